//! The node's state machine, pure and synchronous: it takes an [`Event`] (an input sample,
//! a `/clock` message, a timer tick, a diagnostics tick, a parameter request, a finished
//! model build, a signal) and returns the [`Action`]s to take (publish, log, build, answer,
//! exit). It reads no clock (the adapter passes the system time with every event), spawns
//! nothing and sleeps never; `src/node/` (DDS or Zenoh) turns samples into events and actions into
//! writes.
//!
//! Rules the adapter relies on:
//! - ROS time is the system time, or with `use_sim_time` the last `/clock` (0 before the
//!   first). A `/clock` that goes backwards (`ros2 bag play --loop`) is a time reset, as
//!   rclcpp treats a backward jump: the held samples keep their ages (see
//!   [`Cycle::shift_time`]) and in timer mode the next tick is due at once.
//! - Timer mode on sim time ticks when `/clock` reaches the next tick; on system time the
//!   adapter runs a timer at [`NodeCore::wall_timer_period`] and sends [`Event::Tick`].
//! - A parameter request is answered only once it is decided: a change that needs a model
//!   (or lift curve) build starts one ([`Action::Build`]) and is answered when it ends. A
//!   build that fails (an error or a panic) refuses the change like a bad value: the old
//!   model and every old parameter stay, the reason is logged and returned. Requests that
//!   arrive meanwhile wait their turn (one build at a time, in arrival order).
//! - One `wrench` follows every `lift_prediction`, with the same header.

use super::cycle::{self, Cycle, Input};
use super::diagnostics::{self, DiagnosticArray, Stats};
use super::inputs::{joint_position, KinOutcome, KinematicHold, Vec3};
use super::outputs;
use super::params::{self, Named, ParamList, SetValue};
use crate::model::{GeometryError, Model, ModelParams};
use crate::msgs::{LiftCurve, LiftPrediction, WrenchStamped};
// the parameter registry of the node (pure functions); it moves under core/ with the
// parameter rework
use crate::node::params::NodeConfig;
use crate::params::decl::InputsMode;
use crate::params::{ParamKind, ParamSpec, ParamValue};
use std::collections::VecDeque;
use std::sync::Arc;

/// Severity of a log line.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Level {
    Info,
    Warn,
    Error,
}

