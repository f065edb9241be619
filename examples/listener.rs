//! A minimal ros2-client subscriber of flipper_lift's predictions: the QoS a controller
//! should use and the fields it reads. Start the node, then
//!
//! ```bash
//! cargo run --release --example listener -- [TOPIC] [COUNT]
//! ```
//!
//! TOPIC defaults to `/lift_prediction`; COUNT (default: run until Ctrl-C) stops after that
//! many predictions. Honours `ROS_DOMAIN_ID` and `ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST` /
//! `ROS_LOCALHOST_ONLY=1` (RustDDS on 127.0.0.1 only), like the node.

use flipper_lift::msgs::LiftPrediction;
use ros2_client::qos::{Durability, History, Reliability, WhenFull};
// ros2-client is built with both backends: the DDS entities are under `dds`
use ros2_client::dds::Context;
use ros2_client::{MessageTypeName, Name, NodeName, NodeOptions, QosProfile};
use std::time::{Duration, Instant};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let topic = args.first().cloned().unwrap_or_else(|| "/lift_prediction".into());
    let count: Option<usize> = args.get(1).map(|c| c.parse()).transpose()?;

    let domain: u16 = std::env::var("ROS_DOMAIN_ID")
        .ok()
        .and_then(|d| d.parse().ok())
        .unwrap_or(0);
    let localhost = std::env::var("ROS_AUTOMATIC_DISCOVERY_RANGE").is_ok_and(|v| v.eq_ignore_ascii_case("localhost"))
        || std::env::var("ROS_LOCALHOST_ONLY").is_ok_and(|v| v == "1");
    let mut dp = rustdds::DomainParticipantBuilder::new(domain);
    if localhost {
        dp = dp.with_only_networks([std::net::Ipv4Addr::LOCALHOST]);
    }
    let context = Context::from_domain_participant(dp.build()?)?;
    let mut node = context.new_node(
        NodeName::new("/", "lift_listener")?,
        NodeOptions::new().enable_rosout(false).start_parameter_services(false),
    )?;
    // lift_prediction is published reliable, volatile, keep-last output.depth (10): a reliable
    // reader matches it (ros2-client's default subscription QoS, best effort depth 1, would
    // drop predictions a controller may need).
    let qos = QosProfile::subscription_default()
        .reliability(Reliability::Reliable {
            when_full: WhenFull::Wait(Duration::from_millis(100)),
        })
        .durability(Durability::Volatile)
        .history(History::KeepLast { depth: 10 });
    let t = node.create_topic(
        &Name::parse(&topic)?,
        MessageTypeName::new("flipper_lift_msgs", "LiftPrediction"),
        &qos,
    )?;
    let sub = node.create_subscription::<LiftPrediction>(&t, Some(qos))?;
    let mut seen = 0usize;
    let t0 = Instant::now();
    loop {
        match sub.take() {
            Ok(Some((p, _))) => {
                println!(
                    "lift {:.3} N  C_L {:.4}  stall margin {:.3} deg  status {} {}",
                    p.lift,
                    p.lift_coefficient,
                    p.stall_margin.to_degrees(),
                    p.status,
                    p.status_text
                );
                seen += 1;
                if count.is_some_and(|c| seen >= c) {
                    return Ok(());
                }
            }
            Ok(None) => std::thread::sleep(Duration::from_millis(2)),
            Err(e) => eprintln!("listener: bad sample: {e:?}"),
        }
        // bounded when a count is given: never waits forever in a test
        if count.is_some() && t0.elapsed() > Duration::from_secs(60) {
            return Err(format!("only {seen} predictions within 60 s").into());
        }
    }
}
