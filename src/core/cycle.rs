//! The prediction cycle shared by the live node and the offline replay: sample-and-hold of
//! the two inputs, `on_input` or `timer` triggering, staleness and the published status.
//!
//! Pure logic: time comes in as nanoseconds of whatever clock the caller uses (ROS time,
//! sim time, bag time), so the node and the replay give identical predictions for the same
//! samples at the same times.
//!
//! Rules (documented for users in README.md):
//! - No prediction until both inputs have had a valid sample, except that an invalid sample
//!   always produces an `INVALID_INPUT` prediction at once.
//! - An invalid sample (NaN, ±inf, speed ≤ 0, |α| ≥ 90°) is never held: the last valid
//!   value stays held, but every prediction reports `INVALID_INPUT` (all numbers 0) until a
//!   valid sample of that input arrives.
//! - `header.stamp` is the arrival time of the newest sample used.
//! - Stale: at prediction time, an input whose held sample is older than `timeout` makes the
//!   prediction `STALE_INPUT` (numbers from the held samples, never presented as fresh).
//! - Status precedence: invalid > stale > below speed floor > outside validated range > ok.

use std::borrow::Cow;

use crate::model::{check_query, Model, Prediction, QueryError, SpeedPoint};
use crate::msgs::{Header, LiftPrediction, Time};

/// When predictions are made.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum CycleMode {
    /// After every new sample of either input, once both have arrived.
    OnInput,
    /// On every timer tick (the caller drives the timer at `rate_hz`).
    Timer { rate_hz: f64 },
}

/// Configuration of the cycle.
#[derive(Debug, Clone, PartialEq)]
pub struct CycleConfig {
    pub mode: CycleMode,
    /// An input older than this (s) makes the prediction stale.
    pub timeout: f64,
    /// `header.frame_id` of the predictions.
    pub frame_id: String,
}

impl Default for CycleConfig {
    fn default() -> Self {
        CycleConfig {
            mode: CycleMode::OnInput,
            timeout: 0.5,
            frame_id: String::new(),
        }
    }
}

/// Which input a sample belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Input {
    FlowSpeed,
    AngleOfAttack,
}

#[derive(Debug, Clone, Copy, Default)]
struct Slot {
    /// Last valid value and its arrival time (ns).
    held: Option<(f64, i64)>,
    /// The latest sample, when it was invalid: (value, arrival, reason).
    invalid: Option<(f64, i64, QueryError)>,
    /// Samples received (valid or not).
    count: u64,
}

/// A prediction the cycle has decided to make: complete already (an invalid input), or a
/// model evaluation still to do. [`Cycle::on_sample`] and [`Cycle::on_timer`] complete it at
/// once; the replay completes many in parallel ([`Request::complete`] is pure). The rare
/// finished message is boxed: a `Pending` is small to move and to queue.
#[derive(Debug, Clone)]
pub enum Pending {
    Done(Box<LiftPrediction>),
    Evaluate(Request),
}

/// A model evaluation of the held samples at prediction time `now` (ns).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Request {
    pub flow_speed: f64,
    pub angle_of_attack: f64,
    /// Arrival times (ns) of the held samples.
    pub speed_time: i64,
    pub angle_time: i64,
    pub now: i64,
    pub timeout_ns: i64,
}

impl Request {
    /// The published message: stamped with the newer arrival time, `STALE_INPUT` when a
    /// held sample is older than the timeout at `now`, otherwise the model's status.
    pub fn complete(&self, model: &Model, frame_id: &str) -> LiftPrediction {
        self.complete_reusing(model, frame_id, &mut Reuse::default())
    }

    /// [`Self::complete`], reusing what `reuse` keeps from the previous request (see
    /// [`Reuse`]) and keeping this one's: the same message (the model does the same
    /// arithmetic), less work while the speed, or the speed and the angle, hold.
    pub fn complete_reusing(&self, model: &Model, frame_id: &str, reuse: &mut Reuse) -> LiftPrediction {
        self.outcome_reusing(model, reuse).into_message(frame_id)
    }

