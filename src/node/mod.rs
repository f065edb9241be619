//! The ROS 2 node: the DDS adapter (endpoints, QoS, parameter services, timers, signals)
//! over the pure node core [`crate::core::machine`], on ros2-client/RustDDS, and beside it
//! the Zenoh adapter [`zenoh`] (rmw_zenoh's wire format), chosen with
//! `RMW_IMPLEMENTATION=rmw_zenoh_cpp`. Samples become core events and the core's actions
//! become writes; all timing and parameter logic is in the core. See the README for topics,
//! parameters, QoS and status values.
//!
//! Submodules: [`args`] (ROS arguments, names, remapping), [`params`] (the node's
//! parameters), [`services`] (parameter wire conversions), [`qos`], [`clock`] (the system
//! clock), [`console`] (rcutils' console lines), [`error`]; the DDS run loop is here.

pub mod args;
pub mod clock;
pub mod console;
pub mod error;
pub mod params;
pub mod qos;
pub mod services;
#[cfg(feature = "zenoh")]
pub mod zenoh;

/// The diagnostics status, now in [`crate::core::diagnostics`].
pub use crate::core::diagnostics;

use crate::cache::{self, TableCache};
use crate::core::machine::{Action, Answer, BuildRequest, Built, Event, KinSample, Level, NodeCore, TableBuilt};
use crate::core::BuildPriority;
use crate::cycle::Input;
use crate::model::Model;
use crate::msgs::{
    Clock as ClockMsg, Float64, JointState, LiftCurve, LiftPrediction, TwistStamped, Vector3Stamped, WrenchStamped,
};
use crate::params::decl::InputsMode;
use args::RosArgs;
use clock::system_now;
use diagnostics::DiagnosticArray;
pub use error::NodeError;
use futures::StreamExt;
use params::NodeConfig;
use ros2_client::dds::{Context, Node, Publisher, Server, ServiceMapping, Subscription};
use ros2_client::log::LogLevel;
use ros2_client::parameters::raw;
use ros2_client::rcl_interfaces as rcl;
use ros2_client::rosout::{NodeLoggingHandle, RosoutRaw};
use ros2_client::{MessageTypeName, Name, NodeName, NodeOptions, RmwRequestId, ServiceTypeName};
use std::collections::HashMap;
use std::sync::Arc;
use std::time::{Duration, Instant};

/// Command-line arguments of `flipper_lift node`.
#[derive(clap::Args, Debug, Default)]
pub struct NodeArgs {
    /// ROS arguments: `--ros-args --params-file FILE -p name:=value -r from:=to ...`
    #[arg(trailing_var_arg = true, allow_hyphen_values = true)]
    pub ros_args: Vec<String>,
}

/// Runs the node until SIGINT or SIGTERM, on Zenoh when `RMW_IMPLEMENTATION=rmw_zenoh_cpp`
/// ([`zenoh_chosen`]), on DDS otherwise.
pub fn run(args: NodeArgs) -> Result<(), NodeError> {
    let ros = RosArgs::parse(&args.ros_args)?;
    // a bad --log-level is refused before the model is built
    let console = console::Console::new(&ros.fqn(), &ros.log_levels, None)?;
    // files and -p in command-line order, as rcl merges them; undeclared names: one warning
    let loaded = params::load_ros(&ros)?;
    let now = || {
        std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map(|d| d.as_nanos() as i64)
            .unwrap_or(0)
    };
    let say = |sev: console::Severity, msg: &str| {
        if console.enabled(sev) {
            eprintln!("{}", console.line(sev, now(), msg, "run", file!(), line!()));
        }
    };
    say(console::Severity::Info, &crate::cli::loaded_from(&loaded));
    for w in loaded.warnings() {
        say(console::Severity::Warn, &w);
    }
    let config = loaded.config;
    let rt = tokio::runtime::Builder::new_multi_thread()
        .worker_threads(2)
        .enable_all()
        .build()
        .map_err(|source| NodeError::Io {
            what: "cannot start the async runtime",
            source,
        })?;
    let rmw = std::env::var("RMW_IMPLEMENTATION").ok();
    if zenoh_chosen(rmw.as_deref()) {
        #[cfg(feature = "zenoh")]
        return rt.block_on(zenoh::run_node(ros, config));
        #[cfg(not(feature = "zenoh"))]
        return Err(NodeError::Env(
            "RMW_IMPLEMENTATION=rmw_zenoh_cpp: this flipper_lift was built without Zenoh (cargo build --features zenoh)".into(),
        ));
    }
    rt.block_on(run_node(ros, config))
}

/// True when `RMW_IMPLEMENTATION` names rmw_zenoh (`rmw_zenoh_cpp`), as ROS users choose
/// a middleware.
pub fn zenoh_chosen(rmw_implementation: Option<&str>) -> bool {
    rmw_implementation.map(str::trim) == Some("rmw_zenoh_cpp")
}

/// Runs the node from raw arguments starting at `--ros-args`.
pub fn run_from_args(args: &[String]) -> Result<(), NodeError> {
    run(NodeArgs {
        ros_args: args.to_vec(),
    })
}

/// DDS domain and discovery range from the environment.
#[derive(Debug, Clone, PartialEq)]
pub struct DdsEnv {
    pub domain_id: u16,
    pub localhost_only: bool,
}

