//! The Zenoh adapter: the same node core, topics, parameter services, diagnostics, statuses
//! and rosout as the DDS adapter (`super`), on rmw_zenoh's wire format, chosen with
//! `RMW_IMPLEMENTATION=rmw_zenoh_cpp` ([`chosen`]).
//!
//! What comes from where:
//! - ros2-client's Zenoh backend (`ros2_client::zenoh`): the session (configured here as
//!   rmw_zenoh does, [`config`]), the node and its liveliness token, the six parameter
//!   services, `/parameter_events` and `/rosout`. ros2-client knows the RIHS01 hashes of
//!   these `rcl_interfaces` types and puts them in their keys and tokens.
//! - declared here with the zenoh crate ([`wire`], [`hashes`]): every topic of the node's
//!   own and common-interface types (`lift_prediction`, `wrench`, `lift_curve`,
//!   `/diagnostics`, the inputs, `/clock`). ros2-client 0.12.1 looks a sender's hash up in a
//!   built-in table by type name (`zenoh_backend::type_hash::sender_hash`) and has no trait
//!   or option to give a message type its hash, so its publishers of these types would
//!   carry the all-zero placeholder hash and no rmw_zenoh subscriber would match them.
//!   **Upstream change that removes this workaround**: a way to give a topic its type hash,
//!   e.g. an associated `const TYPE_HASH: Option<&str>` on `ros2_client::Message` (or a
//!   `Node::create_topic_with_hash`) used by `create_publisher` / `create_subscription`
//!   for the key and the token, and a `QosProfile` durability `TransientLocal` that
//!   declares zenoh-ext's advanced publisher with a cache (what [`Endpoint::publisher`]
//!   does for `lift_curve`).
//! - `lift_curve` (transient local) is a zenoh-ext advanced publisher with a cache of its
//!   depth, publisher detection and sporadic-heartbeat sample-miss detection, as rmw_zenoh's
//!   `rmw_publisher_data.cpp` makes a transient-local reliable publisher; a late joiner's
//!   advanced subscriber with history gets the last curve from that cache.

pub mod config;
pub mod hashes;
pub mod wire;

use super::args::RosArgs;
use super::clock::system_now;
use super::diagnostics::InputLink;
use super::params::NodeConfig;
use super::{console, qos, services, DdsEnv, Driver, NodeError, Requests};
use crate::core::machine::{Action, Answer, Event, KinSample, Level, NodeCore};
use crate::cycle::Input;
use crate::msgs::{Clock as ClockMsg, Float64, JointState, TwistStamped, Vector3Stamped};
use crate::params::decl::InputsMode;
use ros2_client::parameters::raw;
use ros2_client::rcl_interfaces as rcl;
use ros2_client::zenoh::{Context, ContextOptions, Node, Publisher, Server};
use ros2_client::{MessageTypeName, Name, NodeName, NodeOptions, QosProfile, ServiceTypeName};
use serde::de::DeserializeOwned;
use serde::Serialize;
use std::sync::atomic::{AtomicI64, Ordering};
use std::time::Duration;
use tokio::sync::mpsc::UnboundedSender;
use zenoh::Wait;
use zenoh_ext::{AdvancedPublisherBuilderExt, CacheConfig, MissDetectionConfig};

pub use super::zenoh_chosen as chosen;

fn zerr(what: impl Into<String>) -> impl FnOnce(zenoh::Error) -> NodeError {
    let what = what.into();
    move |e| NodeError::Middleware {
        what,
        detail: e.to_string(),
    }
}

/// A publisher the node declared itself: the data key with the real type hash, its
/// liveliness token, and rmw_zenoh's attachment on every sample.
pub struct ZPublisher {
    inner: ZPub,
    gid: [u8; 16],
    sequence: AtomicI64,
    _token: zenoh::liveliness::LivelinessToken,
}

