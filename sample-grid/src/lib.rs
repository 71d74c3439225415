//! Times on a uniform sample grid `start + k·period`, `k` an integer sample index.
//!
//! Tools accumulate time in floating point, so a communication point is rarely exactly a
//! grid point. Every model here (and the master) decides which grid point a time means
//! with this one type: grid points are computed from their integer index, never by adding
//! periods up, and a time counts as on the grid within a stated tolerance.

/// Tolerance, in periods, by which a time may fall short of a grid point and still count
/// as having reached it.
pub const INDEX_TOLERANCE: f64 = 1e-6;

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
}