impl DdsEnv {
    /// From `ROS_DOMAIN_ID` (default 0), `ROS_AUTOMATIC_DISCOVERY_RANGE` (LOCALHOST or OFF
    /// restrict RustDDS to 127.0.0.1) and `ROS_LOCALHOST_ONLY=1` (used when the range is
    /// unset, as in Jazzy).
    pub fn from_vars(
        domain: Option<&str>,
        range: Option<&str>,
        localhost_only: Option<&str>,
    ) -> Result<Self, NodeError> {
        let domain_id = match domain.map(str::trim).filter(|s| !s.is_empty()) {
            None => 0,
            Some(s) => s
                .parse::<u16>()
                .ok()
                .filter(|d| *d <= 232)
                .ok_or_else(|| NodeError::Env(format!("ROS_DOMAIN_ID='{s}' is not a domain id (0..232)")))?,
        };
        let range = range.map(str::trim).filter(|s| !s.is_empty());
        let localhost_only = match range {
            Some(r) => matches!(r.to_ascii_uppercase().as_str(), "LOCALHOST" | "OFF"),
            None => localhost_only.map(str::trim) == Some("1"),
        };
        Ok(DdsEnv {
            domain_id,
            localhost_only,
        })
    }

    /// From the process environment.
    pub fn from_env() -> Result<Self, NodeError> {
        let v = |k: &str| std::env::var(k).ok();
        Self::from_vars(
            v("ROS_DOMAIN_ID").as_deref(),
            v("ROS_AUTOMATIC_DISCOVERY_RANGE").as_deref(),
            v("ROS_LOCALHOST_ONLY").as_deref(),
        )
    }
}

fn dds<T, E: std::fmt::Debug>(r: Result<T, E>, what: &str) -> Result<T, NodeError> {
    r.map_err(|e| NodeError::middleware(what, e))
}

/// The console severity and the /rosout level of a core log level (both adapters).
pub(crate) fn severity(level: Level) -> (console::Severity, LogLevel) {
    match level {
        Level::Error => (console::Severity::Error, LogLevel::Error),
        Level::Warn => (console::Severity::Warn, LogLevel::Warn),
        Level::Info => (console::Severity::Info, LogLevel::Info),
    }
}

/// Logs to /rosout and stderr (rcutils' console form), above the `--log-level` threshold.
struct Log {
    handle: NodeLoggingHandle,
    console: console::Console,
}

impl Log {
    fn log(&self, level: Level, stamp: i64, msg: &str) {
        let (sev, level) = severity(level);
        if !self.console.enabled(sev) {
            return;
        }
        let (function, file, line) = ("flipper_lift::node", file!(), line!());
        eprintln!("{}", self.console.line(sev, system_now(), msg, function, file, line));
        let stamp = ros2_client::builtin_interfaces::Time::from_nanos(stamp);
        self.handle
            .rosout_raw(stamp, level, self.console.name(), msg, file, function, line);
    }
}

/// Lowers the calling thread (and the threads it starts later) to `p`. Best effort: a refusal
/// leaves the build at the process's priority.
fn lower_this_thread(p: BuildPriority) {
    match p {
        BuildPriority::Idle => {
            let param = libc::sched_param { sched_priority: 0 };
            // SAFETY: pid 0 is the calling thread; `param` outlives the call.
            unsafe { libc::sched_setscheduler(0, libc::SCHED_IDLE, &param) };
        }
        BuildPriority::Nice(n) => {
            // SAFETY: setpriority on this thread's own id; no memory is touched.
            unsafe { libc::setpriority(libc::PRIO_PROCESS, libc::gettid() as libc::id_t, n) };
        }
    }
}

/// A finished build ([`Event::Built`] or [`Event::Table`]) and the model cache's warnings
/// for the log.
pub(crate) type BuildDone = (Event, Vec<String>);

/// The sending end of the channel builds report back on.
pub(crate) type BuildTx = tokio::sync::mpsc::UnboundedSender<BuildDone>;

/// Builds the speed table of `rest` (a geometry whose model is already in force without
/// one) on the calling thread and reports it as [`Event::Table`].
fn finish_table(params: crate::model::ModelParams, rest: cache::Rest, started: Instant, tx: &BuildTx) {
    let r = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| rest.finish()));
    let (result, note, warnings) = match r {
        Ok(Ok((m, report))) => (
            Ok(Arc::new(m)),
            cache::Report::summary_of(report.as_ref()),
            report.map(|r| r.warnings()).unwrap_or_default(),
        ),
        Ok(Err(e)) => (Err(e.to_string()), String::new(), Vec::new()),
        Err(p) => (
            Err(format!(
                "the speed table build panicked: {}",
                crate::core::panic_text(p.as_ref())
            )),
            String::new(),
            Vec::new(),
        ),
    };
    let t = TableBuilt {
        params,
        result,
        note,
        took: started.elapsed().as_secs_f64(),
    };
    let _ = tx.send((Event::Table(t), warnings));
}

/// Runs a runtime rebuild on a thread of its own, below the prediction path's priority (nice
/// 10; the model's own worker threads inherit it) and on all cores but one (at least one
/// worker, [`crate::model::with_build_workers`]), through the model cache, and sends the
/// result back. The free core is what keeps the predictions' p99 (`benches/node_latency.rs
/// --rebuild`: with a worker on every core of a 2-core machine the p99 during rebuilds was
/// 5-8x the p99 at rest whatever the nice value or `SCHED_IDLE`; with one core left free,
/// 0.6x). `FLIPPER_LIFT_BUILD_WORKERS` overrides the worker count, for that bench.
///
/// A geometry whose table is not in the cache is answered as soon as its model without a
/// table is built (the lifting line and the sections: tens of milliseconds): that model
/// serves the direct computation at once, and the table follows as [`Event::Table`].
fn spawn_build(req: BuildRequest, cache: Option<TableCache>, tx: BuildTx) {
    let generation = req.generation;
    let req_direct = req.direct_while_building;
    let back = tx.clone();
    let spawned = std::thread::Builder::new().name("model-build".into()).spawn(move || {
        lower_this_thread(crate::core::build_priority(BuildPriority::Nice(10)));
        crate::model::with_build_workers(crate::core::rebuild_workers(), || {
            let started = Instant::now();
            let mut warnings = Vec::new();
            let mut rest = None;
            let built = req.run_with(|p| match cache::staged(cache.as_ref(), p)? {
                cache::Staged::Ready(m, report) => {
                    warnings = report.map(|r| r.warnings()).unwrap_or_default();
                    Ok(m)
                }
                cache::Staged::Interim(r) if req_direct => {
                    let m = r.interim();
                    rest = Some((p.clone(), r));
                    Ok(m)
                }
                cache::Staged::Interim(r) => {
                    let (m, report) = r.finish()?;
                    warnings = report.map(|r| r.warnings()).unwrap_or_default();
                    Ok(m)
                }
            });
            let accepted = built.result.is_ok();
            let _ = tx.send((Event::Built(built), warnings));
            if let Some((params, rest)) = rest.filter(|_| accepted) {
                finish_table(params, rest, started, &tx);
            }
        });
    });
    // no thread, no build: refused like a failed one (the request waiting for it is answered)
    if let Err(e) = spawned {
        let built = Built {
            generation,
            result: Err(format!("cannot start the model build thread: {e}")),
        };
        let _ = back.send((Event::Built(built), Vec::new()));
    }
}