enum ZPub {
    Volatile(zenoh::pubsub::Publisher<'static>),
    /// Transient local: with the publication cache late joiners query.
    Cached(zenoh_ext::AdvancedPublisher<'static>),
}

impl ZPublisher {
    /// Publishes `m` (CDR, little-endian, with its encapsulation header).
    pub fn publish<M: Serialize>(&self, m: &M) -> Result<(), String> {
        let payload = crate::replay::cdr::encode(m).map_err(|e| e.to_string())?;
        let seq = self.sequence.fetch_add(1, Ordering::Relaxed) + 1;
        let att = wire::attachment(seq, system_now(), &self.gid).to_vec();
        match &self.inner {
            ZPub::Volatile(p) => p.put(payload).attachment(att).wait(),
            ZPub::Cached(p) => p.put(payload).attachment(att).wait(),
        }
        .map_err(|e| e.to_string())
    }
}

/// What a subscription the node declared itself keeps alive.
pub struct ZSubscription {
    _subscriber: zenoh::pubsub::Subscriber<()>,
    _token: zenoh::liveliness::LivelinessToken,
}

/// Declares the node's own endpoints on its session.
struct Endpoint<'a> {
    session: &'a zenoh::Session,
    domain: u16,
    zid: String,
    namespace: String,
    node: String,
    /// Entity ids of this node's own endpoints; above ros2-client's (rosout, services,
    /// parameter events), which count from 0 on the same node.
    next_id: u64,
}

impl Endpoint<'_> {
    fn owner(&self) -> wire::Owner<'_> {
        wire::Owner {
            domain: self.domain,
            zid: &self.zid,
            // ros2-client's Context numbers nodes from 0: this is its only node
            node_id: 0,
            namespace: &self.namespace,
            node: &self.node,
        }
    }

    /// Key, token and GID of an entity on `topic` (resolved) of type `pkg/ty`.
    fn entity(&mut self, kind: wire::Kind, topic: &str, pkg: &str, ty: &str, q: &QosProfile) -> (String, String) {
        let hash = hashes::of(pkg, ty).expect("every type the node declares itself has its hash");
        let t = wire::dds_type(pkg, ty);
        self.next_id += 1;
        let token = wire::token(&self.owner(), self.next_id, kind, topic, &t, &hash, q);
        (wire::topic_key(self.domain, topic, &t, &hash), token)
    }

    fn token(&self, token: &str) -> Result<zenoh::liveliness::LivelinessToken, NodeError> {
        self.session
            .liveliness()
            .declare_token(token.to_string())
            .wait()
            .map_err(zerr(format!("cannot declare the liveliness token {token}")))
    }

    /// A publisher as rmw_zenoh declares one for `q` (transient local: cached).
    fn publisher(&mut self, topic: &str, pkg: &str, ty: &str, q: &QosProfile) -> Result<ZPublisher, NodeError> {
        let (key, token) = self.entity(wire::Kind::Publisher, topic, pkg, ty, q);
        let b = self.session.declare_publisher(key);
        let b = match q.reliability {
            ros2_client::qos::Reliability::Reliable { .. } => b.reliability(zenoh::qos::Reliability::Reliable),
            ros2_client::qos::Reliability::BestEffort => b.reliability(zenoh::qos::Reliability::BestEffort),
        };
        let what = format!("cannot declare the publisher of {topic}");
        let inner = match q.durability {
            ros2_client::qos::Durability::Volatile => ZPub::Volatile(b.wait().map_err(zerr(what))?),
            ros2_client::qos::Durability::TransientLocal => ZPub::Cached(
                b.cache(CacheConfig::default().max_samples(wire::depth(q)))
                    .sample_miss_detection(MissDetectionConfig::default().sporadic_heartbeat(Duration::from_secs(1)))
                    .publisher_detection()
                    .wait()
                    .map_err(zerr(what))?,
            ),
        };
        Ok(ZPublisher {
            inner,
            gid: wire::gid(&token),
            sequence: AtomicI64::new(0),
            _token: self.token(&token)?,
        })
    }

    /// A subscription whose samples become core events on `tx` (undecodable ones dropped,
    /// as the DDS adapter drops read errors).
    fn subscription<M: DeserializeOwned + 'static>(
        &mut self,
        topic: &str,
        pkg: &str,
        ty: &str,
        q: &QosProfile,
        tx: UnboundedSender<Event>,
        f: impl Fn(M) -> Event + Send + Sync + 'static,
    ) -> Result<ZSubscription, NodeError> {
        let (key, token) = self.entity(wire::Kind::Subscription, topic, pkg, ty, q);
        let s = self
            .session
            .declare_subscriber(key)
            .callback(move |sample| {
                if let Ok(m) = crate::replay::cdr::decode::<M>(&sample.payload().to_bytes()) {
                    let _ = tx.send(f(m));
                }
            })
            .wait()
            .map_err(zerr(format!("cannot declare the subscription of {topic}")))?;
        Ok(ZSubscription {
            _subscriber: s,
            _token: self.token(&token)?,
        })
    }
}

