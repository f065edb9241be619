//! Console lines as rcutils writes them: `[INFO] [1734220000.123456789] [flipper_lift]: ...`
//! by default, `RCUTILS_CONSOLE_OUTPUT_FORMAT` with rcutils' tokens otherwise, filtered by
//! `--ros-args --log-level LEVEL` and `--log-level NAME:=LEVEL`.
//!
//! The logger name is the node's as rcl makes it: the namespace without its leading slash,
//! slashes turned into dots, then the node name (`/port/flipper_lift` logs as
//! `port.flipper_lift`). A `NAME:=LEVEL` rule applies to that logger and, as rcutils'
//! hierarchy does, to its descendants (`port:=warn` covers `port.flipper_lift`); the most
//! specific rule wins, then the plain `--log-level LEVEL`, then INFO. The time is the
//! system time, as rcutils uses for the console even under sim time.

use super::error::NodeError;

/// rcutils' default `RCUTILS_CONSOLE_OUTPUT_FORMAT`.
pub const DEFAULT_FORMAT: &str = "[{severity}] [{time}] [{name}]: {message}";

/// A log severity, in rcutils' order.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Severity {
    Debug,
    Info,
    Warn,
    Error,
    Fatal,
}

impl Severity {
    /// As `{severity}` prints it.
    pub fn as_str(self) -> &'static str {
        match self {
            Severity::Debug => "DEBUG",
            Severity::Info => "INFO",
            Severity::Warn => "WARN",
            Severity::Error => "ERROR",
            Severity::Fatal => "FATAL",
        }
    }

    /// A `--log-level` value (any case, as rcutils_logging_severity_level_from_string).
    pub fn parse(s: &str) -> Result<Self, NodeError> {
        Ok(match s.trim().to_ascii_lowercase().as_str() {
            "debug" => Severity::Debug,
            "info" => Severity::Info,
            "warn" | "warning" => Severity::Warn,
            "error" => Severity::Error,
            "fatal" => Severity::Fatal,
            _ => {
                return Err(NodeError::LogLevel(format!(
                    "--log-level {s}: not a log level (debug, info, warn, error, fatal)"
                )))
            }
        })
    }
}

/// The rcl logger name of node `fqn` (`/port/flipper_lift` -> `port.flipper_lift`).
pub fn logger_name(fqn: &str) -> String {
    fqn.trim_start_matches('/').replace('/', ".")
}

/// The console of one node.
#[derive(Debug, Clone, PartialEq)]
pub struct Console {
    name: String,
    format: String,
    threshold: Severity,
}

impl Console {
    /// For node `fqn`, with the `--log-level` values in command-line order and the value of
    /// `RCUTILS_CONSOLE_OUTPUT_FORMAT` (unset or empty: the default).
    pub fn new(fqn: &str, log_levels: &[String], format: Option<&str>) -> Result<Self, NodeError> {
        let name = logger_name(fqn);
        let mut default = Severity::Info;
        // (rule's name length, level) of the most specific rule covering this logger
        let mut best: Option<(usize, Severity)> = None;
        for l in log_levels {
            match l.split_once(":=") {
                Some((logger, level)) => {
                    let (logger, level) = (logger.trim(), Severity::parse(level)?);
                    let covers = name == logger || name.starts_with(&format!("{logger}."));
                    if covers && best.is_none_or(|(n, _)| logger.len() >= n) {
                        best = Some((logger.len(), level));
                    }
                }
                None => default = Severity::parse(l)?,
            }
        }
        Ok(Console {
            name,
            format: format.filter(|f| !f.is_empty()).unwrap_or(DEFAULT_FORMAT).to_string(),
            threshold: best.map_or(default, |(_, s)| s),
        })
    }

    /// The logger name.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// Whether a message of severity `s` is logged.
    pub fn enabled(&self, s: Severity) -> bool {
        s >= self.threshold
    }

