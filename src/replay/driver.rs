//! Drives [`crate::cycle::Cycle`] (the node's own cycle logic) with bag time as the clock.
//!
//! - `on_input`: each sample goes to [`Cycle::on_sample`] at its log time; whatever it
//!   returns is the prediction, made at that time.
//! - `timer`: ticks at `t0 + round(k · 1e9 / rate_hz)` ns, k = 0, 1, …, where t0 is the log
//!   time of the first input sample, up to and including the last sample's time. A tick
//!   and samples at the same time: the samples first, then the tick (a tick sees every
//!   sample that arrived at or before its time). Invalid samples give their
//!   `INVALID_INPUT` prediction at once in both modes (the cycle's rule).
//!
//! The same [`Driver`] is what tests use to compute the predictions a bag must give.

use crate::cycle::{Cycle, CycleConfig, CycleMode, Input, Pending};
use crate::model::Model;
use crate::msgs::LiftPrediction;

struct Timer {
    t0: i64,
    k: u64,
    period_ns: f64,
}

impl Timer {
    fn next(&self) -> i64 {
        self.t0 + (self.k as f64 * self.period_ns).round() as i64
    }
}

/// The cycle with its clock: samples and timer ticks in bag-time order.
pub struct Driver<'m> {
    model: &'m Model,
    cycle: Cycle,
    rate_hz: Option<f64>,
    timer: Option<Timer>,
    last: Option<i64>,
}

impl<'m> Driver<'m> {
    pub fn new(model: &'m Model, config: CycleConfig) -> Self {
        let rate_hz = match config.mode {
            CycleMode::Timer { rate_hz } => Some(rate_hz),
            CycleMode::OnInput => None,
        };
        Driver {
            model,
            cycle: Cycle::new(config),
            rate_hz,
            timer: None,
            last: None,
        }
    }

    /// Fires every timer tick due strictly before `t` (ns), calling `emit(time, prediction)`.
    pub fn advance_to<E>(
        &mut self,
        t: i64,
        emit: &mut impl FnMut(i64, LiftPrediction) -> Result<(), E>,
    ) -> Result<(), E> {
        let (model, frame_id) = (self.model, self.cycle.config().frame_id.clone());
        self.advance_to_pending(t, &mut |t, p| emit(t, complete(model, &frame_id, p)))
    }

    /// [`Self::advance_to`] with the model evaluations left to `emit` ([`Pending`]).
    pub fn advance_to_pending<E>(
        &mut self,
        t: i64,
        emit: &mut impl FnMut(i64, Pending) -> Result<(), E>,
    ) -> Result<(), E> {
        let Some(rate) = self.rate_hz else {
            return Ok(());
        };
        let timer = self.timer.get_or_insert(Timer {
            t0: t,
            k: 0,
            period_ns: 1e9 / rate,
        });
        loop {
            let tick = timer.next();
            if tick >= t {
                return Ok(());
            }
            timer.k += 1;
            if let Some(p) = self.cycle.on_timer_pending(tick) {
                emit(tick, p)?;
            }
        }
    }

    /// A sample at time `t` (ns, not before the previous one): fires the ticks due before
    /// it, then gives it to the cycle.
    pub fn sample<E>(
        &mut self,
        input: Input,
        value: f64,
        t: i64,
        emit: &mut impl FnMut(i64, LiftPrediction) -> Result<(), E>,
    ) -> Result<(), E> {
        let (model, frame_id) = (self.model, self.cycle.config().frame_id.clone());
        self.sample_pending(input, value, t, &mut |t, p| emit(t, complete(model, &frame_id, p)))
    }

    /// [`Self::sample`] with the model evaluations left to `emit` ([`Pending`]); the ticks
    /// due before `t` are emitted first.
    pub fn sample_pending<E>(
        &mut self,
        input: Input,
        value: f64,
        t: i64,
        emit: &mut impl FnMut(i64, Pending) -> Result<(), E>,
    ) -> Result<(), E> {
        self.advance_to_pending(t, emit)?;
        self.last = Some(t);
        if let Some(p) = self.cycle.on_sample_pending(input, value, t) {
            emit(t, p)?;
        }
        Ok(())
    }