struct ZServers {
    get: Server<rcl::GetParametersRequest, rcl::GetParametersResponse>,
    types: Server<rcl::GetParameterTypesRequest, rcl::GetParameterTypesResponse>,
    set: Server<rcl::SetParametersRequest, rcl::SetParametersResponse>,
    set_atomic: Server<rcl::SetParametersRequest, rcl::SetParametersAtomicallyResponse>,
    list: Server<rcl::ListParametersRequest, rcl::ListParametersResponse>,
    describe: Server<rcl::DescribeParametersRequest, rcl::DescribeParametersResponse>,
}

fn servers(node: &Node, fqn: &str) -> Result<ZServers, NodeError> {
    let c = |e| NodeError::middleware("parameter service", e);
    macro_rules! srv {
        ($name:literal, $ty:literal) => {
            node.create_server(
                &Name::new(fqn, $name).map_err(c)?,
                &ServiceTypeName::new("rcl_interfaces", $ty),
            )
            .map_err(|e| NodeError::middleware(concat!("cannot create service ", $name), e))?
        };
    }
    Ok(ZServers {
        get: srv!("get_parameters", "GetParameters"),
        types: srv!("get_parameter_types", "GetParameterTypes"),
        set: srv!("set_parameters", "SetParameters"),
        set_atomic: srv!("set_parameters_atomically", "SetParametersAtomically"),
        list: srv!("list_parameters", "ListParameters"),
        describe: srv!("describe_parameters", "DescribeParameters"),
    })
}

/// The node's writers on Zenoh.
struct Writers<'n> {
    prediction: ZPublisher,
    wrench: ZPublisher,
    curve: ZPublisher,
    diagnostics: ZPublisher,
    events: Publisher<raw::ParameterEvent>,
    node: &'n Node,
    console: console::Console,
    fqn: String,
    failures: u64,
}

impl Writers<'_> {
    fn log(&self, level: Level, msg: &str) {
        let (sev, level) = super::severity(level);
        if !self.console.enabled(sev) {
            return;
        }
        let (function, file, line) = ("flipper_lift::node::zenoh", file!(), line!());
        eprintln!("{}", self.console.line(sev, system_now(), msg, function, file, line));
        if let Some(l) = self.node.logger() {
            l.log_at(level, msg, file, function, line);
        }
    }

    fn write(&mut self, a: Action) {
        let (what, r) = match a {
            Action::Prediction(p) => ("lift_prediction", self.prediction.publish(&p)),
            Action::Wrench(w) => ("wrench", self.wrench.publish(&w)),
            Action::Curve(c) => ("lift_curve", self.curve.publish(&c)),
            Action::Diagnostics(d) => ("diagnostics", self.diagnostics.publish(&d)),
            Action::ParameterEvent { stamp, new, changed } => (
                "/parameter_events",
                self.events
                    .publish(services::event(&self.fqn, stamp, new, changed))
                    .map_err(|e| format!("{e:?}")),
            ),
            Action::Log(level, text) => return self.log(level, &text),
            other => return self.log(Level::Error, &format!("unexpected action {other:?}")),
        };
        if let Err(e) = r {
            self.failures += 1;
            if self.failures == 1 || self.failures.is_multiple_of(1000) {
                self.log(
                    Level::Warn,
                    &format!("{what} publish failed ({} failures): {e}", self.failures),
                );
            }
        }
    }
}

/// Sends a parameter answer to the request it is for (see the DDS adapter's `answer`).
fn answer(s: &ZServers, a: Answer, requests: &mut Requests) {
    let Some(id) = requests.route(&a) else {
        return;
    };
    let _ = match services::Response::from(a) {
        services::Response::SetAtomic(r) => s.set_atomic.send_response(id, r),
        services::Response::Set(r) => s.set.send_response(id, r),
        services::Response::Get(r) => s.get.send_response(id, r),
        services::Response::Types(r) => s.types.send_response(id, r),
        services::Response::List(r) => s.list.send_response(id, r),
        services::Response::Describe(r) => s.describe.send_response(id, r),
    };
}