/// The first build's result: the model (with its table, or without it while the table is
/// built) and where it came from, or why it failed.
type FirstModel = Result<(Model, String, Vec<String>), crate::model::GeometryError>;

/// The first model, built (or read from the cache) on a thread of its own while the adapter
/// brings its middleware up, so that discovery overlaps the build. Without a cached table
/// the model is handed over without its table as soon as the lifting line and the sections
/// are built (the direct computation, tens of milliseconds), and the table follows on `tx`
/// as [`Event::Table`] (built below the prediction path's priority, nice 10).
pub(crate) struct FirstBuild {
    rx: tokio::sync::oneshot::Receiver<(FirstModel, Duration)>,
}

impl FirstBuild {
    /// Starts the first build; `direct` is `model_cache.direct_while_building` (false: the
    /// model is handed over with its table).
    pub fn start(
        params: &crate::model::ModelParams,
        cache: Option<TableCache>,
        direct: bool,
        tx: BuildTx,
    ) -> Result<Self, NodeError> {
        let started = Instant::now();
        let (first_tx, rx) = tokio::sync::oneshot::channel();
        let params = params.clone();
        std::thread::Builder::new()
            .name("model-build".into())
            .spawn(move || {
                // a panic here loses the thread: the node stops with BuildThreadLost
                match cache::staged(cache.as_ref(), &params) {
                    Err(e) => {
                        let _ = first_tx.send((Err(e), started.elapsed()));
                    }
                    Ok(cache::Staged::Ready(m, report)) => {
                        let what = report.as_ref().map_or_else(String::new, |r| r.summary());
                        let warnings = report.map(|r| r.warnings()).unwrap_or_default();
                        let _ = first_tx.send((Ok((m, what, warnings)), started.elapsed()));
                    }
                    Ok(cache::Staged::Interim(rest)) if !direct => {
                        let r = rest.finish().map(|(m, report)| {
                            let what = cache::Report::summary_of(report.as_ref());
                            (m, what, report.map(|r| r.warnings()).unwrap_or_default())
                        });
                        let _ = first_tx.send((r, started.elapsed()));
                    }
                    Ok(cache::Staged::Interim(rest)) => {
                        let what = "predictions by the direct computation until the speed table is built \
                                    (no table for this geometry in the model cache, or the cache is off)"
                            .to_string();
                        let _ = first_tx.send((Ok((rest.interim(), what, Vec::new())), started.elapsed()));
                        lower_this_thread(crate::core::build_priority(BuildPriority::Nice(10)));
                        finish_table(params, rest, started, &tx);
                    }
                }
            })
            .map_err(|source| NodeError::Io {
                what: "cannot start the model build thread",
                source,
            })?;
        Ok(FirstBuild { rx })
    }

    /// Waits for the model; `Ok(None)` when SIGTERM or SIGINT came first (the build thread
    /// dies with the process). Logs where the table came from and the cache's warnings.
    pub async fn wait(
        self,
        signals: &mut (tokio::signal::unix::Signal, tokio::signal::unix::Signal),
        log: impl Fn(Level, &str),
    ) -> Result<Option<Arc<Model>>, NodeError> {
        let waited = tokio::select! {
            r = self.rx => Ok(r),
            _ = signals.0.recv() => Err("SIGTERM"),
            _ = signals.1.recv() => Err("SIGINT"),
        };
        let (built, took) = match waited {
            Ok(Ok(r)) => r,
            Ok(Err(_)) => return Err(NodeError::BuildThreadLost),
            Err(sig) => {
                log(Level::Info, &format!("{sig}: shutting down before the model was ready"));
                return Ok(None);
            }
        };
        let (model, what, warnings) = built?;
        log(
            Level::Info,
            &format!("model ready in {:.3} s: {what}", took.as_secs_f64()),
        );
        for text in warnings {
            log(Level::Warn, &text);
        }
        Ok(Some(Arc::new(model)))
    }
}

type Srv<Q, R> = Server<Q, R>;

struct ParamServers {
    get: Srv<rcl::GetParametersRequest, rcl::GetParametersResponse>,
    types: Srv<rcl::GetParameterTypesRequest, rcl::GetParameterTypesResponse>,
    set: Srv<rcl::SetParametersRequest, rcl::SetParametersResponse>,
    set_atomic: Srv<rcl::SetParametersRequest, rcl::SetParametersAtomicallyResponse>,
    list: Srv<rcl::ListParametersRequest, rcl::ListParametersResponse>,
    describe: Srv<rcl::DescribeParametersRequest, rcl::DescribeParametersResponse>,
}

