//! `spatula serve`: the planner as a robot process over iceoryx2 (see `spatula_ipc::serve`).

use std::time::Duration;

use spatula_ipc::record::writer::{DomainFile, RecordConfig};
use spatula_ipc::serve::session::SessionConfig;
use spatula_ipc::serve::{serve, ServeConfig};

use crate::common_args::{positive, BusArgs, ProgramFiles};
use crate::{inputs, log, EXIT_BAD_INPUT, EXIT_NO, EXIT_OK};

fn defaults() -> SessionConfig {
    SessionConfig::default()
}

fn timeout_ms_default() -> u64 {
    defaults().planning_timeout.map_or(u64::MAX, |d| {
        u64::try_from(d.as_millis()).unwrap_or(u64::MAX)
    })
}

/// What `serve` was asked.
#[derive(Clone, Debug, PartialEq, clap::Args)]
pub struct ServeArgs {
    #[command(flatten)]
    pub files: ProgramFiles,
    #[command(flatten)]
    pub bus: BusArgs,
    /// Domain units per metre (100 for a domain in centimetres)
    #[arg(long, value_name = "U", value_parser = positive, allow_negative_numbers = true,
          default_value_t = defaults().units_per_metre)]
    pub units_per_metre: f64,
    /// How far (domain units, any corner) an object may be seen from where it is expected
    /// before the plan is redone, and beyond the edges of its support before the view is
    /// refused
    #[arg(long, value_name = "T", value_parser = clap::value_parser!(i64).range(0..), allow_negative_numbers = true,
          default_value_t = defaults().tolerance)]
    pub tolerance: i64,
    /// How many observations in a row must show a change before the plan is redone (1: the
    /// first; 2 rides out a single glitch of perception)
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(1..),
          default_value_t = defaults().confirmations)]
    pub confirm: u32,
    /// Time limit of one planning run, in milliseconds
    #[arg(long, value_name = "MS", default_value_t = timeout_ms_default())]
    pub timeout_ms: u64,
    /// Stop after this many milliseconds [default: until SIGINT/SIGTERM]
    #[arg(long, value_name = "MS")]
    pub run_ms: Option<u64>,
    /// When perception runs at start: how long the first plan waits, at most, for the
    /// observations it published before (handed over at once by a perception that listens for
    /// joiners)
    #[arg(long, value_name = "MS", default_value_t = history_wait_ms_default())]
    pub history_wait_ms: u64,
    /// The cap of every action's watchdog: an action started and not ended after this many
    /// milliseconds is taken as failed
    #[arg(long, value_name = "MS", value_parser = clap::value_parser!(u64).range(1..),
          default_value_t = action_timeout_ms_default())]
    pub action_timeout_ms: u64,
    /// Wall milliseconds per unit of plan time, as control executes it: each action's
    /// watchdog is then twice its scheduled duration plus a second (within
    /// --action-timeout-ms) [default: the cap alone]
    #[arg(long, value_name = "MS", value_parser = clap::value_parser!(u64).range(1..))]
    pub tick_ms: Option<u64>,
    /// Keep the planner's journal in this directory (`<robot>.journal`): what no peer can tell
    /// a restarted planner (the actions done, the goals, the plan and how far it got), written
    /// atomically after every change and taken over at start [default: no journal]
    #[arg(long, value_name = "DIR")]
    pub state: Option<std::path::PathBuf>,
    /// Record every input (accepted or refused), plan, status and step of the planner to this
    /// MCAP file, the domain files attached; `spatula replay` plays it back
    #[arg(long, value_name = "RUN.mcap")]
    pub record: Option<std::path::PathBuf>,
    /// With --record: finish a file past this many MiB and go on in the next (RUN.1.mcap,
    /// RUN.2.mcap, ...) [default: one file]
    #[arg(long, value_name = "N", requires = "record",
          value_parser = clap::value_parser!(u64).range(1..))]
    pub record_max_mib: Option<u64>,
    /// After each input, poll the inputs for up to this many microseconds before blocking
    /// again: an input that comes meanwhile is taken without a wake-up (0: never spin)
    #[arg(long, value_name = "N", default_value_t = 0)]
    pub spin_us: u64,
    /// Run the planning thread under SCHED_FIFO at this priority (1-99; needs CAP_SYS_NICE or
    /// an RLIMIT_RTPRIO of at least it): woken, it preempts the processes of the normal policy
    /// at once instead of waiting up to their time slice [default: the normal policy]
    #[arg(long, value_name = "PRIO", value_parser = clap::value_parser!(i32).range(1..=99))]
    pub fifo: Option<i32>,
    /// Pin the planning thread to this CPU [default: any CPU the process may use]
    #[arg(long, value_name = "N")]
    pub cpu: Option<usize>,
}

