//! `/diagnostics` (`diagnostic_msgs/msg/DiagnosticArray`, 1 Hz): input rates and ages,
//! cycle time, model status and the validity number (MODEL.md §7).
//!
//! Levels: OK; WARN when an input is stale (older than `inputs.timeout`), the last
//! prediction is below the speed floor or outside the validated range, the validity
//! number is >= 1 (the lifting line needs it << 1), or the aspect ratio is below 4 (MODEL.md
//! §9: the lifting line loses accuracy there; reported, never refused), or when an input has
//! no matched publisher once the node has run `inputs.timeout` ("no publisher matched", or
//! the incompatible QoS offer when a discovered publisher offers one); ERROR when the last
//! sample was invalid or the last model rebuild failed; STALE until both inputs have arrived.

use super::cycle::InputAges;
use crate::msgs::{Header, LiftPrediction, Time};
use serde::{Deserialize, Serialize};

/// `diagnostic_msgs/msg/KeyValue`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct KeyValue {
    pub key: String,
    pub value: String,
}

/// `diagnostic_msgs/msg/DiagnosticStatus`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct DiagnosticStatus {
    pub level: u8,
    pub name: String,
    pub message: String,
    pub hardware_id: String,
    pub values: Vec<KeyValue>,
}

impl DiagnosticStatus {
    pub const OK: u8 = 0;
    pub const WARN: u8 = 1;
    pub const ERROR: u8 = 2;
    pub const STALE: u8 = 3;
}

/// `diagnostic_msgs/msg/DiagnosticArray`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct DiagnosticArray {
    pub header: Header,
    pub status: Vec<DiagnosticStatus>,
}

/// Below this aspect ratio the lifting line loses accuracy (MODEL.md §9).
pub const MIN_ASPECT_RATIO: f64 = 4.0;

/// The warning for an aspect ratio below [`MIN_ASPECT_RATIO`] (flagged, never refused:
/// MODEL.md §9), as the node's diagnostics and the `curve` and `span` commands give it.
pub fn low_aspect_ratio(aspect_ratio: f64) -> Option<String> {
    (aspect_ratio < MIN_ASPECT_RATIO).then(|| {
        format!(
            "aspect ratio {aspect_ratio:.2} < {MIN_ASPECT_RATIO}: the lifting line loses accuracy (MODEL.md section 9)"
        )
    })
}

/// What the DDS adapter saw of one input's publishers at a diagnostics tick.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct InputLink {
    /// The input (`flow_speed`, ...).
    pub input: String,
    /// Its resolved topic name.
    pub topic: String,
    /// Publishers matched with the node's subscription.
    pub matched: usize,
    /// Discovered publishers on the topic whose offered QoS the subscription cannot accept:
    /// the first failing policy of each (e.g. `Reliability`).
    pub incompatible: Vec<String>,
}

impl InputLink {
    /// The WARN message for an input without a matched publisher, naming the incompatible
    /// offer when there is one.
    fn problem(&self, timeout: f64) -> Option<String> {
        if self.matched > 0 {
            return None;
        }
        Some(match self.incompatible.first() {
            Some(policy) => format!(
                "{} ({}): a publisher offers incompatible QoS ({policy}; see inputs.reliability), none matched",
                self.input, self.topic
            ),
            None => format!(
                "{} ({}): no publisher matched after inputs.timeout = {timeout} s",
                self.input, self.topic
            ),
        })
    }
}

/// What the node core counts between two diagnostics.
/// One input as the diagnostics show it: samples in the window, age of the held sample,
/// and whether predictions wait for it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct InputRow {
    pub name: &'static str,
    pub samples: u64,
    pub age: Option<f64>,
    pub required: bool,
}

/// The rows of the scalar inputs (`flow_speed`, `angle_of_attack`).
pub fn scalar_rows(stats: &Stats, ages: InputAges) -> [InputRow; 2] {
    [
        InputRow {
            name: "flow_speed",
            samples: stats.speed_samples,
            age: ages.flow_speed,
            required: true,
        },
        InputRow {
            name: "angle_of_attack",
            samples: stats.aoa_samples,
            age: ages.angle_of_attack,
            required: true,
        },
    ]
}

