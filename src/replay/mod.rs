//! Replay of recorded rosbag2 runs through [`crate::cycle`], with the bag's time as the
//! clock: the predictions equal what the live node would have published for the same
//! samples at the same times (one implementation, [`driver::Driver`] over
//! [`crate::cycle::Cycle`]).
//!
//! - [`bag_read`]: rosbag2 input (MCAP and SQLite, directories and bare files).
//! - [`bag_write`]: rosbag2 output (an MCAP file and metadata.yaml, written under a
//!   temporary name and renamed when complete).
//! - [`driver`]: the cycle driven by bag time (on_input and timer modes).
//! - [`cdr`]: CDR payloads through `cdr_encoding`, the node's encoder.
//! - [`summary`]: the closing summary and the progress bar.
//! - [`type_hash`]: REP-2011 type hashes (RIHS01) for the metadata.
//!
//! User documentation: the README, section "Replaying recorded runs".

pub mod bag_read;
pub mod bag_write;
pub mod batch;
pub mod cdr;
pub mod driver;
pub mod error;
pub mod schema;
pub mod summary;
pub mod type_hash;

pub use error::ReplayError;

use crate::cycle::{CycleConfig, Input};
use crate::model::Model;
use crate::msgs::{type_names, Float64};
use bag_read::BagReader;
use bag_write::{BagWriter, ChunkCompression, OutputTopic};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};

/// Command-line arguments of `flipper_lift replay`.
#[derive(clap::Args, Debug, Clone)]
pub struct ReplayArgs {
    /// Input rosbag2 directory (metadata.yaml + .mcap or .db3 files), or a bare .mcap / .db3 file.
    pub input: PathBuf,
    /// Output rosbag2 directory (MCAP); default `<input stem>_lift` next to the input.
    #[arg(short = 'o', long = "output")]
    pub output: Option<PathBuf>,
    /// Params file (ROS 2 layout, node /flipper_lift); default params/humpback_flipper.yaml.
    #[arg(long = "params")]
    pub params: Option<PathBuf>,
    /// Override one parameter (model or cycle), e.g. --set bumps.amplitude=0 --set cycle.mode=timer.
    #[arg(long = "set", value_name = "NAME=VALUE")]
    pub set: Vec<String>,
    /// Topic of the flow speed (std_msgs/msg/Float64).
    #[arg(long = "speed-topic", default_value = "/flow_speed")]
    pub speed_topic: String,
    /// Topic of the angle of attack (std_msgs/msg/Float64).
    #[arg(long = "aoa-topic", default_value = "/angle_of_attack")]
    pub aoa_topic: String,
    /// Topic the predictions are written on.
    #[arg(long = "output-topic", default_value = "/lift_prediction")]
    pub output_topic: String,
    /// Also write one CSV row per prediction to FILE.
    #[arg(long = "csv", value_name = "FILE")]
    pub csv: Option<PathBuf>,
    /// Do not copy the input topics into the output bag.
    #[arg(long = "no-inputs")]
    pub no_inputs: bool,
    /// Compression of the output MCAP's chunks (any of them: the same bytes on every run).
    #[arg(long = "compression", value_enum, default_value_t = ChunkCompression::None)]
    pub compression: ChunkCompression,
    /// Replace an existing OUTPUT (and --csv FILE).
    #[arg(long = "force")]
    pub force: bool,
    /// No progress bar and no summary.
    #[arg(short = 'q', long = "quiet")]
    pub quiet: bool,
    /// Threads that evaluate predictions (0 = one per core). The output is the same for
    /// every value.
    #[arg(long = "threads", default_value_t = 0)]
    pub threads: usize,
}

impl ReplayArgs {
    /// Arguments for replaying `input` with every option at its default.
    pub fn new(input: impl Into<PathBuf>) -> Self {
        ReplayArgs {
            input: input.into(),
            output: None,
            params: None,
            set: Vec::new(),
            speed_topic: "/flow_speed".into(),
            aoa_topic: "/angle_of_attack".into(),
            output_topic: "/lift_prediction".into(),
            csv: None,
            no_inputs: false,
            compression: ChunkCompression::None,
            force: false,
            quiet: false,
            threads: 0,
        }
    }

    /// The number of prediction threads to use: `--threads`, or one per core.
    pub fn threads(&self) -> usize {
        match self.threads {
            0 => std::thread::available_parallelism().map_or(1, |n| n.get()),
            n => n,
        }
    }
}