    /// The message's parts before it is built ([`Outcome`]): what
    /// [`Self::complete_reusing`] turns into the message, for callers that encode it
    /// without building it (the replay).
    pub fn outcome_reusing<'r>(&self, model: &Model, reuse: &'r mut Reuse) -> Outcome<'r> {
        let (tu, ta, now) = (self.speed_time, self.angle_time, self.now);
        let stamp = tu.max(ta);
        let p = match reuse.evaluate(model, self.flow_speed, self.angle_of_attack) {
            Ok(p) => p,
            // unreachable for held (validated) samples; reported, never a panic
            Err(e) => {
                return Outcome {
                    prediction: None,
                    stamp,
                    status: LiftPrediction::STATUS_INVALID_INPUT,
                    text: format!("invalid input: {e}").into(),
                }
            }
        };
        let stale_speed = now - tu > self.timeout_ns;
        let stale_aoa = now - ta > self.timeout_ns;
        let (status, text) = status_of(
            p,
            stale_speed,
            stale_aoa,
            (now - tu) as f64 * 1e-9,
            (now - ta) as f64 * 1e-9,
        );
        Outcome {
            prediction: Some(p),
            stamp,
            status,
            text,
        }
    }
}

/// What a caller completing many requests in order keeps from one to the next: the speed
/// part of the last query ([`Model::at_speed`]) and the last prediction with the bits of its
/// angle. A request at the same flow speed reuses the speed part; one at the same flow
/// speed and angle (bit for bit) reuses the prediction, which is a pure function of the
/// two for one model (a recorded speed held while the angle's topic is quiet, or repeated
/// at its own rate: every speed message of a cruise repeats the last prediction's inputs).
/// Only for one model: a caller with a new model starts a new `Reuse`.
#[derive(Debug, Clone, Copy, Default)]
pub struct Reuse {
    speed: Option<SpeedPoint>,
    last: Option<(u64, Prediction)>,
}

impl Reuse {
    /// `model.evaluate(flow_speed, angle_of_attack)`, bit for bit, from what is kept where
    /// it can be.
    pub fn evaluate(
        &mut self,
        model: &Model,
        flow_speed: f64,
        angle_of_attack: f64,
    ) -> Result<&Prediction, QueryError> {
        let s = match &self.speed {
            Some(s) if s.flow_speed().to_bits() == flow_speed.to_bits() => s,
            _ => {
                self.last = None;
                self.speed.insert(model.at_speed(flow_speed)?)
            }
        };
        let bits = angle_of_attack.to_bits();
        let p = match self.last.take() {
            Some((a, p)) if a == bits => p,
            _ => model.evaluate_at_speed(s, angle_of_attack)?,
        };
        Ok(&self.last.insert((bits, p)).1)
    }
}

/// A completed request before it becomes a [`LiftPrediction`]: the model's prediction
/// (`None` when the model refused the query: `INVALID_INPUT`, every number 0), the stamp
/// (ns), the status and its text.
#[derive(Debug, Clone)]
pub struct Outcome<'a> {
    /// Borrowed from the [`Reuse`] that made or kept it (no copy of the prediction).
    pub prediction: Option<&'a Prediction>,
    pub stamp: i64,
    pub status: u8,
    pub text: Cow<'static, str>,
}

impl Outcome<'_> {
    /// The message, `header.frame_id` `frame_id`.
    pub fn into_message(self, frame_id: &str) -> LiftPrediction {
        match self.prediction {
            Some(p) => to_message(p, self.stamp, frame_id, self.status, self.text.into_owned()),
            None => invalid_message(self.stamp, frame_id, self.text.into_owned()),
        }
    }

    /// The message's numeric fields in message order ([`LiftPrediction::numbers`]).
    pub fn numbers(&self) -> [f64; 13] {
        self.prediction.map_or([0.0; 13], super::outputs::numbers)
    }
}

