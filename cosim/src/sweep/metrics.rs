//! Metrics of one run, computed row by row while it runs (no trajectory is kept), and the
//! stop condition that ends a run early.
//!
//! A metric sees the rows a `cosim run` of the same system would write (every output
//! interval) whose time lies in its window, bounds included. A run stopped early has no
//! rows after its stop; a metric whose window it never reached has no value.

use crate::error::Result;
use crate::recorder::{Observer, Row};
use crate::system::Column;

/// `variable`, `abs(variable)`, either compared with a number; a bare variable holds when
/// it is not 0 (a Boolean such as `plant.fallen`).
#[derive(Clone, Debug, PartialEq)]
pub struct Condition {
    pub variable: String,
    pub abs: bool,
    pub op: Op,
    pub threshold: f64,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Op {
    Above,
    AtLeast,
    Below,
    AtMost,
    Equal,
    NotEqual,
}

/// Longest first, so that `>=` is not read as `>`.
const OPS: [(&str, Op); 6] = [
    (">=", Op::AtLeast),
    ("<=", Op::AtMost),
    ("==", Op::Equal),
    ("!=", Op::NotEqual),
    (">", Op::Above),
    ("<", Op::Below),
];

impl Condition {
    /// Reads `plant.fallen`, `abs(plant.theta) > 0.3`, `controller.motor_command <= -127`.
    pub fn parse(text: &str) -> std::result::Result<Condition, String> {
        let expected = || {
            format!(
                "\"{text}\": expected instance.variable or abs(instance.variable), alone or followed by >, >=, <, <=, == or != and a number"
            )
        };
        let (left, op, threshold) = match OPS
            .iter()
            .find_map(|(word, op)| text.split_once(word).map(|s| (s, *op)))
        {
            Some(((left, right), op)) => (left, op, right.trim().parse::<f64>().map_err(|_| expected())?),
            None => (text, Op::NotEqual, 0.0),
        };
        let left = left.trim();
        let (variable, abs) = match left.strip_prefix("abs(").and_then(|l| l.strip_suffix(')')) {
            Some(inner) => (inner.trim(), true),
            None => (left, false),
        };
        if variable.is_empty() || variable.contains(|c: char| c.is_whitespace() || "<>=!".contains(c)) {
            return Err(expected());
        }
        Ok(Condition {
            variable: variable.to_string(),
            abs,
            op,
            threshold,
        })
    }

    #[inline]
    fn holds(&self, value: f64) -> bool {
        let x = if self.abs { value.abs() } else { value };
        match self.op {
            Op::Above => x > self.threshold,
            Op::AtLeast => x >= self.threshold,
            Op::Below => x < self.threshold,
            Op::AtMost => x <= self.threshold,
            Op::Equal => x == self.threshold,
            Op::NotEqual => x != self.threshold,
        }
    }
}

/// What a metric computes over the rows of its window.
#[derive(Clone, Debug, PartialEq)]
pub enum Kind {
    /// Largest |x|.
    MaxAbs,
    /// sqrt(Σx² / n).
    Rms,
    /// Σx / n.
    Mean,
    Min,
    Max,
    /// x at the last row.
    Final,
    /// 1 if the condition held at some row, else 0.
    Any(Condition),
    /// The time of the first row at which the condition held (none: never).
    FirstTime(Condition),
    /// The share of rows at which the condition held (command saturation, for instance).
    Fraction(Condition),
    /// The time from which |x - target| ≤ band held up to the last row (none: not settled).
    SettlingTime {
        target: f64,
        band: f64,
    },
}

/// A kind as a study file names it, before its figures (condition, band) are checked.
///
/// Not a serde-tagged enum on purpose: serde's refusal of an unknown variant cannot name the
/// metric it belongs to, and "metric 'rms_tilt': unknown kind 'rsm' (kinds: …)" is the
/// message users see (docs/sweep.md). [`KindName::ALL`] is the one list of the names.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum KindName {
    MaxAbs,
    Rms,
    Mean,
    Min,
    Max,
    Final,
    Any,
    FirstTime,
    Fraction,
    SettlingTime,
}

