//! Designs of experiments: the points of a study, each a value per varied parameter.
//!
//! A full grid (every combination, the first parameter varying slowest), a uniform random
//! sample, a Latin-hypercube sample (each parameter's range cut into `count` strata, one
//! point in each), or an explicit list. The samples come from SplitMix64 seeded by the
//! study: written out here rather than taken from a crate, so the same study gives the same
//! points in every version of the tool.

use serde::Deserialize;

/// How values are spread between `from` and `to`.
#[derive(Clone, Copy, Debug, Default, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum Scale {
    #[default]
    Linear,
    /// Evenly spread in the logarithm (from and to of one sign, not zero).
    Log,
}

/// A range of one parameter: `count` grid values, or the bounds of a sample.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Range {
    pub from: f64,
    pub to: f64,
    pub scale: Scale,
}

impl Range {
    /// The point at fraction `u` of the range (0 at `from`, 1 at `to`).
    pub fn at(&self, u: f64) -> f64 {
        match self.scale {
            Scale::Linear => self.from + (self.to - self.from) * u,
            Scale::Log => self.from.signum() * (self.from.abs().ln() * (1.0 - u) + self.to.abs().ln() * u).exp(),
        }
    }

    /// `count` values from `from` to `to`, both included (`from` alone for one), each
    /// rounded to 12 significant digits: 0 to 0.3 in 7 gives 0.05, 0.1, ... as one would
    /// write them, not 0.19999999999999998 (the runs are then repeatable by hand).
    pub fn values(&self, count: usize) -> Vec<f64> {
        if count == 1 {
            return vec![self.from];
        }
        (0..count)
            .map(|i| match i {
                0 => self.from,
                i if i == count - 1 => self.to,
                i => twelve_digits(self.at(i as f64 / (count - 1) as f64)),
            })
            .collect()
    }
}

fn twelve_digits(value: f64) -> f64 {
    format!("{value:.11e}").parse().unwrap_or(value)
}

/// SplitMix64 (Steele, Lea, Flood 2014): small, fast, and fixed by its definition.
pub struct SplitMix64(u64);

impl SplitMix64 {
    pub fn new(seed: u64) -> SplitMix64 {
        SplitMix64(seed)
    }

    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in [0, 1), on the 2⁻⁵³ grid.
    pub fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// The `unit()` of draw number `draw` (from 0) of the generator seeded with `seed`,
    /// without the draws before it: SplitMix64's state is a counter.
    pub fn unit_at(seed: u64, draw: u64) -> f64 {
        SplitMix64::new(seed.wrapping_add(draw.wrapping_mul(0x9E37_79B9_7F4A_7C15))).unit()
    }

    /// Uniform in 0..n (n ≥ 1), without modulo bias worth speaking of for n ≪ 2⁶⁴.
    fn below(&mut self, n: usize) -> usize {
        ((u128::from(self.next_u64()) * n as u128) >> 64) as usize
    }
}

/// `count` points, each parameter's range cut into `count` equal strata (in its scale)
/// with exactly one point in each, strata paired at random between parameters.
pub fn latin_hypercube(ranges: &[Range], count: usize, seed: u64) -> Vec<Vec<f64>> {
    assert!(count <= MAX_LATIN_HYPERCUBE, "checked before");
    let mut rng = SplitMix64::new(seed);
    let mut points = vec![Vec::with_capacity(ranges.len()); count];
    for range in ranges {
        let mut strata: Vec<usize> = (0..count).collect();
        for i in (1..count).rev() {
            strata.swap(i, rng.below(i + 1));
        }
        for (point, stratum) in points.iter_mut().zip(strata) {
            point.push(range.at((stratum as f64 + rng.unit()) / count as f64));
        }
    }
    points
}

/// The runs a study may have unless it sets `max_runs` (docs/sweep.md): ten times the
/// largest study in the docs' examples times ten thousand; its designs are never built in
/// memory, so the limit guards against a typo that would run for years, not against
/// memory.
pub const MAX_RUNS: u64 = 100_000_000;

/// Points of a Latin hypercube at most: it is built in memory (8 bytes per value).
pub const MAX_LATIN_HYPERCUBE: usize = 10_000_000;

/// The points of a design, each made when it is asked for: a grid or a random sample
/// takes memory for its axes or ranges only, whatever its size.
#[derive(Clone, Debug)]
pub enum Points {
    /// No design: one point without values.
    Single,
    /// Every combination of the axes' values, the first axis varying slowest.
    Grid(Vec<Vec<f64>>),
    /// `count` points drawn uniformly in the ranges from SplitMix64 seeded with `seed`,
    /// one draw per value in point order; `whole` rounds a range's values (an Integer
    /// parameter).
    Random {
        ranges: Vec<Range>,
        whole: Vec<bool>,
        count: usize,
        seed: u64,
    },
    /// Points built ahead (a list, a Latin hypercube).
    Table(Vec<Vec<f64>>),
}

impl Points {
    /// How many points; saturated at `u64::MAX`.
    pub fn count(&self) -> u64 {
        match self {
            Points::Single => 1,
            Points::Grid(axes) => axes
                .iter()
                .try_fold(1u64, |product, axis| product.checked_mul(axis.len() as u64))
                .unwrap_or(u64::MAX),
            Points::Random { count, .. } => *count as u64,
            Points::Table(points) => points.len() as u64,
        }
    }

    /// Values per point.
    pub fn dimensions(&self) -> usize {
        match self {
            Points::Single => 0,
            Points::Grid(axes) => axes.len(),
            Points::Random { ranges, .. } => ranges.len(),
            Points::Table(points) => points.first().map_or(0, Vec::len),
        }
    }