static INTERRUPTED: AtomicBool = AtomicBool::new(false);

fn install_interrupt_handler() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        for sig in [libc::SIGINT, libc::SIGTERM] {
            // SAFETY: the action only stores to an atomic, which is async-signal-safe.
            let _ = unsafe { signal_hook_registry::register(sig, || INTERRUPTED.store(true, Ordering::SeqCst)) };
        }
    });
}

/// Test hook (hidden, for tests/replay_errors.rs): with `FLIPPER_LIFT_TEST_STOP_AFTER=N`
/// the replay stops itself (SIGSTOP) after reading N input messages, so that a test can
/// interrupt it at a known point of the stream and then let it continue (SIGCONT).
fn test_stop_after() -> Option<u64> {
    std::env::var("FLIPPER_LIFT_TEST_STOP_AFTER").ok()?.parse().ok()
}

/// Runs `flipper_lift replay`.
pub fn run(args: ReplayArgs) -> Result<(), ReplayError> {
    install_interrupt_handler();
    let s = replay(&args)?;
    if !args.quiet {
        eprint!("{}", s.report());
    }
    Ok(())
}

/// The default output of `input`: `<input stem>_lift` next to it.
pub fn default_output(input: &Path) -> Result<PathBuf, ReplayError> {
    let abs;
    let p = if input.file_name().is_some() {
        input
    } else {
        abs = input.canonicalize().map_err(|err| ReplayError::Resolve {
            path: input.to_path_buf(),
            err,
        })?;
        &abs
    };
    let stem = if p.is_dir() { p.file_name() } else { p.file_stem() }
        .ok_or_else(|| ReplayError::input(p, "cannot derive an output name; give -o"))?;
    Ok(p.with_file_name(format!("{}_lift", stem.to_string_lossy())))
}

/// The model parameters and cycle configuration of a replay: the params file (default
/// `params/humpback_flipper.yaml`) and `--set` overrides, model and cycle names alike,
/// through the one loader ([`crate::cli::load_config`]).
pub fn load_config(
    params: Option<&Path>,
    sets: &[String],
) -> Result<(crate::model::ModelParams, CycleConfig), crate::params::ParamError> {
    let c = crate::cli::load_config(params, sets)?.config;
    Ok((c.model, c.cycle))
}

/// Checks that `topic` is in the bag as std_msgs/msg/Float64 in CDR.
fn check_input_topic(bag: &BagReader, topic: &str) -> Result<usize, ReplayError> {
    let i = bag.topic_index(topic).ok_or_else(|| ReplayError::MissingTopic {
        topic: topic.to_string(),
        path: bag.path.clone(),
        present: bag.topic_list(),
    })?;
    let t = &bag.topics[i];
    if t.type_name != type_names::FLOAT64 {
        return Err(ReplayError::WrongType {
            topic: topic.to_string(),
            path: t.file.clone(),
            found: if t.type_name.is_empty() {
                "(none)".into()
            } else {
                t.type_name.clone()
            },
            expected: type_names::FLOAT64.to_string(),
        });
    }
    if t.serialization_format != "cdr" {
        return Err(ReplayError::input(
            &t.file,
            format!(
                "topic '{topic}' is serialised as '{}', expected cdr",
                t.serialization_format
            ),
        ));
    }
    Ok(i)
}