/// A request to one of the parameter services.
enum ParamRequest {
    Get(RmwRequestId, rcl::GetParametersRequest),
    Types(RmwRequestId, rcl::GetParameterTypesRequest),
    List(RmwRequestId, rcl::ListParametersRequest),
    Describe(RmwRequestId, rcl::DescribeParametersRequest),
    Set(RmwRequestId, rcl::SetParametersRequest),
    SetAtomically(RmwRequestId, rcl::SetParametersRequest),
}

impl ParamServers {
    /// The requests of all six services as one stream. A `SelectAll` polls only the services
    /// whose reader has woken it, where six `select!` branches would poll all six readers
    /// (two takes from the reader's cache and a waker stored, each) every time the loop waits
    /// again, that is after every input sample. A request that cannot be read is skipped.
    fn requests(&self) -> futures::stream::SelectAll<futures::stream::BoxStream<'_, ParamRequest>> {
        fn each<'a, Q: 'a>(
            s: impl futures::Stream<Item = ros2_client::ReadResult<(RmwRequestId, Q)>> + Send + 'a,
            f: fn(RmwRequestId, Q) -> ParamRequest,
        ) -> futures::stream::BoxStream<'a, ParamRequest> {
            s.filter_map(move |r| futures::future::ready(r.ok().map(|(id, q)| f(id, q))))
                .boxed()
        }
        futures::stream::select_all([
            each(self.get.receive_request_stream(), ParamRequest::Get),
            each(self.types.receive_request_stream(), ParamRequest::Types),
            each(self.list.receive_request_stream(), ParamRequest::List),
            each(self.describe.receive_request_stream(), ParamRequest::Describe),
            each(self.set.receive_request_stream(), ParamRequest::Set),
            each(self.set_atomic.receive_request_stream(), ParamRequest::SetAtomically),
        ])
    }
}

fn param_servers(node: &mut Node, fqn: &str) -> Result<ParamServers, NodeError> {
    let q = qos::service();
    macro_rules! srv {
        ($name:literal, $ty:literal) => {
            dds(
                node.create_server(
                    ServiceMapping::Enhanced,
                    &dds(Name::new(fqn, $name), "service name")?,
                    &ServiceTypeName::new("rcl_interfaces", $ty),
                    q.clone(),
                    q.clone(),
                ),
                concat!("cannot create service ", $name),
            )?
        };
    }
    Ok(ParamServers {
        get: srv!("get_parameters", "GetParameters"),
        types: srv!("get_parameter_types", "GetParameterTypes"),
        set: srv!("set_parameters", "SetParameters"),
        set_atomic: srv!("set_parameters_atomically", "SetParametersAtomically"),
        list: srv!("list_parameters", "ListParameters"),
        describe: srv!("describe_parameters", "DescribeParameters"),
    })
}

/// The node's writers.
struct Writers {
    prediction: Publisher<LiftPrediction>,
    wrench: Publisher<WrenchStamped>,
    curve: Publisher<LiftCurve>,
    diagnostics: Publisher<DiagnosticArray>,
    events: Publisher<raw::ParameterEvent>,
    log: Log,
    fqn: String,
    /// Failed prediction/wrench writes (logged at the first and every 1000th).
    failures: u64,
}

impl Writers {
    /// Performs one of the core's publish or log actions (the others are the loop's).
    fn write(&mut self, a: Action, now: i64) {
        fn text<T: std::fmt::Debug>(r: Result<(), ros2_client::WriteError<T>>) -> Result<(), String> {
            r.map_err(|e| format!("{e:?}"))
        }
        let (what, r) = match a {
            Action::Prediction(p) => ("lift_prediction", text(self.prediction.publish(p))),
            Action::Wrench(w) => ("wrench", text(self.wrench.publish(w))),
            Action::Curve(c) => ("lift_curve", text(self.curve.publish(c))),
            Action::Diagnostics(d) => ("diagnostics", text(self.diagnostics.publish(d))),
            Action::ParameterEvent { stamp, new, changed } => (
                "/parameter_events",
                text(self.events.publish(services::event(&self.fqn, stamp, new, changed))),
            ),
            Action::Log(level, text) => return self.log.log(level, now, &text),
            other => return self.log.log(Level::Error, now, &format!("unexpected action {other:?}")),
        };
        if let Err(e) = r {
            self.failures += 1;
            if self.failures == 1 || self.failures.is_multiple_of(1000) {
                let text = format!("{what} publish failed ({} failures): {e}", self.failures);
                self.log.log(Level::Warn, now, &text);
            }
        }
    }
}

/// The parameter requests being answered (both adapters): the one a synchronous answer
/// goes to, and the set requests waiting for their answer (after a build), by ticket.
#[derive(Debug, Default)]
pub(crate) struct Requests {
    reply_to: Option<RmwRequestId>,
    waiting: HashMap<u64, RmwRequestId>,
    ticket: u64,
}

impl Requests {
    /// A get, types, list or describe request from `id`, as the core's `event`: the next
    /// answer goes to it.
    pub fn ask(&mut self, id: RmwRequestId, event: Event) -> Event {
        self.reply_to = Some(id);
        event
    }

    /// A `set_parameters` (or `_atomically`) request from `id`, as the core's event.
    pub fn set(&mut self, id: RmwRequestId, atomic: bool, req: rcl::SetParametersRequest) -> Event {
        self.ticket += 1;
        self.waiting.insert(self.ticket, id);
        Event::SetParameters {
            ticket: self.ticket,
            atomic,
            parameters: services::set_request(req.parameter),
        }
    }

    /// The request answer `a` is for: a set's by its ticket, any other the last asked.
    pub fn route(&mut self, a: &Answer) -> Option<RmwRequestId> {
        let sync = self.reply_to.take();
        match a {
            Answer::Set { ticket, .. } => self.waiting.remove(ticket),
            _ => sync,
        }
    }
}