fn action_timeout_ms_default() -> u64 {
    u64::try_from(defaults().action_timeout.as_millis()).unwrap_or(u64::MAX)
}

fn history_wait_ms_default() -> u64 {
    u64::try_from(spatula_ipc::serve::DEFAULT_HISTORY_WAIT.as_millis()).unwrap_or(u64::MAX)
}

impl ServeArgs {
    /// The planner process' configuration.
    pub fn config(&self) -> ServeConfig {
        let mut c = ServeConfig::new(&self.bus.robot, &self.bus.prefix);
        c.session.units_per_metre = self.units_per_metre;
        c.session.tolerance = self.tolerance;
        c.session.confirmations = self.confirm;
        c.session.planning_timeout = Some(Duration::from_millis(self.timeout_ms));
        c.run_for = self.run_ms.map(Duration::from_millis);
        c.history_wait = Duration::from_millis(self.history_wait_ms);
        c.session.action_timeout = Duration::from_millis(self.action_timeout_ms);
        c.session.tick = self.tick_ms.map(Duration::from_millis);
        c.state_dir = self.state.clone();
        c.spin = Duration::from_micros(self.spin_us);
        c.sched = spatula_ipc::sched::Sched {
            fifo: self.fifo,
            cpu: self.cpu,
        };
        c
    }
}

/// What `--record` records, the domain files read to be attached.
fn record_config(path: &std::path::Path, args: &ServeArgs) -> Result<RecordConfig, String> {
    let files = args
        .files
        .iter()
        .map(|f| {
            std::fs::read(f)
                .map(|bytes| DomainFile {
                    name: f.clone(),
                    bytes,
                })
                .map_err(|e| format!("{f}: {e}"))
        })
        .collect::<Result<Vec<_>, _>>()?;
    Ok(RecordConfig {
        path: path.to_path_buf(),
        max_bytes: args.record_max_mib.map(|m| m.saturating_mul(1 << 20)),
        files,
    })
}

/// Runs the command; returns the exit status.
pub fn run(args: &ServeArgs) -> u8 {
    let program = match inputs::read_program(&args.files) {
        Ok(p) => p,
        Err(msg) => {
            eprintln!("error: {msg}");
            return EXIT_BAD_INPUT;
        }
    };
    if let Err(e) = spatula_ipc::fits::check(&program, &args.files.files) {
        eprintln!("error: {e}");
        return EXIT_BAD_INPUT;
    }
    let mut config = args.config();
    if let Some(path) = &args.record {
        match record_config(path, args) {
            Ok(rc) => config.record = Some(rc),
            Err(msg) => {
                eprintln!("error: {msg}");
                return EXIT_BAD_INPUT;
            }
        }
    }
    log::init("planner");
    tracing::info!(
        "serving robot `{}` (prefix `{}`): {} objects, {} operators, a move believed after {} \
         observation(s)",
        config.robot,
        config.prefix,
        program.objects.len(),
        program.operators.len(),
        config.session.confirmations
    );
    match serve(&program, &config) {
        Ok(summary) => {
            let c = summary.counters;
            tracing::info!(
                "stopped: {} observations, {} goals, {} feedback, {} replans, {} plans kept, {} \
                 rejected, {} stale, {} lost in transport, {} out of order, {} planning \
                 time-outs, {} planning runs cancelled; latency {}",
                c.observations,
                c.goals,
                c.feedback,
                c.replans,
                c.plans_kept,
                c.rejected,
                c.stale,
                c.dropped,
                c.out_of_order,
                c.timeouts,
                c.cancelled,
                c.latency.summary()
            );
            if let Some(w) = summary.recorded {
                let files: Vec<String> = w.files.iter().map(|f| f.display().to_string()).collect();
                tracing::info!(
                    "recorded {} records ({} dropped) in {}",
                    w.records,
                    w.dropped,
                    files.join(", ")
                );
            }
            EXIT_OK
        }
        Err(e @ spatula_ipc::IpcError::TwinPlanner { .. }) => {
            eprintln!("error: {e}");
            EXIT_BAD_INPUT
        }
        Err(e) => {
            eprintln!("error: {e}");
            EXIT_NO
        }
    }
}
