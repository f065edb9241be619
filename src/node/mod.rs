//! The ROS 2 node: a thin shell over [`crate::model`] and [`crate::cycle`] on
//! ros2-client/RustDDS. See the README for topics, parameters, QoS and status values.
//!
//! Submodules: [`args`] (ROS arguments, names, remapping), [`params`] (the node's
//! parameters), [`services`] (the parameter services), [`qos`], [`clock`] (ROS/sim time),
//! [`diagnostics`]; the run loop is here.

pub mod args;
pub mod clock;
pub mod diagnostics;
pub mod params;
pub mod qos;
pub mod services;

use crate::cycle::{Cycle, Input};
use crate::model::Model;
use crate::msgs::{Float64, Header, LiftCurve, LiftPrediction, Time};
use anyhow::{anyhow, Context as _};
use args::RosArgs;
use clock::{Clock, ClockMsg};
use diagnostics::{DiagnosticArray, Stats};
use futures::StreamExt;
use params::{CurveSpec, NodeConfig};
use ros2_client::log::LogLevel;
use ros2_client::rcl_interfaces as rcl;
use ros2_client::rosout::{NodeLoggingHandle, RosoutRaw};
use ros2_client::{
    Context, MessageTypeName, Name, Node, NodeName, NodeOptions, Publisher, Server, ServiceMapping, ServiceTypeName,
    Subscription,
};
use std::sync::Arc;
use std::time::{Duration, Instant};

/// Command-line arguments of `flipper_lift node`.
#[derive(clap::Args, Debug, Default)]
pub struct NodeArgs {
    /// ROS arguments: `--ros-args --params-file FILE -p name:=value -r from:=to ...`
    #[arg(trailing_var_arg = true, allow_hyphen_values = true)]
    pub ros_args: Vec<String>,
}

/// Runs the node until SIGINT or SIGTERM.
pub fn run(args: NodeArgs) -> anyhow::Result<()> {
    let ros = RosArgs::parse(&args.ros_args)?;
    let mut files = Vec::new();
    for p in &ros.params_files {
        let text = std::fs::read_to_string(p).with_context(|| format!("cannot read params file {p}"))?;
        files.push((p.clone(), text));
    }
    let (config, _) = params::initial_config(&files, &ros.params, &ros.fqn())?;
    let rt = tokio::runtime::Builder::new_multi_thread()
        .worker_threads(2)
        .enable_all()
        .build()
        .context("cannot start the async runtime")?;
    rt.block_on(run_node(ros, config))
}