/// Sends a parameter answer to the request it is for ([`Requests::route`]). A peer that
/// is gone cannot be answered.
async fn answer(servers: &ParamServers, a: Answer, requests: &mut Requests) {
    let Some(id) = requests.route(&a) else {
        return;
    };
    let _ = match services::Response::from(a) {
        services::Response::SetAtomic(r) => servers.set_atomic.async_send_response(id, r).await,
        services::Response::Set(r) => servers.set.async_send_response(id, r).await,
        services::Response::Get(r) => servers.get.async_send_response(id, r).await,
        services::Response::Types(r) => servers.types.async_send_response(id, r).await,
        services::Response::List(r) => servers.list.async_send_response(id, r).await,
        services::Response::Describe(r) => servers.describe.async_send_response(id, r).await,
    };
}

/// The run-loop state both adapters share: the core, the system-time timer of timer mode
/// and the channel builds report back on.
pub(crate) struct Driver {
    pub core: NodeCore,
    /// The timer's period (s), if the core runs one; `timer` ticks only then.
    pub period: Option<f64>,
    pub timer: tokio::time::Interval,
    /// The 1 Hz diagnostics timer.
    pub diag: tokio::time::Interval,
    window_start: Instant,
    build_tx: BuildTx,
    cache: Option<TableCache>,
}

impl Driver {
    /// The driver of `core`, its builds through `cache` reporting on `build_tx`.
    pub fn new(core: NodeCore, cache: Option<TableCache>, build_tx: BuildTx) -> Self {
        let period = core.wall_timer_period();
        let mut diag = tokio::time::interval(Duration::from_secs(1));
        diag.set_missed_tick_behavior(tokio::time::MissedTickBehavior::Skip);
        Driver {
            core,
            period,
            timer: wall_timer(period),
            diag,
            window_start: Instant::now(),
            build_tx,
            cache,
        }
    }

    /// The seconds since the last diagnostics window began; a new one begins.
    pub fn window(&mut self) -> f64 {
        let w = self.window_start.elapsed().as_secs_f64();
        self.window_start = Instant::now();
        w
    }

    /// Hands `event` to the core at the system time, starts builds and resets the timer as
    /// it says, and returns the event's ROS time, whether to exit, and the actions left to
    /// the adapter (writes, logs, answers) in order. A prediction and its wrench go to
    /// `publish` the moment the core makes them, before the rest of the step; the cycle
    /// time recorded is from the event to the prediction.
    pub fn step(&mut self, event: Event, publish: &mut dyn FnMut(Action)) -> (i64, bool, Vec<Action>) {
        let sys = system_now();
        let mut sink = StepSink {
            publish,
            t0: Instant::now(),
            cycle: None,
            exit: false,
            timer: None,
            rest: Vec::new(),
            builds: Vec::new(),
        };
        self.core.handle_into(event, sys, &mut sink);
        let StepSink {
            cycle,
            exit,
            timer,
            rest,
            builds,
            ..
        } = sink;
        if let Some(dt) = cycle {
            self.core.record_cycle_time(dt);
        }
        for req in builds {
            spawn_build(req, self.cache.clone(), self.build_tx.clone());
        }
        if let Some(p) = timer {
            self.period = p;
            self.timer = wall_timer(p);
        }
        (self.core.now(sys), exit, rest)
    }
}

/// What [`Driver::step`] does with the core's actions as they come.
struct StepSink<'a> {
    publish: &'a mut dyn FnMut(Action),
    t0: Instant,
    /// Seconds from the event to the first prediction, if one was made.
    cycle: Option<f64>,
    exit: bool,
    /// The timer's new period, if the core set one.
    timer: Option<Option<f64>>,
    rest: Vec<Action>,
    builds: Vec<BuildRequest>,
}

impl crate::core::machine::ActionSink for StepSink<'_> {
    fn push(&mut self, a: Action) {
        match a {
            Action::Prediction(_) => {
                self.cycle.get_or_insert_with(|| self.t0.elapsed().as_secs_f64());
                (self.publish)(a)
            }
            Action::Wrench(_) => (self.publish)(a),
            Action::Build(req) => self.builds.push(req),
            Action::WallTimer(p) => self.timer = Some(p),
            Action::Exit => self.exit = true,
            other => self.rest.push(other),
        }
    }
}

/// The system-time timer of timer mode (1 s, unused, when there is none).
fn wall_timer(period: Option<f64>) -> tokio::time::Interval {
    let mut t = tokio::time::interval(Duration::from_secs_f64(period.unwrap_or(1.0)));
    t.set_missed_tick_behavior(tokio::time::MissedTickBehavior::Skip);
    t
}

/// The node's DDS entities.
struct Endpoints {
    node: Node,
    inputs: InputSubs,
    clock: Subscription<ClockMsg>,
    servers: ParamServers,
    writers: Writers,
    /// The resolved topic names, for the start-up log line.
    topics: String,
    /// The inputs' topics and requested QoS, for their diagnostics.
    watch: InputWatch,
}

/// The input subscriptions of the `inputs.mode` in force.
// one per node, made once: the size difference of the variants costs nothing
#[allow(clippy::large_enum_variant)]
enum InputSubs {
    Scalar {
        speed: Subscription<Float64>,
        aoa: Subscription<Float64>,
    },
    Kinematic {
        velocity: Subscription<TwistStamped>,
        current: Subscription<Vector3Stamped>,
        joints: Subscription<JointState>,
    },
}

/// The samples of a subscription as core events (read errors dropped, as before).
fn events<'a, M>(sub: &'a Subscription<M>, f: impl Fn(M) -> Event + Send + 'a) -> futures::stream::BoxStream<'a, Event>
where
    M: serde::de::DeserializeOwned + Send + Sync + 'static,
{
    sub.async_stream()
        .filter_map(move |r| futures::future::ready(r.ok().map(|(m, _)| f(m))))
        .boxed()
}