#[derive(Debug, Clone, Default)]
pub struct Stats {
    pub speed_samples: u64,
    pub aoa_samples: u64,
    /// Samples of velocity, current, joint_states (kinematic mode).
    pub kin_samples: [u64; 3],
    pub predictions: u64,
    pub cycle_time_sum: f64,
    pub cycle_time_max: f64,
    pub cycles: u64,
    /// What the last published prediction said of itself.
    pub last: Option<LastPrediction>,
    pub model_error: Option<String>,
    pub rebuilding: bool,
    /// The model in force has no speed table yet: predictions by the direct computation.
    pub direct: bool,
    /// Why the speed table of the model in force could not be built, if it could not.
    pub table_error: Option<String>,
    pub model_generation: u64,
    /// Aspect ratio (2s)²/A of the model in use.
    pub aspect_ratio: f64,
    /// Each input's publishers, as of the last diagnostics tick.
    pub links: Vec<InputLink>,
    /// Seconds since the node started (publisher matching is judged after `inputs.timeout`).
    pub uptime: f64,
}

/// The fields of the last prediction the diagnostics report.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct LastPrediction {
    pub status: u8,
    pub status_text: String,
    pub validity_number: f64,
}

impl LastPrediction {
    /// `last` becomes `p`'s, reusing its text's buffer (`String::clone_from`).
    pub fn update(last: &mut Option<LastPrediction>, p: &LiftPrediction) {
        let l = last.get_or_insert_with(LastPrediction::default);
        l.status = p.status;
        l.status_text.clone_from(&p.status_text);
        l.validity_number = p.validity_number;
    }
}

impl Stats {
    /// Records the duration (s) of one cycle computation.
    pub fn cycle_time(&mut self, dt: f64) {
        self.cycles += 1;
        self.cycle_time_sum += dt;
        self.cycle_time_max = self.cycle_time_max.max(dt);
    }
    /// Starts a new window (keeps the last prediction and model status).
    pub fn reset_window(&mut self) {
        self.speed_samples = 0;
        self.aoa_samples = 0;
        self.kin_samples = [0; 3];
        self.predictions = 0;
        self.cycle_time_sum = 0.0;
        self.cycle_time_max = 0.0;
        self.cycles = 0;
    }
}

