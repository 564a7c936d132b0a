//! End-to-end replanning latency across processes.
//!
//! Starts `spatula serve` on experiment 1 as its own process, then, from this process, streams
//! observations of the table at several rates (a share of them moving the fork, which forces a
//! new plan) and listens as control would. For each plan it measures *observation published →
//! plan received*, and prints p50, p99, p99.9 and max per rate beside the planner's own planning
//! time (from its status), so the cost of the transport is visible. Then, per rate, where the
//! time goes, stage by stage (p50 and p99, µs): from this process's send to the planner's
//! wake-up (`receive`), the planner's own stages (its `stages of plan ...` log line, see
//! `spatula_ipc::serve::stages`), and from the plan's publication to its reception here
//! (`deliver`); everything but the search itself; and the planner's own stages but the search,
//! summed plan by plan (`validate … publish`).
//!
//! Every receiver blocks on its event: the planner's threads, and this process, which waits in
//! a WaitSet on the plan and status events until the next observation is due. With `--spin-us N`
//! the planner polls instead for up to N µs after each input, and with `--listen-spin-us N`
//! this process after each send, and each blocks only then. `--cpus P,E` pins the planner to
//! CPU P and this process to CPU E; `--fifo PRIO` runs both under SCHED_FIFO: the planner's
//! planning thread by its own options (`serve --cpu P --fifo PRIO`, as a robot would start it),
//! this process's thread by the same code (`spatula_ipc::sched`).
//!
//! Per rate it also says how the plans were found here: polling, woken by the plans' event or
//! only by the status's, or on this process's timer (the WaitSet woke for the next send, not
//! for the plan: its notification did not wake it). `--show-late-us` and `--show-slowest K`
//! (`--slowest-by latency|all|ours`) name the plans of the tail, each with its id, its
//! observations, its stages and its CLOCK_MONOTONIC times, to look them up in a trace; `--csv`
//! writes every plan so. A plan's latency starts at its observation, the last the planner took
//! in: a planner kept away for milliseconds plans once for the burst it finds, with a short
//! latency. The line `move → plan` starts at each move of the fork instead, and counts the
//! moves that had no plan of their own. Nothing on the way of a plan allocates here: the
//! records of a rate are made room for, and their pages written, before it starts.
//!
//! ```sh
//! cargo build --release && cargo run --release --example latency
//! cargo run --release --example latency -- --seconds 3 --share 0.2 --rates 10,100,1000
//! cargo run --release --example latency -- --spin-us 1000 --record /tmp/latency.mcap
//! target/release/examples/latency --rates 1000 --spin-us 1000 --listen-spin-us 1000 --cpus 1,0 --fifo 1
//! ```
//!
//! `--spin-us` and `--record` are passed to the planner (`serve --spin-us`, `serve --record`),
//! and so are `--fifo` and the planner's CPU of `--cpus` (`serve --fifo`, `serve --cpu`): a
//! planner binary older than those options (`--spatula`) can be driven without them only.

#[path = "support/wake.rs"]
mod wake;

use std::collections::HashMap;
use std::io::Write;
use std::path::PathBuf;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use clap::Parser;
use iceoryx2::prelude::*;
use iceoryx2::waitset::WaitSetGuard;
use spatula_core::lang::{read, Source};
use spatula_ipc::fingerprint::fingerprint;
use spatula_ipc::sched::{pin_to, run_fifo};
use spatula_ipc::serve::stages::{mono_ns, StageLine, STAGE_NAMES};
use spatula_ipc::services::{config_with_prefix, node, remove_shm_files, unique_prefix, Transport};
use spatula_ipc::sim::now_ns;
use spatula_ipc::{
    Inbox, IpcError, Name, Observation, ObservedObject, Outbox, PlanMessage, PlannerStatus, Pose,
};

const FILES: [&str; 3] = [
    "examples/domains/g5.spl",
    "examples/domains/layout-right.spl",
    "examples/domains/exp1.spl",
];

/// Removes this run's shared-memory files however the run ends.
struct Cleanup(String);

impl Drop for Cleanup {
    fn drop(&mut self) {
        let _ = remove_shm_files(&self.0);
    }
}

