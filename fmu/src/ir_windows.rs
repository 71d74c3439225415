//! The GP2D120's own timing (`ir_timing` = averaged): each sensor measures over a window of
//! its own period, averages the distance over it and shows the mean a short delay after the
//! window ends. The four sensors are not synchronised: each period is drawn once per run
//! from the data sheet's spread, each phase at random.
//!
//! The average is the mean of the distance at the solver's grid points inside the window
//! (start included, end excluded): the sensor's LED pulses many times per measurement, and
//! the solver grid (1 ms by default) is where the state is known exactly.

use robot_physics::sensors::Noise;
use serde::{Deserialize, Serialize};

/// One sensor's measuring windows and the reading it has in flight.
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
pub struct MeasuringWindow {
    /// Its measuring period, s.
    pub period: f64,
    /// When its first window ends, an offset from the start in [0, period), s.
    pub phase: f64,
    /// Index of the current window: window k ends at phase + k·period (window 0 began
    /// before the start; it averages what the sensor saw since then).
    index: u64,
    sum: f64,
    samples: u32,
    /// The last finished window's reading (ADC counts) and when it reaches the output.
    pub pending: Option<(f64, i32)>,
}

impl MeasuringWindow {
    /// A sensor whose period is drawn uniformly from `mean ± spread` and whose phase is
    /// drawn uniformly in its period, both from `draws`.
    pub fn drawn(mean: f64, spread: f64, draws: &mut Noise) -> Self {
        let period = mean + spread * (2.0 * draws.uniform() - 1.0);
        let phase = period * (1.0 - draws.uniform());
        MeasuringWindow {
            period,
            phase,
            ..Self::default()
        }
    }

    /// When the current window ends.
    pub fn end(&self) -> f64 {
        self.phase + self.index as f64 * self.period
    }

    /// Takes the distance sampled at `time` (a solver grid point, offset from the start);
    /// first closes the window if it has ended by `time` (within `epsilon`), handing its
    /// mean distance to `reading`, whose counts go out `delay` after the window's end.
    pub fn sample(&mut self, time: f64, distance: f64, epsilon: f64, delay: f64, reading: impl FnOnce(f64) -> i32) {
        if time >= self.end() - epsilon {
            let end = self.end();
            if self.samples > 0 {
                self.pending = Some((end + delay, reading(self.sum / f64::from(self.samples))));
            }
            (self.sum, self.samples) = (0.0, 0);
            // A window shorter than a solver step may pass without a sample of its own.
            while time >= self.end() - epsilon {
                self.index += 1;
            }
        }
        self.sum += distance;
        self.samples += 1;
    }

    /// The reading in flight if it is due by `time`; it leaves the window.
    pub fn due(&mut self, time: f64, epsilon: f64) -> Option<i32> {
        match self.pending {
            Some((at, counts)) if at - time <= epsilon => {
                self.pending = None;
                Some(counts)
            }
            _ => None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A sensor with this period and phase that has sampled nothing yet.
    fn fresh(period: f64, phase: f64) -> MeasuringWindow {
        MeasuringWindow {
            period,
            phase,
            ..MeasuringWindow::default()
        }
    }

    /// A 10 ms window on a 1 ms grid ending at 4 ms: the first reading is the mean of the
    /// samples at 0–3 ms, the next of 4–13 ms, each out 2 ms after its window's end.
    #[test]
    fn a_window_averages_its_samples_and_delivers_after_its_end() {
        let mut window = fresh(0.010, 0.004);
        let mut means = Vec::new();
        for step in 0..=14 {
            let time = f64::from(step) * 0.001;
            window.sample(time, f64::from(step), 1e-12, 0.002, |mean| {
                means.push(mean);
                step
            });
            if step == 4 {
                assert_eq!(window.pending, Some((0.006, 4)));
                assert_eq!(window.due(0.005, 1e-12), None);
                assert_eq!(window.due(0.006, 1e-12), Some(4));
                assert_eq!(window.pending, None);
            }
        }
        assert_eq!(means, [1.5, 8.5]);
        assert!((window.pending.unwrap().0 - 0.016).abs() < 1e-15);
    }

    #[test]
    fn periods_and_phases_are_drawn_within_their_ranges() {
        let mut draws = Noise::stream(1, 2);
        let windows: Vec<_> = (0..200)
            .map(|_| MeasuringWindow::drawn(0.0383, 0.0096, &mut draws))
            .collect();
        for window in &windows {
            assert!((0.0287..=0.0479).contains(&window.period), "{}", window.period);
            assert!((0.0..window.period).contains(&window.phase), "{window:?}");
        }
        let spread = |f: fn(&MeasuringWindow) -> f64| {
            let values: Vec<f64> = windows.iter().map(f).collect();
            values.iter().copied().fold(f64::MIN, f64::max) - values.iter().copied().fold(f64::MAX, f64::min)
        };
        assert!(spread(|w| w.period) > 0.015 && spread(|w| w.phase) > 0.03);
        // No spread: the mean period.
        assert_eq!(MeasuringWindow::drawn(0.038, 0.0, &mut draws).period, 0.038);
    }

    /// A window that ends at the start (phase 0) has seen nothing when the first sample
    /// comes: it hands no reading on, and the output keeps its start value until the next
    /// window, which averages that sample.
    #[test]
    fn a_window_without_samples_hands_no_reading_on() {
        let mut window = fresh(0.04, 0.0);
        window.sample(0.0, 0.1, 1e-9, 0.005, |_| panic!("an empty window was read"));
        assert_eq!(window.pending, None);
        window.sample(0.04, 0.3, 1e-9, 0.005, |mean| (mean * 10.0).round() as i32);
        let (at, counts) = window.pending.unwrap();
        assert!((at - 0.045).abs() < 1e-12 && counts == 1, "{at} {counts}");
    }
}
