//! The closing summary of a replay, the progress bar, and the `--csv` writer.
//!
//! Time stalled: the bag time during which the latest prediction had a stall fraction
//! above zero (each prediction holds until the next one; the last holds until the last
//! input message). Largest stall fraction: the maximum over all predictions.

use super::error::ReplayError;
use crate::msgs::LiftPrediction;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::fs::File;
use std::io::{BufWriter, IsTerminal, Write};
use std::path::{Path, PathBuf};
use std::time::Duration;

/// What a replay did.
#[derive(Debug, Clone, Default)]
pub struct Summary {
    pub input: PathBuf,
    pub output: PathBuf,
    pub output_topic: String,
    pub files: usize,
    /// Input messages read on the two input topics.
    pub messages_read: u64,
    /// Messages written to the output bag (predictions and passed-through inputs).
    pub messages_written: u64,
    pub predictions: u64,
    /// Predictions per status value (index = status).
    pub by_status: [u64; 5],
    /// First and last input log time, ns.
    pub span: Option<(u64, u64)>,
    /// Bag time with a stall fraction above zero, s.
    pub time_stalled: f64,
    /// Largest stall fraction and the bag time (ns) of its prediction.
    pub largest_stall: Option<(f64, i64)>,
    /// Wall-clock time of the replay.
    pub wall: Duration,
    /// Wall-clock time of opening the input (its topics) and of building the model.
    pub phases: Option<(Duration, Duration)>,
    last: Option<(i64, f64)>,
}

impl Summary {
    pub(crate) fn new(input: &Path, files: usize, output: &Path, output_topic: &str) -> Self {
        Summary {
            input: input.to_path_buf(),
            output: output.to_path_buf(),
            output_topic: output_topic.to_string(),
            files,
            ..Default::default()
        }
    }

    /// One input message read (in log-time order).
    pub(crate) fn input(&mut self, log_time: u64) {
        self.messages_read += 1;
        self.span = Some(match self.span {
            None => (log_time, log_time),
            Some((a, _)) => (a, log_time),
        });
    }

    /// A prediction made at `t` (ns) with this status and stall fraction.
    pub(crate) fn prediction(&mut self, t: i64, status: u8, stall_fraction: f64) {
        self.predictions += 1;
        if let Some(c) = self.by_status.get_mut(status as usize) {
            *c += 1;
        }
        if let Some((t0, f)) = self.last {
            if f > 0.0 {
                self.time_stalled += (t - t0) as f64 * 1e-9;
            }
        }
        self.last = Some((t, stall_fraction));
        if self.largest_stall.is_none_or(|(m, _)| stall_fraction > m) {
            self.largest_stall = Some((stall_fraction, t));
        }
    }

    pub(crate) fn finish(&mut self, written: u64, wall: Duration) {
        if let (Some((t0, f)), Some((_, end))) = (self.last, self.span) {
            if f > 0.0 && end as i64 > t0 {
                self.time_stalled += (end as i64 - t0) as f64 * 1e-9;
            }
        }
        self.last = None;
        self.messages_written = written;
        self.wall = wall;
    }

    /// Bag time covered by the input, s.
    pub fn span_seconds(&self) -> f64 {
        self.span.map(|(a, b)| (b - a) as f64 * 1e-9).unwrap_or(0.0)
    }

    /// The summary as printed on stderr.
    pub fn report(&self) -> String {
        let span = self.span_seconds();
        let names = ["ok", "stale", "below speed floor", "outside range", "invalid"];
        let statuses: Vec<String> = names
            .iter()
            .zip(self.by_status)
            .filter(|(_, n)| *n > 0)
            .map(|(name, n)| format!("{name} {n}"))
            .collect();
        let wall = self.wall.as_secs_f64();
        let rate = if wall > 0.0 {
            self.messages_read as f64 / wall
        } else {
            0.0
        };
        let mut s = format!(
            "replay: {} -> {}\n  read:    {} input messages from {} file(s)\n  wrote:   {} messages ({} predictions on {})\n  span:    {:.3} s of bag time\n",
            self.input.display(),
            self.output.display(),
            self.messages_read,
            self.files,
            self.messages_written,
            self.predictions,
            self.output_topic,
            span,
        );
        let pct = if span > 0.0 {
            100.0 * self.time_stalled / span
        } else {
            0.0
        };
        s.push_str(&format!(
            "  stalled: {:.3} s of bag time with stall fraction > 0 ({pct:.1} %)\n",
            self.time_stalled
        ));
        if let Some((f, t)) = self.largest_stall {
            let rel = self.span.map(|(a, _)| (t - a as i64) as f64 * 1e-9).unwrap_or(0.0);
            s.push_str(&format!(
                "  largest stall fraction: {f:.4} at {rel:.3} s into the bag\n"
            ));
        }
        if !statuses.is_empty() {
            s.push_str(&format!("  status:  {}\n", statuses.join(", ")));
        }
        s.push_str(&format!("  took:    {wall:.2} s ({:.0} input messages/s)", rate));
        if let Some((r, m)) = self.phases {
            s.push_str(&format!(
                ": opening {:.2} s, model build {:.2} s, reading, replay and writing {:.2} s",
                r.as_secs_f64(),
                m.as_secs_f64(),
                (wall - r.as_secs_f64() - m.as_secs_f64()).max(0.0)
            ));
        }
        s.push('\n');
        s
    }
}

