//! Arguments several commands share: the program's files, the bus every robot process joins
//! (`--robot`, `--prefix`), and the options of the simulated perception and control, which the
//! `perception` and `control` examples (including this file) parse too. Each default shown by
//! `--help` is the library's own.

use std::ops::Deref;
use std::time::{Duration, Instant};

use spatula_ipc::services::{DEFAULT_PREFIX, DEFAULT_ROBOT};
use spatula_ipc::sim::control::ControlConfig;
use spatula_ipc::sim::perception::PerceptionConfig;

/// The files of the program, read in order as one.
#[derive(Clone, Debug, PartialEq, Eq, clap::Args)]
pub struct ProgramFiles {
    /// The domain and problem files, read in order as one program
    #[arg(required = true, value_name = "FILE")]
    pub files: Vec<String>,
}

impl Deref for ProgramFiles {
    type Target = [String];

    fn deref(&self) -> &[String] {
        &self.files
    }
}

/// How long to look for the lines that explain a failure.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::Args)]
pub struct ExplainArgs {
    /// Time to find the lines that explain a failure, in milliseconds (within `--timeout-ms`
    /// when given); 0: no explanation
    #[arg(long, value_name = "N", default_value_t = 5000)]
    pub explain_ms: u64,
}

impl ExplainArgs {
    /// When the explanation must be done: `--explain-ms` from now, and no later than the
    /// run's own limit (`limit` after `started`); `None` for no explanation.
    pub fn deadline(&self, started: Instant, limit: Option<Duration>) -> Option<Instant> {
        if self.explain_ms == 0 {
            return None;
        }
        let mut deadline = Instant::now() + Duration::from_millis(self.explain_ms);
        if let Some(t) = limit {
            deadline = deadline.min(started + t);
        }
        Some(deadline)
    }
}

/// Which robot, on which iceoryx2 prefix.
#[derive(Clone, Debug, PartialEq, Eq, clap::Args)]
pub struct BusArgs {
    /// Robot name: the services are spatula/NAME/...
    #[arg(long, value_name = "NAME", default_value = DEFAULT_ROBOT)]
    pub robot: String,
    /// iceoryx2 prefix isolating this robot's processes from others on the machine
    #[arg(long, value_name = "P", default_value = DEFAULT_PREFIX)]
    pub prefix: String,
}

/// A finite number above zero.
pub fn positive(s: &str) -> Result<f64, String> {
    match s.parse::<f64>() {
        Ok(v) if v.is_finite() && v > 0.0 => Ok(v),
        _ => Err("expected a finite number above 0".into()),
    }
}

/// A finite number of zero or more.
pub fn non_negative(s: &str) -> Result<f64, String> {
    match s.parse::<f64>() {
        Ok(v) if v.is_finite() && v >= 0.0 => Ok(v),
        _ => Err("expected a finite number of 0 or more".into()),
    }
}

fn perception_defaults() -> PerceptionConfig {
    PerceptionConfig::new(DEFAULT_ROBOT, DEFAULT_PREFIX)
}

/// The simulated perception: what is on each support of the problem, with noise, following
/// the plans control carries out.
#[derive(Clone, Debug, PartialEq, clap::Args)]
pub struct PerceptionArgs {
    #[command(flatten)]
    pub files: ProgramFiles,
    #[command(flatten)]
    pub bus: BusArgs,
    /// Observations per second, of each support
    #[arg(long, value_name = "HZ", value_parser = positive, allow_negative_numbers = true,
          default_value_t = perception_defaults().rate_hz)]
    pub rate: f64,
    /// Uniform noise on positions, ± metres
    #[arg(long, value_name = "M", value_parser = non_negative, allow_negative_numbers = true,
          default_value_t = perception_defaults().noise_m)]
    pub noise_m: f64,
    /// Give poses in the robot frame (through the support's pose) rather than the support's
    #[arg(long)]
    pub robot_frame: bool,
    /// Stop after this many rounds [default: until SIGINT/SIGTERM]
    #[arg(long, value_name = "N")]
    pub rounds: Option<u64>,
    /// Domain units per metre (100 for a domain in centimetres)
    #[arg(long, value_name = "U", value_parser = positive, allow_negative_numbers = true,
          default_value_t = perception_defaults().units_per_metre)]
    pub units_per_metre: f64,
    /// Show the world of the simulated robot's record (kept by `sim control --record`), read
    /// again whenever control adds an action [default: follow the plans and feedback]
    #[arg(long, value_name = "FILE")]
    pub record: Option<std::path::PathBuf>,
    /// Stamp the views with a clock this many milliseconds off (negative: behind), to try the
    /// planner against a clock that is not its own
    #[arg(
        long,
        value_name = "MS",
        allow_negative_numbers = true,
        default_value_t = 0
    )]
    pub clock_skew_ms: i64,
}

impl PerceptionArgs {
    /// The simulator's configuration.
    pub fn config(&self) -> PerceptionConfig {
        let mut c = PerceptionConfig::new(&self.bus.robot, &self.bus.prefix);
        c.rate_hz = self.rate;
        c.noise_m = self.noise_m;
        c.robot_frame = self.robot_frame;
        c.rounds = self.rounds;
        c.units_per_metre = self.units_per_metre;
        c.record = self.record.clone();
        c.clock_skew_ns = self.clock_skew_ms.saturating_mul(1_000_000);
        c
    }
}

fn tick_ms_default() -> u64 {
    let tick = ControlConfig::new(DEFAULT_ROBOT, DEFAULT_PREFIX).tick;
    u64::try_from(tick.as_millis()).unwrap_or(u64::MAX)
}

/// The simulated control: carries out the planner's plans in simulated time and reports each
/// action's start and end.
#[derive(Clone, Debug, PartialEq, Eq, clap::Args)]
pub struct ControlArgs {
    #[command(flatten)]
    pub files: ProgramFiles,
    #[command(flatten)]
    pub bus: BusArgs,
    /// Wall time of one plan tick, in milliseconds
    #[arg(long, value_name = "MS", default_value_t = tick_ms_default())]
    pub tick_ms: u64,
    /// Fail, once, the first action written so, e.g. "pick(knife1, table1)"
    #[arg(long, value_name = "ACTION")]
    pub fail: Option<String>,
    /// Stop after this many milliseconds [default: until SIGINT/SIGTERM]
    #[arg(long, value_name = "MS")]
    pub run_ms: Option<u64>,
    /// Keep the simulated robot's record in FILE: every action completed, appended before its
    /// end is reported (read at start: a restarted control goes on with it)
    #[arg(long, value_name = "FILE")]
    pub record: Option<std::path::PathBuf>,
}

impl ControlArgs {
    /// The simulator's configuration.
    pub fn config(&self) -> ControlConfig {
        let mut c = ControlConfig::new(&self.bus.robot, &self.bus.prefix);
        c.tick = Duration::from_millis(self.tick_ms);
        c.fail_once = self.fail.clone();
        c.run_for = self.run_ms.map(Duration::from_millis);
        c.record = self.record.clone();
        c
    }
}