/// The status `name` of node `hardware_id` (its full name) after a window of `window` seconds.
pub fn status(
    name: &str,
    hardware_id: &str,
    stats: &Stats,
    inputs: &[InputRow],
    timeout: f64,
    window: f64,
) -> DiagnosticStatus {
    let fmt_age = |a: Option<f64>| a.map(|x| format!("{x:.3}")).unwrap_or("never".into());
    let rates = inputs.iter().map(|r| {
        kv(
            &format!("{} rate (Hz)", r.name),
            format!("{:.1}", r.samples as f64 / window),
        )
    });
    let ages = inputs
        .iter()
        .map(|r| kv(&format!("{} age (s)", r.name), fmt_age(r.age)));
    let mut values: Vec<KeyValue> = rates.chain(ages).collect();
    values.extend([
        kv(
            "prediction rate (Hz)",
            format!("{:.1}", stats.predictions as f64 / window),
        ),
        kv(
            "cycle time mean (us)",
            if stats.cycles > 0 {
                format!("{:.1}", 1e6 * stats.cycle_time_sum / stats.cycles as f64)
            } else {
                "n/a".into()
            },
        ),
        kv("cycle time max (us)", format!("{:.1}", 1e6 * stats.cycle_time_max)),
        kv("model generation", stats.model_generation.to_string()),
        kv("aspect_ratio", format!("{:.3}", stats.aspect_ratio)),
        kv(
            "model",
            if stats.rebuilding {
                "rebuilding (predictions use the previous geometry)".into()
            } else {
                "ready".to_string()
            },
        ),
        kv(
            "speed table",
            match (&stats.table_error, stats.direct) {
                (_, false) => "in use".to_string(),
                (None, true) => "building (predictions by the direct computation, milliseconds each)".into(),
                (Some(e), true) => format!("failed, predictions by the direct computation: {e}"),
            },
        ),
    ]);
    for l in &stats.links {
        values.push(kv(&format!("{} publishers matched", l.input), l.matched.to_string()));
        if !l.incompatible.is_empty() {
            values.push(kv(
                &format!("{} incompatible offers", l.input),
                format!("{} ({})", l.incompatible.len(), l.incompatible.join(", ")),
            ));
        }
    }
    if let Some(p) = &stats.last {
        values.push(kv("validity number", format!("{:.4}", p.validity_number)));
        values.push(kv("last status", format!("{} ({})", p.status, p.status_text)));
    }
    let stale = inputs.iter().any(|r| r.age.is_some_and(|x| x > timeout));
    let required: Vec<&str> = inputs.iter().filter(|r| r.required).map(|r| r.name).collect();
    let unmatched = stats
        .links
        .iter()
        .filter_map(|l| l.problem(timeout))
        .filter(|_| stats.uptime > timeout)
        .collect::<Vec<_>>();
    let invalid_last = stats
        .last
        .as_ref()
        .filter(|p| p.status == LiftPrediction::STATUS_INVALID_INPUT);
    let (level, message) = if let Some(e) = &stats.model_error {
        (DiagnosticStatus::ERROR, format!("model rebuild failed: {e}"))
    } else if let Some(e) = stats.table_error.as_ref().filter(|_| stats.direct) {
        (
            DiagnosticStatus::WARN,
            format!("speed table build failed, predictions by the direct computation (milliseconds each): {e}"),
        )
    } else if !unmatched.is_empty() && invalid_last.is_none() {
        (DiagnosticStatus::WARN, unmatched.join("; "))
    } else if inputs.iter().any(|r| r.required && r.age.is_none()) {
        match &stats.last {
            Some(p) if p.status == LiftPrediction::STATUS_INVALID_INPUT => {
                (DiagnosticStatus::ERROR, p.status_text.clone())
            }
            _ => (
                DiagnosticStatus::STALE,
                format!("waiting for both inputs ({})", required.join(", ")),
            ),
        }
    } else if let Some(p) = stats
        .last
        .as_ref()
        .filter(|p| p.status == LiftPrediction::STATUS_INVALID_INPUT)
    {
        (DiagnosticStatus::ERROR, p.status_text.clone())
    } else if stale {
        (
            DiagnosticStatus::WARN,
            format!("stale input: older than inputs.timeout = {timeout} s"),
        )
    } else if let Some(p) = stats.last.as_ref().filter(|p| p.status != LiftPrediction::STATUS_OK) {
        (DiagnosticStatus::WARN, p.status_text.clone())
    } else if let Some(p) = stats.last.as_ref().filter(|p| p.validity_number >= 1.0) {
        (
            DiagnosticStatus::WARN,
            format!(
                "validity number {:.2} >= 1: the lifting line is outside its assumptions",
                p.validity_number
            ),
        )
    } else if let Some(w) = low_aspect_ratio(stats.aspect_ratio) {
        (DiagnosticStatus::WARN, w)
    } else {
        (DiagnosticStatus::OK, "ok".into())
    };
    values.sort_by(|a, b| a.key.cmp(&b.key));
    DiagnosticStatus {
        level,
        name: name.to_string(),
        message,
        hardware_id: hardware_id.into(),
        values,
    }
}

fn kv(k: &str, v: String) -> KeyValue {
    KeyValue {
        key: k.to_string(),
        value: v,
    }
}