/// Runs the node from raw arguments starting at `--ros-args`.
pub fn run_from_args(args: &[String]) -> anyhow::Result<()> {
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
    pub fn from_vars(domain: Option<&str>, range: Option<&str>, localhost_only: Option<&str>) -> anyhow::Result<Self> {
        let domain_id = match domain.map(str::trim).filter(|s| !s.is_empty()) {
            None => 0,
            Some(s) => s
                .parse::<u16>()
                .ok()
                .filter(|d| *d <= 232)
                .ok_or_else(|| anyhow!("ROS_DOMAIN_ID='{s}' is not a domain id (0..232)"))?,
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

    fn from_env() -> anyhow::Result<Self> {
        let v = |k: &str| std::env::var(k).ok();
        Self::from_vars(
            v("ROS_DOMAIN_ID").as_deref(),
            v("ROS_AUTOMATIC_DISCOVERY_RANGE").as_deref(),
            v("ROS_LOCALHOST_ONLY").as_deref(),
        )
    }
}

fn dds<T, E: std::fmt::Debug>(r: Result<T, E>, what: &str) -> anyhow::Result<T> {
    r.map_err(|e| anyhow!("{what}: {e:?}"))
}

/// Logs to /rosout and stderr.
struct Log {
    handle: NodeLoggingHandle,
}

impl Log {
    fn log(&self, level: LogLevel, stamp: i64, msg: &str) {
        let lvl = match level {
            LogLevel::Fatal => "FATAL",
            LogLevel::Error => "ERROR",
            LogLevel::Warn => "WARN",
            LogLevel::Info => "INFO",
            LogLevel::Debug => "DEBUG",
        };
        eprintln!("[{lvl}] [{}]: {msg}", self.handle.base_name());
        let stamp = ros2_client::builtin_interfaces::Time::from_nanos(stamp);
        self.handle.rosout_raw(
            stamp,
            level,
            self.handle.base_name(),
            msg,
            file!(),
            "flipper_lift::node",
            line!(),
        );
    }
}

/// The lift curve message of `model` on `spec`'s grid.
pub fn curve_message(model: &Model, spec: &CurveSpec, frame_id: &str, stamp: i64) -> Result<LiftCurve, String> {
    let c = model
        .curve(spec.reference_speed, &spec.alphas())
        .map_err(|e| e.to_string())?;
    Ok(LiftCurve {
        header: Header {
            stamp: Time::from_nanos(stamp),
            frame_id: frame_id.to_string(),
        },
        reference_speed: c.flow_speed,
        angle_of_attack: c.points.iter().map(|p| p.alpha).collect(),
        lift_coefficient: c.points.iter().map(|p| p.lift_coefficient).collect(),
        stall_fraction: c.points.iter().map(|p| p.stall_fraction).collect(),
        alpha_onset: c.summary.alpha_onset,
        alpha_clmax: c.summary.alpha_clmax,
        cl_max: c.summary.cl_max,
        alpha_full: c.summary.alpha_full,
    })
}

struct Built {
    generation: u64,
    result: Result<(Arc<Model>, LiftCurve), String>,
}

/// Starts a model (and curve) build off the prediction path.
fn spawn_build(
    generation: u64,
    params: Option<crate::model::ModelParams>,
    current: Arc<Model>,
    curve: CurveSpec,
    frame_id: String,
    stamp: i64,
    tx: tokio::sync::mpsc::UnboundedSender<Built>,
) {
    tokio::task::spawn_blocking(move || {
        let model = match params {
            Some(p) => Model::new(&p).map(Arc::new).map_err(|e| e.to_string()),
            None => Ok(current),
        };
        let result = model.and_then(|m| {
            let c = curve_message(&m, &curve, &frame_id, stamp)?;
            Ok((m, c))
        });
        let _ = tx.send(Built { generation, result });
    });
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

fn param_servers(node: &mut Node, fqn: &str) -> anyhow::Result<ParamServers> {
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

/// The node's mutable state, owned by the run loop.
struct State {
    cfg: NodeConfig,
    cycle: Cycle,
    clock: Clock,
    model: Arc<Model>,
    generation: u64,
    latest_requested: u64,
    stats: Stats,
    build_tx: tokio::sync::mpsc::UnboundedSender<Built>,
    timer_changed: bool,
    next_sim_tick: Option<i64>,
    publish_failures: u64,
}

impl State {
    /// Applies a checked configuration: cycle, clock, timer, and (if the geometry or the
    /// curve grid changed) a rebuild off the prediction path.
    fn apply(&mut self, new: NodeConfig) {
        let geometry = new.model != self.cfg.model;
        let curve = new.curve != self.cfg.curve || new.cycle.frame_id != self.cfg.cycle.frame_id;
        if new.cycle != self.cfg.cycle {
            self.cycle.set_config(new.cycle.clone());
            self.timer_changed = true;
            self.next_sim_tick = None;
        }
        self.clock.set_use_sim_time(new.use_sim_time);
        if geometry || curve {
            self.latest_requested += 1;
            self.stats.rebuilding = true;
            spawn_build(
                self.latest_requested,
                geometry.then(|| new.model.clone()),
                self.model.clone(),
                new.curve.clone(),
                new.cycle.frame_id.clone(),
                self.clock.now(),
                self.build_tx.clone(),
            );
        }
        self.cfg = new;
    }

    fn try_set(&mut self, params: &[(String, ros2_client::parameters::raw::ParameterValue)]) -> Result<(), String> {
        let new = services::check_set(&self.cfg, params)?;
        self.apply(new);
        Ok(())
    }

    fn record(&mut self, p: &Option<LiftPrediction>, t0: Instant) {
        self.stats.cycle_time(t0.elapsed().as_secs_f64());
        if let Some(p) = p {
            self.stats.predictions += 1;
            self.stats.last = Some(p.clone());
        }
    }
}

async fn run_node(ros: RosArgs, config: NodeConfig) -> anyhow::Result<()> {
    let env = DdsEnv::from_env()?;
    // The first model is built before the node appears (about a second on the defaults).
    let model =
        Arc::new(Model::new(&config.model).map_err(|e| anyhow!("cannot build the model from the parameters: {e}"))?);

    let mut builder = rustdds::DomainParticipantBuilder::new(env.domain_id);
    if env.localhost_only {
        builder = builder.with_only_networks([std::net::Ipv4Addr::LOCALHOST]);
    }
    let dp = dds(builder.build(), "cannot create the DDS participant")?;
    let context = dds(Context::from_domain_participant(dp), "cannot create the ROS context")?;
    let node_name = dds(NodeName::new(&ros.ns(), &ros.name()), "node name")?;
    let mut node = dds(
        context.new_node(
            node_name,
            NodeOptions::new().enable_rosout(true).start_parameter_services(false),
        ),
        "cannot create the node",
    )?;
    let fqn = node.fully_qualified_name();
    let log = Log {
        handle: node.logging_handle(),
    };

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
    let (t_speed, n_speed) = topic(&node, "flow_speed", "std_msgs", "Float64", &in_q)?;
    let (t_aoa, n_aoa) = topic(&node, "angle_of_attack", "std_msgs", "Float64", &in_q)?;
    let out_q = qos::prediction(config.output_depth);
    let (t_pred, n_pred) = topic(&node, "lift_prediction", "flipper_lift_msgs", "LiftPrediction", &out_q)?;
    let (t_curve, n_curve) = topic(&node, "lift_curve", "flipper_lift_msgs", "LiftCurve", &qos::curve())?;
    let (t_diag, _) = topic(
        &node,
        "/diagnostics",
        "diagnostic_msgs",
        "DiagnosticArray",
        &qos::diagnostics(),
    )?;
    let (t_clock, _) = topic(&node, "/clock", "rosgraph_msgs", "Clock", &qos::clock())?;

    let speed_sub: Subscription<Float64> = dds(node.create_subscription(&t_speed, Some(in_q.clone())), "subscription")?;
    let aoa_sub: Subscription<Float64> = dds(node.create_subscription(&t_aoa, Some(in_q.clone())), "subscription")?;
    let clock_sub: Subscription<ClockMsg> =
        dds(node.create_subscription(&t_clock, Some(qos::clock())), "subscription")?;
    let pred_pub: Publisher<LiftPrediction> = dds(node.create_publisher(&t_pred, Some(out_q)), "publisher")?;
    let curve_pub: Publisher<LiftCurve> = dds(node.create_publisher(&t_curve, Some(qos::curve())), "publisher")?;
    let diag_pub: Publisher<DiagnosticArray> =
        dds(node.create_publisher(&t_diag, Some(qos::diagnostics())), "publisher")?;
    let servers = param_servers(&mut node, &fqn)?;
    // /parameter_events for changes through our own services (ros2-client's built-in
    // writer only reports changes to its own parameter store, which the node does not use)
    let events_pub: Publisher<ros2_client::parameters::raw::ParameterEvent> = dds(
        node.create_publisher(&context.get_parameter_events_topic(), Some(qos::parameter_events())),
        "publisher",
    )?;
    let publish_event = |new: Vec<_>, changed: Vec<_>, now: i64| {
        if new.is_empty() && changed.is_empty() {
            return;
        }
        if let Err(e) = events_pub.publish(services::event(&fqn, now, new, changed)) {
            log.log(
                LogLevel::Error,
                now,
                &format!("cannot publish /parameter_events: {e:?}"),
            );
        }
    };
    let spinner = dds(node.spinner(), "cannot create the spinner")?;
    let spin_task = tokio::spawn(spinner.spin());

    let (build_tx, mut build_rx) = tokio::sync::mpsc::unbounded_channel::<Built>();
    let mut st = State {
        cycle: Cycle::new(config.cycle.clone()),
        clock: Clock::new(config.use_sim_time),
        cfg: config,
        model,
        generation: 0,
        latest_requested: 0,
        stats: Stats::default(),
        build_tx,
        timer_changed: false,
        next_sim_tick: None,
        publish_failures: 0,
    };

    publish_event(services::declared(&st.cfg), vec![], st.clock.now());
    // The first curve (tens of ms) before the loop: late joiners get it (transient local).
    match curve_message(&st.model, &st.cfg.curve, &st.cfg.cycle.frame_id, st.clock.now()) {
        Ok(c) => {
            if let Err(e) = curve_pub.publish(c) {
                log.log(
                    LogLevel::Error,
                    st.clock.now(),
                    &format!("cannot publish lift_curve: {e:?}"),
                );
            }
        }
        Err(e) => log.log(LogLevel::Error, st.clock.now(), &format!("lift_curve: {e}")),
    }
    log.log(
        LogLevel::Info,
        st.clock.now(),
        &format!(
            "{fqn} ready on domain {}{}: {n_speed} + {n_aoa} -> {n_pred}, {n_curve}",
            env.domain_id,
            if env.localhost_only { " (localhost only)" } else { "" }
        ),
    );

    let speed_stream = speed_sub.async_stream();
    let aoa_stream = aoa_sub.async_stream();
    let clock_stream = clock_sub.async_stream();
    let get_s = servers.get.receive_request_stream();
    let types_s = servers.types.receive_request_stream();
    let set_s = servers.set.receive_request_stream();
    let set_atomic_s = servers.set_atomic.receive_request_stream();
    let list_s = servers.list.receive_request_stream();
    let describe_s = servers.describe.receive_request_stream();
    futures::pin_mut!(
        speed_stream,
        aoa_stream,
        clock_stream,
        get_s,
        types_s,
        set_s,
        set_atomic_s,
        list_s,
        describe_s
    );

    let mut sigterm = tokio::signal::unix::signal(tokio::signal::unix::SignalKind::terminate())
        .context("cannot install the SIGTERM handler")?;
    let mut sigint = tokio::signal::unix::signal(tokio::signal::unix::SignalKind::interrupt())
        .context("cannot install the SIGINT handler")?;

    let make_timer = |rate: Option<f64>| {
        let period = Duration::from_secs_f64(1.0 / rate.unwrap_or(1.0).max(1e-3));
        let mut t = tokio::time::interval(period);
        t.set_missed_tick_behavior(tokio::time::MissedTickBehavior::Skip);
        t
    };
    let mut timer = make_timer(st.cfg.timer_rate());
    let mut diag_timer = tokio::time::interval(Duration::from_secs(1));
    diag_timer.set_missed_tick_behavior(tokio::time::MissedTickBehavior::Skip);
    let mut window_start = Instant::now();
    let diag_name = format!("{}: lift prediction", fqn.trim_start_matches('/'));

    let publish = |st: &mut State, p: Option<LiftPrediction>| {
        if let Some(p) = p {
            if let Err(e) = pred_pub.publish(p) {
                st.publish_failures += 1;
                if st.publish_failures == 1 || st.publish_failures.is_multiple_of(1000) {
                    log.log(
                        LogLevel::Warn,
                        st.clock.now(),
                        &format!("lift_prediction publish failed ({} times): {e:?}", st.publish_failures),
                    );
                }
            }
        }
    };

    loop {
        let wall_timer = st.cfg.timer_rate().is_some() && !st.clock.use_sim_time();
        tokio::select! {
            // the clock first: a /clock message that arrived before a sample is applied before
            // the sample is stamped (select! would otherwise pick among ready branches at random)
            biased;
            Some(r) = clock_stream.next() => {
                if let Ok((m, _)) = r {
                    let ns = m.clock.to_nanos();
                    st.clock.on_clock(ns);
                    // timer mode on sim time: ticks are driven by /clock advancing
                    if let (Some(rate), true) = (st.cfg.timer_rate(), st.clock.use_sim_time()) {
                        let period = (1e9 / rate) as i64;
                        let due = st.next_sim_tick.is_none_or(|t| ns >= t);
                        if due {
                            let t0 = Instant::now();
                            let p = st.cycle.on_timer(&st.model, ns);
                            st.record(&p, t0);
                            publish(&mut st, p);
                            st.next_sim_tick = Some(ns + period.max(1));
                        }
                    }
                }
            }
            Some(r) = speed_stream.next() => {
                if let Ok((m, _)) = r {
                    let t0 = Instant::now();
                    let now = st.clock.now();
                    st.stats.speed_samples += 1;
                    let p = st.cycle.on_sample(&st.model, Input::FlowSpeed, m.data, now);
                    st.record(&p, t0);
                    publish(&mut st, p);
                }
            }
            Some(r) = aoa_stream.next() => {
                if let Ok((m, _)) = r {
                    let t0 = Instant::now();
                    let now = st.clock.now();
                    st.stats.aoa_samples += 1;
                    let p = st.cycle.on_sample(&st.model, Input::AngleOfAttack, m.data, now);
                    st.record(&p, t0);
                    publish(&mut st, p);
                }
            }
            _ = timer.tick(), if wall_timer => {
                let t0 = Instant::now();
                let p = st.cycle.on_timer(&st.model, st.clock.now());
                st.record(&p, t0);
                publish(&mut st, p);
            }
            _ = diag_timer.tick() => {
                let window = window_start.elapsed().as_secs_f64().max(1e-3);
                window_start = Instant::now();
                let now = st.clock.now();
                let s = diagnostics::status(&diag_name, &st.stats, st.cycle.ages(now), st.cfg.cycle.timeout, window);
                st.stats.reset_window();
                if let Err(e) = diag_pub.publish(diagnostics::array(now, s)) {
                    log.log(LogLevel::Warn, now, &format!("diagnostics publish failed: {e:?}"));
                }
            }
            Some(b) = build_rx.recv() => {
                if b.generation == st.latest_requested {
                    st.stats.rebuilding = false;
                }
                if b.generation > st.generation {
                    let now = st.clock.now();
                    match b.result {
                        Ok((m, c)) => {
                            st.model = m;
                            st.generation = b.generation;
                            st.stats.model_generation = b.generation;
                            st.stats.model_error = None;
                            if let Err(e) = curve_pub.publish(c) {
                                log.log(LogLevel::Error, now, &format!("cannot publish lift_curve: {e:?}"));
                            }
                            log.log(LogLevel::Info, now, &format!("model generation {} ready; lift_curve republished", b.generation));
                        }
                        Err(e) => {
                            // keep the old model; its parameters become the current ones again
                            let mut cfg = st.cfg.clone();
                            cfg.model = st.model.params().clone();
                            publish_event(vec![], services::changed(&st.cfg, &cfg), now);
                            st.cfg = cfg;
                            st.stats.model_error = Some(e.clone());
                            log.log(LogLevel::Error, now, &format!("model rebuild failed, keeping the previous model: {e}"));
                        }
                    }
                }
            }
            Some(r) = get_s.next() => {
                if let Ok((id, req)) = r {
                    let values = services::values(&st.cfg, &req.names);
                    let _ = servers.get.async_send_response(id, rcl::GetParametersResponse { values }).await;
                }
            }
            Some(r) = types_s.next() => {
                if let Ok((id, req)) = r {
                    let values = services::types(&req.names);
                    let _ = servers.types.async_send_response(id, rcl::GetParameterTypesResponse { values }).await;
                }
            }
            Some(r) = list_s.next() => {
                if let Ok((id, req)) = r {
                    let result = services::list(&req.prefixes, req.depth);
                    let _ = servers.list.async_send_response(id, rcl::ListParametersResponse { result }).await;
                }
            }
            Some(r) = describe_s.next() => {
                if let Ok((id, req)) = r {
                    let values = req.names.iter().map(|n| services::describe(n)).collect();
                    let _ = servers.describe.async_send_response(id, rcl::DescribeParametersResponse { values }).await;
                }
            }
            Some(r) = set_s.next() => {
                if let Ok((id, req)) = r {
                    let mut results = Vec::new();
                    for p in &req.parameter {
                        let old = st.cfg.clone();
                        let r = st.try_set(&[(p.name.clone(), p.value.clone())]);
                        let now = st.clock.now();
                        match &r {
                            Ok(()) => {
                                log.log(LogLevel::Info, now, &format!("parameter {} set", p.name));
                                publish_event(vec![], services::changed(&old, &st.cfg), now);
                            }
                            Err(e) => log.log(LogLevel::Warn, now, &format!("set_parameters refused: {e}")),
                        }
                        results.push(ros2_client::parameters::raw::SetParametersResult {
                            successful: r.is_ok(),
                            reason: r.err().unwrap_or_default(),
                        });
                    }
                    let _ = servers.set.async_send_response(id, rcl::SetParametersResponse { results }).await;
                }
            }
            Some(r) = set_atomic_s.next() => {
                if let Ok((id, req)) = r {
                    let ps: Vec<_> = req.parameter.iter().map(|p| (p.name.clone(), p.value.clone())).collect();
                    let old = st.cfg.clone();
                    let r = st.try_set(&ps);
                    match &r {
                        Err(e) => log.log(LogLevel::Warn, st.clock.now(), &format!("set_parameters_atomically refused: {e}")),
                        Ok(()) => publish_event(vec![], services::changed(&old, &st.cfg), st.clock.now()),
                    }
                    let result = ros2_client::parameters::raw::SetParametersResult {
                        successful: r.is_ok(),
                        reason: r.err().unwrap_or_default(),
                    };
                    let _ = servers.set_atomic.async_send_response(id, rcl::SetParametersAtomicallyResponse { result }).await;
                }
            }
            _ = sigterm.recv() => {
                log.log(LogLevel::Info, st.clock.now(), "SIGTERM: shutting down");
                break;
            }
            _ = sigint.recv() => {
                log.log(LogLevel::Info, st.clock.now(), "SIGINT: shutting down");
                break;
            }
        }
        if st.timer_changed {
            st.timer_changed = false;
            timer = make_timer(st.cfg.timer_rate());
        }
    }
    node.stop_spinner();
    let _ = tokio::time::timeout(Duration::from_secs(1), spin_task).await;
    drop(node);
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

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
