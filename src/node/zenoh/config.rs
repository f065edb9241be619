//! The Zenoh session configuration, as rmw_zenoh makes it (ros2/rmw_zenoh,
//! `rmw_zenoh_cpp/src/detail/zenoh_config.cpp` and `config/DEFAULT_RMW_ZENOH_SESSION_CONFIG.json5`):
//!
//! 1. the file named by `ZENOH_SESSION_CONFIG_URI` (json5), or rmw_zenoh's defaults: peer
//!    mode, connect to the router at `tcp/localhost:7447`, listen on `tcp/localhost:0`
//!    (loopback, a port of the system's choice), multicast scouting off, gossip scouting on
//!    (the router tells peers about each other), timestamps on (the publication cache of
//!    transient-local topics needs them);
//! 2. `ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST` (or `ROS_LOCALHOST_ONLY=1` with the range
//!    unset): rmw_zenoh reads neither variable, its defaults are loopback already; so that a
//!    config file with multicast scouting cannot reach past the host, multicast scouting is
//!    turned off (discovery then goes only through the configured endpoints);
//! 3. `ZENOH_CONFIG_OVERRIDE`: `key=value` pairs separated by `;`, each value json5, applied
//!    last (they win); a pair that is not `key=value` or that zenoh refuses is ignored with
//!    a warning, as rmw_zenoh does.

/// rmw_zenoh's default session configuration, reduced to the keys it sets differently from
/// zenoh's own defaults.
pub const DEFAULT_SESSION_CONFIG: &str = r#"{
  mode: "peer",
  connect: { endpoints: ["tcp/localhost:7447"] },
  listen: { endpoints: ["tcp/localhost:0"] },
  scouting: { multicast: { enabled: false }, gossip: { enabled: true } },
  timestamping: { enabled: { router: true, peer: true, client: true } },
}"#;

/// The session configuration and what the node says about it.
pub struct SessionConfig {
    pub config: zenoh::Config,
    /// `ZENOH_SESSION_CONFIG_URI`'s file, if one was read.
    pub file: Option<String>,
    /// The override pairs applied.
    pub overrides: Vec<String>,
    /// Override pairs ignored, with the reason (logged as warnings).
    pub warnings: Vec<String>,
    pub localhost_only: bool,
}

/// Why the session cannot be configured.
#[derive(Debug, thiserror::Error)]
pub enum ConfigError {
    #[error("ZENOH_SESSION_CONFIG_URI={uri}: {detail}")]
    File { uri: String, detail: String },
    #[error("Zenoh session configuration: {0}")]
    Invalid(String),
}

/// The configuration from the values of `ZENOH_SESSION_CONFIG_URI`, `ZENOH_CONFIG_OVERRIDE`
/// and the localhost-only choice (see the module's rules).
pub fn session_config(
    uri: Option<&str>,
    overrides: Option<&str>,
    localhost_only: bool,
) -> Result<SessionConfig, ConfigError> {
    let uri = uri.map(str::trim).filter(|u| !u.is_empty());
    let mut config = match uri {
        Some(u) => zenoh::Config::from_file(u).map_err(|e| ConfigError::File {
            uri: u.to_string(),
            detail: e.to_string(),
        })?,
        None => zenoh::Config::from_json5(DEFAULT_SESSION_CONFIG).map_err(|e| ConfigError::Invalid(e.to_string()))?,
    };
    if localhost_only {
        config
            .insert_json5("scouting/multicast/enabled", "false")
            .map_err(|e| ConfigError::Invalid(e.to_string()))?;
    }
    let mut applied = Vec::new();
    let mut warnings = Vec::new();
    for pair in overrides
        .unwrap_or("")
        .split(';')
        .map(str::trim)
        .filter(|p| !p.is_empty())
    {
        match pair.split_once('=') {
            Some((k, v)) => match config.insert_json5(k.trim(), v.trim()) {
                Ok(()) => applied.push(pair.to_string()),
                Err(e) => warnings.push(format!("ZENOH_CONFIG_OVERRIDE: ignored '{pair}': {e}")),
            },
            None => warnings.push(format!("ZENOH_CONFIG_OVERRIDE: ignored '{pair}' (not key=value)")),
        }
    }
    Ok(SessionConfig {
        config,
        file: uri.map(str::to_string),
        overrides: applied,
        warnings,
        localhost_only,
    })
}

impl SessionConfig {
    /// `mode`, `connect/endpoints` and `listen/endpoints` as the configuration has them
    /// (JSON text), for the start-up log line.
    pub fn endpoints(&self) -> (String, String, String) {
        let get = |k: &str| self.config.get_json(k).unwrap_or_else(|_| "?".into());
        (
            get("mode").trim_matches('"').to_string(),
            get("connect/endpoints"),
            get("listen/endpoints"),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_rmw_zenohs() {
        let c = session_config(None, None, false).unwrap();
        let (mode, connect, listen) = c.endpoints();
        assert_eq!(mode, "peer");
        assert_eq!(connect, r#"["tcp/localhost:7447"]"#);
        assert_eq!(listen, r#"["tcp/localhost:0"]"#);
        assert_eq!(c.config.get_json("scouting/multicast/enabled").unwrap(), "false");
        assert!(c.file.is_none() && c.overrides.is_empty() && c.warnings.is_empty());
    }

    #[test]
    fn a_file_then_localhost_then_overrides() {
        let dir = std::env::temp_dir().join(format!("flz-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let f = dir.join("s.json5");
        std::fs::write(
            &f,
            r#"{ mode: "client", connect: { endpoints: ["tcp/127.0.0.1:7500"] }, scouting: { multicast: { enabled: true } } }"#,
        )
        .unwrap();
        let c = session_config(
            f.to_str(),
            Some(r#"connect/endpoints=["tcp/127.0.0.1:7601"]; nonsense ;no/such/key=1"#),
            true,
        )
        .unwrap();
        let (mode, connect, _) = c.endpoints();
        assert_eq!(mode, "client", "from the file");
        assert_eq!(connect, r#"["tcp/127.0.0.1:7601"]"#, "the override wins");
        assert_eq!(
            c.config.get_json("scouting/multicast/enabled").unwrap(),
            "false",
            "localhost only"
        );
        assert_eq!(c.overrides.len(), 1);
        assert_eq!(c.warnings.len(), 2, "{:?}", c.warnings);
        // an override may turn multicast back on (it is applied last, as rmw_zenoh does)
        let c = session_config(None, Some("scouting/multicast/enabled=true"), true).unwrap();
        assert_eq!(c.config.get_json("scouting/multicast/enabled").unwrap(), "true");
        let e = session_config(Some("/no/such/file.json5"), None, false).err().unwrap();
        assert!(
            e.to_string().contains("ZENOH_SESSION_CONFIG_URI=/no/such/file.json5"),
            "{e}"
        );
        let _ = std::fs::remove_dir_all(&dir);
    }
}
