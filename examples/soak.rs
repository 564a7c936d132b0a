//! A soak run of `spatula serve`: minutes of mixed traffic, the peers killed and restarted.
//!
//! Starts the planner on experiment 1 as its own process, then runs, each as a process of its
//! own (this binary again, `--role`): a perception publishing observations of the table at
//! `--rate` Hz with noise below the tolerance and a real move of the fork every 4 s; a control
//! following the planner's status, each action 20 ms, one in ten failed. This process adds a
//! goal every 2 s and withdraws it a second later. One message in a hundred of every sender is
//! malformed (a NaN, an unknown name, a bad enum). Every `--restart-s` seconds perception and
//! control are killed (SIGKILL) and started again.
//!
//! At the end it prints the plans made, observation → plan latency (p50/p99/p99.9), the
//! planner's resident memory at the start and the end, and what was sent against what the
//! planner took in, refused and lost: every message sent must be one of the three (a sender
//! killed between a send and its count leaves one message ambiguous). Exit 1 if not.
//!
//! ```sh
//! cargo build --release && target/release/examples/soak --minutes 2
//! ```

#[path = "support/wake.rs"]
mod wake;

use std::collections::HashMap;
use std::fs::File;
use std::os::unix::fs::FileExt;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use clap::Parser;
use iceoryx2::prelude::*;
use spatula_core::lang::{read, Source};
use spatula_ipc::fingerprint::fingerprint;
use spatula_ipc::services::{
    config_with_prefix, node, remove_shm_files, unique_prefix, with_waitset,
};
use spatula_ipc::sim::now_ns;
use spatula_ipc::{
    ActionFeedback, FeedbackKind, GoalRequest, Inbox, IpcError, Name, Observation, ObservedObject,
    Outbox, PlanMessage, PlannerState, PlannerStatus, Pose, Transport,
};

const FILES: [&str; 3] = [
    "examples/domains/g5.spl",
    "examples/domains/layout-right.spl",
    "examples/domains/exp1.spl",
];
const ROBOT: &str = "soak";

/// A soak run of `spatula serve` (see the file's documentation).
#[derive(Parser)]
#[command(name = "soak", version)]
struct Cli {
    /// How long, in minutes
    #[arg(long, value_name = "M", default_value_t = 10.0)]
    minutes: f64,
    /// Observations per second
    #[arg(long, value_name = "HZ", default_value_t = 1000.0)]
    rate: f64,
    /// Perception and control are killed and restarted this often, in seconds
    #[arg(long, value_name = "S", default_value_t = 30.0)]
    restart_s: f64,
    /// The planner binary
    #[arg(long, value_name = "PATH", default_value = "target/release/spatula")]
    spatula: PathBuf,
    /// Internal: run as one of the peers
    #[arg(long, hide = true)]
    role: Option<String>,
    /// Internal: the peers' prefix
    #[arg(long, hide = true, default_value = "")]
    prefix: String,
    /// Internal: where a peer keeps its counts
    #[arg(long, hide = true)]
    counts: Option<PathBuf>,
    /// Internal: a peer's first sequence number and seed
    #[arg(long, hide = true, default_value_t = 1)]
    base: u64,
}

type Error = Box<dyn std::error::Error>;

/// A small deterministic generator (xorshift64*).
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_f491_4f6c_dd1d)
    }
    /// Uniform in [-1, 1).
    fn unit(&mut self) -> f64 {
        (self.next() >> 11) as f64 / (1u64 << 52) as f64 - 1.0
    }
}

/// What a peer sent, kept in a file so that it survives a SIGKILL: per kind, `[sent,
/// pending]`, where `pending` is 1 between the start of a send and its count (a kill then
/// leaves that one message ambiguous).
struct Counts {
    file: File,
    values: [u64; 6],
}

/// Slots of [`Counts`].
const OBS: usize = 0;
const FEEDBACK: usize = 2;
const MALFORMED: usize = 4;