/// The cycle state machine.
#[derive(Debug, Clone)]
pub struct Cycle {
    config: CycleConfig,
    speed: Slot,
    aoa: Slot,
}

/// What the cycle reports with each prediction, for diagnostics.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct InputAges {
    /// Age (s) of the held flow speed at prediction time, if any.
    pub flow_speed: Option<f64>,
    /// Age (s) of the held angle of attack at prediction time, if any.
    pub angle_of_attack: Option<f64>,
}

impl Cycle {
    pub fn new(config: CycleConfig) -> Self {
        Cycle {
            config,
            speed: Slot::default(),
            aoa: Slot::default(),
        }
    }

    pub fn config(&self) -> &CycleConfig {
        &self.config
    }

    /// Replaces the configuration, keeping the held samples.
    pub fn set_config(&mut self, config: CycleConfig) {
        self.config = config;
    }

    /// Number of samples received on each input (flow speed, angle of attack).
    pub fn sample_counts(&self) -> (u64, u64) {
        (self.speed.count, self.aoa.count)
    }

    /// Ages (s) of the held samples at time `now` (ns).
    pub fn ages(&self, now: i64) -> InputAges {
        let age = |s: &Slot| s.held.map(|(_, t)| (now - t) as f64 * 1e-9);
        InputAges {
            flow_speed: age(&self.speed),
            angle_of_attack: age(&self.aoa),
        }
    }

    /// A new sample arrived at time `now` (ns). In `on_input` mode returns the prediction
    /// to publish (if any); in `timer` mode returns a prediction only for an invalid sample.
    pub fn on_sample(&mut self, model: &Model, input: Input, value: f64, now: i64) -> Option<LiftPrediction> {
        self.on_sample_reusing(model, &mut Reuse::default(), input, value, now)
    }

    /// [`Self::on_sample`], the evaluation through `reuse` ([`Request::complete_reusing`]:
    /// the same message; the speed's part of the query is kept while the speed holds). One
    /// `reuse` per model: a caller whose model changes starts a new one.
    pub fn on_sample_reusing(
        &mut self,
        model: &Model,
        reuse: &mut Reuse,
        input: Input,
        value: f64,
        now: i64,
    ) -> Option<LiftPrediction> {
        match self.on_sample_pending(input, value, now)? {
            Pending::Done(p) => Some(*p),
            Pending::Evaluate(r) => Some(r.complete_reusing(model, &self.config.frame_id, reuse)),
        }
    }

    /// [`Self::on_sample`] with the model evaluation left to the caller ([`Pending`]), so
    /// that a caller can evaluate many in parallel (the replay); the same state change.
    pub fn on_sample_pending(&mut self, input: Input, value: f64, now: i64) -> Option<Pending> {
        let check = match input {
            Input::FlowSpeed => check_query(value, 0.0),
            Input::AngleOfAttack => check_query(1.0, value),
        };
        let slot = match input {
            Input::FlowSpeed => &mut self.speed,
            Input::AngleOfAttack => &mut self.aoa,
        };
        slot.count += 1;
        match check {
            Ok(()) => {
                slot.held = Some((value, now));
                slot.invalid = None;
            }
            Err(e) => {
                slot.invalid = Some((value, now, e));
                return Some(Pending::Done(Box::new(self.invalid_prediction(now, e))));
            }
        }
        match self.config.mode {
            CycleMode::OnInput => self.pending(now),
            CycleMode::Timer { .. } => None,
        }
    }

    /// A timer tick at time `now` (ns): the prediction to publish, if both inputs are known.
    pub fn on_timer(&mut self, model: &Model, now: i64) -> Option<LiftPrediction> {
        self.on_timer_reusing(model, &mut Reuse::default(), now)
    }

    /// [`Self::on_timer`] through `reuse` (as [`Self::on_sample_reusing`]).
    pub fn on_timer_reusing(&mut self, model: &Model, reuse: &mut Reuse, now: i64) -> Option<LiftPrediction> {
        match self.pending(now)? {
            Pending::Done(p) => Some(*p),
            Pending::Evaluate(r) => Some(r.complete_reusing(model, &self.config.frame_id, reuse)),
        }
    }

