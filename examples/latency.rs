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
//! a WaitSet on the plan and status events until the next observation is due.
//!
//! ```sh
//! cargo build --release && cargo run --release --example latency
//! cargo run --release --example latency -- --seconds 3 --share 0.2 --rates 10,100,1000
//! cargo run --release --example latency -- --spin-us 1000 --record /tmp/latency.mcap
//! ```
//!
//! `--spin-us` and `--record` are passed to the planner (`serve --spin-us`, `serve --record`).

#[path = "support/wake.rs"]
mod wake;

use std::collections::HashMap;
use std::path::PathBuf;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use clap::Parser;
use spatula_core::lang::{read, Source};
use spatula_ipc::fingerprint::fingerprint;
use spatula_ipc::serve::stages::{mono_ns, StageLine, STAGE_NAMES};
use spatula_ipc::services::{
    config_with_prefix, node, remove_shm_files, unique_prefix, with_waitset,
};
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
    /// The planner's `--record`: record the run to this MCAP file
    #[arg(long, value_name = "RUN.mcap")]
    record: Option<PathBuf>,
}

/// The row of the planner's own stages but the search, summed plan by plan: from its wake-up
/// to the plan's publication (from the line's nanoseconds, not the stages' rounded figures),
/// less the search.
const OURS: &str = "validate … publish";

/// The columns of the stage breakdown: this process's send to the planner's reception, the
/// planner's own stages, its publication to this process's reception, all but the search, and
/// the planner's own stages but the search summed ([`OURS`]).
fn stages() -> Vec<&'static str> {
    let mut names = vec!["receive"];
    names.extend(STAGE_NAMES);
    names.extend(["deliver", "all but the search", OURS]);
    names
}

/// One plan's way, stage by stage (µs, in the order of [`stages`]), from the planner's line and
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
    (v.len() == stages().len()).then_some(v)
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let Cli {
        seconds,
        share,
        rates,
        spatula: exe,
        spin_us,
        record,
    } = Cli::parse();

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
    let _planner = Planner(
        Command::new(&exe)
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
            .stderr(Stdio::from(log))
            .spawn()
            .map_err(|e| {
                format!(
                    "cannot start {} (build it with `cargo build --release`): {e}",
                    exe.display()
                )
            })?,
    );
    let iox = config_with_prefix(&prefix)?;
    let node = node("latency_bench", &iox)?;
    let plans = Inbox::<PlanMessage>::open(&node, robot)?;
    let status = Inbox::<PlannerStatus>::open(&node, robot)?;
    with_waitset(&[plans.listener(), status.listener()], |waitset| {
        // Blocks until a plan or status event comes or `until`, whichever is first.
        let wait_until = |until: Instant| wake::wait_until(waitset, until);
        // Wait for the first plan: the planner is up.
        wake::first_plan(waitset, &plans, Duration::from_secs(10))?;
        // Opened once the planner runs: a planner that finds an observation publisher at start
        // waits for its history (this process keeps none).
        let observations = Outbox::<Observation>::open(&node, robot)?;

        println!(
            "machine: {} logical CPUs; planner `spatula serve` on exp1 in its own process",
            std::thread::available_parallelism().map_or(0, |n| n.get())
        );
        println!(
            "{:>8} {:>8} {:>8} {:>10} {:>10} {:>10} {:>10} {:>12}",
            "rate Hz", "sent", "plans", "p50 µs", "p99 µs", "p99.9 µs", "max µs", "planning µs"
        );
        let mut seq = 0u64;
        let mut fork_x = 24.0;
        let mut last_plan = 0u64;
        let mut breakdowns: Vec<(f64, Vec<Vec<u64>>)> = Vec::new();
        for rate in rates {
            let period = Duration::from_secs_f64(1.0 / rate);
            let mut sent_at: HashMap<u64, u64> = HashMap::new();
            let mut sent_mono: HashMap<u64, u64> = HashMap::new();
            // Plan id → when it was received here (mono_ns).
            let mut got_mono: HashMap<u64, u64> = HashMap::new();
            let mut latencies: Vec<u64> = Vec::new();
            let mut planning: Vec<u64> = Vec::new();
            let start = Instant::now();
            let mut next = start;
            let mut sent = 0u64;
            let mut accumulated = 0.0;
            let mut receive = |plans: &Inbox<PlanMessage>,
                               status: &Inbox<PlannerStatus>,
                               latencies: &mut Vec<u64>,
                               got_mono: &mut HashMap<u64, u64>,
                               sent_at: &HashMap<u64, u64>|
             -> Result<(), IpcError> {
                plans.drain(|p| {
                    let (now, mono) = (now_ns(), mono_ns());
                    got_mono.insert(p.plan_id, mono);
                    if let Some(t) = sent_at.get(&p.observation_seq) {
                        latencies.push(now.saturating_sub(*t) / 1000);
                    }
                })?;
                status.drain(|s| {
                    if s.plan_id != last_plan {
                        last_plan = s.plan_id;
                        planning.push(s.last_planning_us);
                    }
                })?;
                Ok(())
            };
            while start.elapsed() < Duration::from_secs_f64(seconds) {
                seq += 1;
                accumulated += share;
                if accumulated >= 1.0 {
                    accumulated -= 1.0;
                    fork_x = if fork_x == 24.0 { 20.0 } else { 24.0 };
                }
                let msg = observation(fp, seq, fork_x);
                sent_at.insert(seq, msg.capture_ns);
                sent_mono.insert(seq, mono_ns());
                observations.send(&msg)?;
                sent += 1;
                next += period;
                // Receive while waiting for the next send, blocked on the events.
                while Instant::now() < next {
                    wait_until(next)?;
                    receive(&plans, &status, &mut latencies, &mut got_mono, &sent_at)?;
                }
            }
            let end = Instant::now() + Duration::from_millis(200);
            while Instant::now() < end {
                wait_until(end)?;
                receive(&plans, &status, &mut latencies, &mut got_mono, &sent_at)?;
            }
            let mut stages: Vec<Vec<u64>> = Vec::new();
            let text = std::fs::read_to_string(&log_path)?;
            for line in text.lines().filter_map(StageLine::parse) {
                let (Some(&sent), Some(&got)) =
                    (sent_mono.get(&line.seq), got_mono.get(&line.plan_id))
                else {
                    continue;
                };
                if let Some(b) = breakdown(&line, sent, got) {
                    stages.push(b);
                }
            }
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
            breakdowns.push((rate, stages));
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
        for (k, name) in stages().iter().enumerate() {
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
        Ok(())
    })
}