impl Counts {
    fn create(path: &Path) -> Result<Counts, Error> {
        let c = Counts {
            file: File::create(path)?,
            values: [0; 6],
        };
        c.store()?;
        Ok(c)
    }
    fn store(&self) -> std::io::Result<()> {
        let bytes: Vec<u8> = self.values.iter().flat_map(|v| v.to_le_bytes()).collect();
        self.file.write_all_at(&bytes, 0)
    }
    /// Counts one message of `kind` around `send`.
    fn around<T>(
        &mut self,
        kind: usize,
        malformed: bool,
        send: impl FnOnce() -> Result<T, IpcError>,
    ) -> Result<T, Error> {
        self.values[kind + 1] = 1;
        self.store()?;
        let r = send()?;
        self.values[kind] += 1;
        self.values[kind + 1] = 0;
        if malformed {
            self.values[MALFORMED] += 1;
        }
        self.store()?;
        Ok(r)
    }
    /// What a peer counted; nothing if it was killed before it made its file.
    fn read(path: &Path) -> Result<[u64; 6], Error> {
        let bytes = match std::fs::read(path) {
            Ok(b) => b,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => Vec::new(),
            Err(e) => return Err(e.into()),
        };
        let mut v = [0u64; 6];
        for (k, chunk) in bytes.chunks_exact(8).take(6).enumerate() {
            v[k] = u64::from_le_bytes(chunk.try_into()?);
        }
        Ok(v)
    }
}

fn name(s: &str) -> Name {
    Name::new(s).unwrap_or(Name::EMPTY)
}

/// The program's fingerprint.
fn program_fingerprint() -> Result<u64, Error> {
    let texts: Vec<Source> = FILES
        .iter()
        .map(|f| Ok(Source::new(*f, std::fs::read_to_string(f)?)))
        .collect::<Result<_, std::io::Error>>()?;
    Ok(fingerprint(&read(&texts)?))
}

/// Perception: the table at `rate` Hz, noise of ±3 mm, the fork moved 4 cm every 4 s, one
/// observation in a hundred malformed.
fn perception(cli: &Cli, counts: &Path) -> Result<(), Error> {
    let fp = program_fingerprint()?;
    let iox = config_with_prefix(&cli.prefix)?;
    let node = node(&format!("soak_perception_{}", cli.base), &iox)?;
    let out = Outbox::<Observation>::open(&node, ROBOT)?;
    let mut counts = Counts::create(counts)?;
    let mut rng = Rng(cli.base.wrapping_mul(0x9e37_79b9_7f4a_7c15) | 1);
    let waitset = WaitSetBuilder::new()
        .create::<Transport>()
        .map_err(IpcError::waitset)?;
    let _tick = waitset
        .attach_interval(Duration::from_secs_f64(1.0 / cli.rate))
        .map_err(IpcError::waitset)?;
    let mut seq = cli.base;
    let mut failure: Option<Error> = None;
    let _ = waitset.wait_and_process(|_| {
        let moved = (now_ns() / 4_000_000_000) % 2 == 1;
        let fork_x = if moved { 0.20 } else { 0.24 };
        let mut o = Observation::new(fp, seq, now_ns(), name("table1"));
        o.support_in_robot = Pose::IDENTITY;
        let noise = 0.003;
        let malformed = seq.is_multiple_of(100);
        let x = |rng: &mut Rng, x: f64| x + noise * rng.unit();
        let fork_pose = if malformed && seq.is_multiple_of(200) {
            Pose::from_xyz_yaw(f64::NAN, 0.18, 0.0, 0.0)
        } else {
            Pose::from_xyz_yaw(x(&mut rng, fork_x + 0.02), 0.18, 0.0, 0.0)
        };
        let fork_name = if malformed && !seq.is_multiple_of(200) {
            "spoon9"
        } else {
            "fork1"
        };
        let _ = o.push(ObservedObject::new(
            name(fork_name),
            name("fork"),
            fork_pose,
            0.04,
            0.16,
        ));
        let _ = o.push(ObservedObject::new(
            name("knife1"),
            name("knife"),
            Pose::from_xyz_yaw(x(&mut rng, 0.34), 0.18, 0.0, 0.0),
            0.04,
            0.16,
        ));
        seq += 1;
        match counts.around(OBS, malformed, || out.send(&o)) {
            Ok(_) => CallbackProgression::Continue,
            Err(e) => {
                failure = Some(e);
                CallbackProgression::Stop
            }
        }
    });
    failure.map_or(Ok(()), Err)
}

