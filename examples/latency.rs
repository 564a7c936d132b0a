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
//! for the plan: its notification did not wake it). `--show-late-us` and `--show-slowest` name
//! the plans of the tail, to look them up in a trace.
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
    /// Print the K plans whose way took longest but for the search, stage by stage
    #[arg(long, value_name = "K", default_value_t = 0)]
    show_slowest: usize,
    /// The planner's `--record`: record the run to this MCAP file
    #[arg(long, value_name = "RUN.mcap")]
    record: Option<PathBuf>,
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

/// What one rate's run took in.
#[derive(Default)]
struct Taken {
    /// Observation seq → when it was sent (ns since the epoch).
    sent_at: HashMap<u64, u64>,
    /// Plan id → when it was received here ([`mono_ns`]) and how it was found.
    got_mono: HashMap<u64, (u64, Found)>,
    /// Observation published → plan received, µs.
    latencies: Vec<u64>,
    /// The planner's search per plan, from its status.
    planning: Vec<u64>,
    /// The plan id of the last status seen.
    last_plan: u64,
}

impl Taken {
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
                self.got_mono.insert(p.plan_id, (mono, found));
                if let Some(t) = self.sent_at.get(&p.observation_seq) {
                    self.latencies.push(now.saturating_sub(*t) / 1000);
                }
            })?;
            status.receive_from(|_, s| {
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

/// The row of the planner's own stages but the search, summed plan by plan: from its wake-up
/// to the plan's publication (from the line's nanoseconds, not the stages' rounded figures),
/// less the search.
const OURS: &str = "validate … publish";

/// The column of `deliver` in a [`breakdown`]: after `receive` and the planner's stages.
const DELIVER: usize = 1 + STAGE_NAMES.len();

/// The column of "all but the search" in a [`breakdown`]: after `deliver`.
const ALL_BUT_SEARCH: usize = DELIVER + 1;

/// The columns of the stage breakdown: this process's send to the planner's reception, the
/// planner's own stages, its publication to this process's reception, all but the search, and
/// the planner's own stages but the search summed ([`OURS`]).
fn stage_names() -> Vec<&'static str> {
    let mut names = vec!["receive"];
    names.extend(STAGE_NAMES);
    names.extend(["deliver", "all but the search", OURS]);
    names
}

/// One plan's way, stage by stage (µs, in the order of [`stage_names`]), from the planner's line and
/// this process's clocks; `None` when a time is missing.
fn breakdown(line: &StageLine, sent_ns: u64, received_ns: u64) -> Option<Vec<u64>> {
    let us = |from: u64, to: u64| to.checked_sub(from).map(|d| d / 1000);
    let mut v = vec![us(sent_ns, line.received_ns)?];
    v.extend(line.stages.iter().map(|(_, t)| *t));
    v.push(us(line.published_ns, received_ns)?);
    let total = us(sent_ns, received_ns)?;
    let search = line.stages.iter().find(|(n, _)| n == "search")?.1;
    v.push(total.saturating_sub(search));
    v.push(us(line.received_ns, line.published_ns)?.saturating_sub(search));
    (v.len() == stage_names().len()).then_some(v)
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
        let mut seq = 0u64;
        let mut fork_x = 24.0;
        let mut last_plan = 0u64;
        let mut breakdowns: Vec<(f64, Vec<Vec<u64>>)> = Vec::new();
        let mut ways: Vec<(f64, [usize; 4])> = Vec::new();
        for rate in rates {
            let period = Duration::from_secs_f64(1.0 / rate);
            let mut taken = Taken {
                last_plan,
                ..Taken::default()
            };
            let mut sent_mono: HashMap<u64, u64> = HashMap::new();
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
                }
                let msg = observation(fp, seq, fork_x);
                taken.sent_at.insert(seq, msg.capture_ns);
                sent_mono.insert(seq, mono_ns());
                observations.send(&msg)?;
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
            let mut stages: Vec<Vec<u64>> = Vec::new();
            let mut way = [0usize; 4];
            let text = std::fs::read_to_string(&log_path)?;
            for line in text.lines().filter_map(StageLine::parse) {
                let (Some(&sent), Some(&(got, found))) =
                    (sent_mono.get(&line.seq), taken.got_mono.get(&line.plan_id))
                else {
                    continue;
                };
                if let Some(b) = breakdown(&line, sent, got) {
                    if show_late_us.is_some_and(|late| b[DELIVER] > late) {
                        println!(
                            "late: plan {} (observation #{}) published at {} ns, received at {} \
                             ns (CLOCK_MONOTONIC), {found:?}",
                            line.plan_id, line.seq, line.published_ns, got
                        );
                    }
                    stages.push(b);
                    way[found as usize] += 1;
                }
            }
            let Taken {
                mut latencies,
                mut planning,
                ..
            } = taken;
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
            if show_slowest > 0 {
                let mut slowest: Vec<&Vec<u64>> = stages.iter().collect();
                slowest.sort_unstable_by_key(|b| std::cmp::Reverse(b[ALL_BUT_SEARCH]));
                for b in slowest.into_iter().take(show_slowest) {
                    let named: Vec<String> = stage_names()
                        .iter()
                        .zip(b)
                        .map(|(n, t)| format!("{n} {t}"))
                        .collect();
                    println!("slow: {}", named.join(", "));
                }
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