/// Removes a file however the run ends.
struct RemoveFile(PathBuf);

impl Drop for RemoveFile {
    fn drop(&mut self) {
        let _ = std::fs::remove_file(&self.0);
    }
}

struct Planner(Child);

impl Drop for Planner {
    fn drop(&mut self) {
        // SAFETY: kill(2) on the pid of our own child, not yet reaped.
        unsafe {
            libc::kill(self.0.id() as libc::pid_t, libc::SIGTERM);
        }
        let _ = self.0.wait();
    }
}

fn percentile(sorted: &[u64], p: f64) -> u64 {
    if sorted.is_empty() {
        return 0;
    }
    let k = ((sorted.len() as f64 - 1.0) * p).round() as usize;
    sorted[k.min(sorted.len() - 1)]
}

/// An observation of table1 with the fork at `fork_x` cm (the knife where exp1 has it).
fn observation(fp: u64, seq: u64, fork_x: f64) -> Observation {
    let name = |s: &str| Name::new(s).unwrap_or(Name::EMPTY);
    let mut o = Observation::new(fp, seq, now_ns(), name("table1"));
    o.support_in_robot = Pose::IDENTITY;
    let fork = ObservedObject::new(
        name("fork1"),
        name("fork"),
        Pose::from_xyz_yaw((fork_x + 2.0) / 100.0, 0.18, 0.0, 0.0),
        0.04,
        0.16,
    );
    let knife = ObservedObject::new(
        name("knife1"),
        name("knife"),
        Pose::from_xyz_yaw(0.34, 0.18, 0.0, 0.0),
        0.04,
        0.16,
    );
    let _ = o.push(fork);
    let _ = o.push(knife);
    o
}

/// End-to-end replanning latency across processes: observation published → plan received.
#[derive(Parser)]
#[command(name = "latency", version)]
struct Cli {
    /// Seconds of observations at each rate
    #[arg(long, value_name = "S", default_value_t = 2.0)]
    seconds: f64,
    /// Share of the observations that move the fork (and so force a new plan)
    #[arg(long, value_name = "F", default_value_t = 0.1)]
    share: f64,
    /// Observation rates to measure, in Hz
    #[arg(
        long,
        value_name = "HZ,...",
        value_delimiter = ',',
        default_value = "10,100,1000"
    )]
    rates: Vec<f64>,
    /// The planner binary
    #[arg(long, value_name = "PATH", default_value = "target/release/spatula")]
    spatula: PathBuf,
    /// The planner's `--spin-us`: after each input it polls for this many microseconds before
    /// it blocks again
    #[arg(long, value_name = "N", default_value_t = 0)]
    spin_us: u64,
    /// How long this process polls for plans after each send before it blocks on its WaitSet,
    /// in microseconds (0: it blocks at once). Polling pays only on a CPU of its own
    /// (`--cpus`, `--fifo`): on CPUs shared with other work a poller holds the CPU the planner
    /// needs, or waits behind that work itself
    #[arg(long, value_name = "N", default_value_t = 0)]
    listen_spin_us: u64,
    /// Pin the planner to CPU P and this process to CPU E (the same CPU may be given twice)
    #[arg(long, value_name = "P,E", value_delimiter = ',')]
    cpus: Option<Vec<usize>>,
    /// Run the planner and this process under SCHED_FIFO at this priority (1–99; needs the
    /// right to, CAP_SYS_NICE): a process woken preempts the other processes' at once, instead
    /// of waiting up to their time slice (about a millisecond) on a CPU they hold
    #[arg(long, value_name = "PRIO")]
    fifo: Option<i32>,
    /// Print each plan whose `deliver` took longer than this many microseconds, with the
    /// planner's publication and this process's reception (CLOCK_MONOTONIC ns, as `perf record
    /// -k CLOCK_MONOTONIC` stamps events), to find it in a trace
    #[arg(long, value_name = "N")]
    show_late_us: Option<u64>,
    /// Print the K slowest plans of each rate, stage by stage, with their ids, observations and
    /// CLOCK_MONOTONIC times (slowest by what `--slowest-by` says)
    #[arg(long, value_name = "K", default_value_t = 0)]
    show_slowest: usize,
    /// What `--show-slowest` ranks by: `latency` (observation published → plan received; every
    /// plan received, those without a stage breakdown too), `all` (all but the search) or `ours`
    /// (validate … publish)
    #[arg(long, value_name = "WHAT", default_value = "latency")]
    slowest_by: SlowestBy,
    /// Write every plan received (each rate's, one line each) to this CSV file: ids, its
    /// observations, CLOCK_MONOTONIC times (ns) and stages (µs), to put beside a trace
    #[arg(long, value_name = "PATH")]
    csv: Option<PathBuf>,
    /// The planner's `--record`: record the run to this MCAP file
    #[arg(long, value_name = "RUN.mcap")]
    record: Option<PathBuf>,
}

