//! Times on a uniform sample grid `start + k·period`, `k` an integer sample index.
//!
//! Tools accumulate time in floating point, so a communication point is rarely exactly a
//! grid point. Every model here (and the master) decides which grid point a time means
//! with this one type: grid points are computed from their integer index, never by adding
//! periods up, and a time counts as on the grid within a stated tolerance.

/// Tolerance, in periods, by which a time may fall short of a grid point and still count
/// as having reached it.
pub const INDEX_TOLERANCE: f64 = 1e-6;

/// Relative precision of a tool's times: within `TIME_EPSILON·(1 + |t|)` of a grid point,
/// a time is that point (tools accumulate time in floating point).
pub const TIME_EPSILON: f64 = 1e-12;

/// The largest time tolerance, in periods: a wider one would swallow whole steps at large
/// times.
pub const MAX_TOLERANCE: f64 = 1e-3;

/// How many float spacings of a time its tolerance must span, so that a tool's rounding
/// of that time still lands within it.
const SPACINGS_PER_TOLERANCE: f64 = 8.0;

/// Why a grid cannot serve a time: floating-point numbers near it are too far apart to
/// tell its grid points from their neighbours.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Unresolvable {
    pub time: f64,
    pub period: f64,
}

impl std::fmt::Display for Unresolvable {
    fn fmt(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        write!(
            f,
            "time {:e} s cannot be resolved on a grid of {:e} s: floating-point numbers there are {:e} s apart; \
             start nearer to 0 or use a longer period",
            self.time,
            self.period,
            spacing(self.time)
        )
    }
}

/// The distance from `time` to the next larger float in magnitude.
fn spacing(time: f64) -> f64 {
    let magnitude = time.abs();
    f64::from_bits(magnitude.to_bits() + 1) - magnitude
}

/// The grid `start + k·period`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SampleGrid {
    pub start: f64,
    pub period: f64,
}

impl SampleGrid {
    pub fn new(start: f64, period: f64) -> Self {
        SampleGrid { start, period }
    }

    /// Grid point `index`: `start + index·period`.
    pub fn point(&self, index: i64) -> f64 {
        self.start + index as f64 * self.period
    }

    /// The index of the last grid point at or before `time`, allowing `time` to fall
    /// short of it by [`INDEX_TOLERANCE`] periods.
    pub fn index_at_or_before(&self, time: f64) -> i64 {
        ((time - self.start) / self.period + INDEX_TOLERANCE).floor() as i64
    }

    /// How far `time` may lie from a grid point and still be that point: [`TIME_EPSILON`]
    /// relative to the time, at most [`MAX_TOLERANCE`] periods; refused where floats near
    /// `time` are too coarse for that.
    pub fn tolerance_at(&self, time: f64) -> Result<f64, Unresolvable> {
        let tolerance = (TIME_EPSILON * (1.0 + time.abs())).min(MAX_TOLERANCE * self.period);
        if SPACINGS_PER_TOLERANCE * spacing(time) > tolerance {
            return Err(Unresolvable {
                time,
                period: self.period,
            });
        }
        Ok(tolerance)
    }

    /// As [`index_at_or_before`](Self::index_at_or_before), allowing `time` to fall short
    /// by `tolerance` too (a tolerance from [`tolerance_at`](Self::tolerance_at)).
    pub fn index_reached(&self, time: f64, tolerance: f64) -> i64 {
        ((time - self.start) / self.period + INDEX_TOLERANCE.max(tolerance / self.period)).floor() as i64
    }

    /// The first grid point later than `time` by more than `tolerance`. It always lies
    /// ahead, so a loop stepping from point to point makes progress.
    pub fn next_point_after(&self, time: f64, tolerance: f64) -> f64 {
        let mut index = self.index_at_or_before(time) + 1;
        while self.point(index) - time <= tolerance {
            index += 1;
        }
        self.point(index)
    }

    /// The index of the grid point nearest to `time`.
    pub fn nearest_index(&self, time: f64) -> i64 {
        ((time - self.start) / self.period).round() as i64
    }