/// Performs a replay; returns its summary. Writes nothing that looks finished unless the
/// whole replay succeeded.
pub fn replay(args: &ReplayArgs) -> Result<summary::Summary, ReplayError> {
    let wall = std::time::Instant::now();
    let output = match &args.output {
        Some(o) => o.clone(),
        None => default_output(&args.input)?,
    };
    if args.speed_topic == args.aoa_topic {
        return Err(ReplayError::Args(format!(
            "--speed-topic and --aoa-topic are both '{}'",
            args.speed_topic
        )));
    }
    if args.output_topic == args.speed_topic || args.output_topic == args.aoa_topic {
        return Err(ReplayError::Args(format!(
            "--output-topic '{}' is one of the input topics",
            args.output_topic
        )));
    }
    if !args.force {
        for p in std::iter::once(&output).chain(args.csv.iter()) {
            if p.exists() {
                return Err(ReplayError::input(p, "already exists (use --force to replace it)"));
            }
        }
    }
    if let (Ok(a), Ok(b)) = (args.input.canonicalize(), output.canonicalize()) {
        if a == b || a.starts_with(&b) {
            return Err(ReplayError::input(&output, "the output would replace the input"));
        }
    }
    let loaded = if args.quiet {
        crate::cli::load_config(args.params.as_deref(), &args.set)?
    } else {
        crate::cli::load_config_noting(args.params.as_deref(), &args.set)?
    };
    let (mp, cycle_config) = (loaded.config.model, loaded.config.cycle);
    // the node's speed-table cache (model_cache.*): a cached table evaluates bit for bit as
    // a fresh one (tests/model_cache.rs), so the output does not depend on it
    let cache = loaded.config.model_cache.cache();
    // built by the first pass once the input topics are checked
    let mut model = ModelSlot {
        cache: cache.as_ref(),
        model: None,
    };
    // MCAP files found out of log-time order within the file are read whole and sorted, in
    // a second attempt (the first one's output is removed)
    let mut sort_in_memory = Vec::new();
    loop {
        match replay_pass(args, &output, (&mp, &mut model), &cycle_config, &sort_in_memory) {
            Err(ReplayError::Unordered { path }) => {
                let bag_files = BagReader::open(&args.input, &[], &[])?.files;
                match bag_files.iter().position(|f| *f == path) {
                    Some(i) if !sort_in_memory.contains(&i) => sort_in_memory.push(i),
                    _ => return Err(ReplayError::Unordered { path }),
                }
            }
            Err(e) => return Err(e),
            Ok((mut stats, out, csv)) => {
                stats.finish(out.message_count(), wall.elapsed());
                out.finish()?;
                if let Some(c) = csv {
                    c.finish()?;
                }
                return Ok(stats);
            }
        }
    }
}

/// The replay's model, built (or read from the cache) once by the first pass.
struct ModelSlot<'c> {
    cache: Option<&'c crate::cache::TableCache>,
    model: Option<Model>,
}