/// What `--show-slowest` ranks the plans by.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
enum SlowestBy {
    /// Observation published → plan received.
    Latency,
    /// All but the search.
    All,
    /// The planner's own stages but the search (validate … publish).
    Ours,
}

/// How a plan was found here.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Found {
    /// Polling, after a send.
    Polling,
    /// Woken by the plans' event.
    PlanEvent,
    /// Woken by the status's event only.
    StatusEvent,
    /// Woken by the timer of the next send: no event woke this process for it.
    Timer,
}

/// Blocks until the plans' or the status's event comes or `until`, whichever is first; says
/// which woke this process. The WaitSet's epoll timeout is whole milliseconds, rounded up
/// (iceoryx2-bb-linux's `Epoll::timed_wait`): without an event this returns up to a millisecond
/// after `until`.
fn wait_until(
    waitset: &WaitSet<Transport>,
    plans: &WaitSetGuard<'_, '_, Transport>,
    until: Instant,
) -> Result<Found, IpcError> {
    let left = until.saturating_duration_since(Instant::now());
    let mut found = Found::Timer;
    if !left.is_zero() {
        waitset
            .wait_and_process_once_with_timeout(
                |id| {
                    if id.has_event_from(plans) {
                        found = Found::PlanEvent;
                    } else if found == Found::Timer {
                        found = Found::StatusEvent;
                    }
                    CallbackProgression::Continue
                },
                left,
            )
            .map_err(IpcError::waitset)?;
    }
    Ok(found)
}

/// When one observation was sent ([`mono_ns`] but `capture_ns`).
#[derive(Clone, Copy, Debug, Default)]
struct Sent {
    /// Its capture stamp (ns since the epoch): the plan's latency is measured from it.
    capture_ns: u64,
    /// Just before the send.
    mono_ns: u64,
    /// The send returned (the sample published, the planner notified).
    returned_ns: u64,
}

/// A plan as this process received it.
#[derive(Clone, Copy, Debug)]
struct Got {
    /// Its id.
    plan_id: u64,
    /// Its observation: the last one the planner had taken in when it planned.
    observation_seq: u64,
    /// When it was received here.
    mono_ns: u64,
    /// When it was received here (ns since the epoch, the clock of the observations' stamps).
    wall_ns: u64,
    /// Observation published → plan received, µs; `None` when that observation was not sent at
    /// this rate.
    latency_us: Option<u64>,
    /// How it was found.
    found: Found,
}

/// An empty vector with room for `n`, its pages written once (with `fill`): pushing up to `n`
/// items allocates nothing and faults no page in on the way of a plan.
fn touched<T: Copy>(n: usize, fill: T) -> Vec<T> {
    let mut v = Vec::with_capacity(n);
    v.resize(n, fill);
    std::hint::black_box(&mut v);
    v.clear();
    v
}

/// What one rate's run took in; nothing on the way of a plan allocates while the run lasts
/// within the room made at start ([`touched`]).
struct Taken {
    /// The first observation sent at this rate: `sent[k]` is observation `first_seq + k`.
    first_seq: u64,
    /// The observations sent, in order.
    sent: Vec<Sent>,
    /// The plans received, in order.
    got: Vec<Got>,
    /// The observations that moved the fork, in order.
    moves: Vec<u64>,
    /// The planner's count of observations lost in transport, in the first status and the
    /// last seen.
    dropped: Option<(u64, u64)>,
    /// The planner's search per plan, from its status.
    planning: Vec<u64>,
    /// The plan id of the last status seen.
    last_plan: u64,
}