impl InputSubs {
    /// Every input sample as one stream of core events.
    fn events(&self) -> futures::stream::SelectAll<futures::stream::BoxStream<'_, Event>> {
        let v = |x: crate::msgs::Vector3| x.to_array();
        futures::stream::select_all(match self {
            InputSubs::Scalar { speed, aoa } => vec![
                events(speed, |m| Event::Sample {
                    input: Input::FlowSpeed,
                    value: m.data,
                }),
                events(aoa, |m| Event::Sample {
                    input: Input::AngleOfAttack,
                    value: m.data,
                }),
            ],
            InputSubs::Kinematic {
                velocity,
                current,
                joints,
            } => vec![
                events(velocity, move |m| {
                    Event::Kinematic(KinSample::Velocity {
                        linear: v(m.twist.linear),
                        angular: v(m.twist.angular),
                        stamp: m.header.stamp.to_nanos(),
                    })
                }),
                events(current, move |m| {
                    Event::Kinematic(KinSample::Current {
                        vector: v(m.vector),
                        stamp: m.header.stamp.to_nanos(),
                    })
                }),
                events(joints, |m| {
                    Event::Kinematic(KinSample::Joints {
                        names: m.name,
                        positions: m.position,
                        stamp: m.header.stamp.to_nanos(),
                    })
                }),
            ],
        })
    }

    /// Matched publishers of each input, in the order of [`InputWatch`]'s inputs.
    fn matched(&self, node: &Node) -> Vec<usize> {
        match self {
            InputSubs::Scalar { speed, aoa } => vec![speed.get_publisher_count(node), aoa.get_publisher_count(node)],
            InputSubs::Kinematic {
                velocity,
                current,
                joints,
            } => vec![
                velocity.get_publisher_count(node),
                current.get_publisher_count(node),
                joints.get_publisher_count(node),
            ],
        }
    }
}