/// Control: follows the status; each action 20 ms, one in ten failed; one feedback message in
/// a hundred malformed (an unknown kind).
fn control(cli: &Cli, counts: &Path) -> Result<(), Error> {
    let fp = program_fingerprint()?;
    let iox = config_with_prefix(&cli.prefix)?;
    let node = node(&format!("soak_control_{}", cli.base), &iox)?;
    let status = Inbox::<PlannerStatus>::open(&node, ROBOT)?;
    let out = Outbox::<ActionFeedback>::open(&node, ROBOT)?;
    let mut counts = Counts::create(counts)?;
    let mut rng = Rng(cli.base.wrapping_mul(0xbf58_476d_1ce4_e5b9) | 1);
    with_waitset(&[status.listener()], |waitset| {
        let mut seq = cli.base;
        let mut last: Option<PlannerStatus> = None;
        // (incarnation, plan, action, when it ends)
        let mut running: Option<(u64, u64, u32, Instant)> = None;
        let mut send =
            |counts: &mut Counts, inc: u64, plan: u64, action: u32, kind: FeedbackKind| {
                let mut fb =
                    ActionFeedback::new(fp, inc, plan, action, kind, 0, now_ns()).with_seq(seq);
                let malformed = seq.is_multiple_of(100);
                if malformed {
                    fb.kind = 99;
                }
                seq += 1;
                counts.around(FEEDBACK, malformed, || out.send(&fb))
            };
        loop {
            let timeout = running.map_or(Duration::from_secs(3600), |(_, _, _, end)| {
                end.saturating_duration_since(Instant::now())
            });
            let r = waitset
                .wait_and_process_once_with_timeout(|_| CallbackProgression::Stop, timeout)
                .map_err(IpcError::waitset)?;
            if matches!(r, iceoryx2::waitset::WaitSetRunResult::TerminationRequest) {
                return Ok(());
            }
            status.drain(|s| last = Some(*s))?;
            if let Some((inc, plan, action, end)) = running {
                if Instant::now() >= end {
                    let kind = if rng.next().is_multiple_of(10) {
                        FeedbackKind::Failed
                    } else {
                        FeedbackKind::Succeeded
                    };
                    send(&mut counts, inc, plan, action, kind)?;
                    running = None;
                }
            }
            if running.is_none() {
                if let Some(s) = last.filter(|s| {
                    s.plan_id != 0 && s.state().is_ok_and(|st| st == PlannerState::Executing)
                }) {
                    send(
                        &mut counts,
                        s.incarnation,
                        s.plan_id,
                        s.next_action,
                        FeedbackKind::Started,
                    )?;
                    running = Some((
                        s.incarnation,
                        s.plan_id,
                        s.next_action,
                        Instant::now() + Duration::from_millis(20),
                    ));
                    last = None; // wait for the status that follows
                }
            }
        }
    })
}

/// A child process, killed (SIGKILL) when dropped.
struct Peer(Child);

impl Peer {
    fn kill(&mut self, signal: i32) {
        // SAFETY: kill(2) on the pid of our own child, not yet reaped.
        unsafe {
            libc::kill(self.0.id() as libc::pid_t, signal);
        }
        let _ = self.0.wait();
    }
}

impl Drop for Peer {
    fn drop(&mut self) {
        if let Ok(None) = self.0.try_wait() {
            self.kill(libc::SIGKILL);
        }
    }
}

/// Removes this run's shared-memory files and its temporary files however the run ends.
struct Cleanup(String, Vec<PathBuf>);

impl Drop for Cleanup {
    fn drop(&mut self) {
        let _ = remove_shm_files(&self.0);
        for f in &self.1 {
            let _ = std::fs::remove_file(f);
        }
    }
}

/// Resident memory of process `pid`, KiB (0 if unknown).
fn rss_kib(pid: u32) -> u64 {
    std::fs::read_to_string(format!("/proc/{pid}/status"))
        .ok()
        .and_then(|s| {
            s.lines()
                .find_map(|l| l.strip_prefix("VmRSS:"))
                .and_then(|v| v.trim().trim_end_matches("kB").trim().parse().ok())
        })
        .unwrap_or(0)
}

fn percentile(sorted: &[u64], p: f64) -> u64 {
    if sorted.is_empty() {
        return 0;
    }
    let k = ((sorted.len() as f64 - 1.0) * p).round() as usize;
    sorted[k.min(sorted.len() - 1)]
}

/// The number before `what` in the planner's `stopped: ...` line.
fn counter(line: &str, what: &str) -> Option<u64> {
    line.split(", ").find_map(|part| {
        let part = part.rsplit(": ").next()?;
        let (n, rest) = part.split_once(' ')?;
        (rest == what).then(|| n.parse().ok()).flatten()
    })
}