    /// The console line (without the newline) of a message logged at `time_ns` (system
    /// time) from `function`, `file`, `line`.
    pub fn line(&self, s: Severity, time_ns: i64, message: &str, function: &str, file: &str, line: u32) -> String {
        let mut out = String::with_capacity(self.format.len() + message.len() + 32);
        let mut rest = self.format.as_str();
        while let Some(open) = rest.find('{') {
            out.push_str(&rest[..open]);
            let after = &rest[open..];
            let Some(close) = after.find('}') else {
                rest = after;
                break;
            };
            let token = &after[1..close];
            let value = match token {
                "severity" => s.as_str().to_string(),
                "name" => self.name.clone(),
                "message" => message.to_string(),
                "function_name" => function.to_string(),
                "file_name" => file.to_string(),
                "line_number" => line.to_string(),
                "time" => format!(
                    "{}.{:09}",
                    time_ns.div_euclid(1_000_000_000),
                    time_ns.rem_euclid(1_000_000_000)
                ),
                "time_as_nanoseconds" => time_ns.to_string(),
                // not a token: copied as it is
                _ => after[..=close].to_string(),
            };
            out.push_str(&value);
            rest = &after[close + 1..];
        }
        out.push_str(rest);
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn levels(v: &[&str]) -> Vec<String> {
        v.iter().map(|s| s.to_string()).collect()
    }

    #[test]
    fn default_form_as_rcutils() {
        let c = Console::new("/flipper_lift", &[], None).unwrap();
        let l = c.line(Severity::Info, 1_734_220_000_123_456_789, "hello", "f", "x.rs", 3);
        assert_eq!(l, "[INFO] [1734220000.123456789] [flipper_lift]: hello");
        // leading zeros of the nanoseconds kept
        let c = Console::new("/port/flipper_lift", &[], Some("")).unwrap();
        let l = c.line(Severity::Warn, 5_000_000_007, "m", "f", "x.rs", 3);
        assert_eq!(l, "[WARN] [5.000000007] [port.flipper_lift]: m");
    }

    #[test]
    fn every_token() {
        let f = "{severity}|{name}|{time_as_nanoseconds}|{file_name}:{line_number}|{function_name}|{message}|{nope}|{";
        let c = Console::new("/a/b/fin", &[], Some(f)).unwrap();
        let l = c.line(Severity::Error, 42, "msg", "flipper_lift::node", "src/node/mod.rs", 7);
        assert_eq!(l, "ERROR|a.b.fin|42|src/node/mod.rs:7|flipper_lift::node|msg|{nope}|{");
    }

    #[test]
    fn levels_plain_and_by_logger() {
        let on = |fqn: &str, v: &[&str], s| Console::new(fqn, &levels(v), None).unwrap().enabled(s);
        assert!(on("/flipper_lift", &[], Severity::Info));
        assert!(!on("/flipper_lift", &[], Severity::Debug));
        assert!(!on("/flipper_lift", &["WARN"], Severity::Info));
        assert!(on("/flipper_lift", &["debug"], Severity::Debug));
        // a rule for this logger or an ancestor beats the plain level; others are ignored
        assert!(!on(
            "/port/flipper_lift",
            &["debug", "port.flipper_lift:=error"],
            Severity::Warn
        ));
        assert!(!on("/port/flipper_lift", &["port:=warn"], Severity::Info));
        assert!(on(
            "/port/flipper_lift",
            &["port:=warn", "port.flipper_lift:=info"],
            Severity::Info
        ));
        assert!(on(
            "/port/flipper_lift",
            &["starboard.flipper_lift:=error"],
            Severity::Info
        ));
        assert!(on("/port/flipper_lift", &["port.flipper:=error"], Severity::Info));
        assert!(Console::new("/flipper_lift", &levels(&["loud"]), None).is_err());
        assert!(Console::new("/flipper_lift", &levels(&["x:=loud"]), None).is_err());
    }
}