impl KindName {
    /// Every kind with its name in the study file, in the order the docs list them.
    pub const ALL: [(&str, KindName); 10] = [
        ("max_abs", KindName::MaxAbs),
        ("rms", KindName::Rms),
        ("mean", KindName::Mean),
        ("min", KindName::Min),
        ("max", KindName::Max),
        ("final", KindName::Final),
        ("any", KindName::Any),
        ("first_time", KindName::FirstTime),
        ("fraction", KindName::Fraction),
        ("settling_time", KindName::SettlingTime),
    ];

    /// The kind a study file's `"kind"` names, or the list of names for the refusal.
    pub fn parse(name: &str) -> std::result::Result<KindName, String> {
        Self::ALL
            .iter()
            .find(|(n, _)| *n == name)
            .map(|(_, kind)| *kind)
            .ok_or_else(|| Self::ALL.map(|(n, _)| n).join(", "))
    }
}

/// A checked metric: its column name, what it computes, on which variable, when.
#[derive(Clone, Debug, PartialEq)]
pub struct Metric {
    pub name: String,
    pub kind: Kind,
    /// The variable it reads (a condition's variable for the condition kinds).
    pub variable: String,
    /// The window, s: rows with `from ≤ t ≤ to` count (to 1e-6 of a step).
    pub from: f64,
    pub to: f64,
}

/// The running state of one metric.
#[derive(Clone, Copy, Debug, Default)]
struct Accumulator {
    rows: u64,
    hits: u64,
    /// Σx or Σx², the extremum, the last value, or a time, by kind.
    value: f64,
    time: Option<f64>,
}

/// The metrics of one run, as an [`Observer`]: fixed-size state per metric, nothing
/// stored per row.
pub struct MetricsRecorder<'a> {
    metrics: &'a [Metric],
    stop_when: Option<&'a Condition>,
    /// Tolerance of the window bounds: 1e-6 of a base step.
    slack: f64,
    /// Column position of each metric's variable, then of the stop condition's.
    columns: Vec<usize>,
    state: Vec<Accumulator>,
    stopped_at: Option<f64>,
}

impl<'a> MetricsRecorder<'a> {
    pub fn new(metrics: &'a [Metric], stop_when: Option<&'a Condition>, step_size: f64) -> MetricsRecorder<'a> {
        MetricsRecorder {
            metrics,
            stop_when,
            slack: step_size * 1e-6,
            columns: Vec::with_capacity(metrics.len() + 1),
            state: vec![Accumulator::default(); metrics.len()],
            stopped_at: None,
        }
    }

    /// When the stop condition held (the run ended there), if it did.
    pub fn stopped_at(&self) -> Option<f64> {
        self.stopped_at
    }

    /// Each metric's value, in declared order; `None` where it has none.
    pub fn values(&self) -> Vec<Option<f64>> {
        self.metrics
            .iter()
            .zip(&self.state)
            .map(|(m, s)| result(m, s))
            .collect()
    }
}

fn result(metric: &Metric, state: &Accumulator) -> Option<f64> {
    if state.rows == 0 {
        return None;
    }
    let n = state.rows as f64;
    match metric.kind {
        Kind::MaxAbs | Kind::Min | Kind::Max | Kind::Final => Some(state.value),
        Kind::Rms => Some((state.value / n).sqrt()),
        Kind::Mean => Some(state.value / n),
        Kind::Any(_) => Some(if state.hits > 0 { 1.0 } else { 0.0 }),
        Kind::Fraction(_) => Some(state.hits as f64 / n),
        Kind::FirstTime(_) | Kind::SettlingTime { .. } => state.time,
    }
}

