//! The first stage: start, stop, step, output interval and step multiples, all checked to
//! be whole numbers of base steps, so that time is a tick count and never drifts.

use crate::SystemDescription;
use crate::error::{Result, number, system};
use sample_grid::SampleGrid;

/// The clock of a run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Timing {
    pub start_time: f64,
    pub step_size: f64,
    pub stop_time: f64,
    /// Number of base steps from start to stop.
    pub steps: u64,
    /// Record every `decimation` base steps.
    pub decimation: u64,
}

impl Timing {
    pub fn check(description: &SystemDescription) -> Result<Timing> {
        let (start_time, step_size, stop_time) = (description.start_time, description.step_size, description.stop_time);
        if !(step_size.is_finite() && step_size > 0.0) {
            return Err(system(format!(
                "step_size must be positive and finite, got {}",
                number(step_size)
            )));
        }
        if !start_time.is_finite() {
            return Err(system(format!("start_time must be finite, got {start_time}")));
        }
        if !(stop_time.is_finite() && stop_time > start_time) {
            return Err(system(format!(
                "stop_time {} must be finite and after start_time {}",
                number(stop_time),
                number(start_time)
            )));
        }
        let ratio = (stop_time - start_time) / step_size;
        let steps = ratio.round();
        // A tick is a grid index (`i64`): every tick of a run must be one.
        if steps >= i64::MAX as f64 {
            return Err(system(format!(
                "stop_time - start_time = {} is {} steps of step_size {}: more than a run can count",
                number(stop_time - start_time),
                number(ratio),
                number(step_size)
            )));
        }
        if (ratio - steps).abs() > 1e-6 || steps < 1.0 {
            return Err(system(format!(
                "stop_time - start_time = {} is not a whole multiple of step_size {}",
                number(stop_time - start_time),
                number(step_size)
            )));
        }
        let timing = Timing {
            start_time,
            step_size,
            stop_time,
            steps: steps as u64,
            decimation: decimation(description.output_interval, step_size)?,
        };
        for spec in &description.fmus {
            if spec.step_multiple == 0 || !timing.steps.is_multiple_of(spec.step_multiple) {
                return Err(system(format!(
                    "instance '{}': step_multiple {} must be at least 1 and divide the {} base steps",
                    spec.name, spec.step_multiple, timing.steps
                )));
            }
        }
        Ok(timing)
    }

    /// Time of a tick: the point of that index on the grid `start_time + k·step_size`,
    /// computed from the count so it never drifts.
    #[inline]
    pub fn time_at(&self, tick: u64) -> f64 {
        let index = i64::try_from(tick).expect("Timing::check keeps a run below i64::MAX steps");
        SampleGrid::new(self.start_time, self.step_size).point(index)
    }
}

/// Base steps between recorded rows.
fn decimation(output_interval: Option<f64>, step_size: f64) -> Result<u64> {
    let Some(interval) = output_interval else {
        return Ok(1);
    };
    let ratio = interval / step_size;
    if interval.is_nan() || interval <= 0.0 || (ratio - ratio.round()).abs() > 1e-6 || ratio.round() < 1.0 {
        return Err(system(format!(
            "output_interval {} is not a positive multiple of step_size {}",
            number(interval),
            number(step_size)
        )));
    }
    Ok(ratio.round() as u64)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Base;

    /// The timing of a one-instance system with these top-level fields.
    fn timing(fields: &str) -> Result<Timing> {
        let json = format!(r#"{{ "fmus": [{{ "path": "g.fmu", "name": "g", "step_multiple": 2 }}], {fields} }}"#);
        Timing::check(&SystemDescription::from_json("t.json", &json, Base::CurrentDir)?)
    }

    fn error(fields: &str) -> String {
        timing(fields).expect_err("refused").to_string()
    }

    #[test]
    fn an_infinite_start_is_named_as_such() {
        let json = r#"{ "fmus": [], "stop_time": 1, "step_size": 0.1 }"#;
        let mut description = SystemDescription::from_json("t.json", json, Base::CurrentDir).unwrap();
        description.start_time = f64::NEG_INFINITY;
        assert_eq!(
            Timing::check(&description).unwrap_err().to_string(),
            "start_time must be finite, got -inf"
        );
    }

    #[test]
    fn counts_base_steps_and_steps_between_rows() {
        let clock =
            timing(r#""start_time": 0.3, "stop_time": 1.3, "step_size": 0.01, "output_interval": 0.1"#).unwrap();
        assert_eq!((clock.steps, clock.decimation), (100, 10));
        assert_eq!(clock.time_at(100), 0.3 + 100.0 * 0.01);
        assert_eq!(timing(r#""stop_time": 1, "step_size": 0.5"#).unwrap().decimation, 1);
        // The shortest run and interval: one step.
        let json = r#"{ "fmus": [], "stop_time": 1, "step_size": 1, "output_interval": 1 }"#;
        let one = Timing::check(&SystemDescription::from_json("t.json", json, Base::CurrentDir).unwrap()).unwrap();
        assert_eq!((one.steps, one.decimation), (1, 1));
    }

    #[test]
    fn refuses_what_is_no_whole_number_of_steps() {
        // One row per refusal, word for word.
        #[rustfmt::skip]
        let refused = [
            (r#""stop_time": 1, "step_size": 0"#, "step_size must be positive and finite, got 0"),
            (r#""start_time": 2, "stop_time": 1, "step_size": 0.1"#, "stop_time 1 must be finite and after start_time 2"),
            (r#""stop_time": 1, "step_size": 0.3"#, "stop_time - start_time = 1 is not a whole multiple of step_size 0.3"),
            (r#""stop_time": 1e300, "step_size": 0.5"#, "stop_time - start_time = 1e300 is 2e300 steps of step_size 0.5: more than a run can count"),
            (r#""stop_time": 1e19, "step_size": 1"#, "stop_time - start_time = 10000000000000000000 is 10000000000000000000 steps of step_size 1: more than a run can count"),
            (r#""stop_time": 1, "step_size": 0.1, "output_interval": 0.15"#, "output_interval 0.15 is not a positive multiple of step_size 0.1"),
            (r#""stop_time": 0.5, "step_size": 0.1"#, "instance 'g': step_multiple 2 must be at least 1 and divide the 5 base steps"),
            (r#""start_time": 1, "stop_time": 1, "step_size": 0.1"#, "stop_time 1 must be finite and after start_time 1"),
            (r#""stop_time": 1e-9, "step_size": 1"#, "stop_time - start_time = 0.000000001 is not a whole multiple of step_size 1"),
            (r#""stop_time": 1, "step_size": 0.5, "output_interval": 1e-9"#, "output_interval 0.000000001 is not a positive multiple of step_size 0.5"),
        ];
        for (fields, message) in refused {
            assert_eq!(error(fields), message, "{fields}");
        }
        // JSON has no NaN, but a study or the command line can give one.
        assert_eq!(
            decimation(Some(f64::NAN), 0.5).unwrap_err().to_string(),
            "output_interval NaN is not a positive multiple of step_size 0.5"
        );
    }
}