    /// The nearest grid point if `time` lies within `epsilon` of it, else `time` itself.
    pub fn snap(&self, time: f64, epsilon: f64) -> f64 {
        let nearest = self.point(self.nearest_index(time));
        if (time - nearest).abs() <= epsilon {
            nearest
        } else {
            time
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn points_come_from_the_index_not_from_adding_periods() {
        let grid = SampleGrid::new(0.0, 0.001);
        let mut added = 0.0;
        for _ in 0..1000 {
            added += 0.001;
        }
        assert_ne!(added, 1.0, "adding periods drifts");
        assert_eq!(grid.point(1000), 1.0);
        assert_eq!(SampleGrid::new(0.2, 0.001).point(3), 0.2 + 3.0 * 0.001);
        assert_eq!(grid.point(-2), -0.002);
    }

    #[test]
    fn index_at_or_before_tolerates_accumulated_time() {
        let mut time = 0.0;
        for _ in 0..10 {
            time += 0.1;
        }
        assert!(time < 1.0, "ten steps of 0.1 fall short of 1");
        assert_eq!(SampleGrid::new(0.0, 0.1).index_at_or_before(time), 10);
        let grid = SampleGrid::new(0.0, 0.001);
        assert_eq!(grid.index_at_or_before(0.0025), 2);
        assert_eq!(grid.index_at_or_before(0.001 - 2e-9), 0, "beyond the tolerance");
        assert_eq!(SampleGrid::new(1.0, 0.001).index_at_or_before(0.5), -500);
        assert_eq!(SampleGrid::new(0.2, 0.001).index_at_or_before(0.2 + 3.0 * 0.001), 3);
    }

    #[test]
    fn snap_moves_only_times_within_epsilon_of_a_point() {
        let grid = SampleGrid::new(0.5, 0.01);
        assert_eq!(grid.snap(0.53 + 1e-13, 1e-12), grid.point(3));
        assert_eq!(grid.snap(0.53 - 1e-13, 1e-12), grid.point(3));
        assert_eq!(grid.snap(0.531, 1e-12), 0.531);
        assert_eq!(grid.nearest_index(0.536), 4);
    }

    #[test]
    fn the_tolerance_is_relative_to_the_time_but_never_wider_than_a_thousandth_period() {
        let grid = SampleGrid::new(0.0, 0.001);
        assert_eq!(grid.tolerance_at(10.0), Ok(TIME_EPSILON * 11.0));
        assert_eq!(grid.tolerance_at(1e8), Ok(1e-6));
        let refused = grid.tolerance_at(1e10).unwrap_err();
        assert_eq!(
            refused,
            Unresolvable {
                time: 1e10,
                period: 0.001
            }
        );
        assert!(
            refused
                .to_string()
                .starts_with("time 1e10 s cannot be resolved on a grid of 1e-3 s")
        );
        assert!(SampleGrid::new(0.0, 1.0).tolerance_at(1e10).is_ok());
    }

    /// A tolerance must span eight float spacings: one of exactly eight is served, one a
    /// hair narrower is refused.
    #[test]
    fn a_tolerance_of_exactly_eight_spacings_is_enough() {
        let time = 1e6;
        let eight = 8.0 * spacing(time);
        let period = eight / MAX_TOLERANCE;
        let grid = SampleGrid::new(0.0, period);
        assert_eq!(
            grid.tolerance_at(time),
            Ok(eight),
            "MAX_TOLERANCE periods, exactly eight spacings"
        );
        let narrower = SampleGrid::new(0.0, f64::from_bits(period.to_bits() - 1));
        assert!(narrower.tolerance_at(time).is_err());
    }

    #[test]
    fn large_times_reach_and_pass_their_grid_points() {
        let start = 1e8;
        let grid = SampleGrid::new(start, 0.001);
        let tolerance = grid.tolerance_at(start + 1.0).unwrap();
        for index in [1, 7, 999, 1000] {
            let time = start + index as f64 * 0.001;
            assert_eq!(grid.index_reached(time, tolerance), index, "at index {index}");
            assert!(grid.next_point_after(time, tolerance) > time + tolerance);
        }
        assert_eq!(
            grid.index_at_or_before(grid.point(4)),
            3,
            "the fixed tolerance alone is swallowed"
        );
    }
}