/// Runs the node on Zenoh until SIGINT or SIGTERM.
pub async fn run_node(ros: RosArgs, config: NodeConfig) -> Result<(), NodeError> {
    let env = DdsEnv::from_env()?;
    let v = |k: &str| std::env::var(k).ok();
    let sc = config::session_config(
        v("ZENOH_SESSION_CONFIG_URI").as_deref(),
        v("ZENOH_CONFIG_OVERRIDE").as_deref(),
        env.localhost_only,
    )
    .map_err(|e| NodeError::Env(e.to_string()))?;
    // signals first, then the first model on a thread of its own while the session opens
    let mut sig = super::signals()?;
    let table_cache = config.model_cache.cache();
    let (build_tx, mut build_rx) = tokio::sync::mpsc::unbounded_channel();
    let first = super::FirstBuild::start(
        &config.model,
        table_cache.clone(),
        config.model_cache.direct_while_building,
        build_tx.clone(),
    )?;

    let context = Context::with_options(
        ContextOptions::new()
            .domain_id(env.domain_id)
            .zenoh_config(sc.config.clone()),
    )
    .map_err(|e| NodeError::middleware("cannot open the Zenoh session", e))?;
    let node_name = NodeName::new(&ros.ns(), &ros.name()).map_err(|e| NodeError::middleware("node name", e))?;
    let node = context
        .new_node(
            node_name,
            NodeOptions::new().enable_rosout(true).start_parameter_services(false),
        )
        .map_err(|e| NodeError::middleware("cannot create the node", e))?;
    let fqn = node.fully_qualified_name();
    let session = context.session();
    let zid = session.zid().to_string();
    let mut ep = Endpoint {
        session,
        domain: env.domain_id,
        zid: zid.clone(),
        namespace: ros.ns(),
        node: ros.name(),
        next_id: 100,
    };

    let resolve = |name: &str| -> Result<String, NodeError> {
        let r = ros.resolve_topic(name)?;
        super::args::check_topic(&r)?;
        Ok(r)
    };
    let (tx, mut rx) = tokio::sync::mpsc::unbounded_channel::<Event>();
    let in_q = qos::input(config.reliability, config.input_depth);
    let out_q = qos::prediction(config.output_depth);
    let mut inputs: Vec<(&'static str, String)> = Vec::new();
    let mut subs = Vec::new();
    match config.inputs_mode {
        InputsMode::Scalar => {
            for (name, input) in [
                ("flow_speed", Input::FlowSpeed),
                ("angle_of_attack", Input::AngleOfAttack),
            ] {
                let t = resolve(name)?;
                subs.push(
                    ep.subscription(&t, "std_msgs", "Float64", &in_q, tx.clone(), move |m: Float64| {
                        Event::Sample { input, value: m.data }
                    })?,
                );
                inputs.push((name, t));
            }
        }
        InputsMode::Kinematic => {
            let t = resolve("velocity")?;
            subs.push(ep.subscription(
                &t,
                "geometry_msgs",
                "TwistStamped",
                &in_q,
                tx.clone(),
                |m: TwistStamped| {
                    Event::Kinematic(KinSample::Velocity {
                        linear: m.twist.linear.to_array(),
                        angular: m.twist.angular.to_array(),
                        stamp: m.header.stamp.to_nanos(),
                    })
                },
            )?);
            inputs.push(("velocity", t));
            let t = resolve("current")?;
            subs.push(ep.subscription(
                &t,
                "geometry_msgs",
                "Vector3Stamped",
                &in_q,
                tx.clone(),
                |m: Vector3Stamped| {
                    Event::Kinematic(KinSample::Current {
                        vector: m.vector.to_array(),
                        stamp: m.header.stamp.to_nanos(),
                    })
                },
            )?);
            inputs.push(("current", t));
            let t = resolve("joint_states")?;
            subs.push(
                ep.subscription(&t, "sensor_msgs", "JointState", &in_q, tx.clone(), |m: JointState| {
                    Event::Kinematic(KinSample::Joints {
                        names: m.name,
                        positions: m.position,
                        stamp: m.header.stamp.to_nanos(),
                    })
                })?,
            );
            inputs.push(("joint_states", t));
        }
    }
    subs.push(ep.subscription(
        "/clock",
        "rosgraph_msgs",
        "Clock",
        &qos::clock(),
        tx.clone(),
        |m: ClockMsg| Event::Clock { ns: m.clock.to_nanos() },
    )?);
    let (n_pred, n_wrench, n_curve) = (resolve("lift_prediction")?, resolve("wrench")?, resolve("lift_curve")?);
    let servers = servers(&node, &fqn)?;
    let events_topic = node.create_topic(
        &Name::new("/", "parameter_events").map_err(|e| NodeError::middleware("topic name", e))?,
        MessageTypeName::new("rcl_interfaces", "ParameterEvent"),
        &qos::parameter_events(),
    );
    let mut w = Writers {
        prediction: ep.publisher(&n_pred, "flipper_lift_msgs", "LiftPrediction", &out_q)?,
        wrench: ep.publisher(&n_wrench, "geometry_msgs", "WrenchStamped", &out_q)?,
        curve: ep.publisher(&n_curve, "flipper_lift_msgs", "LiftCurve", &qos::curve())?,
        diagnostics: ep.publisher(
            "/diagnostics",
            "diagnostic_msgs",
            "DiagnosticArray",
            &qos::diagnostics(),
        )?,
        events: node
            .create_publisher(&events_topic, Some(qos::parameter_events()))
            .map_err(|e| NodeError::middleware("publisher", e))?,
        node: &node,
        console: console::Console::new(
            &fqn,
            &ros.log_levels,
            std::env::var("RCUTILS_CONSOLE_OUTPUT_FORMAT").ok().as_deref(),
        )?,
        fqn: fqn.clone(),
        failures: 0,
    };

    let Some(model) = first.wait(&mut sig, |level, text| w.log(level, text)).await? else {
        return Ok(());
    };
    let mut driver = Driver::new(NodeCore::new(config, model, &fqn), table_cache, build_tx);
    for a in driver.core.start(system_now()) {
        w.write(a);
    }
    for warning in &sc.warnings {
        w.log(Level::Warn, warning);
    }
    let routers = session.info().routers_zid().wait().count();
    if routers == 0 {
        // rmw_zenoh checks once at start (ZENOH_ROUTER_CHECK_ATTEMPTS) and goes on without
        w.log(
            Level::Warn,
            "no Zenoh router reached: only peers this session connects to directly will see the node",
        );
    }
    let (mode, connect, listen) = sc.endpoints();
    w.log(
        Level::Info,
        &format!(
            "{fqn} ready on Zenoh (rmw_zenoh_cpp wire format), domain {}{}: session {zid}, mode {mode}, connect {connect}, listen {listen}, routers {routers}{}{}: {} -> {n_pred}, {n_wrench}, {n_curve}",
            env.domain_id,
            if sc.localhost_only { " (localhost only)" } else { "" },
            sc.file.as_ref().map(|f| format!(", config {f}")).unwrap_or_default(),
            if sc.overrides.is_empty() {
                String::new()
            } else {
                format!(", overrides {}", sc.overrides.join("; "))
            },
            inputs.iter().map(|(_, n)| n.as_str()).collect::<Vec<_>>().join(" + "),
        ),
    );

    let (sigterm, sigint) = &mut sig;
    let mut r = Requests::default();
    loop {
        let event = tokio::select! {
            // samples and /clock in arrival order (one channel)
            Some(e) = rx.recv() => e,
            _ = driver.timer.tick(), if driver.period.is_some() => Event::Tick,
            _ = driver.diag.tick() => {
                let window = driver.window();
                // the graph cache's publishers per input topic (Zenoh has no incompatible QoS)
                let links = inputs
                    .iter()
                    .map(|(input, topic)| InputLink {
                        input: input.to_string(),
                        topic: topic.clone(),
                        matched: context.publisher_count(topic),
                        incompatible: vec![],
                    })
                    .collect();
                Event::Diagnostics { window, links }
            }
            Some((e, warnings)) = build_rx.recv() => {
                for text in warnings {
                    w.log(Level::Warn, &text);
                }
                e
            }
            Ok((id, q)) = servers.get.async_receive_request() => r.ask(id, Event::GetParameters { names: q.names }),
            Ok((id, q)) = servers.types.async_receive_request() => r.ask(id, Event::GetParameterTypes { names: q.names }),
            Ok((id, q)) = servers.list.async_receive_request() => {
                r.ask(id, Event::ListParameters { prefixes: q.prefixes, depth: q.depth })
            }
            Ok((id, q)) = servers.describe.async_receive_request() => r.ask(id, Event::DescribeParameters { names: q.names }),
            Ok((id, q)) = servers.set.async_receive_request() => r.set(id, false, q),
            Ok((id, q)) = servers.set_atomic.async_receive_request() => r.set(id, true, q),
            _ = sigterm.recv() => Event::Signal("SIGTERM"),
            _ = sigint.recv() => Event::Signal("SIGINT"),
        };
        let (_, exit, actions) = driver.step(event, &mut |a| w.write(a));
        for a in actions {
            match a {
                Action::Answer(a) => answer(&servers, a, &mut r),
                other => w.write(other),
            }
        }
        if exit {
            break;
        }
    }
    drop(subs);
    Ok(())
}

#[cfg(test)]
mod tests {
    #[test]
    fn chosen_by_rmw_implementation() {
        assert!(super::chosen(Some("rmw_zenoh_cpp")));
        assert!(!super::chosen(Some("rmw_fastrtps_cpp")));
        assert!(!super::chosen(Some("")));
        assert!(!super::chosen(None));
    }
}