/// What happened. Times are nanoseconds of ROS time, decided by the core.
#[derive(Debug)]
pub enum Event {
    /// A sample of one input arrived.
    Sample {
        input: Input,
        value: f64,
    },
    /// A sample of a kinematic input (`inputs.mode: kinematic`; ignored in scalar mode).
    Kinematic(KinSample),
    /// A `/clock` message (sim time, ns).
    Clock {
        ns: i64,
    },
    /// The adapter's system-time timer fired (timer mode without sim time).
    Tick,
    /// The 1 Hz diagnostics timer fired, `window` seconds after the last one; `links` is
    /// what the adapter sees of each input's publishers.
    Diagnostics {
        window: f64,
        links: Vec<diagnostics::InputLink>,
    },
    GetParameters {
        names: Vec<String>,
    },
    GetParameterTypes {
        names: Vec<String>,
    },
    ListParameters {
        prefixes: Vec<String>,
        depth: u64,
    },
    DescribeParameters {
        names: Vec<String>,
    },
    /// `set_parameters` (each parameter on its own) or `set_parameters_atomically` (all or
    /// none); answered with [`Answer::Set`] carrying the same `ticket`.
    SetParameters {
        ticket: u64,
        atomic: bool,
        parameters: Vec<(String, SetValue)>,
    },
    /// A build started by [`Action::Build`] finished.
    Built(Built),
    /// The speed table of a model that went into force without one (a geometry whose table
    /// was not cached: its model serves the direct computation at once) is built.
    Table(TableBuilt),
    /// SIGINT or SIGTERM.
    Signal(&'static str),
}

/// One sample of a kinematic input, as it came off the wire (header stamps in ns).
#[derive(Debug, Clone, PartialEq)]
pub enum KinSample {
    /// `velocity` (TwistStamped): linear (m/s) and angular (rad/s), body frame.
    Velocity { linear: Vec3, angular: Vec3, stamp: i64 },
    /// `current` (Vector3Stamped): the water's velocity (m/s), body frame.
    Current { vector: Vec3, stamp: i64 },
    /// `joint_states` (JointState): names and positions; the core picks `fin.joint`.
    Joints {
        names: Vec<String>,
        positions: Vec<f64>,
        stamp: i64,
    },
}

/// The answer to a parameter request.
#[derive(Debug, Clone)]
pub enum Answer {
    /// The values asked for (`None`: no such parameter).
    Get(Vec<Option<ParamValue>>),
    /// The types asked for (`None`: no such parameter).
    Types(Vec<Option<ParamKind>>),
    List(ParamList),
    /// The declarations asked for, with the names asked (`None`: no such parameter).
    Describe(Vec<(String, Option<&'static ParamSpec>)>),
    /// One result per parameter (`set_parameters`), or one for all (`atomic`): `Ok` or the
    /// reason of the refusal.
    Set {
        ticket: u64,
        atomic: bool,
        results: Vec<Result<(), String>>,
    },
}

/// What to do, in order.
#[derive(Debug)]
pub enum Action {
    Prediction(LiftPrediction),
    Wrench(WrenchStamped),
    /// Publish on `lift_curve` (transient local).
    Curve(LiftCurve),
    Diagnostics(DiagnosticArray),
    /// A `/parameter_events` message of this node at `stamp`.
    ParameterEvent {
        stamp: i64,
        new: Vec<Named>,
        changed: Vec<Named>,
    },
    Log(Level, String),
    /// Run this build off the prediction path and send its result back as [`Event::Built`].
    Build(BuildRequest),
    /// The system-time timer's new period (s), or none (on_input mode, or sim time).
    WallTimer(Option<f64>),
    Answer(Answer),
    Exit,
}

/// Where [`NodeCore::handle_into`] puts its actions, one by one as it makes them.
pub trait ActionSink {
    fn push(&mut self, a: Action);
}

/// Collects them in order ([`NodeCore::handle`]).
impl ActionSink for Vec<Action> {
    fn push(&mut self, a: Action) {
        Vec::push(self, a)
    }
}

/// A model (and lift curve) build to run off the prediction path.
#[derive(Debug)]
pub struct BuildRequest {
    pub generation: u64,
    /// The new geometry, or `None` for a new lift curve of the current model.
    pub params: Option<ModelParams>,
    pub current: Arc<Model>,
    pub reference_speed: f64,
    pub alphas: Vec<f64>,
    pub frame_id: String,
    pub stamp: i64,
    /// Without a cached table, answer with the model without it (the direct computation)
    /// and build the table after ([`Event::Table`]); else answer with the table.
    pub direct_while_building: bool,
}

/// The speed table of a geometry, built after its model went into force without one.
#[derive(Debug)]
pub struct TableBuilt {
    /// The geometry the table is for.
    pub params: ModelParams,
    /// The model with its table, or why the table could not be built.
    pub result: Result<Arc<Model>, String>,
    /// Where the table came from and went (the model cache's summary), for the log.
    pub note: String,
    /// Seconds the table took.
    pub took: f64,
}

/// The result of a [`BuildRequest`].
#[derive(Debug)]
pub struct Built {
    pub generation: u64,
    pub result: Result<(Arc<Model>, LiftCurve), String>,
}

impl BuildRequest {
    /// Builds with [`Model::new`] (seconds on large geometries: run it on its own thread).
    pub fn run(self) -> Built {
        self.run_with(Model::new)
    }

    /// Builds with `build`; an error or a panic of `build` (or of the curve) is the
    /// failure text of the result, never a panic of the caller.
    pub fn run_with(self, build: impl FnOnce(&ModelParams) -> Result<Model, GeometryError>) -> Built {
        let generation = self.generation;
        let result = std::panic::catch_unwind(std::panic::AssertUnwindSafe(move || {
            let model = match &self.params {
                Some(p) => Arc::new(build(p).map_err(|e| e.to_string())?),
                None => self.current.clone(),
            };
            let c = outputs::curve_message(&model, self.reference_speed, &self.alphas, &self.frame_id, self.stamp)
                .map_err(|e| format!("lift_curve: {e}"))?;
            Ok((model, c))
        }))
        .unwrap_or_else(|panic| {
            Err(format!(
                "the model build panicked: {}",
                super::panic_text(panic.as_ref())
            ))
        });
        Built { generation, result }
    }
}

/// A parameter request being decided.
#[derive(Debug)]
struct Job {
    ticket: u64,
    atomic: bool,
    steps: VecDeque<Vec<(String, SetValue)>>,
    results: Vec<Result<(), String>>,
    /// The configuration waiting for the build in flight.
    pending: Option<NodeConfig>,
}

/// The node's state.
#[derive(Debug)]
pub struct NodeCore {
    cfg: NodeConfig,
    cycle: Cycle,
    /// The kinematic inputs' sample-and-hold (used in `inputs.mode: kinematic`).
    kin: KinematicHold,
    model: Arc<Model>,
    /// What the scalar cycle keeps of `model`'s last query (the speed's part while the
    /// speed holds); a new one with every new model ([`NodeCore::set_model`]).
    reuse: cycle::Reuse,
    /// Generation of `model` (0: the model built at start).
    generation: u64,
    /// The last `/clock`, if any.
    sim_ns: Option<i64>,
    next_sim_tick: Option<i64>,
    stats: Stats,
    jobs: VecDeque<Job>,
    diag_name: String,
    hardware_id: String,
    /// System time of [`NodeCore::start`].
    started: Option<i64>,
}

/// Whether two models are of the same geometry (parameters and downwash).
fn same_geometry(a: &Model, b: &Model) -> bool {
    a.params() == b.params() && a.downwash() == b.downwash()
}

fn wall_period(cfg: &NodeConfig) -> Option<f64> {
    match cfg.timer_rate() {
        Some(rate) if !cfg.use_sim_time => Some(1.0 / rate.max(1e-3)),
        _ => None,
    }
}

impl NodeCore {
    /// The core of a node configured by `cfg`, with `model` built from `cfg.model`;
    /// `fqn` (the node's full name) names its diagnostics status (`FQN: lift prediction`)
    /// and is its `hardware_id`, so two fins are told apart.
    pub fn new(cfg: NodeConfig, model: Arc<Model>, fqn: &str) -> Self {
        let stats = Stats {
            aspect_ratio: model.aspect_ratio(),
            direct: !model.has_speed_table(),
            ..Default::default()
        };
        NodeCore {
            cycle: Cycle::new(cfg.cycle.clone()),
            kin: KinematicHold::new(cfg.fin),
            cfg,
            model,
            reuse: cycle::Reuse::default(),
            generation: 0,
            sim_ns: None,
            next_sim_tick: None,
            stats,
            jobs: VecDeque::new(),
            diag_name: format!("{fqn}: lift prediction"),
            hardware_id: fqn.to_string(),
            started: None,
        }
    }

    /// The configuration in force.
    pub fn config(&self) -> &NodeConfig {
        &self.cfg
    }

    /// The model predictions use.
    pub fn model(&self) -> &Arc<Model> {
        &self.model
    }

    /// ROS time (ns) when the system clock reads `system_ns`.
    pub fn now(&self, system_ns: i64) -> i64 {
        if self.cfg.use_sim_time {
            self.sim_ns.unwrap_or(0)
        } else {
            system_ns
        }
    }

    /// The period (s) of the system-time timer the adapter must run, if any.
    pub fn wall_timer_period(&self) -> Option<f64> {
        wall_period(&self.cfg)
    }

    /// Records how long (s) the adapter measured one prediction to take.
    pub fn record_cycle_time(&mut self, dt: f64) {
        self.stats.cycle_time(dt);
    }

    /// What to do once the node's endpoints exist: announce the parameters and publish the
    /// first lift curve (late joiners get it: transient local).
    pub fn start(&mut self, system_ns: i64) -> Vec<Action> {
        self.started = Some(system_ns);
        let now = self.now(system_ns);
        let mut out = vec![Action::ParameterEvent {
            stamp: now,
            new: params::declared(&self.cfg),
            changed: vec![],
        }];
        let c = &self.cfg.curve;
        match outputs::curve_message(
            &self.model,
            c.reference_speed,
            &c.alphas(),
            &self.cfg.cycle.frame_id,
            now,
        ) {
            Ok(c) => out.push(Action::Curve(c)),
            Err(e) => out.push(Action::Log(Level::Error, format!("lift_curve: {e}"))),
        }
        out
    }

    /// Handles one event at system time `system_ns`: its actions, in order.
    pub fn handle(&mut self, event: Event, system_ns: i64) -> Vec<Action> {
        let mut out = Vec::new();
        self.handle_into(event, system_ns, &mut out);
        out
    }

    /// [`Self::handle`], each action handed to `out` as soon as it is made: a shell that
    /// publishes from its sink sends a prediction before the core makes the event's later
    /// actions (the wrench, anything after), without collecting the actions first.
    pub fn handle_into(&mut self, event: Event, system_ns: i64, out: &mut dyn ActionSink) {
        let now = self.now(system_ns);
        match event {
            // the scalar inputs are not subscribed in kinematic mode; ignored if they come
            Event::Sample { .. } if self.kinematic() => {}
            Event::Sample { input, value } => {
                match input {
                    Input::FlowSpeed => self.stats.speed_samples += 1,
                    Input::AngleOfAttack => self.stats.aoa_samples += 1,
                }
                let p = self
                    .cycle
                    .on_sample_reusing(&self.model, &mut self.reuse, input, value, now);
                self.emit(p, out);
            }
            Event::Kinematic(k) => {
                if self.kinematic() {
                    let p = self.on_kinematic(k, now);
                    self.emit(p, out);
                }
            }
            Event::Clock { ns } => self.on_clock(ns, out),
            Event::Tick => {
                if self.wall_timer_period().is_some() {
                    let p = self.on_tick(now);
                    self.emit(p, out);
                }
            }
            Event::Diagnostics { window, links } => {
                self.stats.links = links;
                self.stats.uptime = self.started.map_or(0.0, |t0| (system_ns - t0) as f64 * 1e-9);
                let s = diagnostics::status(
                    &self.diag_name,
                    &self.hardware_id,
                    &self.stats,
                    &self.input_rows(now),
                    self.cfg.cycle.timeout,
                    window.max(1e-3),
                );
                self.stats.reset_window();
                out.push(Action::Diagnostics(diagnostics::array(now, s)));
            }
            Event::GetParameters { names } => out.push(Action::Answer(Answer::Get(params::values(&self.cfg, &names)))),
            Event::GetParameterTypes { names } => out.push(Action::Answer(Answer::Types(params::kinds(&names)))),
            Event::ListParameters { prefixes, depth } => {
                out.push(Action::Answer(Answer::List(params::list(&prefixes, depth))))
            }
            Event::DescribeParameters { names } => out.push(Action::Answer(Answer::Describe(params::describe(&names)))),
            Event::SetParameters {
                ticket,
                atomic,
                parameters,
            } => {
                let steps = if atomic {
                    VecDeque::from([parameters])
                } else {
                    parameters.into_iter().map(|p| vec![p]).collect()
                };
                self.jobs.push_back(Job {
                    ticket,
                    atomic,
                    steps,
                    results: Vec::new(),
                    pending: None,
                });
                self.run_jobs(now, out);
            }
            Event::Built(b) => self.on_built(b, now, out),
            Event::Table(t) => self.on_table(t, out),
            Event::Signal(name) => {
                out.push(Action::Log(Level::Info, format!("{name}: shutting down")));
                out.push(Action::Exit);
            }
        }
    }

    /// The inputs of the mode in force, for the diagnostics.
    fn input_rows(&self, now: i64) -> Vec<diagnostics::InputRow> {
        if !self.kinematic() {
            return diagnostics::scalar_rows(&self.stats, self.cycle.ages(now)).to_vec();
        }
        self.kin
            .ages(now)
            .iter()
            .zip(self.stats.kin_samples)
            .map(|((input, age), samples)| diagnostics::InputRow {
                name: input.name(),
                samples,
                age: *age,
                required: *input != super::inputs::KinInput::Current,
            })
            .collect()
    }

    fn kinematic(&self) -> bool {
        self.cfg.inputs_mode == InputsMode::Kinematic
    }

    /// A timer tick: the prediction from the held inputs of the mode in force.
    fn on_tick(&mut self, now: i64) -> Option<LiftPrediction> {
        if self.kinematic() {
            self.kinematic_prediction(now)
        } else {
            self.cycle.on_timer_reusing(&self.model, &mut self.reuse, now)
        }
    }

    /// A kinematic sample: held (or marked invalid), then, like a scalar sample, a
    /// prediction at once in `on_input` mode, and in `timer` mode only for an invalid input.
    fn on_kinematic(&mut self, k: KinSample, now: i64) -> Option<LiftPrediction> {
        match k {
            KinSample::Velocity { linear, angular, stamp } => {
                self.stats.kin_samples[0] += 1;
                self.kin.velocity(linear, angular, stamp, now)
            }
            KinSample::Current { vector, stamp } => {
                self.stats.kin_samples[1] += 1;
                self.kin.current(vector, stamp, now)
            }
            KinSample::Joints {
                names,
                positions,
                stamp,
            } => {
                self.stats.kin_samples[2] += 1;
                let d = joint_position(&names, &positions, &self.cfg.fin_joint);
                self.kin.joint(d, stamp, now)
            }
        }
        let p = self.kinematic_prediction(now)?;
        match self.cfg.cycle.mode {
            cycle::CycleMode::Timer { .. } if p.status != LiftPrediction::STATUS_INVALID_INPUT => None,
            _ => Some(p),
        }
    }

    /// The prediction from the held kinematic inputs at `now`, stamped with the newest
    /// header stamp used; status precedence as for the scalar inputs (invalid > stale >
    /// speed floor > validated range > ok).
    fn kinematic_prediction(&self, now: i64) -> Option<LiftPrediction> {
        let frame = &self.cfg.cycle.frame_id;
        let (flow, stamp, stale) = match self.kin.outcome(now, self.cfg.cycle.timeout) {
            KinOutcome::Waiting => return None,
            KinOutcome::Invalid { text, stamp } => return Some(cycle::invalid_message(stamp, frame, text)),
            KinOutcome::Flow { flow, stamp, stale } => (flow, stamp, stale),
        };
        let p = match self.model.evaluate(flow.speed, flow.angle_of_attack) {
            Ok(p) => p,
            // e.g. no flow in the chord plane (U = 0) or |α| ≥ 90° (flow from behind)
            Err(e) => {
                let text = format!(
                    "invalid input: the flow at the fin (U = {:.4} m/s, alpha = {:.4} rad) is outside the model: {e}",
                    flow.speed, flow.angle_of_attack
                );
                return Some(cycle::invalid_message(stamp, frame, text));
            }
        };
        let (status, text) = if stale.is_empty() {
            cycle::model_status(&p)
        } else {
            (
                LiftPrediction::STATUS_STALE_INPUT,
                format!("stale input: {}", stale.join(", ")),
            )
        };
        Some(outputs::to_message(&p, stamp, frame, status, text))
    }

    /// A prediction (if any) and its wrench. What the diagnostics keep of it is copied
    /// into the last one's buffers (no allocation while the status text fits).
    fn emit(&mut self, p: Option<LiftPrediction>, out: &mut dyn ActionSink) {
        if let Some(p) = p {
            self.stats.predictions += 1;
            diagnostics::LastPrediction::update(&mut self.stats.last, &p);
            let w = outputs::wrench(&p, self.model.mount());
            out.push(Action::Prediction(p));
            out.push(Action::Wrench(w));
        }
    }

    fn on_clock(&mut self, ns: i64, out: &mut dyn ActionSink) {
        let before = self.sim_ns.replace(ns);
        if !self.cfg.use_sim_time {
            return;
        }
        if let Some(t) = before.filter(|t| ns < *t) {
            self.cycle.shift_time(ns - t);
            self.next_sim_tick = None;
            out.push(Action::Log(
                Level::Info,
                format!(
                    "/clock jumped back {:.3} s: time reset (held inputs keep their ages)",
                    (t - ns) as f64 * 1e-9
                ),
            ));
        }
        if let Some(rate) = self.cfg.timer_rate() {
            if self.next_sim_tick.is_none_or(|t| ns >= t) {
                let p = self.on_tick(ns);
                self.emit(p, out);
                self.next_sim_tick = Some(ns + ((1e9 / rate) as i64).max(1));
            }
        }
    }

    /// Decides queued parameter requests until one waits for a build.
    fn run_jobs(&mut self, now: i64, out: &mut dyn ActionSink) {
        while let Some(job) = self.jobs.front_mut() {
            if job.pending.is_some() {
                return;
            }
            let Some(step) = job.steps.pop_front() else {
                let job = self.jobs.pop_front().expect("front job");
                out.push(Action::Answer(Answer::Set {
                    ticket: job.ticket,
                    atomic: job.atomic,
                    results: job.results,
                }));
                continue;
            };
            let new = match params::check_set(&self.cfg, &step) {
                Ok(new) => new,
                Err(e) => {
                    out.push(Action::Log(Level::Warn, format!("parameter change refused: {e}")));
                    job.results.push(Err(e));
                    continue;
                }
            };
            let geometry = new.model != self.cfg.model;
            if geometry || new.curve != self.cfg.curve || new.cycle.frame_id != self.cfg.cycle.frame_id {
                self.generation += 1;
                self.stats.rebuilding = true;
                out.push(Action::Log(
                    Level::Info,
                    format!(
                        "building model generation {}{}",
                        self.generation,
                        if geometry { "" } else { " (lift curve only)" }
                    ),
                ));
                out.push(Action::Build(BuildRequest {
                    generation: self.generation,
                    params: geometry.then(|| new.model.clone()),
                    current: self.model.clone(),
                    reference_speed: new.curve.reference_speed,
                    alphas: new.curve.alphas(),
                    frame_id: new.cycle.frame_id.clone(),
                    stamp: now,
                    direct_while_building: new.model_cache.direct_while_building,
                }));
                job.pending = Some(new);
                return;
            }
            job.results.push(Ok(()));
            self.commit(new, now, out);
        }
    }

    fn on_built(&mut self, b: Built, now: i64, out: &mut dyn ActionSink) {
        let Some(job) = self.jobs.front_mut().filter(|_| b.generation == self.generation) else {
            out.push(Action::Log(
                Level::Warn,
                format!("ignored the result of build {} (not the one in flight)", b.generation),
            ));
            return;
        };
        let Some(new) = job.pending.take() else {
            return;
        };
        self.stats.rebuilding = false;
        match b.result {
            Ok((model, curve)) => {
                job.results.push(Ok(()));
                // a lift-curve build returns the model it started from; if that model's
                // table came in meanwhile, the model with the table stays
                if !(same_geometry(&model, &self.model) && self.model.has_speed_table() && !model.has_speed_table()) {
                    self.set_model(model);
                }
                self.stats.model_generation = b.generation;
                self.stats.model_error = None;
                self.commit(new, now, out);
                out.push(Action::Curve(curve));
                out.push(Action::Log(
                    Level::Info,
                    format!("model generation {} ready; lift_curve republished", b.generation),
                ));
            }
            Err(e) => {
                job.results.push(Err(format!(
                    "the model could not be built, the previous model is kept: {e}"
                )));
                out.push(Action::Log(
                    Level::Error,
                    format!("model rebuild failed, keeping the previous model and parameters: {e}"),
                ));
                self.stats.model_error = Some(e);
            }
        }
        self.run_jobs(now, out);
    }

    /// The model predictions use from now on.
    fn set_model(&mut self, model: Arc<Model>) {
        self.model = model;
        // what was kept of the old model's queries is not this one's
        self.reuse = cycle::Reuse::default();
        self.stats.aspect_ratio = self.model.aspect_ratio();
        self.stats.direct = !self.model.has_speed_table();
    }

    /// A speed table finished: it replaces the model in force if that is the same geometry
    /// still without a table (else the geometry changed meanwhile and it is dropped). The
    /// predictions are the same model's either way: the direct computation before, the
    /// table (within the fast path's tolerances of it) after.
    fn on_table(&mut self, t: TableBuilt, out: &mut dyn ActionSink) {
        let current = t.params == *self.model.params() && !self.model.has_speed_table();
        match t.result {
            Ok(m) if current && m.downwash() == self.model.downwash() && m.has_speed_table() => {
                self.set_model(m);
                self.stats.table_error = None;
                out.push(Action::Log(
                    Level::Info,
                    format!(
                        "speed table ready in {:.3} s: {}; predictions from the table",
                        t.took, t.note
                    ),
                ));
            }
            Err(e) if current => {
                out.push(Action::Log(
                    Level::Error,
                    format!("speed table build failed; predictions stay on the direct computation: {e}"),
                ));
                self.stats.table_error = Some(e);
            }
            Ok(_) => out.push(Action::Log(
                Level::Info,
                format!(
                    "speed table ready in {:.3} s for a geometry no longer in force: not used",
                    t.took
                ),
            )),
            Err(e) => out.push(Action::Log(
                Level::Warn,
                format!("speed table build of a geometry no longer in force failed: {e}"),
            )),
        }
    }

    /// Puts an accepted configuration in force.
    fn commit(&mut self, new: NodeConfig, now: i64, out: &mut dyn ActionSink) {
        let old = std::mem::replace(&mut self.cfg, new);
        let changed = params::changed(&old, &self.cfg);
        if changed.is_empty() {
            return;
        }
        if self.cfg.fin != old.fin {
            self.kin.set_pose(self.cfg.fin);
        }
        if self.cfg.cycle != old.cycle {
            self.cycle.set_config(self.cfg.cycle.clone());
            self.next_sim_tick = None;
        }
        let names: Vec<&str> = changed.iter().map(|p| p.0.as_str()).collect();
        out.push(Action::Log(
            Level::Info,
            format!("parameters set: {}", names.join(", ")),
        ));
        out.push(Action::ParameterEvent {
            stamp: now,
            new: vec![],
            changed,
        });
        let period = wall_period(&self.cfg);
        if period != wall_period(&old) {
            out.push(Action::WallTimer(period));
        }
    }
}

#[cfg(test)]
// exact equality on purpose: the core must pass the model's numbers through unchanged
#[allow(clippy::float_cmp)]
mod tests {
    use super::*;
    use crate::core::cycle::test_support::MS;
    use crate::model::Mount;

    const S: i64 = 1_000 * MS;

    /// A smooth wing on 64 stations (builds in milliseconds), then `set`.
    fn core_with(set: &[(&str, ParamValue)], mount: Mount) -> NodeCore {
        let mut model = ModelParams::smooth();
        model.numerics.stations = 64;
        model.wing.mount = mount;
        let base = NodeConfig {
            model,
            ..Default::default()
        };
        let a: Vec<(String, ParamValue)> = set.iter().map(|(n, v)| (n.to_string(), v.clone())).collect();
        let cfg = base.with(&a).unwrap();
        // the plain smooth wing, built once for the many tests (and cases) that use it
        static PLAIN: std::sync::OnceLock<Arc<Model>> = std::sync::OnceLock::new();
        let m = if cfg.model == base.model && mount == Mount::Free {
            PLAIN.get_or_init(|| Arc::new(Model::new(&cfg.model).unwrap())).clone()
        } else {
            Arc::new(Model::new(&cfg.model).unwrap())
        };
        NodeCore::new(cfg, m, "test")
    }

    fn core(set: &[(&str, ParamValue)]) -> NodeCore {
        core_with(set, Mount::Free)
    }

    /// The actions as short names, for hand-written expected sequences.
    fn kinds(actions: &[Action]) -> Vec<&'static str> {
        actions
            .iter()
            .map(|a| match a {
                Action::Prediction(_) => "prediction",
                Action::Wrench(_) => "wrench",
                Action::Curve(_) => "curve",
                Action::Diagnostics(_) => "diagnostics",
                Action::ParameterEvent { .. } => "event",
                Action::Log(Level::Info, _) => "info",
                Action::Log(Level::Warn, _) => "warn",
                Action::Log(Level::Error, _) => "error",
                Action::Build(_) => "build",
                Action::WallTimer(_) => "timer",
                Action::Answer(_) => "answer",
                Action::Exit => "exit",
            })
            .collect()
    }

    fn sample(c: &mut NodeCore, input: Input, value: f64, t: i64) -> Vec<Action> {
        c.handle(Event::Sample { input, value }, t)
    }

    fn predictions(actions: &[Action]) -> Vec<&LiftPrediction> {
        actions
            .iter()
            .filter_map(|a| match a {
                Action::Prediction(p) => Some(p),
                _ => None,
            })
            .collect()
    }

    fn set(c: &mut NodeCore, ticket: u64, atomic: bool, ps: &[(&str, ParamValue)], t: i64) -> Vec<Action> {
        let parameters = ps.iter().map(|(n, v)| (n.to_string(), Ok(v.clone()))).collect();
        c.handle(
            Event::SetParameters {
                ticket,
                atomic,
                parameters,
            },
            t,
        )
    }

    fn set_results(actions: &[Action]) -> Vec<(bool, String)> {
        let answers: Vec<_> = actions
            .iter()
            .filter_map(|a| match a {
                Action::Answer(Answer::Set { results, .. }) => Some(results),
                _ => None,
            })
            .collect();
        assert_eq!(answers.len(), 1, "one answer: {actions:?}");
        answers[0]
            .iter()
            .map(|r| (r.is_ok(), r.clone().err().unwrap_or_default()))
            .collect()
    }

    fn take_build(actions: Vec<Action>) -> BuildRequest {
        let mut builds: Vec<BuildRequest> = actions
            .into_iter()
            .filter_map(|a| match a {
                Action::Build(b) => Some(b),
                _ => None,
            })
            .collect();
        assert_eq!(builds.len(), 1);
        builds.pop().unwrap()
    }

    fn double(c: &NodeCore, name: &str) -> f64 {
        match c.config().get(name) {
            Some(ParamValue::Double(d)) => d,
            other => panic!("{name}: {other:?}"),
        }
    }

    #[test]
    fn on_input_publishes_a_prediction_and_its_wrench_per_sample_once_both_are_known() {
        let mut c = core(&[]);
        assert_eq!(c.wall_timer_period(), None);
        assert!(kinds(&sample(&mut c, Input::FlowSpeed, 2.0, 10 * S)).is_empty());
        let a = sample(&mut c, Input::AngleOfAttack, 0.2, 10 * S + 5 * MS);
        assert_eq!(kinds(&a), ["prediction", "wrench"]);
        let e = c.model().evaluate(2.0, 0.2).unwrap();
        let (Action::Prediction(p), Action::Wrench(w)) = (&a[0], &a[1]) else {
            panic!("{a:?}")
        };
        assert_eq!(p.header.stamp.to_nanos(), 10 * S + 5 * MS);
        assert_eq!((p.lift, p.drag, p.stall_margin), (e.lift, e.drag, e.stall_margin));
        assert_eq!(w.header, p.header);
        // the fin frame of MODEL.md §10, written out: F = (L sin α − D cos α, L cos α + D sin α, 0)
        let fx = e.lift * 0.2f64.sin() - e.drag * 0.2f64.cos();
        let fy = e.lift * 0.2f64.cos() + e.drag * 0.2f64.sin();
        assert!((w.wrench.force.x - fx).abs() <= 1e-12 * fy.abs() && (w.wrench.force.y - fy).abs() <= 1e-12 * fy);
        assert!(fy > 0.0, "lift at +alpha along +y");
        let a = sample(&mut c, Input::FlowSpeed, 3.0, 11 * S);
        assert_eq!(kinds(&a), ["prediction", "wrench"]);
        assert_eq!(predictions(&a)[0].flow_speed, 3.0);
    }

    #[test]
    fn wall_mount_wrench_has_the_torque_of_the_force_at_the_centre_of_pressure() {
        let mut c = core_with(&[], Mount::Wall);
        sample(&mut c, Input::FlowSpeed, 2.0, S);
        let a = sample(&mut c, Input::AngleOfAttack, -0.15, S);
        let e = c.model().evaluate(2.0, -0.15).unwrap();
        let Action::Wrench(w) = &a[1] else { panic!("{a:?}") };
        let f = w.wrench.force;
        assert!(f.y < 0.0, "lift at −alpha along −y: {f:?}");
        let y = e.span_center_of_pressure;
        assert!((w.wrench.torque.x + y * f.y).abs() <= 1e-12 * (y * f.y).abs().max(1e-12));
        assert!((w.wrench.torque.y - y * f.x).abs() <= 1e-12 * (y * f.x).abs().max(1e-12));
    }

    #[test]
    fn stale_and_invalid_inputs() {
        let mut c = core(&[("inputs.timeout", ParamValue::Double(0.1))]);
        sample(&mut c, Input::FlowSpeed, 2.0, 0);
        let a = sample(&mut c, Input::AngleOfAttack, 0.1, 200 * MS);
        assert_eq!(predictions(&a)[0].status, LiftPrediction::STATUS_STALE_INPUT);
        let a = sample(&mut c, Input::FlowSpeed, f64::NAN, 250 * MS);
        assert_eq!(kinds(&a), ["prediction", "wrench"]);
        assert_eq!(predictions(&a)[0].status, LiftPrediction::STATUS_INVALID_INPUT);
        let Action::Wrench(w) = &a[1] else { panic!() };
        assert_eq!(
            w.wrench,
            crate::msgs::Wrench::default(),
            "all zeros under INVALID_INPUT"
        );
        let a = sample(&mut c, Input::FlowSpeed, 2.0, 260 * MS);
        assert_eq!(predictions(&a)[0].status, LiftPrediction::STATUS_OK);
    }

    #[test]
    fn timer_mode_on_system_time_predicts_on_ticks() {
        let mut c = core(&[
            ("cycle.mode", ParamValue::String("timer".into())),
            ("cycle.rate_hz", ParamValue::Double(20.0)),
        ]);
        assert_eq!(c.wall_timer_period(), Some(0.05));
        assert!(c.handle(Event::Tick, S).is_empty(), "nothing before both inputs");
        assert!(sample(&mut c, Input::FlowSpeed, 2.0, S + MS).is_empty());
        assert!(sample(&mut c, Input::AngleOfAttack, 0.1, S + 2 * MS).is_empty());
        let a = c.handle(Event::Tick, S + 50 * MS);
        assert_eq!(kinds(&a), ["prediction", "wrench"]);
        assert_eq!(predictions(&a)[0].header.stamp.to_nanos(), S + 2 * MS);
        // inputs older than the timeout: the ticks go on, stale
        let a = c.handle(Event::Tick, 2 * S);
        assert_eq!(predictions(&a)[0].status, LiftPrediction::STATUS_STALE_INPUT);
        // an invalid sample is reported at once, also in timer mode
        let a = sample(&mut c, Input::AngleOfAttack, 2.0, 2 * S);
        assert_eq!(predictions(&a)[0].status, LiftPrediction::STATUS_INVALID_INPUT);
    }

    fn kinematic_core(extra: &[(&str, ParamValue)]) -> NodeCore {
        let mut set = vec![
            ("inputs.mode", ParamValue::String("kinematic".into())),
            ("fin.joint", ParamValue::String("port_fin".into())),
            ("fin.position", ParamValue::DoubleArray(vec![-1.2, 0.3, 0.0])),
        ];
        set.extend(extra.iter().cloned());
        core(&set)
    }

    fn velocity(c: &mut NodeCore, v: Vec3, w: Vec3, stamp: i64, t: i64) -> Vec<Action> {
        c.handle(
            Event::Kinematic(KinSample::Velocity {
                linear: v,
                angular: w,
                stamp,
            }),
            t,
        )
    }

    fn joints(c: &mut NodeCore, names: &[&str], positions: &[f64], stamp: i64, t: i64) -> Vec<Action> {
        c.handle(
            Event::Kinematic(KinSample::Joints {
                names: names.iter().map(|n| n.to_string()).collect(),
                positions: positions.to_vec(),
                stamp,
            }),
            t,
        )
    }

    #[test]
    fn kinematic_inputs_predict_like_scalar_samples_stamped_with_the_newest_header() {
        let mut c = kinematic_core(&[]);
        // scalar samples are not the inputs in kinematic mode, and nothing before both
        // velocity and the joint
        assert!(sample(&mut c, Input::FlowSpeed, 2.0, S).is_empty());
        assert!(sample(&mut c, Input::AngleOfAttack, 0.1, S).is_empty());
        assert!(velocity(&mut c, [2.0, 0.0, 0.0], [0.0, 0.0, 0.5], S, S + MS).is_empty());
        let a = joints(&mut c, &["rudder", "port_fin"], &[0.3, 0.1], S + 2 * MS, S + 3 * MS);
        assert_eq!(kinds(&a), ["prediction", "wrench"]);
        // the README example written out: w = −((2, 0, 0) + (0, 0, 0.5) × (−1.2, 0.3, 0))
        // = (−1.85, 0.6, 0), U = |w|, α = atan(0.6/1.85) + δ
        let (u, alpha) = (1.85f64.hypot(0.6), (0.6f64 / 1.85).atan() + 0.1);
        let p = predictions(&a)[0];
        assert!(
            (p.flow_speed - u).abs() < 1e-12 && (p.angle_of_attack - alpha).abs() < 1e-12,
            "{p:?}"
        );
        let e = c.model().evaluate(p.flow_speed, p.angle_of_attack).unwrap();
        assert_eq!((p.lift, p.drag, p.stall_margin), (e.lift, e.drag, e.stall_margin));
        assert_eq!(p.status, LiftPrediction::STATUS_OK, "{}", p.status_text);
        // the header stamp, not the arrival time
        assert_eq!(p.header.stamp.to_nanos(), S + 2 * MS);
        // a current (0.5, 0, 0): w = (−1.35, 0.6, 0); an older header keeps the newest stamp
        let a = c.handle(
            Event::Kinematic(KinSample::Current {
                vector: [0.5, 0.0, 0.0],
                stamp: S,
            }),
            S + 4 * MS,
        );
        let p = predictions(&a)[0];
        assert!((p.flow_speed - 1.35f64.hypot(0.6)).abs() < 1e-12, "{p:?}");
        assert!((p.angle_of_attack - ((0.6f64 / 1.35).atan() + 0.1)).abs() < 1e-12);
        assert_eq!(p.header.stamp.to_nanos(), S + 2 * MS);
    }

    #[test]
    fn kinematic_missing_joint_stale_and_timer_mode() {
        let mut c = kinematic_core(&[
            ("cycle.mode", ParamValue::String("timer".into())),
            ("cycle.rate_hz", ParamValue::Double(20.0)),
        ]);
        assert!(c.handle(Event::Tick, S).is_empty(), "nothing before the inputs");
        assert!(velocity(&mut c, [2.0, 0.0, 0.0], [0.0; 3], S, S).is_empty());
        assert!(
            joints(&mut c, &["port_fin"], &[0.2], S, S).is_empty(),
            "timer mode: held"
        );
        let a = c.handle(Event::Tick, S + 50 * MS);
        assert_eq!(kinds(&a), ["prediction", "wrench"]);
        let p = predictions(&a)[0];
        // head-on: α = δ, U = |v|
        assert!((p.angle_of_attack - 0.2).abs() < 1e-12 && (p.flow_speed - 2.0).abs() < 1e-12);
        // 0.6 s later (timeout 0.5 s) both are stale, named with their ages
        let a = c.handle(Event::Tick, S + 600 * MS);
        let p = predictions(&a)[0];
        assert_eq!(p.status, LiftPrediction::STATUS_STALE_INPUT);
        assert_eq!(
            p.status_text,
            "stale input: velocity 0.600 s old, joint_states 0.600 s old"
        );
        // a JointState without fin.joint: INVALID_INPUT at once (also in timer mode)
        let a = joints(&mut c, &["rudder"], &[0.0], 2 * S, 2 * S);
        let p = predictions(&a)[0];
        assert_eq!(p.status, LiftPrediction::STATUS_INVALID_INPUT);
        assert_eq!(
            p.status_text,
            "invalid input: joint 'port_fin' (fin.joint) is not in joint_states (names: rudder)"
        );
        assert_eq!((p.lift, p.flow_speed, p.header.stamp.to_nanos()), (0.0, 0.0, 2 * S));
        // and on every tick until a valid joint sample
        let a = c.handle(Event::Tick, 2 * S + 50 * MS);
        assert_eq!(predictions(&a)[0].status, LiftPrediction::STATUS_INVALID_INPUT);
        velocity(&mut c, [2.0, 0.0, 0.0], [0.0; 3], 2 * S, 2 * S + 60 * MS);
        joints(&mut c, &["port_fin"], &[-0.1], 2 * S, 2 * S + 60 * MS);
        let a = c.handle(Event::Tick, 2 * S + 100 * MS);
        let p = predictions(&a)[0];
        assert_eq!(p.status, LiftPrediction::STATUS_OK, "{}", p.status_text);
        assert!((p.angle_of_attack + 0.1).abs() < 1e-12);
        // flow from behind (reversing): |α| ≥ 90° is outside the model, said so
        velocity(&mut c, [-1.0, 0.0, 0.0], [0.0; 3], 3 * S, 3 * S);
        let a = c.handle(Event::Tick, 3 * S);
        let p = predictions(&a)[0];
        assert_eq!(p.status, LiftPrediction::STATUS_INVALID_INPUT);
        assert!(p.status_text.contains("flow at the fin"), "{}", p.status_text);
    }

    #[test]
    fn kinematic_diagnostics_show_each_input() {
        let mut c = kinematic_core(&[]);
        let diag = |c: &mut NodeCore, t: i64| {
            let a = c.handle(
                Event::Diagnostics {
                    window: 1.0,
                    links: vec![],
                },
                t,
            );
            let Some(Action::Diagnostics(d)) = a.into_iter().next() else {
                panic!()
            };
            d.status[0].clone()
        };
        let d = diag(&mut c, S);
        assert_eq!(d.level, diagnostics::DiagnosticStatus::STALE);
        assert_eq!(d.message, "waiting for both inputs (velocity, joint_states)");
        velocity(&mut c, [2.0, 0.0, 0.0], [0.0; 3], S, S);
        velocity(&mut c, [2.0, 0.0, 0.0], [0.0; 3], S, S);
        joints(&mut c, &["port_fin"], &[0.1], S, S + 100 * MS);
        let d = diag(&mut c, S + 200 * MS);
        let value = |k: &str| d.values.iter().find(|v| v.key == k).map(|v| v.value.clone());
        // two velocity samples and one joint sample in a 1 s window; current never came
        // (optional: the status is not waiting for it)
        assert_eq!(value("velocity rate (Hz)").as_deref(), Some("2.0"));
        assert_eq!(value("joint_states rate (Hz)").as_deref(), Some("1.0"));
        assert_eq!(value("current age (s)").as_deref(), Some("never"));
        assert_eq!(value("velocity age (s)").as_deref(), Some("0.200"));
        assert_eq!(value("joint_states age (s)").as_deref(), Some("0.100"));
        assert_eq!(value("flow_speed age (s)"), None);
        assert_eq!(d.level, diagnostics::DiagnosticStatus::OK, "{}", d.message);
    }

    #[test]
    fn inputs_mode_is_read_only_and_a_new_fin_pose_applies_to_the_held_samples() {
        let mut c = kinematic_core(&[]);
        let a = set(
            &mut c,
            1,
            false,
            &[("inputs.mode", ParamValue::String("scalar".into()))],
            S,
        );
        let r = set_results(&a);
        assert!(!r[0].0 && r[0].1.contains("inputs.mode"), "{r:?}");
        assert_eq!(c.config().inputs_mode, InputsMode::Kinematic);
        velocity(&mut c, [2.0, 0.0, 0.0], [0.0, 0.0, 0.5], S, S);
        joints(&mut c, &["port_fin"], &[0.0], S, S);
        // the fin moved to the body origin: r = 0, so ω × r = 0 and head-on α = δ = 0, U = 2
        let a = set(
            &mut c,
            2,
            false,
            &[("fin.position", ParamValue::DoubleArray(vec![0.0; 3]))],
            S,
        );
        assert_eq!(set_results(&a), [(true, String::new())]);
        let a = joints(&mut c, &["port_fin"], &[0.0], S, S);
        let p = predictions(&a)[0];
        assert!(
            (p.flow_speed - 2.0).abs() < 1e-12 && p.angle_of_attack.abs() < 1e-12,
            "{p:?}"
        );
    }

    #[test]
    fn scalar_mode_ignores_kinematic_samples() {
        let mut c = core(&[("fin.joint", ParamValue::String("port_fin".into()))]);
        assert!(velocity(&mut c, [2.0, 0.0, 0.0], [0.0; 3], S, S).is_empty());
        assert!(joints(&mut c, &["rudder"], &[0.0], S, S).is_empty());
    }

    #[test]
    fn sim_time_ticks_follow_clock_and_a_backward_jump_resets_them_at_once() {
        let mut c = core(&[
            ("use_sim_time", ParamValue::Bool(true)),
            ("cycle.mode", ParamValue::String("timer".into())),
            ("cycle.rate_hz", ParamValue::Double(10.0)),
        ]);
        assert_eq!(c.wall_timer_period(), None, "ticks come from /clock");
        let wall = 1_700_000_000 * S; // the system time, which sim time ignores
        assert_eq!(c.now(wall), 0, "0 before the first /clock (rclcpp)");
        let clock = |c: &mut NodeCore, t: i64| c.handle(Event::Clock { ns: t }, wall);
        assert!(clock(&mut c, 100 * S).is_empty(), "a due tick without inputs");
        sample(&mut c, Input::FlowSpeed, 2.0, wall);
        sample(&mut c, Input::AngleOfAttack, 0.1, wall);
        // ticks every 100 ms of sim time: at 100.0 (done, no inputs), 100.1, 100.2
        assert!(clock(&mut c, 100 * S + 50 * MS).is_empty());
        let a = clock(&mut c, 100 * S + 100 * MS);
        assert_eq!(kinds(&a), ["prediction", "wrench"]);
        assert_eq!(
            predictions(&a)[0].header.stamp.to_nanos(),
            100 * S,
            "arrival in sim time"
        );
        assert!(clock(&mut c, 100 * S + 150 * MS).is_empty());
        // `ros2 bag play --loop`: back to 50 s. A tick at once, the held inputs 0.15 s old
        let a = clock(&mut c, 50 * S);
        assert_eq!(kinds(&a), ["info", "prediction", "wrench"]);
        let p = predictions(&a)[0];
        assert_eq!(p.header.stamp.to_nanos(), 50 * S - 150 * MS);
        assert_eq!(p.status, LiftPrediction::STATUS_OK);
        assert!(clock(&mut c, 50 * S + 50 * MS).is_empty());
        assert_eq!(kinds(&clock(&mut c, 50 * S + 100 * MS)), ["prediction", "wrench"]);
        // a new sample is stamped in the new time
        let a = sample(&mut c, Input::AngleOfAttack, 0.12, wall);
        assert!(a.is_empty(), "timer mode");
        let a = clock(&mut c, 50 * S + 200 * MS);
        assert_eq!(predictions(&a)[0].header.stamp.to_nanos(), 50 * S + 100 * MS);
    }

    #[test]
    fn a_refused_parameter_keeps_everything() {
        let mut c = core(&[]);
        let model = c.model().clone();
        let cfg = c.config().clone();
        let a = set(&mut c, 1, false, &[("wing.semi_span", ParamValue::Double(-1.0))], S);
        assert_eq!(kinds(&a), ["warn", "answer"]);
        let r = set_results(&a);
        assert!(!r[0].0 && r[0].1.contains("wing.semi_span"), "{r:?}");
        assert!(Arc::ptr_eq(c.model(), &model));
        assert_eq!(c.config(), &cfg);
        // read-only and unknown names, through the same path
        let a = set(&mut c, 2, false, &[("output.depth", ParamValue::Integer(3))], S);
        assert!(set_results(&a)[0].1.contains("read-only"));
        let a = set(&mut c, 3, false, &[("no.such", ParamValue::Double(1.0))], S);
        assert!(!set_results(&a)[0].0);
        assert_eq!(c.config(), &cfg);
    }

    #[test]
    fn a_parameter_without_geometry_applies_at_once_and_is_announced() {
        let mut c = core(&[]);
        let a = set(&mut c, 7, false, &[("inputs.timeout", ParamValue::Double(2.0))], S);
        assert_eq!(kinds(&a), ["info", "event", "answer"]);
        let Action::ParameterEvent { changed, .. } = &a[1] else {
            panic!()
        };
        assert_eq!(changed.len(), 1);
        assert_eq!(changed[0].0, "inputs.timeout");
        assert_eq!(set_results(&a), [(true, String::new())]);
        assert_eq!(double(&c, "inputs.timeout"), 2.0);
        // to timer mode: the adapter is told to start its timer
        let a = set(
            &mut c,
            8,
            false,
            &[("cycle.mode", ParamValue::String("timer".into()))],
            S,
        );
        assert_eq!(kinds(&a), ["info", "event", "timer", "answer"]);
    }

    #[test]
    fn accepted_geometry_is_answered_after_its_build_and_then_in_force() {
        let mut c = core(&[]);
        let old = c.model().clone();
        let a = set(&mut c, 1, false, &[("wing.semi_span", ParamValue::Double(2.0))], S);
        assert_eq!(kinds(&a), ["info", "build"], "no answer before the build");
        let req = take_build(a);
        assert_eq!(req.params.as_ref().unwrap().wing.semi_span, 2.0);
        // meanwhile: predictions use the old model and get returns the old value
        assert_eq!(double(&c, "wing.semi_span"), old.params().wing.semi_span);
        sample(&mut c, Input::FlowSpeed, 2.0, S);
        let p = predictions(&sample(&mut c, Input::AngleOfAttack, 0.1, S))[0].clone();
        assert_eq!(p.lift, old.evaluate(2.0, 0.1).unwrap().lift);
        // a second request waits for the first
        let a = set(&mut c, 2, false, &[("inputs.timeout", ParamValue::Double(3.0))], S);
        assert!(a.is_empty(), "{a:?}");
        let a = c.handle(Event::Built(req.run()), 2 * S);
        assert_eq!(
            kinds(&a),
            ["info", "event", "curve", "info", "answer", "info", "event", "answer"]
        );
        let answers: Vec<u64> = a
            .iter()
            .filter_map(|x| match x {
                Action::Answer(Answer::Set { ticket, .. }) => Some(*ticket),
                _ => None,
            })
            .collect();
        assert_eq!(answers, [1, 2], "in arrival order");
        assert_eq!(c.model().params().wing.semi_span, 2.0);
        assert_eq!(double(&c, "wing.semi_span"), 2.0);
        assert_eq!(double(&c, "inputs.timeout"), 3.0);
        let p = predictions(&sample(&mut c, Input::AngleOfAttack, 0.1, 2 * S))[0].clone();
        assert_eq!(p.lift, c.model().evaluate(2.0, 0.1).unwrap().lift);
        assert_ne!(p.lift, old.evaluate(2.0, 0.1).unwrap().lift);
    }

    /// The diagnostics status at `t`.
    fn diag_status(c: &mut NodeCore, t: i64) -> diagnostics::DiagnosticStatus {
        let a = c.handle(
            Event::Diagnostics {
                window: 1.0,
                links: vec![],
            },
            t,
        );
        let Some(Action::Diagnostics(d)) = a.into_iter().next() else {
            panic!("no diagnostics")
        };
        d.status[0].clone()
    }

    fn diag_value(d: &diagnostics::DiagnosticStatus, key: &str) -> String {
        d.values
            .iter()
            .find(|v| v.key == key)
            .map(|v| v.value.clone())
            .unwrap_or_default()
    }

    fn logs(actions: &[Action]) -> Vec<&str> {
        actions
            .iter()
            .filter_map(|a| match a {
                Action::Log(_, t) => Some(t.as_str()),
                _ => None,
            })
            .collect()
    }

    /// A geometry change applied with the model without its table (the node's uncached
    /// geometries): answered and in force at once, predicting by the direct computation;
    /// the table then replaces it, and a table of another geometry does not.
    #[test]
    fn a_model_without_its_table_serves_the_direct_computation_until_its_table_comes() {
        let mut c = core(&[]);
        let a = set(&mut c, 1, false, &[("wing.semi_span", ParamValue::Double(2.0))], S);
        let req = take_build(a);
        let p = req.params.clone().unwrap();
        let a = c.handle(
            Event::Built(req.run_with(|p| Model::without_table(p, crate::model::Downwash::Full))),
            S,
        );
        assert_eq!(set_results(&a), [(true, String::new())]);
        assert!(!c.model().has_speed_table());
        assert!(diag_value(&diag_status(&mut c, S), "speed table").starts_with("building"));
        // the reference: a model of the same parameters built on its own, its direct path
        let tabled = Arc::new(Model::new(&p).unwrap());
        sample(&mut c, Input::FlowSpeed, 2.0, S);
        let d = predictions(&sample(&mut c, Input::AngleOfAttack, 0.1, S))[0].clone();
        let direct = tabled.evaluate_direct(2.0, 0.1).unwrap();
        assert_eq!((d.lift, d.stall_fraction), (direct.lift, direct.stall_fraction));

        // a table for another geometry (the change before this one): dropped
        let mut other = p.clone();
        other.wing.semi_span = 2.5;
        let a = c.handle(
            Event::Table(TableBuilt {
                params: other,
                result: Err("not this one".into()),
                note: String::new(),
                took: 0.1,
            }),
            S,
        );
        assert_eq!(kinds(&a), ["warn"]);
        assert!(!c.model().has_speed_table());

        let a = c.handle(
            Event::Table(TableBuilt {
                params: p.clone(),
                result: Ok(tabled.clone()),
                note: "built".into(),
                took: 0.6,
            }),
            2 * S,
        );
        assert_eq!(
            logs(&a),
            ["speed table ready in 0.600 s: built; predictions from the table"]
        );
        assert!(Arc::ptr_eq(c.model(), &tabled));
        assert_eq!(diag_value(&diag_status(&mut c, 2 * S), "speed table"), "in use");
        let f = predictions(&sample(&mut c, Input::AngleOfAttack, 0.1, 2 * S))[0].clone();
        assert_eq!(f.lift, tabled.evaluate(2.0, 0.1).unwrap().lift);
        // the table's answer is the same model's within the fast path's 1e-4 in C_L
        assert!((f.lift_coefficient - d.lift_coefficient).abs() < 1e-4, "{f:?} {d:?}");
        // a second table of the same geometry does not replace the one in force
        let a = c.handle(
            Event::Table(TableBuilt {
                params: p,
                result: Ok(Arc::new(Model::new(&c.config().model).unwrap())),
                note: String::new(),
                took: 0.1,
            }),
            2 * S,
        );
        assert_eq!(kinds(&a), ["info"]);
        assert!(Arc::ptr_eq(c.model(), &tabled));
    }

    /// A lift-curve rebuild started on the model without its table returns that model; if
    /// the table came in meanwhile, the model with the table stays in force. A table that
    /// cannot be built leaves the direct computation in force with a WARN status.
    #[test]
    fn a_curve_rebuild_keeps_a_table_that_came_meanwhile_and_a_failed_table_is_a_warning() {
        let mut c = core(&[]);
        let req = take_build(set(&mut c, 1, false, &[("wing.semi_span", ParamValue::Double(2.0))], S));
        assert!(req.direct_while_building, "the default");
        let p = req.params.clone().unwrap();
        let interim = req.run_with(|p| Model::without_table(p, crate::model::Downwash::Full));
        c.handle(Event::Built(interim), S);
        // a curve-only change: its build starts from the model in force (no table)
        let req = take_build(set(
            &mut c,
            2,
            false,
            &[("curve.reference_speed", ParamValue::Double(3.0))],
            S,
        ));
        assert!(req.params.is_none() && !req.current.has_speed_table());
        let tabled = Arc::new(Model::new(&p).unwrap());
        c.handle(
            Event::Table(TableBuilt {
                params: p.clone(),
                result: Ok(tabled.clone()),
                note: String::new(),
                took: 0.5,
            }),
            S,
        );
        let a = c.handle(Event::Built(req.run()), S);
        assert_eq!(set_results(&a), [(true, String::new())]);
        assert!(Arc::ptr_eq(c.model(), &tabled), "the table stays");
        assert_eq!(double(&c, "curve.reference_speed"), 3.0);

        // model_cache.direct_while_building is settable at run time and goes with the
        // next geometry's build request (the adapter then builds the table before answering)
        let a = set(
            &mut c,
            3,
            false,
            &[("model_cache.direct_while_building", ParamValue::Bool(false))],
            S,
        );
        assert_eq!(set_results(&a), [(true, String::new())]);
        let req = take_build(set(&mut c, 4, false, &[("wing.semi_span", ParamValue::Double(2.1))], S));
        assert!(!req.direct_while_building);
        c.handle(Event::Built(req.run()), S);
        assert!(c.model().has_speed_table());
        let a = set(
            &mut c,
            5,
            false,
            &[("model_cache.direct_while_building", ParamValue::Bool(true))],
            S,
        );
        assert_eq!(set_results(&a), [(true, String::new())]);

        // another geometry, whose table fails
        let req = take_build(set(&mut c, 6, false, &[("wing.semi_span", ParamValue::Double(2.2))], S));
        let p = req.params.clone().unwrap();
        c.handle(
            Event::Built(req.run_with(|p| Model::without_table(p, crate::model::Downwash::Full))),
            S,
        );
        sample(&mut c, Input::FlowSpeed, 2.0, S);
        sample(&mut c, Input::AngleOfAttack, 0.1, S);
        let a = c.handle(
            Event::Table(TableBuilt {
                params: p,
                result: Err("out of memory".into()),
                note: String::new(),
                took: 0.5,
            }),
            S,
        );
        assert_eq!(kinds(&a), ["error"]);
        let d = diag_status(&mut c, S);
        assert_eq!(d.level, diagnostics::DiagnosticStatus::WARN);
        assert_eq!(
            d.message,
            "speed table build failed, predictions by the direct computation (milliseconds each): out of memory"
        );
        assert!(diag_value(&d, "speed table").starts_with("failed"));
        // still predicting, by the direct computation
        let q = predictions(&sample(&mut c, Input::AngleOfAttack, 0.12, S))[0].clone();
        assert_eq!(q.lift, c.model().evaluate_direct(2.0, 0.12).unwrap().lift);
    }

    #[test]
    fn a_failed_build_is_refused_and_keeps_the_old_model_and_parameters() {
        let mut c = core(&[]);
        let old = c.model().clone();
        let cfg = c.config().clone();
        let req = take_build(set(&mut c, 5, false, &[("wing.semi_span", ParamValue::Double(2.0))], S));
        let built = req.run_with(|_| {
            Err(GeometryError::Numerical {
                what: "lifting line did not converge".into(),
            })
        });
        let a = c.handle(Event::Built(built), 2 * S);
        assert_eq!(kinds(&a), ["error", "answer"]);
        let r = set_results(&a);
        assert!(!r[0].0 && r[0].1.contains("lifting line did not converge"), "{r:?}");
        assert!(Arc::ptr_eq(c.model(), &old));
        assert_eq!(c.config(), &cfg);
        let d = c.handle(
            Event::Diagnostics {
                window: 1.0,
                links: vec![],
            },
            2 * S,
        );
        let Action::Diagnostics(d) = &d[0] else { panic!() };
        assert!(d.status[0].message.contains("did not converge"), "{:?}", d.status[0]);
        // the next geometry builds normally
        let req = take_build(set(
            &mut c,
            6,
            false,
            &[("wing.semi_span", ParamValue::Double(2.5))],
            3 * S,
        ));
        let a = c.handle(Event::Built(req.run()), 3 * S);
        assert_eq!(set_results(&a), [(true, String::new())]);
        assert_eq!(c.model().params().wing.semi_span, 2.5);
    }

    #[test]
    fn a_panicking_build_is_a_failure_text() {
        let mut c = core(&[]);
        let req = take_build(set(&mut c, 1, true, &[("wing.semi_span", ParamValue::Double(2.0))], S));
        let built = req.run_with(|_| panic!("worker 3 died"));
        let Err(e) = &built.result else { panic!("{built:?}") };
        assert!(e.contains("panicked") && e.contains("worker 3 died"), "{e}");
        let a = c.handle(Event::Built(built), S);
        let r = set_results(&a);
        assert!(!r[0].0 && r[0].1.contains("worker 3 died"));
    }

    #[test]
    fn atomic_sets_are_all_or_nothing_and_curve_changes_rebuild_only_the_curve() {
        let mut c = core(&[]);
        let cfg = c.config().clone();
        let a = set(
            &mut c,
            1,
            true,
            &[
                ("inputs.timeout", ParamValue::Double(2.0)),
                ("wing.semi_span", ParamValue::Double(-2.0)),
            ],
            S,
        );
        assert_eq!(kinds(&a), ["warn", "answer"]);
        assert_eq!(set_results(&a).len(), 1);
        assert_eq!(c.config(), &cfg, "the good half is not applied either");
        let req = take_build(set(
            &mut c,
            2,
            false,
            &[("curve.reference_speed", ParamValue::Double(1.5))],
            S,
        ));
        assert!(req.params.is_none(), "same model, new curve");
        let a = c.handle(Event::Built(req.run()), S);
        let curve = a
            .iter()
            .find_map(|x| match x {
                Action::Curve(c) => Some(c),
                _ => None,
            })
            .unwrap();
        assert_eq!(curve.reference_speed, 1.5);
        assert_eq!(curve.aspect_ratio, c.model().aspect_ratio());
    }

    #[test]
    fn start_announces_parameters_and_the_curve_and_signals_exit() {
        let mut c = core(&[]);
        let a = c.start(S);
        assert_eq!(kinds(&a), ["event", "curve"]);
        let Action::Curve(curve) = &a[1] else { panic!() };
        let want = c.model().curve(2.6, &c.config().curve.alphas()).unwrap();
        assert_eq!(curve.lift_coefficient[10], want.points[10].lift_coefficient);
        assert_eq!(curve.drag_coefficient.len(), want.points.len());
        assert_eq!(kinds(&c.handle(Event::Signal("SIGTERM"), S)), ["info", "exit"]);
    }

    #[test]
    fn parameter_queries_answer_at_once() {
        let mut c = core(&[]);
        let a = c.handle(
            Event::GetParameters {
                names: vec!["inputs.timeout".into(), "nope".into()],
            },
            S,
        );
        let Action::Answer(Answer::Get(v)) = &a[0] else {
            panic!("{a:?}")
        };
        assert_eq!(v[..], [Some(ParamValue::Double(0.5)), None]);
        let a = c.handle(
            Event::DescribeParameters {
                names: vec!["wing.semi_span".into()],
            },
            S,
        );
        let Action::Answer(Answer::Describe(d)) = &a[0] else {
            panic!()
        };
        assert_eq!(d[0].0, "wing.semi_span");
        assert_eq!(d[0].1.map(|s| s.unit), Some("m"));
    }

    mod random_sets {
        use super::*;
        use crate::node::params::all_specs;
        use proptest::prelude::*;

        fn value() -> impl Strategy<Value = ParamValue> {
            prop_oneof![
                any::<bool>().prop_map(ParamValue::Bool),
                any::<i64>().prop_map(ParamValue::Integer),
                prop_oneof![any::<f64>(), -1e4..1e4f64].prop_map(ParamValue::Double),
                "[a-z_]{0,12}".prop_map(ParamValue::String),
            ]
        }

        fn name() -> impl Strategy<Value = String> {
            let names: Vec<String> = all_specs().map(|s| s.name.to_string()).collect();
            prop_oneof![3 => proptest::sample::select(names), 1 => "[a-z._]{0,16}"]
        }

        proptest! {
            #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

            /// Any name, type and value: never a panic, always one answer per parameter;
            /// a refusal (or a build that then fails) keeps the model and every parameter;
            /// an acceptance changes no parameter but the one set.
            #[test]
            fn any_set_is_answered_and_a_refusal_keeps_everything(n in name(), v in value()) {
                let mut c = core(&[]);
                let (cfg, model) = (c.config().clone(), c.model().clone());
                let a = set(&mut c, 1, false, &[(n.as_str(), v)], S);
                let a = match a.iter().position(|x| matches!(x, Action::Build(_))) {
                    // do not build (random geometry can take minutes): fail it instead
                    Some(_) => {
                        let req = take_build(a);
                        c.handle(Event::Built(Built { generation: req.generation, result: Err("skipped".into()) }), S)
                    }
                    None => a,
                };
                let r = set_results(&a);
                prop_assert_eq!(r.len(), 1);
                if r[0].0 {
                    for s in all_specs().filter(|s| s.name != n) {
                        prop_assert_eq!(c.config().get(s.name), cfg.get(s.name), "{} changed", s.name);
                    }
                } else {
                    prop_assert!(!r[0].1.is_empty(), "a refusal without a reason");
                    prop_assert_eq!(c.config(), &cfg);
                }
                prop_assert!(Arc::ptr_eq(c.model(), &model));
            }
        }
    }
}