impl Taken {
    /// Room for `sends` observations from `first_seq` on, and their plans.
    fn new(first_seq: u64, sends: usize, last_plan: u64) -> Taken {
        Taken {
            first_seq,
            sent: touched(sends, Sent::default()),
            got: touched(
                sends,
                Got {
                    plan_id: 0,
                    observation_seq: 0,
                    mono_ns: 0,
                    wall_ns: 0,
                    latency_us: None,
                    found: Found::Timer,
                },
            ),
            planning: touched(sends, 0),
            moves: touched(sends, 0),
            dropped: None,
            last_plan,
        }
    }

    /// When observation `seq` was sent, if at this rate.
    fn sent(&self, seq: u64) -> Option<&Sent> {
        let k = usize::try_from(seq.checked_sub(self.first_seq)?).ok()?;
        self.sent.get(k)
    }

    /// Takes every plan and status waiting, the plans first, then consumes their events (their
    /// system calls after the plans are stamped), and looks again, until none is left.
    fn take(
        &mut self,
        plans: &Inbox<PlanMessage>,
        status: &Inbox<PlannerStatus>,
        found: Found,
    ) -> Result<(), IpcError> {
        loop {
            plans.receive_from(|_, p| {
                let (now, mono) = (now_ns(), mono_ns());
                let latency_us = self
                    .sent(p.observation_seq)
                    .map(|s| now.saturating_sub(s.capture_ns) / 1000);
                self.got.push(Got {
                    plan_id: p.plan_id,
                    observation_seq: p.observation_seq,
                    mono_ns: mono,
                    wall_ns: now,
                    latency_us,
                    found,
                });
            })?;
            status.receive_from(|_, s| {
                let first = self.dropped.map_or(s.dropped, |(f, _)| f);
                self.dropped = Some((first, s.dropped));
                if s.plan_id != self.last_plan {
                    self.last_plan = s.plan_id;
                    self.planning.push(s.last_planning_us);
                }
            })?;
            // A sample that lands after its look but before its event is consumed is seen by
            // the look below; one that lands after has its event pending.
            plans.consume_events()?;
            status.consume_events()?;
            if !plans.has_samples()? && !status.has_samples()? {
                return Ok(());
            }
        }
    }
}

/// The `k` largest keys offered, with their items, largest first (the first offered first
/// among equals); it never holds more than `k`.
struct TopK<T> {
    k: usize,
    items: Vec<(u64, T)>,
}

impl<T> TopK<T> {
    fn new(k: usize) -> TopK<T> {
        TopK {
            k,
            items: Vec::with_capacity(k),
        }
    }

    fn offer(&mut self, key: u64, item: T) {
        if self.items.len() == self.k {
            match self.items.last() {
                Some((least, _)) if key > *least => drop(self.items.pop()),
                _ => return,
            }
        }
        let at = self.items.partition_point(|(m, _)| *m >= key);
        self.items.insert(at, (key, item));
    }
}

/// The row of the planner's own stages but the search, summed plan by plan: from its wake-up
/// to the plan's publication (from the line's nanoseconds, not the stages' rounded figures),
/// less the search.
const OURS: &str = "validate … publish";

/// The column of `receive` in a [`breakdown`]: after `send` (which it includes).
const RECEIVE: usize = 1;

/// The column of `deliver` in a [`breakdown`]: after `receive` and the planner's stages.
const DELIVER: usize = RECEIVE + 1 + STAGE_NAMES.len();

/// The column of "all but the search" in a [`breakdown`]: after `deliver`.
const ALL_BUT_SEARCH: usize = DELIVER + 1;

/// The column of [`OURS`] in a [`breakdown`]: the last.
const OURS_COLUMN: usize = ALL_BUT_SEARCH + 1;