/// One pass over the input: the whole output written but not yet finished (renamed).
fn replay_pass(
    args: &ReplayArgs,
    output: &Path,
    (params, slot): (&crate::model::ModelParams, &mut ModelSlot<'_>),
    cycle_config: &CycleConfig,
    sort_in_memory: &[usize],
) -> Result<(summary::Summary, BagWriter, Option<summary::CsvWriter>), ReplayError> {
    let t_open = std::time::Instant::now();
    let mut bag = BagReader::open(&args.input, &[&args.speed_topic, &args.aoa_topic], sort_in_memory)?;
    let speed = check_input_topic(&bag, &args.speed_topic)?;
    let aoa = check_input_topic(&bag, &args.aoa_topic)?;
    let open_s = t_open.elapsed();
    let t_model = std::time::Instant::now();
    let model: &Model = match &mut slot.model {
        Some(m) => m,
        m @ None => {
            let (built, report) = crate::cache::build(slot.cache, params).map_err(ReplayError::Build)?;
            if !args.quiet {
                for w in report.iter().flat_map(|r| r.warnings()) {
                    eprintln!("flipper_lift: warning: {w}");
                }
            }
            m.insert(built)
        }
    };
    let model_s = t_model.elapsed();

    let mut out = BagWriter::create(output, args.force, args.compression)?;
    let pred_topic = out.add_topic(OutputTopic {
        name: args.output_topic.clone(),
        type_name: type_names::LIFT_PREDICTION.to_string(),
        schema_encoding: "ros2msg".into(),
        schema: schema::lift_prediction_schema().into_bytes(),
        offered_qos_profiles: bag_write::PREDICTION_QOS.to_string(),
        type_description_hash: type_hash::lift_prediction(),
    })?;
    // input topic index -> output topic index
    let mut pass = [None, None];
    if !args.no_inputs {
        for (k, &i) in [speed, aoa].iter().enumerate() {
            let t = &bag.topics[i];
            let (enc, data) = match &t.schema {
                Some(s) if !s.encoding.is_empty() => (s.encoding.clone(), s.data.clone()),
                _ => ("ros2msg".to_string(), schema::FLOAT64_MSG.as_bytes().to_vec()),
            };
            pass[k] = Some(out.add_topic(OutputTopic {
                name: t.name.clone(),
                type_name: t.type_name.clone(),
                schema_encoding: enc,
                schema: data,
                offered_qos_profiles: t.offered_qos_profiles.clone(),
                type_description_hash: t.type_description_hash.clone(),
            })?);
        }
    }
    let csv = match &args.csv {
        Some(p) => Some(summary::CsvWriter::create(p, args.force)?),
        None => None,
    };

    let mut sink = Sink {
        out,
        csv,
        stats: summary::Summary::new(&bag.path, bag.files.len(), output, &args.output_topic),
        pred_topic,
        seq: 0,
    };
    let progress = summary::progress_bar(bag.expected_messages, args.quiet);
    let files = bag.files.clone();
    let names = [bag.topics[speed].name.clone(), bag.topics[aoa].name.clone()];
    let mut driver = driver::Driver::new(model, cycle_config.clone());
    let threads = args.threads();
    let out_dir = sink.out.final_dir().to_path_buf();
    let mut counts = [0u64; 2];
    let mut n = 0u64;
    let stop_after = test_stop_after();
    std::thread::scope(|scope| -> Result<(), ReplayError> {
        let mut pipe = batch::Pipeline::new(scope, (model, &cycle_config.frame_id), threads, &out_dir)?;
        let mut batch = batch::Batch::default();
        batch.keep_messages = sink.csv.is_some();
        while let Some(m) = bag.next_message()? {
            if stop_after == Some(n) {
                // SAFETY: raise has no memory-safety preconditions.
                unsafe { libc::raise(libc::SIGSTOP) };
            }
            if INTERRUPTED.load(Ordering::Relaxed) {
                // the partial output goes when `sink` is dropped
                let path = sink.out.partial_dir().to_path_buf();
                return Err(ReplayError::Interrupted { path });
            }
            if n.is_multiple_of(8192) {
                progress.set_position(n);
            }
            n += 1;
            let (k, input) = if m.topic == speed {
                (0, Input::FlowSpeed)
            } else if m.topic == aoa {
                (1, Input::AngleOfAttack)
            } else {
                continue;
            };
            counts[k] += 1;
            sink.stats.input(m.log_time);
            let value = cdr::decode::<Float64>(m.data)
                .map_err(|e| ReplayError::BadMessage {
                    path: files[m.file].clone(),
                    topic: names[k].clone(),
                    index: counts[k] - 1,
                    time: m.log_time,
                    problem: e.to_string(),
                })?
                .data;
            let t = i64::try_from(m.log_time).map_err(|_| {
                ReplayError::input(
                    &files[m.file],
                    format!("log time {} ns is beyond the year 2262", m.log_time),
                )
            })?;
            let Ok(()) = driver.advance_to_pending(t, &mut batch.predictions());
            if let Some(o) = pass[k] {
                batch.input(o, m.log_time, m.publish_time, m.sequence, m.data);
            }
            let Ok(()) = driver.sample_pending(input, value, t, &mut batch.predictions());
            batch.messages += 1;
            if batch.messages >= batch::MESSAGES {
                pipe.submit(&mut batch, |o| sink.write(o))?;
            }
        }
        let Ok(()) = driver.finish_pending(&mut batch.predictions());
        pipe.finish(&mut batch, |o| sink.write(o))?;
        Ok(())
    })?;
    progress.finish_and_clear();
    if INTERRUPTED.load(Ordering::SeqCst) {
        let partial = sink.out.partial_dir().to_path_buf();
        drop(sink);
        return Err(ReplayError::Interrupted { path: partial });
    }
    let Sink {
        out, csv, mut stats, ..
    } = sink;
    stats.phases = Some((open_s, model_s));
    Ok((stats, out, csv))
}

/// Where predictions go: the output bag, the CSV file, the summary.
struct Sink {
    out: BagWriter,
    csv: Option<summary::CsvWriter>,
    stats: summary::Summary,
    pred_topic: usize,
    seq: u32,
}

impl Sink {
    fn write(&mut self, o: batch::Out<'_>) -> Result<(), ReplayError> {
        match o {
            batch::Out::Input {
                topic,
                log_time,
                publish_time,
                sequence,
                bytes,
            } => self.out.write(topic, log_time, publish_time, sequence, bytes),
            batch::Out::Prediction {
                t,
                status,
                stall_fraction,
                message,
                bytes,
            } => {
                let time = t as u64;
                self.seq = self.seq.wrapping_add(1);
                self.out.write(self.pred_topic, time, time, self.seq, bytes)?;
                if let (Some(c), Some(m)) = (self.csv.as_mut(), message) {
                    c.row(t, m)?;
                }
                self.stats.prediction(t, status, stall_fraction);
                Ok(())
            }
        }
    }
}