/// One row into one metric's state.
#[inline]
fn update(kind: &Kind, state: &mut Accumulator, time: f64, x: f64) {
    let first = state.rows == 0;
    state.rows += 1;
    match kind {
        Kind::MaxAbs => state.value = if first { x.abs() } else { state.value.max(x.abs()) },
        Kind::Rms => state.value += x * x,
        Kind::Mean => state.value += x,
        Kind::Min => state.value = if first { x } else { state.value.min(x) },
        Kind::Max => state.value = if first { x } else { state.value.max(x) },
        Kind::Final => state.value = x,
        Kind::Any(condition) | Kind::Fraction(condition) => state.hits += u64::from(condition.holds(x)),
        Kind::FirstTime(condition) => {
            if state.time.is_none() && condition.holds(x) {
                state.time = Some(time);
            }
        }
        Kind::SettlingTime { target, band } => {
            if (x - target).abs() > *band {
                state.time = None;
            } else if state.time.is_none() {
                state.time = Some(time);
            }
        }
    }
}

impl Observer for MetricsRecorder<'_> {
    fn start(&mut self, columns: &[Column]) -> Result<()> {
        let position = |name: &str| {
            columns
                .iter()
                .position(|c| c.name == name)
                .ok_or_else(|| crate::error::system(format!("sweep: '{name}' is not recorded")))
        };
        self.columns.clear();
        for metric in self.metrics {
            self.columns.push(position(&metric.variable)?);
        }
        if let Some(condition) = self.stop_when {
            self.columns.push(position(&condition.variable)?);
        }
        Ok(())
    }

    fn record(&mut self, time: f64, columns: &[Column], row: Row<'_>) -> Result<()> {
        for ((metric, state), &column) in self.metrics.iter().zip(&mut self.state).zip(&self.columns) {
            if time >= metric.from - self.slack && time <= metric.to + self.slack {
                update(&metric.kind, state, time, row.value(&columns[column]));
            }
        }
        if let Some(condition) = self.stop_when
            && condition.holds(row.value(&columns[self.columns[self.metrics.len()]]))
        {
            self.stopped_at = Some(time);
        }
        Ok(())
    }

    fn stop_requested(&self) -> bool {
        self.stopped_at.is_some()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn condition(text: &str) -> Condition {
        Condition::parse(text).unwrap()
    }

    #[test]
    fn conditions_read_a_variable_its_absolute_value_and_a_comparison() {
        assert_eq!(
            condition("plant.fallen"),
            Condition {
                variable: "plant.fallen".into(),
                abs: false,
                op: Op::NotEqual,
                threshold: 0.0
            }
        );
        let saturated = condition(" abs( controller.motor_command ) >= 127 ");
        assert_eq!(
            (saturated.variable.as_str(), saturated.abs),
            ("controller.motor_command", true)
        );
        assert_eq!((saturated.op, saturated.threshold), (Op::AtLeast, 127.0));
        assert!(saturated.holds(-127.0) && !saturated.holds(126.9));
        assert_eq!(condition("plant.p < -0.5").op, Op::Below);
        assert!(condition("plant.p <= -0.5").holds(-0.5));
        assert!(condition("plant.fallen").holds(1.0) && !condition("plant.fallen").holds(0.0));
    }

    #[test]
    fn each_comparison_holds_below_at_and_above_its_threshold_as_its_sign_says() {
        for (text, expected) in [
            ("a.x > 1", [false, false, true]),
            ("a.x >= 1", [false, true, true]),
            ("a.x < 1", [true, false, false]),
            ("a.x <= 1", [true, true, false]),
            ("a.x == 1", [false, true, false]),
            ("a.x != 1", [true, false, true]),
            ("abs(a.x) > 1", [true, false, true]),
        ] {
            let condition = condition(text);
            let at = |x: f64| condition.holds(x);
            let got = if condition.abs {
                [at(-3.0), at(1.0), at(2.0)]
            } else {
                [at(0.5), at(1.0), at(2.0)]
            };
            assert_eq!(got, expected, "{text}");
        }
    }

    #[test]
    fn a_condition_that_does_not_read_says_what_is_expected() {
        let tail = "expected instance.variable or abs(instance.variable), alone or followed by >, >=, <, <=, == or != and a number";
        for text in ["plant.theta > x", "plant.theta >", "", "plant theta", "a.x >> 1"] {
            assert_eq!(Condition::parse(text).unwrap_err(), format!("\"{text}\": {tail}"));
        }
    }

    /// Feeds (time, value) rows into one metric of the given kind over [from, to].
    fn metric(kind: Kind, from: f64, to: f64, rows: &[(f64, f64)]) -> Option<f64> {
        let metric = Metric {
            name: "m".into(),
            kind,
            variable: "a.x".into(),
            from,
            to,
        };
        let mut state = Accumulator::default();
        for &(time, x) in rows.iter().filter(|(t, _)| (from..=to).contains(t)) {
            update(&metric.kind, &mut state, time, x);
        }
        result(&metric, &state)
    }

    #[test]
    fn each_kind_reduces_the_rows_of_its_window() {
        let rows = [(0.0, 1.0), (1.0, -3.0), (2.0, 0.5), (3.0, 0.1), (4.0, -0.05)];
        let all = |kind: Kind| metric(kind, 0.0, 4.0, &rows);
        assert_eq!(all(Kind::MaxAbs), Some(3.0));
        assert_eq!(metric(Kind::MaxAbs, 2.0, 4.0, &rows), Some(0.5));
        assert_eq!(
            all(Kind::Rms),
            Some(((1.0 + 9.0 + 0.25 + 0.01 + 0.0025) / 5.0f64).sqrt())
        );
        assert_eq!(all(Kind::Mean), Some((1.0 - 3.0 + 0.5 + 0.1 - 0.05) / 5.0));
        assert_eq!(
            (all(Kind::Min), all(Kind::Max), all(Kind::Final)),
            (Some(-3.0), Some(1.0), Some(-0.05))
        );
        assert_eq!(all(Kind::Any(condition("a.x < -2"))), Some(1.0));
        assert_eq!(metric(Kind::Any(condition("a.x < -2")), 2.0, 4.0, &rows), Some(0.0));
        assert_eq!(all(Kind::FirstTime(condition("abs(a.x) < 0.2"))), Some(3.0));
        assert_eq!(all(Kind::FirstTime(condition("a.x > 5"))), None);
        assert_eq!(all(Kind::Fraction(condition("abs(a.x) >= 0.5"))), Some(3.0 / 5.0));
        let settling = |band| Kind::SettlingTime { target: 0.0, band };
        assert_eq!(all(settling(0.2)), Some(3.0));
        assert_eq!(all(settling(5.0)), Some(0.0));
        assert_eq!(
            all(settling(0.01)),
            None,
            "outside the band at the last row: not settled"
        );
        assert_eq!(
            metric(Kind::Rms, 5.0, 6.0, &rows),
            None,
            "no row in the window: no value"
        );
    }

    #[test]
    fn settling_is_within_the_band_about_the_target_edges_included() {
        // Target 1, band 0.25 (exact in binary): 1.25 is on the edge and counts as settled.
        let settling = Kind::SettlingTime {
            target: 1.0,
            band: 0.25,
        };
        let rows = [(0.0, 3.0), (1.0, 1.25), (2.0, 0.8), (3.0, 1.1)];
        assert_eq!(metric(settling.clone(), 0.0, 3.0, &rows), Some(1.0));
        let left = [(0.0, 1.0), (1.0, 0.7), (2.0, 0.9), (3.0, 1.0)];
        assert_eq!(
            metric(settling, 0.0, 3.0, &left),
            Some(2.0),
            "0.7 is outside: settled from 2 s"
        );
    }

    #[test]
    fn every_kind_is_read_by_its_name_and_an_unknown_one_lists_them() {
        for (name, kind) in KindName::ALL {
            assert_eq!(KindName::parse(name), Ok(kind));
        }
        assert_eq!(
            KindName::parse("rsm"),
            Err("max_abs, rms, mean, min, max, final, any, first_time, fraction, settling_time".into())
        );
    }

    /// Recorded columns `a.y` and `b.no` of two gains, filled row by row.
    struct Rows {
        layout: crate::system::Layout,
    }

    impl Rows {
        fn new() -> Rows {
            let model = system_description::test_models::gain();
            let names = system_description::test_models::names(&["a", "b"], &model).unwrap();
            let recorded = ["a.y", "b.no"].map(|name| names.variable(name, "test").unwrap());
            Rows {
                layout: crate::system::Layout::new(&names, &[], Vec::new(), &recorded),
            }
        }

        /// Feeds `(time, a.y, b.no)` rows until the recorder asks to stop.
        fn feed(&mut self, recorder: &mut MetricsRecorder, rows: &[(f64, f64, f64)]) {
            recorder.start(&self.layout.columns).unwrap();
            for &(time, y, no) in rows {
                let [column_y, column_no] = [0, 1].map(|i| self.layout.columns[i].port);
                self.layout.outputs.set(column_y, y);
                self.layout.outputs.set(column_no, no);
                let columns = &self.layout.columns;
                recorder.record(time, columns, Row::new(&self.layout.outputs)).unwrap();
                if recorder.stop_requested() {
                    break;
                }
            }
        }
    }

    fn on(variable: &str, kind: Kind, from: f64, to: f64) -> Metric {
        Metric {
            name: format!("{variable} {kind:?}"),
            kind,
            variable: variable.into(),
            from,
            to,
        }
    }

    #[test]
    fn a_window_takes_its_bounds_to_a_millionth_of_a_step() {
        // Steps of 0.1 s: a millionth is 1e-7 s. Rows just inside the slack count, rows
        // just beyond it do not.
        let metrics = [on("a.y", Kind::Mean, 1.0, 2.0), on("b.no", Kind::Max, 1.0, 2.0)];
        let mut recorder = MetricsRecorder::new(&metrics, None, 0.1);
        let rows = [
            (1.0 - 2e-7, 100.0, 100.0),
            (1.0 - 5e-8, 1.0, 1.0),
            (1.5, 2.0, 2.0),
            (2.0 + 5e-8, 6.0, 6.0),
            (2.0 + 2e-7, -100.0, 100.0),
        ];
        Rows::new().feed(&mut recorder, &rows);
        assert_eq!(recorder.values(), [Some(3.0), Some(6.0)]);
        assert_eq!(recorder.stopped_at(), None);
    }

    #[test]
    fn the_stop_condition_ends_the_run_at_its_first_row_on_its_own_column() {
        // The metrics read a.y; the stop reads b.no, which they do not.
        let metrics = [on("a.y", Kind::Final, 0.0, 10.0), on("a.y", Kind::Max, 0.0, 10.0)];
        let stop = condition("b.no >= 2");
        let mut recorder = MetricsRecorder::new(&metrics, Some(&stop), 0.1);
        let rows = [(0.0, 5.0, 0.0), (0.1, 7.0, 1.0), (0.2, 4.0, 2.0), (0.3, 9.0, 3.0)];
        Rows::new().feed(&mut recorder, &rows);
        assert_eq!(recorder.stopped_at(), Some(0.2));
        assert_eq!(recorder.values(), [Some(4.0), Some(7.0)], "no row after the stop");
    }

    #[test]
    fn a_metric_or_stop_on_a_variable_not_recorded_is_refused_by_name() {
        let columns = Rows::new().layout.columns;
        let metrics = [on("a.no", Kind::Max, 0.0, 1.0)];
        let refused = MetricsRecorder::new(&metrics, None, 0.1).start(&columns).unwrap_err();
        assert_eq!(refused.to_string(), "sweep: 'a.no' is not recorded");
        let stop = condition("b.y > 1");
        let refused = MetricsRecorder::new(&[], Some(&stop), 0.1).start(&columns).unwrap_err();
        assert_eq!(refused.to_string(), "sweep: 'b.y' is not recorded");
    }
}
