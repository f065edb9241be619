//! The node's ROS time: the system clock, or the last `/clock` message when
//! `use_sim_time` is true (zero until the first one arrives, as in rclcpp).

use serde::{Deserialize, Serialize};

/// `rosgraph_msgs/msg/Clock`.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct ClockMsg {
    pub clock: crate::msgs::Time,
}

/// ROS time source.
#[derive(Debug, Clone, Default)]
pub struct Clock {
    use_sim_time: bool,
    sim_ns: i64,
}

impl Clock {
    pub fn new(use_sim_time: bool) -> Self {
        Clock {
            use_sim_time,
            sim_ns: 0,
        }
    }
    pub fn use_sim_time(&self) -> bool {
        self.use_sim_time
    }
    pub fn set_use_sim_time(&mut self, on: bool) {
        self.use_sim_time = on;
    }
    /// A `/clock` message (kept even when sim time is off, as rclcpp does).
    pub fn on_clock(&mut self, ns: i64) {
        self.sim_ns = ns;
    }
    /// Now, ns since the epoch of the clock in use.
    pub fn now(&self) -> i64 {
        if self.use_sim_time {
            self.sim_ns
        } else {
            system_now()
        }
    }
}

/// System time, ns since the Unix epoch.
pub fn system_now() -> i64 {
    std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map(|d| d.as_nanos() as i64)
        .unwrap_or(0)
}

#[cfg(test)]
mod tests {
    use super::*;
    #[test]
    fn sim_time_follows_clock_messages() {
        let mut c = Clock::new(true);
        assert_eq!(c.now(), 0);
        c.on_clock(5_000_000_000);
        assert_eq!(c.now(), 5_000_000_000);
        c.set_use_sim_time(false);
        assert!(c.now() > 1_000_000_000_000_000_000);
    }
}