    fn invalid_prediction(&self, stamp: i64, e: QueryError) -> LiftPrediction {
        invalid_message(stamp, &self.config.frame_id, format!("invalid input: {e}"))
    }

    /// [`Self::on_timer`] with the model evaluation left to the caller.
    pub fn on_timer_pending(&self, now: i64) -> Option<Pending> {
        self.pending(now)
    }

    /// What the prediction at time `now` needs: an `INVALID_INPUT` message at once, or a
    /// model evaluation of the held samples.
    fn pending(&self, now: i64) -> Option<Pending> {
        for s in [&self.speed, &self.aoa] {
            if let Some((_, t, e)) = s.invalid {
                return Some(Pending::Done(Box::new(
                    self.invalid_prediction(t.max(self.newest_arrival()), e),
                )));
            }
        }
        let (flow_speed, speed_time) = self.speed.held?;
        let (angle_of_attack, angle_time) = self.aoa.held?;
        Some(Pending::Evaluate(Request {
            flow_speed,
            angle_of_attack,
            speed_time,
            angle_time,
            now,
            timeout_ns: (self.config.timeout * 1e9) as i64,
        }))
    }

    /// The clock was reset by `delta_ns` (< 0 for a backward jump, e.g. `ros2 bag play
    /// --loop`): the held samples' arrival times move with it, so their ages (and with
    /// them staleness) are what they were just before the jump, and stamps never lie
    /// ahead of the new time.
    pub fn shift_time(&mut self, delta_ns: i64) {
        for s in [&mut self.speed, &mut self.aoa] {
            if let Some((_, t)) = s.held.as_mut() {
                *t = t.saturating_add(delta_ns);
            }
            if let Some((_, t, _)) = s.invalid.as_mut() {
                *t = t.saturating_add(delta_ns);
            }
        }
    }

    fn newest_arrival(&self) -> i64 {
        let t = |s: &Slot| s.held.map(|h| h.1).unwrap_or(i64::MIN);
        t(&self.speed).max(t(&self.aoa))
    }
}

/// An `INVALID_INPUT` prediction (all numbers 0) stamped `stamp` with `text`.
pub fn invalid_message(stamp: i64, frame_id: &str, text: String) -> LiftPrediction {
    LiftPrediction {
        header: Header {
            stamp: Time::from_nanos(stamp),
            frame_id: frame_id.to_string(),
        },
        status: LiftPrediction::STATUS_INVALID_INPUT,
        status_text: text,
        ..Default::default()
    }
}

/// The status of a prediction from fresh inputs: below speed floor > outside validated
/// range > ok.
pub fn model_status(p: &Prediction) -> (u8, String) {
    let (status, text) = model_status_text(p);
    (status, text.to_string())
}

/// [`model_status`] with its text unallocated.
fn model_status_text(p: &Prediction) -> (u8, &'static str) {
    if p.flags.below_speed_floor {
        return (
            LiftPrediction::STATUS_SPEED_BELOW_FLOOR,
            "flow speed below the model's speed floor: stall evaluated at the floor",
        );
    }
    if p.flags.outside_angle_range {
        return (
            LiftPrediction::STATUS_OUTSIDE_VALIDATED_RANGE,
            "|angle of attack| above 30 deg: outside the validated range",
        );
    }
    if p.flags.above_max_speed {
        return (
            LiftPrediction::STATUS_OUTSIDE_VALIDATED_RANGE,
            "flow speed above numerics.max_speed: stall evaluated there",
        );
    }
    (LiftPrediction::STATUS_OK, "ok")
}

