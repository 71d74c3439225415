//! Values that drive inputs from outside the system: simple signals or CSV columns.
//! Built once; evaluation in the hot loop allocates nothing.

use crate::Shape;
use std::sync::Arc;

/// One input source: a shape, or a column of a CSV table.
#[derive(Clone)]
pub enum Source {
    Shape(Shape),
    /// Linear interpolation between samples (Real inputs) or the last sample at or before
    /// `t` (Integer and Boolean inputs), as fmpy does; held constant outside the table.
    Table {
        time: Arc<Vec<f64>>,
        values: Arc<Vec<f64>>,
        interpolate: bool,
        cursor: usize,
    },
}

impl Source {
    /// The value at `now`; times must not decrease between calls (the cursor only moves on).
    pub fn at(&mut self, now: f64) -> f64 {
        match self {
            Source::Shape(shape) => shape.at(now),
            Source::Table {
                time,
                values,
                interpolate,
                cursor,
            } => {
                let samples = time.len();
                if samples == 0 {
                    return 0.0;
                }
                if now <= time[0] {
                    return values[0];
                }
                while *cursor + 1 < samples && time[*cursor + 1] <= now {
                    *cursor += 1;
                }
                let last = *cursor;
                if last + 1 >= samples || !*interpolate {
                    return values[last];
                }
                // t0 <= now < t1: the cursor stops at the last row at or before `now`, so a
                // repeated time (a jump) is passed over and t1 - t0 is never 0.
                let (t0, t1) = (time[last], time[last + 1]);
                values[last] + (values[last + 1] - values[last]) * (now - t0) / (t1 - t0)
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn table(interpolate: bool) -> Source {
        Source::Table {
            time: Arc::new(vec![0.0, 1.0, 1.0, 2.0]),
            values: Arc::new(vec![0.0, 10.0, 20.0, 30.0]),
            interpolate,
            cursor: 0,
        }
    }

    #[test]
    fn tables_interpolate_reals_and_hold_discrete_values() {
        let mut real = table(true);
        let got: Vec<f64> = [-1.0, 0.5, 1.0, 1.5, 3.0].iter().map(|t| real.at(*t)).collect();
        assert_eq!(got, [0.0, 5.0, 20.0, 25.0, 30.0]);
        let mut discrete = table(false);
        let got: Vec<f64> = [0.5, 1.0, 1.5, 3.0].iter().map(|t| discrete.at(*t)).collect();
        assert_eq!(got, [0.0, 20.0, 20.0, 30.0]);
        // Between rows 2 s apart, from a value that is not 0: the straight line.
        let mut wide = Source::Table {
            time: Arc::new(vec![1.0, 3.0]),
            values: Arc::new(vec![2.0, 12.0]),
            interpolate: true,
            cursor: 0,
        };
        let got: Vec<f64> = [1.5, 2.0, 2.5].iter().map(|t| wide.at(*t)).collect();
        assert_eq!(got, [4.5, 7.0, 9.5]);
    }

    #[test]
    fn shapes() {
        let step = Shape::Step {
            time: 1.0,
            before: 2.0,
            after: 3.0,
        };
        assert_eq!((step.at(0.999), step.at(1.0)), (2.0, 3.0));
        let ramp = Shape::Ramp {
            start: 1.0,
            slope: 2.0,
            offset: 1.0,
        };
        assert_eq!((ramp.at(0.0), ramp.at(2.0)), (1.0, 3.0));
        let pulse = Shape::Pulse {
            time: 1.0,
            duration: 0.5,
            amplitude: 4.0,
            offset: 0.0,
        };
        assert_eq!([0.9, 1.0, 1.49, 1.5].map(|t| pulse.at(t)), [0.0, 4.0, 4.0, 0.0]);
        let halved = Shape::Pulse {
            time: 5.0,
            duration: 3.0,
            amplitude: 180.28,
            offset: -360.56,
        };
        assert_eq!(
            [4.999, 5.0, 7.999, 8.0].map(|t| halved.at(t)),
            [-360.56, -180.28, -180.28, -360.56]
        );
    }
}