/// What the adapter reports of each input's publishers: matched ones (ros2-client's
/// count of RustDDS's remote-writer-matched events) and discovered ones on the topic whose
/// offered QoS the subscription cannot accept (RustDDS's own compatibility rule on the
/// discovered writer's QoS; the participant's incompatible-QoS events go to ros2-client's
/// spinner, which would lose its matched counts if they were read here).
struct InputWatch {
    dp: rustdds::DomainParticipant,
    /// (input, resolved topic, DDS topic name)
    inputs: Vec<(&'static str, String, String)>,
    requested: rustdds::QosPolicies,
}

impl InputWatch {
    fn new(dp: rustdds::DomainParticipant, inputs: &[(&'static str, &str)], q: &ros2_client::QosProfile) -> Self {
        InputWatch {
            dp,
            inputs: inputs
                .iter()
                .map(|(i, t)| (*i, t.to_string(), format!("rt{t}")))
                .collect(),
            requested: q.into(),
        }
    }

    /// Each input's link; `matched[i]` is input i's matched publisher count.
    fn links(&self, matched: &[usize]) -> Vec<crate::core::diagnostics::InputLink> {
        let writers = self.dp.discovered_writers();
        self.inputs
            .iter()
            .zip(matched)
            .map(
                |((input, topic, dds_name), &matched)| crate::core::diagnostics::InputLink {
                    input: input.to_string(),
                    topic: topic.clone(),
                    matched,
                    incompatible: writers
                        .iter()
                        .filter(|w| &w.publication_topic_data.topic_name == dds_name)
                        .filter_map(|w| w.publication_topic_data.qos().compliance_failure_wrt(&self.requested))
                        .map(|p| format!("{p:?}"))
                        .collect(),
                },
            )
            .collect()
    }
}

/// Creates the participant, the node and every endpoint (names resolved with `ros`'s
/// remappings, QoS from `config`).
fn endpoints(ros: &RosArgs, env: &DdsEnv, config: &NodeConfig) -> Result<Endpoints, NodeError> {
    let mut builder = rustdds::DomainParticipantBuilder::new(env.domain_id);
    if env.localhost_only {
        builder = builder.with_only_networks([std::net::Ipv4Addr::LOCALHOST]);
    }
    let dp = dds(builder.build(), "cannot create the DDS participant")?;
    let context = dds(
        Context::from_domain_participant(dp.clone()),
        "cannot create the ROS context",
    )?;
    let node_name = dds(NodeName::new(&ros.ns(), &ros.name()), "node name")?;
    let mut node = dds(
        context.new_node(
            node_name,
            NodeOptions::new().enable_rosout(true).start_parameter_services(false),
        ),
        "cannot create the node",
    )?;
    let fqn = node.fully_qualified_name();

    let topic = |node: &Node, name: &str, pkg: &str, ty: &str, q: &ros2_client::QosProfile| {
        let resolved = ros.resolve_topic(name)?;
        args::check_topic(&resolved)?;
        let n = dds(Name::parse(&resolved), "topic name")?;
        dds(
            node.create_topic(&n, MessageTypeName::new(pkg, ty), q),
            "cannot create topic",
        )
        .map(|t| (t, resolved))
    };

    let in_q = qos::input(config.reliability, config.input_depth);
    let out_q = qos::prediction(config.output_depth);
    let (t_pred, n_pred) = topic(&node, "lift_prediction", "flipper_lift_msgs", "LiftPrediction", &out_q)?;
    let (t_wrench, n_wrench) = topic(&node, "wrench", "geometry_msgs", "WrenchStamped", &out_q)?;
    let (t_curve, n_curve) = topic(&node, "lift_curve", "flipper_lift_msgs", "LiftCurve", &qos::curve())?;
    let (t_diag, _) = topic(
        &node,
        "/diagnostics",
        "diagnostic_msgs",
        "DiagnosticArray",
        &qos::diagnostics(),
    )?;
    let (t_clock, _) = topic(&node, "/clock", "rosgraph_msgs", "Clock", &qos::clock())?;

    // the inputs of the mode in force only (relative names, remappable, the inputs' QoS)
    let mut names: Vec<(&'static str, String)> = Vec::new();
    let mut input = |node: &mut Node, name: &'static str, pkg: &str, ty: &str| {
        let (t, n) = topic(node, name, pkg, ty, &in_q)?;
        names.push((name, n));
        Ok::<_, NodeError>(t)
    };
    let inputs = match config.inputs_mode {
        InputsMode::Scalar => {
            let ts = input(&mut node, "flow_speed", "std_msgs", "Float64")?;
            let ta = input(&mut node, "angle_of_attack", "std_msgs", "Float64")?;
            InputSubs::Scalar {
                speed: dds(node.create_subscription(&ts, Some(in_q.clone())), "subscription")?,
                aoa: dds(node.create_subscription(&ta, Some(in_q.clone())), "subscription")?,
            }
        }
        InputsMode::Kinematic => {
            let tv = input(&mut node, "velocity", "geometry_msgs", "TwistStamped")?;
            let tc = input(&mut node, "current", "geometry_msgs", "Vector3Stamped")?;
            let tj = input(&mut node, "joint_states", "sensor_msgs", "JointState")?;
            InputSubs::Kinematic {
                velocity: dds(node.create_subscription(&tv, Some(in_q.clone())), "subscription")?,
                current: dds(node.create_subscription(&tc, Some(in_q.clone())), "subscription")?,
                joints: dds(node.create_subscription(&tj, Some(in_q.clone())), "subscription")?,
            }
        }
    };
    let clock_sub: Subscription<ClockMsg> =
        dds(node.create_subscription(&t_clock, Some(qos::clock())), "subscription")?;
    let servers = param_servers(&mut node, &fqn)?;
    let writers = Writers {
        prediction: dds(node.create_publisher(&t_pred, Some(out_q.clone())), "publisher")?,
        wrench: dds(node.create_publisher(&t_wrench, Some(out_q)), "publisher")?,
        curve: dds(node.create_publisher(&t_curve, Some(qos::curve())), "publisher")?,
        diagnostics: dds(node.create_publisher(&t_diag, Some(qos::diagnostics())), "publisher")?,
        // /parameter_events for changes through our own services (ros2-client's built-in
        // writer only reports changes to its own parameter store, which the node does not use)
        events: dds(
            node.create_publisher(&context.get_parameter_events_topic(), Some(qos::parameter_events())),
            "publisher",
        )?,
        log: Log {
            handle: node.logging_handle(),
            console: console::Console::new(
                &fqn,
                &ros.log_levels,
                std::env::var("RCUTILS_CONSOLE_OUTPUT_FORMAT").ok().as_deref(),
            )?,
        },
        fqn: fqn.clone(),
        failures: 0,
    };
    Ok(Endpoints {
        node,
        inputs,
        clock: clock_sub,
        servers,
        writers,
        topics: format!(
            "{} -> {n_pred}, {n_wrench}, {n_curve}",
            names.iter().map(|(_, n)| n.as_str()).collect::<Vec<_>>().join(" + ")
        ),
        watch: InputWatch::new(
            dp,
            &names.iter().map(|(i, n)| (*i, n.as_str())).collect::<Vec<_>>(),
            &in_q,
        ),
    })
}

async fn run_node(ros: RosArgs, config: NodeConfig) -> Result<(), NodeError> {
    let env = DdsEnv::from_env()?;
    // before anything is announced: a SIGTERM right after the ready line is a clean shutdown
    let mut sig = signals()?;
    let table_cache = config.model_cache.cache();
    let (build_tx, mut build_rx) = tokio::sync::mpsc::unbounded_channel();
    let first = FirstBuild::start(
        &config.model,
        table_cache.clone(),
        config.model_cache.direct_while_building,
        build_tx.clone(),
    )?;

    let Endpoints {
        mut node,
        inputs,
        clock: clock_sub,
        servers,
        writers: mut w,
        topics,
        watch,
    } = endpoints(&ros, &env, &config)?;
    let fqn = w.fqn.clone();
    let spinner = dds(node.spinner(), "cannot create the spinner")?;
    let spin_task = tokio::spawn(spinner.spin());

    // the core's ROS time before there is a core: sim time has not started yet
    let pre_core_now = || if config.use_sim_time { 0 } else { system_now() };
    let Some(model) = first
        .wait(&mut sig, |level, text| w.log.log(level, pre_core_now(), text))
        .await?
    else {
        node.stop_spinner();
        let _ = tokio::time::timeout(Duration::from_secs(1), spin_task).await;
        return Ok(());
    };
    let mut driver = Driver::new(NodeCore::new(config, model, &fqn), table_cache, build_tx);
    let now = system_now();
    for a in driver.core.start(now) {
        w.write(a, driver.core.now(now));
    }
    w.log.log(
        Level::Info,
        driver.core.now(system_now()),
        &format!(
            "{fqn} ready on domain {}{} (DDS: RustDDS{}): {topics}",
            env.domain_id,
            if env.localhost_only { " (localhost only)" } else { "" },
            if env.localhost_only {
                ", 127.0.0.1"
            } else {
                ", every interface"
            }
        ),
    );

    let mut input_events = inputs.events();
    // behind a `SelectAll` (of one) for the same reason as the services: it polls the clock's
    // reader only once that reader has woken it, not first thing on every wake-up
    let mut clock_stream = futures::stream::select_all([clock_sub.async_stream().boxed()]);
    let mut requests = servers.requests();

    let (sigterm, sigint) = &mut sig;

    let mut r = Requests::default();

    loop {
        let event = tokio::select! {
            // the clock first: a /clock message that arrived before a sample is applied before
            // the sample is stamped (select! would otherwise pick among ready branches at random)
            biased;
            Some(Ok((m, _))) = clock_stream.next() => Event::Clock { ns: m.clock.to_nanos() },
            Some(e) = input_events.next() => e,
            _ = driver.timer.tick(), if driver.period.is_some() => Event::Tick,
            _ = driver.diag.tick() => {
                let window = driver.window();
                let matched = inputs.matched(&node);
                Event::Diagnostics { window, links: watch.links(&matched) }
            }
            Some((e, warnings)) = build_rx.recv() => {
                for text in warnings {
                    w.log.log(Level::Warn, driver.core.now(system_now()), &text);
                }
                e
            }
            Some(q) = requests.next() => match q {
                ParamRequest::Get(id, q) => r.ask(id, Event::GetParameters { names: q.names }),
                ParamRequest::Types(id, q) => r.ask(id, Event::GetParameterTypes { names: q.names }),
                ParamRequest::List(id, q) => r.ask(id, Event::ListParameters { prefixes: q.prefixes, depth: q.depth }),
                ParamRequest::Describe(id, q) => r.ask(id, Event::DescribeParameters { names: q.names }),
                ParamRequest::Set(id, q) => r.set(id, false, q),
                ParamRequest::SetAtomically(id, q) => r.set(id, true, q),
            },
            _ = sigterm.recv() => Event::Signal("SIGTERM"),
            _ = sigint.recv() => Event::Signal("SIGINT"),
        };
        let ros_now = driver.core.now(system_now());
        // the wrench (volatile) is published only while a subscriber is matched: without
        // one, RustDDS would drop it after the serialisation and a wake-up of its event
        // loop on the prediction's path (a reader that matches gets the next one)
        let wrench_wanted = w.wrench.get_subscription_count(&node) > 0;
        let (now, exit, actions) = driver.step(event, &mut |a| {
            if wrench_wanted || !matches!(a, Action::Wrench(_)) {
                w.write(a, ros_now)
            }
        });
        for a in actions {
            match a {
                Action::Answer(a) => answer(&servers, a, &mut r).await,
                other => w.write(other, now),
            }
        }
        if exit {
            break;
        }
    }
    node.stop_spinner();
    let _ = tokio::time::timeout(Duration::from_secs(1), spin_task).await;
    drop(node);
    Ok(())
}

/// SIGTERM and SIGINT as streams (both adapters).
pub(crate) fn signals() -> Result<(tokio::signal::unix::Signal, tokio::signal::unix::Signal), NodeError> {
    use tokio::signal::unix::{signal, SignalKind};
    let io = |what| move |source| NodeError::Io { what, source };
    Ok((
        signal(SignalKind::terminate()).map_err(io("cannot install the SIGTERM handler"))?,
        signal(SignalKind::interrupt()).map_err(io("cannot install the SIGINT handler"))?,
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The driver hands a prediction and its wrench to `publish` as the core makes them,
    /// in that order, and returns the rest; an exit comes back as the flag.
    #[tokio::test(flavor = "current_thread")]
    async fn a_step_publishes_the_prediction_and_wrench_at_once_and_returns_the_rest() {
        let mut model = crate::model::ModelParams::smooth();
        model.numerics.stations = 64;
        let m = Arc::new(Model::new(&model).unwrap());
        let cfg = NodeConfig {
            model,
            ..Default::default()
        };
        let (tx, _rx) = tokio::sync::mpsc::unbounded_channel();
        let mut d = Driver::new(NodeCore::new(cfg, m.clone(), "/t"), None, tx);
        let mut published: Vec<Action> = Vec::new();
        let sample = |input, value| Event::Sample { input, value };
        let (_, exit, rest) = d.step(sample(Input::FlowSpeed, 2.0), &mut |a| published.push(a));
        assert!(
            !exit && rest.is_empty() && published.is_empty(),
            "one input: nothing yet"
        );
        let (_, exit, rest) = d.step(sample(Input::AngleOfAttack, 0.1), &mut |a| published.push(a));
        assert!(!exit && rest.is_empty(), "{rest:?}");
        let want = m.evaluate(2.0, 0.1).unwrap();
        match &published[..] {
            [Action::Prediction(p), Action::Wrench(w)] => {
                assert_eq!((p.lift, p.stall_fraction), (want.lift, want.stall_fraction));
                // a free wing: force (L sin α − D cos α, L cos α + D sin α, 0), MODEL.md §10
                let (sa, ca) = 0.1f64.sin_cos();
                assert!((w.wrench.force.y - (want.lift * ca + want.drag * sa)).abs() < 1e-9);
            }
            other => panic!("want [prediction, wrench], got {other:?}"),
        }
        published.clear();
        let (_, exit, rest) = d.step(Event::Signal("SIGTERM"), &mut |a| published.push(a));
        assert!(exit && published.is_empty());
        match &rest[..] {
            [Action::Log(Level::Info, t)] => assert_eq!(t, "SIGTERM: shutting down"),
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn dds_env() {
        let e = DdsEnv::from_vars(None, None, None).unwrap();
        assert_eq!(
            e,
            DdsEnv {
                domain_id: 0,
                localhost_only: false
            }
        );
        let e = DdsEnv::from_vars(Some("42"), Some("LOCALHOST"), None).unwrap();
        assert_eq!(
            e,
            DdsEnv {
                domain_id: 42,
                localhost_only: true
            }
        );
        assert!(DdsEnv::from_vars(None, None, Some("1")).unwrap().localhost_only);
        assert!(
            !DdsEnv::from_vars(None, Some("SUBNET"), Some("1"))
                .unwrap()
                .localhost_only
        );
        assert!(DdsEnv::from_vars(Some("x"), None, None).is_err());
        assert!(DdsEnv::from_vars(Some("300"), None, None).is_err());
    }
}