/// The array published on `/diagnostics`.
pub fn array(stamp: i64, status: DiagnosticStatus) -> DiagnosticArray {
    DiagnosticArray {
        header: Header {
            stamp: Time::from_nanos(stamp),
            frame_id: String::new(),
        },
        status: vec![status],
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn levels() {
        let mut s = Stats {
            aspect_ratio: 12.2,
            ..Default::default()
        };
        let none = InputAges::default();
        assert_eq!(
            status("n", "/n", &s, &scalar_rows(&s, none), 0.5, 1.0).level,
            DiagnosticStatus::STALE
        );
        let fresh = InputAges {
            flow_speed: Some(0.01),
            angle_of_attack: Some(0.02),
        };
        s.last = Some(LastPrediction {
            status: LiftPrediction::STATUS_OK,
            validity_number: 0.1,
            ..Default::default()
        });
        assert_eq!(
            status("n", "/n", &s, &scalar_rows(&s, fresh), 0.5, 1.0).level,
            DiagnosticStatus::OK
        );
        // a low aspect ratio warns (and is reported) but everything else is as before
        s.aspect_ratio = 3.5;
        let low = status("n", "/n", &s, &scalar_rows(&s, fresh), 0.5, 1.0);
        assert_eq!(low.level, DiagnosticStatus::WARN);
        assert!(low.message.contains("aspect ratio 3.50"), "{}", low.message);
        let ar = low
            .values
            .iter()
            .find(|k| k.key == "aspect_ratio")
            .expect("aspect_ratio value");
        assert_eq!(ar.value, "3.500");
        s.aspect_ratio = 4.0;
        assert_eq!(
            status("n", "/n", &s, &scalar_rows(&s, fresh), 0.5, 1.0).level,
            DiagnosticStatus::OK
        );
        let old = InputAges {
            flow_speed: Some(0.9),
            ..fresh
        };
        assert_eq!(
            status("n", "/n", &s, &scalar_rows(&s, old), 0.5, 1.0).level,
            DiagnosticStatus::WARN
        );
        s.last = Some(LastPrediction {
            status: LiftPrediction::STATUS_INVALID_INPUT,
            status_text: "invalid input: x".into(),
            ..Default::default()
        });
        assert_eq!(
            status("n", "/n", &s, &scalar_rows(&s, fresh), 0.5, 1.0).level,
            DiagnosticStatus::ERROR
        );
    }

    #[test]
    fn publishers_per_input() {
        let fresh = InputAges {
            flow_speed: Some(0.01),
            angle_of_attack: Some(0.02),
        };
        let link = |input: &str, matched: usize, incompatible: &[&str]| InputLink {
            input: input.into(),
            topic: format!("/{input}"),
            matched,
            incompatible: incompatible.iter().map(|s| s.to_string()).collect(),
        };
        let mut s = Stats {
            aspect_ratio: 12.2,
            last: Some(LastPrediction {
                status: LiftPrediction::STATUS_OK,
                validity_number: 0.1,
                ..Default::default()
            }),
            links: vec![link("flow_speed", 1, &[]), link("angle_of_attack", 2, &[])],
            uptime: 3.0,
            ..Default::default()
        };
        let ok = status(
            "/port/flipper_lift: lift prediction",
            "/port/flipper_lift",
            &s,
            &scalar_rows(&s, fresh),
            0.5,
            1.0,
        );
        assert_eq!(ok.level, DiagnosticStatus::OK);
        assert_eq!(ok.hardware_id, "/port/flipper_lift");
        let value = |st: &DiagnosticStatus, k: &str| st.values.iter().find(|v| v.key == k).map(|v| v.value.clone());
        assert_eq!(value(&ok, "flow_speed publishers matched").as_deref(), Some("1"));
        assert_eq!(value(&ok, "angle_of_attack publishers matched").as_deref(), Some("2"));
        // no publisher: WARN once the node has run inputs.timeout, before that as it was
        s.links[1] = link("angle_of_attack", 0, &[]);
        let w = status("n", "/n", &s, &scalar_rows(&s, InputAges::default()), 0.5, 1.0);
        assert_eq!(w.level, DiagnosticStatus::WARN);
        assert_eq!(
            w.message,
            "angle_of_attack (/angle_of_attack): no publisher matched after inputs.timeout = 0.5 s"
        );
        s.uptime = 0.4;
        assert_eq!(
            status("n", "/n", &s, &scalar_rows(&s, InputAges::default()), 0.5, 1.0).level,
            DiagnosticStatus::STALE
        );
        // an incompatible offer is named instead
        s.uptime = 3.0;
        s.links[1] = link("angle_of_attack", 0, &["Reliability"]);
        let w = status("n", "/n", &s, &scalar_rows(&s, fresh), 0.5, 1.0);
        assert_eq!(w.level, DiagnosticStatus::WARN);
        assert!(w.message.contains("incompatible QoS (Reliability"), "{}", w.message);
        assert_eq!(
            value(&w, "angle_of_attack incompatible offers").as_deref(),
            Some("1 (Reliability)")
        );
        // an invalid last sample stays an ERROR
        s.last = Some(LastPrediction {
            status: LiftPrediction::STATUS_INVALID_INPUT,
            status_text: "invalid input: x".into(),
            ..Default::default()
        });
        assert_eq!(
            status("n", "/n", &s, &scalar_rows(&s, fresh), 0.5, 1.0).level,
            DiagnosticStatus::ERROR
        );
    }
}