fn status_of(p: &Prediction, stale_speed: bool, stale_aoa: bool, age_u: f64, age_a: f64) -> (u8, Cow<'static, str>) {
    if stale_speed || stale_aoa {
        let mut parts = Vec::new();
        if stale_speed {
            parts.push(format!("flow_speed {age_u:.3} s old"));
        }
        if stale_aoa {
            parts.push(format!("angle_of_attack {age_a:.3} s old"));
        }
        return (
            LiftPrediction::STATUS_STALE_INPUT,
            format!("stale input: {}", parts.join(", ")).into(),
        );
    }
    let (status, text) = model_status_text(p);
    (status, text.into())
}

/// Kept here for the callers of `cycle::to_message`; it lives in [`super::outputs`].
pub use super::outputs::to_message;

/// Fixtures shared by the unit tests of the cycle and of the replay driver.
#[cfg(test)]
pub(crate) mod test_support {
    use crate::model::{Model, ModelParams};

    /// A smooth wing on 64 stations: builds in milliseconds.
    pub fn model() -> Model {
        let mut p = ModelParams::smooth();
        p.numerics.stations = 64;
        Model::new(&p).unwrap()
    }

    /// One millisecond in nanoseconds.
    pub const MS: i64 = 1_000_000;
}

#[cfg(test)]
// exact equality on purpose: the same computation must give bit-identical numbers
#[allow(clippy::float_cmp)]
mod tests {
    use super::test_support::{model, MS};
    use super::*;

    #[test]
    fn reuse_gives_the_bits_of_a_fresh_evaluation_for_any_order_of_repeats() {
        let m = model();
        // repeats of both, of the speed alone, of the angle alone across a speed change
        // (the kept prediction belongs to the old speed), a return to an earlier pair, and
        // 0.0 against -0.0 (equal numbers, different bits: evaluated again)
        let seq = [
            (2.0, 0.1),
            (2.0, 0.1),
            (2.0, 0.2),
            (3.0, 0.2),
            (3.0, 0.2),
            (2.0, 0.2),
            (2.0, 0.1),
            (2.0, 0.0),
            (2.0, -0.0),
            (0.01, 0.3),
            (0.01, 0.3),
            (25.0, -0.4),
        ];
        let mut reuse = Reuse::default();
        for (u, a) in seq {
            let got = *reuse.evaluate(&m, u, a).unwrap();
            let want = m.evaluate(u, a).unwrap();
            assert_eq!(format!("{got:?}"), format!("{want:?}"), "at U {u}, alpha {a}");
            assert_eq!(got.lift.to_bits(), want.lift.to_bits());
            assert_eq!(got.angle_of_attack.to_bits(), want.angle_of_attack.to_bits());
        }
        // a refused query is refused, and what is kept stays usable
        assert!(reuse.evaluate(&m, f64::NAN, 0.1).is_err());
        let got = *reuse.evaluate(&m, 25.0, -0.4).unwrap();
        assert_eq!(format!("{got:?}"), format!("{:?}", m.evaluate(25.0, -0.4).unwrap()));
    }

    #[test]
    fn on_input_waits_for_both_then_predicts_each_sample() {
        let m = model();
        let mut c = Cycle::new(CycleConfig::default());
        assert!(c.on_sample(&m, Input::FlowSpeed, 2.0, 0).is_none());
        let p = c.on_sample(&m, Input::AngleOfAttack, 0.1, 10 * MS).unwrap();
        assert_eq!(p.status, LiftPrediction::STATUS_OK);
        assert_eq!(p.header.stamp.to_nanos(), 10 * MS);
        let direct = m.evaluate(2.0, 0.1).unwrap();
        assert_eq!(p.lift, direct.lift);
        let p = c.on_sample(&m, Input::FlowSpeed, 3.0, 20 * MS).unwrap();
        assert_eq!(p.flow_speed, 3.0);
        assert_eq!(p.angle_of_attack, 0.1);
    }