    /// End of the input: fires the ticks up to and including the last sample's time.
    pub fn finish<E>(&mut self, emit: &mut impl FnMut(i64, LiftPrediction) -> Result<(), E>) -> Result<(), E> {
        let (model, frame_id) = (self.model, self.cycle.config().frame_id.clone());
        self.finish_pending(&mut |t, p| emit(t, complete(model, &frame_id, p)))
    }

    /// [`Self::finish`] with the model evaluations left to `emit`.
    pub fn finish_pending<E>(&mut self, emit: &mut impl FnMut(i64, Pending) -> Result<(), E>) -> Result<(), E> {
        if let Some(t) = self.last {
            self.advance_to_pending(t.saturating_add(1), emit)?;
        }
        Ok(())
    }

    /// `header.frame_id` of the predictions.
    pub fn frame_id(&self) -> &str {
        &self.cycle.config().frame_id
    }
}

/// The message of a pending prediction.
pub fn complete(model: &Model, frame_id: &str, p: Pending) -> LiftPrediction {
    match p {
        Pending::Done(m) => *m,
        Pending::Evaluate(r) => r.complete(model, frame_id),
    }
}

/// The predictions a sequence of samples `(input, value, time ns)` gives, with the time
/// each was made: what the replay writes and the node publishes.
pub fn predictions(
    model: &Model,
    config: CycleConfig,
    samples: impl IntoIterator<Item = (Input, f64, i64)>,
) -> Vec<(i64, LiftPrediction)> {
    let mut out = Vec::new();
    let mut d = Driver::new(model, config);
    let mut emit = |t: i64, p: LiftPrediction| -> Result<(), std::convert::Infallible> {
        out.push((t, p));
        Ok(())
    };
    for (input, value, t) in samples {
        let Ok(()) = d.sample(input, value, t, &mut emit);
    }
    let Ok(()) = d.finish(&mut emit);
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cycle::test_support::{model, MS};

    #[test]
    fn on_input_gives_one_prediction_per_sample_once_both_arrived() {
        let m = model();
        let s = vec![
            (Input::FlowSpeed, 2.0, 0),
            (Input::AngleOfAttack, 0.1, 5 * MS),
            (Input::FlowSpeed, 2.5, 10 * MS),
        ];
        let p = predictions(&m, CycleConfig::default(), s);
        assert_eq!(p.len(), 2);
        assert_eq!(p[0].0, 5 * MS);
        assert_eq!(p[1].0, 10 * MS);
        assert_eq!(p[1].1.flow_speed.to_bits(), 2.5f64.to_bits());
    }

    #[test]
    fn timer_ticks_from_the_first_sample_and_samples_go_before_ticks() {
        let m = model();
        let cfg = CycleConfig {
            mode: CycleMode::Timer { rate_hz: 100.0 },
            ..Default::default()
        };
        // ticks at 0, 10, 20, 30 ms; a sample exactly at 20 ms is seen by the 20 ms tick
        let s = vec![
            (Input::FlowSpeed, 2.0, 0),
            (Input::AngleOfAttack, 0.1, 5 * MS),
            (Input::FlowSpeed, 3.0, 20 * MS),
            (Input::AngleOfAttack, 0.1, 30 * MS),
        ];
        let p = predictions(&m, cfg, s);
        let times: Vec<i64> = p.iter().map(|x| x.0).collect();
        assert_eq!(times, vec![10 * MS, 20 * MS, 30 * MS]);
        assert_eq!(p[1].1.flow_speed.to_bits(), 3.0f64.to_bits());
        assert_eq!(p[2].1.header.stamp.to_nanos(), 30 * MS);
    }

    #[test]
    fn timer_does_not_drift() {
        let m = model();
        let cfg = CycleConfig {
            mode: CycleMode::Timer { rate_hz: 3.0 },
            timeout: 100.0,
            ..Default::default()
        };
        let s = vec![
            (Input::FlowSpeed, 2.0, 0),
            (Input::AngleOfAttack, 0.1, 0),
            (Input::AngleOfAttack, 0.1, 3_000_000_000),
        ];
        let p = predictions(&m, cfg, s);
        let times: Vec<i64> = p.iter().map(|x| x.0).collect();
        assert_eq!(times.len(), 10); // 0, 1/3, ..., 3 s
        assert_eq!(times[3], 1_000_000_000);
        assert_eq!(times[9], 3_000_000_000);
    }
}