/// A progress bar on stderr (of `len` messages when known), hidden when stderr is not a
/// terminal or with `quiet`.
pub fn progress_bar(len: Option<u64>, quiet: bool) -> ProgressBar {
    if quiet || !std::io::stderr().is_terminal() {
        return ProgressBar::hidden();
    }
    let pb = ProgressBar::with_draw_target(len, ProgressDrawTarget::stderr());
    let template = if len.is_some() {
        "replay {bar:40} {pos}/{len} messages ({per_sec}, {eta} left)"
    } else {
        "replay {spinner} {pos} messages ({per_sec})"
    };
    if let Ok(style) = ProgressStyle::with_template(template) {
        pb.set_style(style);
    }
    pb
}

/// The `--csv` file: written under a temporary name, renamed when complete.
pub struct CsvWriter {
    path: PathBuf,
    tmp: PathBuf,
    w: Option<BufWriter<File>>,
}

/// The CSV header line.
pub const CSV_HEADER: &str = "time_ns,stamp_ns,flow_speed,angle_of_attack,lift,lift_coefficient,stall_fraction,stall_margin,onset_margin,lift_slope,validity_number,drag,drag_coefficient,root_bending_moment,span_center_of_pressure,status,status_text";

impl CsvWriter {
    pub fn create(path: &Path, force: bool) -> Result<Self, ReplayError> {
        if path.exists() && !force {
            return Err(ReplayError::output(path, "already exists (use --force to replace it)"));
        }
        let tmp = super::bag_write::partial_path(path);
        let f = File::create(&tmp).map_err(|e| ReplayError::output(&tmp, e))?;
        let mut w = BufWriter::new(f);
        writeln!(w, "{CSV_HEADER}").map_err(|e| ReplayError::output(&tmp, e))?;
        Ok(CsvWriter {
            path: path.to_path_buf(),
            tmp,
            w: Some(w),
        })
    }

    /// One row: the time the prediction was made (ns), then the message's fields.
    pub fn row(&mut self, t: i64, p: &LiftPrediction) -> Result<(), ReplayError> {
        let tmp = self.tmp.clone();
        let Some(w) = self.w.as_mut() else {
            return Err(ReplayError::output(&tmp, "already finished"));
        };
        let text = p.status_text.replace('"', "\"\"");
        let mut row = format!("{t},{}", p.header.stamp.to_nanos());
        for (_, x) in p.numbers() {
            row.push_str(&format!(",{x}"));
        }
        writeln!(w, "{row},{},\"{text}\"", p.status).map_err(|e| ReplayError::output(&tmp, e))
    }

    /// Flushes and renames the file to its name.
    pub fn finish(mut self) -> Result<(), ReplayError> {
        let tmp = self.tmp.clone();
        if let Some(w) = self.w.take() {
            let f = w.into_inner().map_err(|e| ReplayError::output(&tmp, e.error()))?;
            f.sync_all().map_err(|e| ReplayError::output(&tmp, e))?;
        }
        std::fs::rename(&tmp, &self.path).map_err(|e| ReplayError::output(&self.path, e))?;
        Ok(())
    }
}

impl Drop for CsvWriter {
    fn drop(&mut self) {
        if self.w.take().is_some() {
            let _ = std::fs::remove_file(&self.tmp);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn csv_header_names_every_number_of_the_message_in_order() {
        let names: Vec<&str> = LiftPrediction::default().numbers().iter().map(|(n, _)| *n).collect();
        let want = format!("time_ns,stamp_ns,{},status,status_text", names.join(","));
        assert_eq!(CSV_HEADER, want);
    }
}