/// The columns of the stage breakdown: this process's send call (part of `receive`), its send
/// to the planner's reception, the planner's own stages, its publication to this process's
/// reception, all but the search, and the planner's own stages but the search summed ([`OURS`]).
fn stage_names() -> Vec<&'static str> {
    let mut names = vec!["send", "receive"];
    names.extend(STAGE_NAMES);
    names.extend(["deliver", "all but the search", OURS]);
    names
}

/// One plan's way, stage by stage (µs, in the order of [`stage_names`]), from the planner's line and
/// this process's clocks; `None` when a time is missing.
fn breakdown(line: &StageLine, sent: &Sent, received_ns: u64) -> Option<Vec<u64>> {
    let us = |from: u64, to: u64| to.checked_sub(from).map(|d| d / 1000);
    let mut v = vec![us(sent.mono_ns, sent.returned_ns)?];
    v.push(us(sent.mono_ns, line.received_ns)?);
    v.extend(line.stages.iter().map(|(_, t)| *t));
    v.push(us(line.published_ns, received_ns)?);
    let total = us(sent.mono_ns, received_ns)?;
    let search = line.stages.iter().find(|(n, _)| n == "search")?.1;
    v.push(total.saturating_sub(search));
    v.push(us(line.received_ns, line.published_ns)?.saturating_sub(search));
    (v.len() == stage_names().len()).then_some(v)
}

/// How the moves of the fork were answered ([`move_to_plan`]).
struct Moved {
    /// Move captured → the first plan made from it or a later observation received, µs,
    /// sorted.
    latencies: Vec<u64>,
    /// Moves whose first plan was made from a later move's observation (the planner was away
    /// for both, or lost the first in transport).
    merged: usize,
    /// Moves no plan answered.
    unanswered: usize,
}

/// For each move of the fork, the first plan that knows of it: made from its observation or
/// a later one. Unlike the latency of the plans, which starts at the plan's observation (the
/// last the planner took in), this starts at the move: a planner kept off its CPU for 50 ms
/// takes a burst in at once and plans once, its plan's own latency short.
fn move_to_plan(taken: &Taken) -> Moved {
    let mut moved = Moved {
        latencies: Vec::new(),
        merged: 0,
        unanswered: 0,
    };
    let mut plans = taken.got.iter().peekable();
    for (k, &m) in taken.moves.iter().enumerate() {
        while plans.next_if(|g| g.observation_seq < m).is_some() {}
        let (Some(g), Some(sent)) = (plans.peek(), taken.sent(m)) else {
            moved.unanswered += 1;
            continue;
        };
        moved
            .latencies
            .push(g.wall_ns.saturating_sub(sent.capture_ns) / 1000);
        if taken
            .moves
            .get(k + 1)
            .is_some_and(|&next| g.observation_seq >= next)
        {
            moved.merged += 1;
        }
    }
    moved.latencies.sort_unstable();
    moved
}

/// Why a plan received has no [`breakdown`], when it has none.
fn no_breakdown(line: Option<&StageLine>, taken: &Taken) -> &'static str {
    match line {
        None => "no stages line (no observation made it due, or the log was cut)",
        Some(l) if taken.sent(l.seq).is_none() => "its observation was not sent at this rate",
        Some(l) if l.published_ns == 0 => "no publication time",
        Some(_) => "a time out of order",
    }
}