    /// Point `index` (below [`Points::count`]).
    pub fn point(&self, index: usize) -> Vec<f64> {
        match self {
            Points::Single => Vec::new(),
            Points::Grid(axes) => {
                let mut rest = index;
                let mut point = vec![0.0; axes.len()];
                for (value, axis) in point.iter_mut().zip(axes).rev() {
                    *value = axis[rest % axis.len()];
                    rest /= axis.len();
                }
                point
            }
            Points::Random {
                ranges, whole, seed, ..
            } => {
                let first = index as u64 * ranges.len() as u64;
                let draw = |(offset, (range, whole)): (usize, (&Range, &bool))| {
                    let value = range.at(SplitMix64::unit_at(*seed, first + offset as u64));
                    if *whole { value.round() } else { value }
                };
                ranges.iter().zip(whole).enumerate().map(draw).collect()
            }
            Points::Table(points) => points[index].clone(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn linear(from: f64, to: f64) -> Range {
        Range {
            from,
            to,
            scale: Scale::Linear,
        }
    }

    #[test]
    fn ranges_include_both_ends_in_either_scale() {
        assert_eq!(linear(1.0, 2.0).values(5), [1.0, 1.25, 1.5, 1.75, 2.0]);
        assert_eq!(linear(3.0, 7.0).values(1), [3.0]);
        assert_eq!(linear(0.0, 0.3).values(7), [0.0, 0.05, 0.1, 0.15, 0.2, 0.25, 0.3]);
        assert_eq!(linear(-100.0, -3000.0).values(12)[1], -363.636363636);
        let log = Range {
            from: -1.0,
            to: -100.0,
            scale: Scale::Log,
        };
        let values = log.values(3);
        assert_eq!((values[0], values[2]), (-1.0, -100.0));
        assert_eq!(values, [-1.0, -10.0, -100.0]);
    }

    fn all(points: &Points) -> Vec<Vec<f64>> {
        (0..points.count() as usize).map(|i| points.point(i)).collect()
    }

    #[test]
    fn a_grid_varies_the_first_axis_slowest() {
        let points = Points::Grid(vec![vec![1.0, 2.0], vec![10.0, 20.0, 30.0]]);
        let expected: Vec<Vec<f64>> = [[1., 10.], [1., 20.], [1., 30.], [2., 10.], [2., 20.], [2., 30.]]
            .iter()
            .map(|p| p.to_vec())
            .collect();
        assert_eq!((points.count(), points.dimensions()), (6, 2));
        assert_eq!(all(&points), expected);
    }

    #[test]
    fn a_huge_grid_is_counted_not_built() {
        let axis: Vec<f64> = (0..1000).map(f64::from).collect();
        let points = Points::Grid(vec![axis.clone(), axis.clone(), axis]);
        assert_eq!(points.count(), 1_000_000_000);
        assert_eq!(points.point(999_999_999), [999.0, 999.0, 999.0]);
        assert_eq!(points.point(1_002_003), [1.0, 2.0, 3.0]);
        let wide = Points::Grid(vec![vec![0.0, 1.0]; 65]);
        assert_eq!(wide.count(), u64::MAX, "a count past u64 saturates");
    }

    #[test]
    fn splitmix64_gives_the_published_sequence() {
        // The first outputs for seed 1234567 of the reference implementation (prng.di.unimi.it).
        let mut rng = SplitMix64::new(1234567);
        let first: Vec<u64> = (0..3).map(|_| rng.next_u64()).collect();
        assert_eq!(first, [6457827717110365317, 3203168211198807973, 9817491932198370423]);
    }

    #[test]
    fn a_latin_hypercube_puts_one_point_in_every_stratum() {
        let ranges = [linear(0.0, 1.0), linear(-10.0, 10.0)];
        let points = latin_hypercube(&ranges, 50, 7);
        for (axis, range) in ranges.iter().enumerate() {
            let mut strata: Vec<usize> = points
                .iter()
                .map(|p| ((p[axis] - range.from) / (range.to - range.from) * 50.0) as usize)
                .collect();
            strata.sort_unstable();
            assert_eq!(strata, (0..50).collect::<Vec<_>>(), "axis {axis}");
        }
        assert_eq!(points, latin_hypercube(&ranges, 50, 7), "the seed fixes the points");
        assert_ne!(points, latin_hypercube(&ranges, 50, 8));
    }

    fn random(ranges: &[Range], count: usize, seed: u64) -> Points {
        Points::Random {
            ranges: ranges.to_vec(),
            whole: vec![false; ranges.len()],
            count,
            seed,
        }
    }

    #[test]
    fn random_points_stay_in_their_ranges() {
        let points = all(&random(&[linear(2.0, 3.0)], 200, 1));
        assert!(points.iter().all(|p| (2.0..3.0).contains(&p[0])));
        let mean = points.iter().map(|p| p[0]).sum::<f64>() / 200.0;
        assert!((mean - 2.5).abs() < 0.05, "{mean}");
    }

    #[test]
    fn a_random_point_is_the_draws_of_one_sequence_in_point_order() {
        let ranges = [linear(0.0, 1.0), linear(-5.0, 5.0)];
        let mut rng = SplitMix64::new(42);
        let sequential: Vec<Vec<f64>> = (0..50)
            .map(|_| ranges.iter().map(|range| range.at(rng.unit())).collect())
            .collect();
        assert_eq!(all(&random(&ranges, 50, 42)), sequential);
        let whole = Points::Random {
            ranges: vec![linear(0.0, 10.0)],
            whole: vec![true],
            count: 20,
            seed: 3,
        };
        assert!(all(&whole).iter().all(|p| p[0].fract() == 0.0));
    }
}