    #[test]
    fn stale_input_is_reported_not_hidden() {
        let m = model();
        let mut c = Cycle::new(CycleConfig {
            timeout: 0.1,
            ..Default::default()
        });
        c.on_sample(&m, Input::FlowSpeed, 2.0, 0);
        let p = c.on_sample(&m, Input::AngleOfAttack, 0.1, 200 * MS).unwrap();
        assert_eq!(p.status, LiftPrediction::STATUS_STALE_INPUT);
        assert!(p.status_text.contains("flow_speed"), "{}", p.status_text);
        let p = c.on_sample(&m, Input::FlowSpeed, 2.0, 250 * MS).unwrap();
        assert_eq!(p.status, LiftPrediction::STATUS_OK);
    }

    #[test]
    fn invalid_samples_are_reported_without_nan_and_not_held() {
        let m = model();
        let mut c = Cycle::new(CycleConfig::default());
        c.on_sample(&m, Input::FlowSpeed, 2.0, 0);
        c.on_sample(&m, Input::AngleOfAttack, 0.1, MS);
        for bad in [f64::NAN, f64::INFINITY, -1.0, 0.0] {
            let p = c.on_sample(&m, Input::FlowSpeed, bad, 2 * MS).unwrap();
            assert_eq!(p.status, LiftPrediction::STATUS_INVALID_INPUT);
            assert!(p.lift == 0.0 && p.flow_speed == 0.0 && p.lift_coefficient == 0.0);
            // every later prediction stays invalid until a valid speed arrives
            let p = c.on_sample(&m, Input::AngleOfAttack, 0.1, 3 * MS).unwrap();
            assert_eq!(p.status, LiftPrediction::STATUS_INVALID_INPUT);
            let p = c.on_sample(&m, Input::FlowSpeed, 2.0, 4 * MS).unwrap();
            assert_eq!(p.status, LiftPrediction::STATUS_OK);
        }
        let p = c.on_sample(&m, Input::AngleOfAttack, 2.0, 5 * MS).unwrap();
        assert_eq!(p.status, LiftPrediction::STATUS_INVALID_INPUT);
    }

    #[test]
    fn a_time_shift_keeps_ages_and_moves_stamps() {
        let m = model();
        let mut c = Cycle::new(CycleConfig {
            timeout: 0.5,
            ..Default::default()
        });
        let s = 1_000 * MS;
        c.on_sample(&m, Input::FlowSpeed, 2.0, 100 * s);
        c.on_sample(&m, Input::AngleOfAttack, 0.1, 100 * s + 200 * MS);
        // the clock jumps from 100.3 s back to 50.3 s
        c.shift_time(-50 * s);
        let a = c.ages(50 * s + 300 * MS);
        assert!((a.flow_speed.unwrap() - 0.3).abs() < 1e-9, "{a:?}");
        assert!((a.angle_of_attack.unwrap() - 0.1).abs() < 1e-9, "{a:?}");
        let p = c.on_timer(&m, 50 * s + 300 * MS).unwrap();
        assert_eq!(p.header.stamp.to_nanos(), 50 * s + 200 * MS);
        assert_eq!(p.status, LiftPrediction::STATUS_OK);
        // 0.6 s after the speed sample (at 50.6 s of the new time) it is stale, as it
        // would have been at 100.6 s without the jump
        let p = c.on_timer(&m, 50 * s + 600 * MS + 1).unwrap();
        assert_eq!(p.status, LiftPrediction::STATUS_STALE_INPUT, "{}", p.status_text);
    }

    #[test]
    fn timer_mode_predicts_on_ticks_only() {
        let m = model();
        let mut c = Cycle::new(CycleConfig {
            mode: CycleMode::Timer { rate_hz: 50.0 },
            ..Default::default()
        });
        assert!(c.on_timer(&m, 0).is_none());
        assert!(c.on_sample(&m, Input::FlowSpeed, 2.0, MS).is_none());
        assert!(c.on_sample(&m, Input::AngleOfAttack, 0.1, 2 * MS).is_none());
        let p = c.on_timer(&m, 20 * MS).unwrap();
        assert_eq!(p.header.stamp.to_nanos(), 2 * MS);
        assert_eq!(p.status, LiftPrediction::STATUS_OK);
    }
}