/// One of the slowest plans, as `--show-slowest` prints it.
fn slow_line(
    by: SlowestBy,
    g: &Got,
    line: Option<&StageLine>,
    b: Option<&[u64]>,
    taken: &Taken,
) -> String {
    let latency = g
        .latency_us
        .map_or("latency not known".to_string(), |l| format!("{l} µs"));
    let first = line.map_or(String::new(), |l| format!("observation #{}, ", l.seq));
    let mut text = format!(
        "slowest by {by:?}: plan {} ({first}the plan's #{}), {latency}, {:?}",
        g.plan_id, g.observation_seq, g.found
    );
    match (line, b) {
        (Some(l), Some(b)) => {
            let named: Vec<String> = stage_names()
                .iter()
                .zip(b)
                .map(|(n, t)| format!("{n} {t}"))
                .collect();
            text += &format!(
                "; at {} ns, woke {}, published {}, received {} (CLOCK_MONOTONIC): {}",
                taken.sent(l.seq).map_or(0, |s| s.mono_ns),
                l.received_ns,
                l.published_ns,
                g.mono_ns,
                named.join(", ")
            );
        }
        _ => {
            text += &format!(
                "; received at {} ns (CLOCK_MONOTONIC): {}",
                g.mono_ns,
                no_breakdown(line, taken)
            );
        }
    }
    text
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let Cli {
        seconds,
        share,
        rates,
        spatula: exe,
        spin_us,
        listen_spin_us,
        cpus,
        fifo,
        show_late_us,
        show_slowest,
        slowest_by,
        csv,
        record,
    } = Cli::parse();
    let listen_spin = Duration::from_micros(listen_spin_us);
    let (planner_cpu, own_cpu) = match cpus.as_deref() {
        Some(&[p, e]) => (Some(p), Some(e)),
        Some(_) => return Err("--cpus takes two CPUs: the planner's, this process's".into()),
        None => (None, None),
    };

    let texts: Vec<Source> = FILES
        .iter()
        .map(|f| Ok(Source::new(*f, std::fs::read_to_string(f)?)))
        .collect::<Result<_, std::io::Error>>()?;
    let program = read(&texts)?;
    let fp = fingerprint(&program);
    let prefix = unique_prefix("latency");
    let _cleanup = Cleanup(prefix.clone());
    let robot = "bench";
    // The planner's log goes to a file, read between the rates: a reader woken by every line
    // would compete for the CPUs with what is measured.
    let log_path = std::env::temp_dir().join(format!("{prefix}.log"));
    let _log_cleanup = RemoveFile(log_path.clone());
    let log = std::fs::File::create(&log_path)?;
    // Counted before this process is pinned to one.
    let cpus_online = std::thread::available_parallelism().map_or(0, |n| n.get());
    let mut command = Command::new(&exe);
    command
        .arg("serve")
        .args(FILES)
        .args(["--robot", robot, "--prefix", &prefix, "--confirm", "1"])
        .args(["--spin-us", &spin_us.to_string()])
        .args(
            record
                .iter()
                .flat_map(|r| [std::ffi::OsStr::new("--record"), r.as_os_str()]),
        )
        // The log goes to standard error (`docs/cli.md`).
        .stderr(Stdio::from(log));
    // The planner sets its planning thread's scheduling itself, as on a robot.
    if let Some(priority) = fifo {
        command.args(["--fifo", &priority.to_string()]);
    }
    if let Some(cpu) = planner_cpu {
        command.args(["--cpu", &cpu.to_string()]);
    }
    let _planner = Planner(command.spawn().map_err(|e| {
        format!(
            "cannot start {} (build it with `cargo build --release`): {e}",
            exe.display()
        )
    })?);
    // Before any other thread of this process starts: they inherit the CPU (not SCHED_FIFO,
    // which this thread alone needs).
    if let Some(cpu) = own_cpu {
        pin_to(cpu).map_err(|e| format!("this process: {e}"))?;
    }
    if let Some(priority) = fifo {
        run_fifo(priority).map_err(|e| format!("this process: {e}"))?;
    }
    let iox = config_with_prefix(&prefix)?;
    let node = node("latency_bench", &iox)?;
    let plans = Inbox::<PlanMessage>::open(&node, robot)?;
    let status = Inbox::<PlannerStatus>::open(&node, robot)?;
    let waitset = WaitSetBuilder::new()
        .create::<Transport>()
        .map_err(IpcError::waitset)?;
    let attach = |l| waitset.attach_notification(l).map_err(IpcError::waitset);
    let plan_event = attach(plans.listener())?;
    let _status_event = attach(status.listener())?;
    {
        let waitset = &waitset;
        // Wait for the first plan: the planner is up.
        wake::first_plan(waitset, &plans, Duration::from_secs(10))?;
        // Opened once the planner runs: a planner that finds an observation publisher at start
        // waits for its history (this process keeps none).
        let observations = Outbox::<Observation>::open(&node, robot)?;

        println!(
            "machine: {} logical CPUs; planner `spatula serve` on exp1 in its own process",
            cpus_online
        );
        let cpu = |c: Option<usize>| c.map_or("any CPU".to_string(), |c| format!("CPU {c}"));
        let policy = fifo.map_or("SCHED_OTHER".to_string(), |p| format!("SCHED_FIFO {p}"));
        println!(
            "planner: --spin-us {spin_us}, {}; this process: polls {} µs after each send, {}; \
             both {policy}",
            cpu(planner_cpu),
            listen_spin.as_micros(),
            cpu(own_cpu)
        );
        println!(
            "{:>8} {:>8} {:>8} {:>10} {:>10} {:>10} {:>10} {:>12}",
            "rate Hz", "sent", "plans", "p50 µs", "p99 µs", "p99.9 µs", "max µs", "planning µs"
        );
        let mut csv = match &csv {
            Some(path) => {
                let mut f = std::io::BufWriter::new(std::fs::File::create(path)?);
                writeln!(
                    f,
                    "rate,plan,plan_seq,seq,found,latency_us,sent_ns,send_returned_ns,woke_ns,\
                     published_ns,received_ns,{}",
                    stage_names().join(",").replace(' ', "_").replace('…', "to")
                )?;
                Some(f)
            }
            None => None,
        };
        let mut seq = 0u64;
        let mut fork_x = 24.0;
        let mut last_plan = 0u64;
        let mut breakdowns: Vec<(f64, Vec<Vec<u64>>)> = Vec::new();
        let mut ways: Vec<(f64, [usize; 4])> = Vec::new();
        for rate in rates {
            let period = Duration::from_secs_f64(1.0 / rate);
            // Room for every send of the rate (one per period, a late one caught up at once:
            // never more), and a margin.
            let sends = (seconds * rate).ceil() as usize + 16;
            let mut taken = Taken::new(seq + 1, sends, last_plan);
            let start = Instant::now();
            let mut next = start;
            let mut sent = 0u64;
            let mut accumulated = 0.0;
            while start.elapsed() < Duration::from_secs_f64(seconds) {
                seq += 1;
                accumulated += share;
                if accumulated >= 1.0 {
                    accumulated -= 1.0;
                    fork_x = if fork_x == 24.0 { 20.0 } else { 24.0 };
                    taken.moves.push(seq);
                }
                let msg = observation(fp, seq, fork_x);
                let mono = mono_ns();
                observations.send(&msg)?;
                taken.sent.push(Sent {
                    capture_ns: msg.capture_ns,
                    mono_ns: mono,
                    returned_ns: mono_ns(),
                });
                sent += 1;
                next += period;
                // Receive while waiting for the next send: polling for `listen_spin` first,
                // then blocked on the events.
                let spin_until = (Instant::now() + listen_spin).min(next);
                loop {
                    let now = Instant::now();
                    if now >= next {
                        break;
                    }
                    if now < spin_until {
                        if plans.has_samples()? || status.has_samples()? {
                            taken.take(&plans, &status, Found::Polling)?;
                        } else {
                            std::hint::spin_loop();
                        }
                        continue;
                    }
                    let found = wait_until(waitset, &plan_event, next)?;
                    taken.take(&plans, &status, found)?;
                }
            }
            let end = Instant::now() + Duration::from_millis(200);
            while Instant::now() < end {
                let found = wait_until(waitset, &plan_event, end)?;
                taken.take(&plans, &status, found)?;
            }
            last_plan = taken.last_plan;
            let text = std::fs::read_to_string(&log_path)?;
            let lines: HashMap<u64, StageLine> = text
                .lines()
                .filter_map(StageLine::parse)
                .map(|l| (l.plan_id, l))
                .collect();
            let mut stages: Vec<Vec<u64>> = Vec::new();
            let mut way = [0usize; 4];
            let mut latencies: Vec<u64> = Vec::new();
            let mut slowest = TopK::new(show_slowest);
            for g in &taken.got {
                latencies.extend(g.latency_us);
                let line = lines.get(&g.plan_id);
                let b = line.and_then(|l| breakdown(l, taken.sent(l.seq)?, g.mono_ns));
                if let (Some(l), Some(b)) = (line, &b) {
                    if show_late_us.is_some_and(|late| b[DELIVER] > late) {
                        println!(
                            "late: plan {} (observation #{}) published at {} ns, received at {} \
                             ns (CLOCK_MONOTONIC), {:?}",
                            l.plan_id, l.seq, l.published_ns, g.mono_ns, g.found
                        );
                    }
                    way[g.found as usize] += 1;
                }
                let key = match slowest_by {
                    SlowestBy::Latency => g.latency_us,
                    SlowestBy::All => b.as_ref().map(|b| b[ALL_BUT_SEARCH]),
                    SlowestBy::Ours => b.as_ref().map(|b| b[OURS_COLUMN]),
                };
                if let Some(key) = key {
                    slowest.offer(key, (g, line, b.clone()));
                }
                if let Some(f) = csv.as_mut() {
                    let sent = line.and_then(|l| taken.sent(l.seq));
                    let opt = |v: Option<u64>| v.map_or(String::new(), |v| v.to_string());
                    let stages = b.as_ref().map_or(String::new(), |b| {
                        b.iter()
                            .map(|t| t.to_string())
                            .collect::<Vec<_>>()
                            .join(",")
                    });
                    writeln!(
                        f,
                        "{rate},{},{},{},{:?},{},{},{},{},{},{},{stages}",
                        g.plan_id,
                        g.observation_seq,
                        opt(line.map(|l| l.seq)),
                        g.found,
                        opt(g.latency_us),
                        opt(sent.map(|s| s.mono_ns)),
                        opt(sent.map(|s| s.returned_ns)),
                        opt(line.map(|l| l.received_ns)),
                        opt(line.map(|l| l.published_ns)),
                        g.mono_ns,
                    )?;
                }
                stages.extend(b);
            }
            let mut planning = taken.planning.clone();
            latencies.sort_unstable();
            planning.sort_unstable();
            println!(
                "{:>8} {:>8} {:>8} {:>10} {:>10} {:>10} {:>10} {:>12}",
                rate,
                sent,
                latencies.len(),
                percentile(&latencies, 0.5),
                percentile(&latencies, 0.99),
                percentile(&latencies, 0.999),
                latencies.last().copied().unwrap_or(0),
                percentile(&planning, 0.5)
            );
            let moved = move_to_plan(&taken);
            println!(
                "{:>8} move → plan µs: p50 {}, p99 {}, max {} over {} moves; {} without a plan \
                 of their own (a later one came first), {} unanswered; {} observations lost in \
                 transport",
                "",
                percentile(&moved.latencies, 0.5),
                percentile(&moved.latencies, 0.99),
                moved.latencies.last().copied().unwrap_or(0),
                taken.moves.len(),
                moved.merged,
                moved.unanswered,
                taken
                    .dropped
                    .map_or(0, |(first, last)| last.saturating_sub(first))
            );
            for (_, (g, line, b)) in &slowest.items {
                println!("{}", slow_line(slowest_by, g, *line, b.as_deref(), &taken));
            }
            breakdowns.push((rate, stages));
            ways.push((rate, way));
        }
        println!();
        println!(
            "stages, µs (p50 / p99 of each stage on its own, over the plans an observation caused):"
        );
        print!("{:>20}", "stage");
        for (rate, stages) in &breakdowns {
            print!(" {:>16}", format!("{rate} Hz ({})", stages.len()));
        }
        println!();
        for (k, name) in stage_names().iter().enumerate() {
            print!("{name:>20}");
            for (_, stages) in &breakdowns {
                let mut v: Vec<u64> = stages.iter().map(|b| b[k]).collect();
                v.sort_unstable();
                print!(
                    " {:>16}",
                    format!("{} / {}", percentile(&v, 0.5), percentile(&v, 0.99))
                );
            }
            println!();
        }
        println!();
        for (rate, [polling, plan, status, timer]) in ways {
            println!(
                "{rate} Hz: plans found polling {polling}, woken by the plans' event {plan}, \
                 by the status's only {status}, on the timer (no event woke this process) {timer}"
            );
        }
    }
    Ok(())
}