fn main() -> Result<(), Error> {
    let cli = Cli::parse();
    // A peer killed leaves a dead node, cleaned by the next one with a warning: expected here.
    set_log_level(LogLevel::Error);
    match (cli.role.as_deref(), cli.counts.as_deref()) {
        (Some("perception"), Some(c)) => return perception(&cli, c),
        (Some("control"), Some(c)) => return control(&cli, c),
        (Some(r), _) => return Err(format!("unknown role {r} (or no --counts)").into()),
        (None, _) => {}
    }
    let fp = program_fingerprint()?;
    let prefix = unique_prefix("soak");
    let tmp = std::env::temp_dir();
    let log_path = tmp.join(format!("{prefix}.log"));
    let mut cleanup = Cleanup(prefix.clone(), vec![log_path.clone()]);
    let mut planner = Peer(
        Command::new(&cli.spatula)
            .arg("serve")
            .args(FILES)
            .args(["--robot", ROBOT, "--prefix", &prefix])
            .stdout(Stdio::from(File::create(&log_path)?))
            .spawn()
            .map_err(|e| {
                format!(
                    "cannot start {} (build it with `cargo build --release`): {e}",
                    cli.spatula.display()
                )
            })?,
    );
    let iox = config_with_prefix(&prefix)?;
    let node = node("soak_main", &iox)?;
    let plans = Inbox::<PlanMessage>::open(&node, ROBOT)?;
    let status = Inbox::<PlannerStatus>::open(&node, ROBOT)?;
    let observations = Inbox::<Observation>::open(&node, ROBOT)?;
    let goals = Outbox::<GoalRequest>::open(&node, ROBOT)?;
    with_waitset(&[plans.listener(), observations.listener()], |waitset| {
        // Blocks until a plan or observation event comes or `until`, whichever is first.
        let wait_until = |until: Instant| wake::wait_until(waitset, until);
        // Wait for the first plan: the planner is up.
        wake::first_plan(waitset, &plans, Duration::from_secs(10))?;
        let rss_start = rss_kib(planner.0.id());
        let exe = std::env::current_exe()?;
        let mut restarts = 0u64;
        let spawn = |role: &str, restarts: u64, cleanup: &mut Cleanup| -> Result<Peer, Error> {
            let counts = tmp.join(format!("{prefix}.{role}.{restarts}"));
            cleanup.1.push(counts.clone());
            let base = (restarts + 1) * 1_000_000_000;
            Ok(Peer(
                Command::new(&exe)
                    .args(["--role", role, "--prefix", &prefix, "--rate"])
                    .arg(cli.rate.to_string())
                    .arg("--counts")
                    .arg(&counts)
                    .args(["--base", &base.to_string()])
                    .spawn()?,
            ))
        };
        let mut peers = vec![
            spawn("perception", restarts, &mut cleanup)?,
            spawn("control", restarts, &mut cleanup)?,
        ];
        println!(
        "soak: {} min, observations at {} Hz, perception and control killed and restarted every \
         {} s, planner `spatula serve` on exp1 (pid {})",
        cli.minutes,
        cli.rate,
        cli.restart_s,
        planner.0.id()
    );
        let start = Instant::now();
        let end = start + Duration::from_secs_f64(cli.minutes * 60.0);
        let restart_every = Duration::from_secs_f64(cli.restart_s);
        let mut next_restart = start + restart_every;
        let mut next_goal = start + Duration::from_secs(2);
        let mut goal_added: Option<u64> = None;
        let (mut goal_seq, mut goals_sent, mut goals_malformed) = (1u64, 0u64, 0u64);
        let mut capture: HashMap<u64, u64> = HashMap::new();
        let mut latencies: Vec<u64> = Vec::new();
        let mut plan_ids: std::collections::HashSet<u64> = Default::default();
        let mut next_report = start + Duration::from_secs(30);
        while Instant::now() < end {
            let until = [end, next_restart, next_goal, next_report]
                .into_iter()
                .min()
                .unwrap_or(end);
            wait_until(until)?;
            observations.drain(|o| {
                capture.insert(o.seq, o.capture_ns);
            })?;
            plans.drain(|p| {
                plan_ids.insert(p.plan_id);
                if let Some(t) = capture.get(&p.observation_seq) {
                    latencies.push(now_ns().saturating_sub(*t) / 1000);
                }
            })?;
            if capture.len() > 100_000 {
                capture.clear();
            }
            let now = Instant::now();
            if now >= next_goal {
                let malformed = goal_seq.is_multiple_of(100);
                let g = match goal_added.take() {
                    Some(id) => GoalRequest::withdraw(fp, id),
                    None => {
                        let id = 100 + goal_seq;
                        goal_added = Some(id);
                        let pred = if malformed { "levitating" } else { "on" };
                        GoalRequest::add(fp, id, name(pred), &[name("knife1"), name("table1")])?
                    }
                };
                goals.send(&g.with_seq(goal_seq))?;
                goal_seq += 1;
                goals_sent += 1;
                goals_malformed += u64::from(malformed);
                next_goal = now + Duration::from_secs(1);
            }
            if now >= next_restart {
                restarts += 1;
                for p in &mut peers {
                    p.kill(libc::SIGKILL);
                }
                peers = vec![
                    spawn("perception", restarts, &mut cleanup)?,
                    spawn("control", restarts, &mut cleanup)?,
                ];
                next_restart = now + restart_every;
            }
            if now >= next_report {
                println!(
                    "  {:>4.0} s: {} plans, serve RSS {} KiB",
                    start.elapsed().as_secs_f64(),
                    plan_ids.len(),
                    rss_kib(planner.0.id())
                );
                next_report = now + Duration::from_secs(30);
            }
        }
        let mut status_last: Option<PlannerStatus> = None;
        status.drain(|s| status_last = Some(*s))?;
        let rss_end = rss_kib(planner.0.id());
        for p in &mut peers {
            p.kill(libc::SIGKILL);
        }
        // What is on its way is taken in; then the planner stops and says what it counted.
        std::thread::sleep(Duration::from_millis(500));
        planner.kill(libc::SIGTERM);
        let log = std::fs::read_to_string(&log_path)?;
        let stopped = log
            .lines()
            .rev()
            .find(|l| l.contains("stopped: "))
            .ok_or("the planner did not say what it counted")?;
        let get =
            |what: &str| counter(stopped, what).ok_or_else(|| format!("no `{what}` in: {stopped}"));
        let (taken_obs, taken_goals, taken_fb) =
            (get("observations")?, get("goals")?, get("feedback")?);
        let (rejected, dropped, out_of_order) = (
            get("rejected")?,
            get("lost in transport")?,
            get("out of order")?,
        );
        let replans = get("replans")?;
        let mut sent = [0u64; 6];
        for f in cleanup.1.iter().skip(1) {
            let c = Counts::read(f)?;
            for k in 0..6 {
                sent[k] += c[k];
            }
        }
        let (sent_obs, sent_fb, malformed) = (sent[OBS], sent[FEEDBACK], sent[MALFORMED]);
        let ambiguous = sent[OBS + 1] + sent[FEEDBACK + 1];
        let total_sent = sent_obs + sent_fb + goals_sent;
        let accounted = taken_obs + taken_goals + taken_fb + rejected + dropped;
        latencies.sort_unstable();
        println!("plans made: {} ({} replans)", replans + 1, replans);
        println!(
            "observation → plan: p50 {} µs, p99 {} µs, p99.9 {} µs ({} plans timed)",
            percentile(&latencies, 0.5),
            percentile(&latencies, 0.99),
            percentile(&latencies, 0.999),
            latencies.len()
        );
        println!(
            "serve RSS: {} KiB at start, {} KiB at the end",
            rss_start, rss_end
        );
        println!(
        "sent: {sent_obs} observations, {sent_fb} feedback, {goals_sent} goals ({} malformed), \
         {restarts} restarts of perception and control",
        malformed + goals_malformed
    );
        println!(
        "planner: {taken_obs} observations, {taken_goals} goals, {taken_fb} feedback taken in, \
         {rejected} rejected, {dropped} lost in transport, {out_of_order} out of order"
    );
        if let Some(s) = status_last {
            println!(
                "last status: plan {}, {} observations, {} rejected, {} dropped",
                s.plan_id, s.observations, s.rejected, s.dropped
            );
        }
        let diff = total_sent.abs_diff(accounted);
        if diff <= ambiguous {
            println!(
                "accounting: sent {total_sent} = taken in + rejected + lost {accounted}{}: ok",
                if ambiguous > 0 {
                    format!(" (within {ambiguous} message(s) a kill left uncounted)")
                } else {
                    String::new()
                }
            );
            Ok(())
        } else {
            println!(
            "accounting: sent {total_sent} != taken in + rejected + lost {accounted} (ambiguous \
             {ambiguous}): MISMATCH"
        );
            std::process::exit(1);
        }
    })
}
