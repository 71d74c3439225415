//! Values that drive inputs from outside the system: simple signals or CSV columns.
//! Built once; evaluation in the hot loop allocates nothing.

use crate::system_description::Shape;
use std::sync::Arc;

/// One input source: a shape, or a column of a CSV table.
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
    /// The value at `t`; times must not decrease between calls (the cursor only moves on).
    pub fn at(&mut self, t: f64) -> f64 {
        match self {
            Source::Shape(shape) => shape.at(t),
            Source::Table {
                time,
                values,
                interpolate,
                cursor,
            } => {
                let n = time.len();
                if n == 0 {
                    return 0.0;
                }
                if t <= time[0] {
                    return values[0];
                }
                while *cursor + 1 < n && time[*cursor + 1] <= t {
                    *cursor += 1;
                }
                let i = *cursor;
                if i + 1 >= n || !*interpolate {
                    return values[i];
                }
                let (t0, t1) = (time[i], time[i + 1]);
                if t1 == t0 {
                    return values[i + 1];
                }
                values[i] + (values[i + 1] - values[i]) * (t - t0) / (t1 - t0)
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
        };
        assert_eq!([0.9, 1.0, 1.49, 1.5].map(|t| pulse.at(t)), [0.0, 4.0, 4.0, 0.0]);
    }
}
