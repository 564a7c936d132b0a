//! Helpers of the cross-process tests (`ipc_*.rs`): child processes whose output is kept, a
//! [`Bus`] guard that owns them and cleans the test's iceoryx2 prefix on drop (even when the
//! test fails), and a [`Peer`] in the test process that publishes observations and goals and
//! follows the planner's plans and status with a WaitSet and deadlines.

#![allow(dead_code)]

use std::ffi::OsStr;
use std::io::{BufRead, BufReader, Read};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, ExitStatus, Stdio};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use iceoryx2::prelude::*;
use spatula_core::lang::{self, Source};
use spatula_core::model::Program;
use spatula_ipc::joined::Joined;
use spatula_ipc::services::{config_with_prefix, node, remove_shm_files, unique_prefix, Transport};
use spatula_ipc::{
    GoalRequest, Inbox, Name, Observation, ObservedObject, Outbox, PlanMessage, PlannerState,
    PlannerStatus, Pose,
};

use crate::util::{experiment, BIN};

/// How long a process gets to end after SIGTERM before it is SIGKILLed.
const TERM_GRACE: Duration = Duration::from_secs(5);

/// A child process; both output streams are collected, line by line, into one log.
pub struct Proc {
    /// Short name for messages (`serve`, `perception`, ...).
    pub name: String,
    child: Child,
    log: Arc<Mutex<String>>,
    open_streams: Arc<AtomicUsize>,
    status: Option<ExitStatus>,
}

fn collect(stream: impl Read + Send + 'static, tag: &'static str, proc: &Proc) {
    let log = Arc::clone(&proc.log);
    let open = Arc::clone(&proc.open_streams);
    open.fetch_add(1, Ordering::SeqCst);
    // Not joined: a grandchild (the demo's processes) may keep the pipe open.
    std::thread::spawn(move || {
        for line in BufReader::new(stream).lines() {
            let Ok(line) = line else { break };
            let mut l = log.lock().unwrap_or_else(|e| e.into_inner());
            l.push_str(tag);
            l.push_str(&line);
            l.push('\n');
        }
        open.fetch_sub(1, Ordering::SeqCst);
    });
}

impl Proc {
    /// Starts `program ARGS...` with piped output.
    pub fn spawn<S: AsRef<OsStr>>(name: &str, program: impl AsRef<OsStr>, args: &[S]) -> Proc {
        let program = program.as_ref();
        let mut child = Command::new(program)
            .args(args)
            .current_dir(crate::util::root())
            .env("PYTHONDONTWRITEBYTECODE", "1")
            .stdin(Stdio::null())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap_or_else(|e| panic!("cannot start {name} ({}): {e}", program.to_string_lossy()));
        let out = child.stdout.take().expect("piped stdout");
        let err = child.stderr.take().expect("piped stderr");
        let p = Proc {
            name: name.to_string(),
            child,
            log: Arc::new(Mutex::new(String::new())),
            open_streams: Arc::new(AtomicUsize::new(0)),
            status: None,
        };
        collect(out, "", &p);
        collect(err, "(stderr) ", &p);
        p
    }

    /// Its pid.
    pub fn pid(&self) -> libc::pid_t {
        self.child.id() as libc::pid_t
    }

    /// What it printed so far (stderr lines marked `(stderr)`).
    pub fn log(&self) -> String {
        self.log.lock().unwrap_or_else(|e| e.into_inner()).clone()
    }

    /// Whether it has not exited yet (reaps it if it has).
    pub fn alive(&mut self) -> bool {
        if self.status.is_none() {
            if let Ok(Some(s)) = self.child.try_wait() {
                self.status = Some(s);
            }
        }
        self.status.is_none()
    }

    /// Its exit status, once it has exited.
    pub fn status(&mut self) -> Option<ExitStatus> {
        self.alive();
        self.status
    }

    fn signal(&mut self, sig: libc::c_int) {
        if self.alive() {
            // SAFETY: kill(2) on the pid of our own child, which has not been reaped (so the
            // pid cannot have been reused).
            unsafe {
                libc::kill(self.pid(), sig);
            }
        }
    }

    /// Waits up to `timeout` for it to exit.
    pub fn wait_exit(&mut self, timeout: Duration) -> Option<ExitStatus> {
        let until = Instant::now() + timeout;
        while self.alive() && Instant::now() < until {
            std::thread::sleep(Duration::from_millis(10));
        }
        self.status()
    }

    /// Waits up to `timeout` for both output streams to close (everything printed is logged).
    pub fn wait_output(&self, timeout: Duration) {
        let until = Instant::now() + timeout;
        while self.open_streams.load(Ordering::SeqCst) > 0 && Instant::now() < until {
            std::thread::sleep(Duration::from_millis(10));
        }
    }

    /// SIGTERM, then waits; SIGKILL if it has not ended within [`TERM_GRACE`]. Returns the exit
    /// status and whether it needed the SIGKILL.
    pub fn terminate(&mut self) -> (Option<ExitStatus>, bool) {
        self.signal(libc::SIGTERM);
        if self.wait_exit(TERM_GRACE).is_some() {
            return (self.status, false);
        }
        self.kill9();
        (self.status, true)
    }

    /// SIGKILL, then waits (a crash).
    pub fn kill9(&mut self) {
        self.signal(libc::SIGKILL);
        if self.status.is_none() {
            self.status = self.child.wait().ok();
        }
    }

    /// Waits up to `timeout` for its log to contain `needle`.
    pub fn wait_log(&self, needle: &str, timeout: Duration) -> bool {
        let until = Instant::now() + timeout;
        loop {
            if self.log().contains(needle) {
                return true;
            }
            if Instant::now() >= until {
                return false;
            }
            std::thread::sleep(Duration::from_millis(10));
        }
    }
}

/// One test's robot bus: a unique prefix and robot name, and the processes started on it.
/// Dropping it ends every process (SIGTERM, then SIGKILL after a grace period) and removes what
/// the prefix left in `/dev/shm` and `/tmp/iceoryx2`; when the test is failing it prints the
/// processes' logs.
pub struct Bus {
    /// The iceoryx2 prefix of this test.
    pub prefix: String,
    /// The robot name of this test.
    pub robot: String,
    /// The iceoryx2 config for `prefix`.
    pub config: iceoryx2::config::Config,
    procs: Vec<Proc>,
}

impl Bus {
    /// A new bus for the test `tag`.
    pub fn new(tag: &str) -> Bus {
        set_log_level(LogLevel::Error);
        let prefix = unique_prefix(tag);
        // The prefix already isolates the test; a distinct robot name as well makes a mix-up
        // of the two visible.
        let robot = format!("r{}", prefix.trim_start_matches("sp").trim_end_matches('_'));
        let robot: String = robot.chars().take(64).collect();
        let config = config_with_prefix(&prefix).expect("unique_prefix gives a valid prefix");
        Bus {
            prefix,
            robot,
            config,
            procs: Vec::new(),
        }
    }

    /// `--robot R --prefix P`.
    pub fn common(&self) -> Vec<String> {
        vec![
            "--robot".into(),
            self.robot.clone(),
            "--prefix".into(),
            self.prefix.clone(),
        ]
    }

    /// Starts `program ARGS...` and returns its index.
    pub fn spawn<S: AsRef<OsStr>>(
        &mut self,
        name: &str,
        program: impl AsRef<OsStr>,
        args: &[S],
    ) -> usize {
        self.procs.push(Proc::spawn(name, program, args));
        self.procs.len() - 1
    }

    /// Starts `spatula ARGS...` and returns its index.
    pub fn spatula(&mut self, name: &str, args: &[String]) -> usize {
        self.spawn(name, BIN, args)
    }

    /// Starts `spatula serve FILES --robot R --prefix P EXTRA...`.
    pub fn serve(&mut self, files: &[PathBuf], extra: &[&str]) -> usize {
        let mut args = vec!["serve".to_string()];
        args.extend(files.iter().map(|f| f.to_string_lossy().into_owned()));
        args.extend(self.common());
        args.extend(extra.iter().map(|s| s.to_string()));
        self.spatula("serve", &args)
    }

    /// Starts `spatula sim ROLE FILES --robot R --prefix P EXTRA...`.
    pub fn sim(&mut self, role: &str, files: &[PathBuf], extra: &[&str]) -> usize {
        let mut args = vec!["sim".to_string(), role.to_string()];
        args.extend(files.iter().map(|f| f.to_string_lossy().into_owned()));
        args.extend(self.common());
        args.extend(extra.iter().map(|s| s.to_string()));
        self.spatula(role, &args)
    }

    /// The process at `i`.
    pub fn proc(&mut self, i: usize) -> &mut Proc {
        &mut self.procs[i]
    }

    /// Every process' log, for failure messages.
    pub fn logs(&self) -> String {
        let mut s = String::new();
        for p in &self.procs {
            s.push_str(&format!("--- {} (pid {})\n{}", p.name, p.pid(), p.log()));
        }
        s
    }

    /// Asserts that process `i` is running; panics with the logs otherwise.
    pub fn assert_alive(&mut self, i: usize) {
        if !self.procs[i].alive() {
            let status = self.procs[i].status();
            panic!(
                "{} exited ({status:?}):\n{}",
                self.procs[i].name,
                self.logs()
            );
        }
    }
}

/// Removes the files of `prefix` under the iceoryx2 root (`/tmp/iceoryx2`: service and node
/// records, event sockets); node directories left empty go too.
fn remove_root_files(prefix: &str) {
    /// Removes the files of `prefix` in `dir` (and, at the top, in its subdirectories);
    /// returns how many went.
    fn sweep(dir: &Path, prefix: &str, depth: u32) -> usize {
        let Ok(entries) = std::fs::read_dir(dir) else {
            return 0;
        };
        let mut removed = 0;
        for e in entries.flatten() {
            let path = e.path();
            let ours = e
                .file_name()
                .as_encoded_bytes()
                .starts_with(prefix.as_bytes());
            match e.file_type() {
                Ok(t) if t.is_dir() && depth < 2 => {
                    let here = sweep(&path, prefix, depth + 1);
                    // a node's directory (`nodes/<id>/`) that held our files and is now empty
                    if depth == 1 && here > 0 {
                        let _ = std::fs::remove_dir(&path);
                    }
                    removed += here;
                }
                Ok(_) if ours => removed += usize::from(std::fs::remove_file(&path).is_ok()),
                _ => {}
            }
        }
        removed
    }
    if !prefix.is_empty() {
        sweep(Path::new("/tmp/iceoryx2"), prefix, 0);
    }
}

impl Drop for Bus {
    fn drop(&mut self) {
        for p in &mut self.procs {
            p.signal(libc::SIGTERM);
        }
        let mut forced = Vec::new();
        for p in &mut self.procs {
            if p.wait_exit(TERM_GRACE).is_none() {
                p.kill9();
                forced.push(p.name.clone());
            }
        }
        if std::thread::panicking() {
            eprintln!(
                "=== prefix {} robot {}: logs of the processes\n{}",
                self.prefix,
                self.robot,
                self.logs()
            );
        }
        if !forced.is_empty() {
            eprintln!("warning: {forced:?} did not end on SIGTERM and were killed");
        }
        // What SIGKILLed processes left: clean it the iceoryx2 way, then sweep the rest.
        spatula_ipc::serve::clean_dead_nodes(&self.config);
        remove_root_files(&self.prefix);
        let _ = remove_shm_files(&self.prefix);
    }
}

/// The files of experiment 1 (`g5.spl layout-right.spl exp1.spl`).
pub fn exp1() -> Vec<PathBuf> {
    experiment(1)
}

/// Reads and checks `files` as the binary does.
pub fn program(files: &[PathBuf]) -> Program {
    let sources: Vec<Source> = files
        .iter()
        .map(|f| {
            let bytes = std::fs::read(f).unwrap_or_else(|e| panic!("{}: {e}", f.display()));
            Source::from_bytes(f.to_string_lossy().into_owned(), bytes)
                .unwrap_or_else(|e| panic!("{e}"))
        })
        .collect();
    lang::read(&sources).unwrap_or_else(|e| panic!("{e}"))
}

/// The domain fingerprint of `files`.
pub fn fingerprint_of(files: &[PathBuf]) -> u64 {
    spatula_ipc::fingerprint::fingerprint(&program(files))
}

/// `s` as a [`Name`].
pub fn name(s: &str) -> Name {
    Name::new(s).unwrap()
}

/// Wall-clock nanoseconds, as the planner compares capture times with control's stamps.
pub fn now_ns() -> u64 {
    spatula_ipc::sim::now_ns()
}

/// An object of `rect = [x1, x2, y1, y2]` (centimetres) as perception reports it in the
/// support's frame: centre and size in metres.
pub fn object_at(obj: &str, concept: &str, rect: [i64; 4]) -> ObservedObject {
    let [x1, x2, y1, y2] = rect.map(|v| v as f64 / 100.0);
    ObservedObject::new(
        name(obj),
        name(concept),
        Pose::from_xyz_yaw((x1 + x2) / 2.0, (y1 + y2) / 2.0, 0.0, 0.0),
        x2 - x1,
        y2 - y1,
    )
}

/// Where exp1.spl puts the fork and the knife on table1.
pub const FORK_RECT: [i64; 4] = [24, 28, 10, 26];
/// See [`FORK_RECT`].
pub const KNIFE_RECT: [i64; 4] = [32, 36, 10, 26];

/// Where the tests say table1 is in the robot frame (as the perception simulator does).
pub fn table_in_robot() -> Pose {
    Pose::from_xyz_yaw(0.6, -0.3, 0.7, 0.0)
}

/// An observation of table1 (frame 0, table1 at [`table_in_robot`]) with the fork and the
/// knife of exp1, the knife shifted by `knife_dx` centimetres along x.
pub fn table1(fp: u64, seq: u64, knife_dx: i64) -> Observation {
    let mut o = Observation::new(fp, seq, now_ns(), name("table1"));
    o.support_in_robot = table_in_robot();
    o.push(object_at("fork1", "fork", FORK_RECT)).unwrap();
    let [x1, x2, y1, y2] = KNIFE_RECT;
    o.push(object_at(
        "knife1",
        "knife",
        [x1 + knife_dx, x2 + knife_dx, y1, y2],
    ))
    .unwrap();
    o
}

/// `name(arg, ...)` of each action of `plan`.
pub fn action_texts(plan: &PlanMessage) -> Vec<String> {
    plan.actions()
        .iter()
        .map(spatula_ipc::sim::action_text)
        .collect()
}

/// The planner's state of a status, as text.
pub fn state_of(s: &PlannerStatus) -> String {
    s.state()
        .map_or_else(|_| format!("?{}", s.state), |st| format!("{st:?}"))
}

/// The test process' ports on the bus.
pub struct Ports {
    /// Observations to the planner.
    pub observations: Outbox<Observation>,
    /// Goal requests to the planner.
    pub goals: Outbox<GoalRequest>,
    /// The planner's plans.
    pub plans: Inbox<PlanMessage>,
    /// The planner's status.
    pub status: Inbox<PlannerStatus>,
}

/// What the test process has received.
#[derive(Default)]
pub struct Seen {
    /// The newest status.
    pub status: Option<PlannerStatus>,
    /// How many statuses arrived.
    pub statuses: u64,
    /// Every plan, in arrival order.
    pub plans: Vec<PlanMessage>,
}

impl Seen {
    /// The newest plan.
    pub fn plan(&self) -> Option<&PlanMessage> {
        self.plans.last()
    }

    /// A one-line summary, for failure messages.
    pub fn summary(&self) -> String {
        let plans: Vec<(u64, u32)> = self
            .plans
            .iter()
            .map(|p| (p.plan_id, p.n_actions))
            .collect();
        match &self.status {
            None => format!("no status yet; plans (id, actions) {plans:?}"),
            Some(s) => format!(
                "status #{} {}: plan {}, {} observations, {} replans, {} kept, {} rejected, \
                 planning {} µs, reason {:?}; plans (id, actions) {plans:?}",
                s.seq,
                state_of(s),
                s.plan_id,
                s.observations,
                s.replans,
                s.plans_kept,
                s.rejected,
                s.last_planning_us,
                s.last_reason.as_str().unwrap_or("?"),
            ),
        }
    }
}

/// The test process as a peer on the bus: a node, its ports, and what it has received. It plays
/// perception too: while it waits, it hands its observations' history to a planner that joins.
pub struct Peer {
    /// The fingerprint everything is checked against.
    pub fp: u64,
    /// The ports.
    pub ports: Ports,
    /// Woken when a subscriber of a topic with history joins.
    joined: Joined,
    /// What arrived.
    pub seen: Seen,
    seq: u64,
    goal_seq: u64,
    _node: Node<Transport>,
}

impl Peer {
    /// A node `test_peer` on `bus` with the four ports, checking against fingerprint `fp`.
    pub fn new(bus: &Bus, fp: u64) -> Peer {
        let n = node("test_peer", &bus.config).expect("test node");
        let ports = Ports {
            observations: Outbox::open(&n, &bus.robot).expect("observation outbox"),
            goals: Outbox::open(&n, &bus.robot).expect("goal outbox"),
            plans: Inbox::open(&n, &bus.robot).expect("plan inbox"),
            status: Inbox::open(&n, &bus.robot).expect("status inbox"),
        };
        let joined = Joined::open(&n, &bus.robot).expect("joined listener");
        Peer {
            fp,
            ports,
            joined,
            seen: Seen::default(),
            seq: 0,
            goal_seq: 0,
            _node: n,
        }
    }

    /// The next observation sequence number.
    pub fn next_seq(&mut self) -> u64 {
        self.seq += 1;
        self.seq
    }

    /// Publishes an observation.
    pub fn send_obs(&self, o: &Observation) {
        self.ports.observations.send(o).expect("send observation");
    }

    /// How many observations were numbered so far ([`next_seq`](Self::next_seq) starts at 1,
    /// and every test sends each number once).
    pub fn observations_sent(&self) -> u64 {
        self.seq
    }

    /// The next goal request sequence number.
    pub fn next_goal_seq(&mut self) -> u64 {
        self.goal_seq += 1;
        self.goal_seq
    }

    /// Publishes a goal request, numbered with [`next_goal_seq`](Self::next_goal_seq).
    pub fn send_goal(&mut self, g: &GoalRequest) {
        let g = g.with_seq(self.next_goal_seq());
        self.ports.goals.send(&g).expect("send goal");
    }

    /// Takes in what is pending (plans and status, each checked against the fingerprint).
    fn drain(ports: &Ports, seen: &mut Seen, fp: u64) {
        ports
            .plans
            .drain_checked(fp, |p| match p {
                Ok(p) => seen.plans.push(*p),
                Err(e) => panic!("the planner published an invalid plan: {e}"),
            })
            .expect("drain plans");
        ports
            .status
            .drain_checked(fp, |s| match s {
                Ok(s) => {
                    if let Some(old) = &seen.status {
                        assert!(
                            s.seq > old.seq,
                            "status seq went from {} to {}",
                            old.seq,
                            s.seq
                        );
                    }
                    seen.status = Some(*s);
                    seen.statuses += 1;
                }
                Err(e) => panic!("the planner published an invalid status: {e}"),
            })
            .expect("drain status");
    }

    /// Waits (WaitSet on the plan and status listeners, woken at least every `period`) until
    /// `check` returns `Some`, calling `tick` every `period`; panics after `timeout`, naming
    /// `what` and what was seen.
    pub fn until_ticking<T>(
        &mut self,
        what: &str,
        timeout: Duration,
        period: Duration,
        tick: impl FnMut(&mut Peer),
        check: impl FnMut(&Seen) -> Option<T>,
    ) -> T {
        match self.within(timeout, period, tick, check) {
            Some(v) => v,
            None => panic!(
                "timed out after {:?} waiting for {what}; seen: {}",
                timeout,
                self.seen.summary()
            ),
        }
    }

    /// [`until_ticking`](Self::until_ticking), but `None` after `timeout`.
    pub fn within<T>(
        &mut self,
        timeout: Duration,
        period: Duration,
        mut tick: impl FnMut(&mut Peer),
        mut check: impl FnMut(&Seen) -> Option<T>,
    ) -> Option<T> {
        let start = Instant::now();
        let until = start + timeout;
        let mut next_tick = start;
        loop {
            if Instant::now() >= next_tick {
                tick(self);
                next_tick += period;
            }
            {
                let waitset = WaitSetBuilder::new()
                    .create::<Transport>()
                    .expect("waitset");
                let _p = waitset
                    .attach_notification(self.ports.plans.listener())
                    .expect("attach");
                let _s = waitset
                    .attach_notification(self.ports.status.listener())
                    .expect("attach");
                let _j = waitset
                    .attach_notification(self.joined.listener())
                    .expect("attach");
                let now = Instant::now();
                let wait = next_tick
                    .min(until)
                    .saturating_duration_since(now)
                    .max(Duration::from_millis(1));
                waitset
                    .wait_and_process_once_with_timeout(|_| CallbackProgression::Stop, wait)
                    .expect("wait");
            }
            if self.joined.take().expect("joined events") {
                self.ports
                    .observations
                    .hand_history()
                    .expect("hand the observations' history");
            }
            Self::drain(&self.ports, &mut self.seen, self.fp);
            if let Some(v) = check(&self.seen) {
                return Some(v);
            }
            if Instant::now() >= until {
                return None;
            }
        }
    }

    /// [`until_ticking`](Self::until_ticking) with nothing to do on the ticks.
    pub fn until<T>(
        &mut self,
        what: &str,
        timeout: Duration,
        check: impl FnMut(&Seen) -> Option<T>,
    ) -> T {
        self.until_ticking(what, timeout, Duration::from_millis(100), |_| {}, check)
    }

    /// Waits for a status satisfying `pred`; returns it.
    pub fn status_where(
        &mut self,
        what: &str,
        timeout: Duration,
        pred: impl Fn(&PlannerStatus) -> bool,
    ) -> PlannerStatus {
        self.until(what, timeout, |s| s.status.filter(|st| pred(st)))
    }

    /// Waits for a plan whose id is above `after`; returns it.
    pub fn plan_after(&mut self, after: u64, timeout: Duration) -> PlanMessage {
        self.until(&format!("a plan with id > {after}"), timeout, |s| {
            s.plans.iter().find(|p| p.plan_id > after).copied()
        })
    }

    /// Sends good observations of table1 (see [`table1`]) every 50 ms until the planner has
    /// counted one more; returns that status. Sending again matters right after the planner
    /// starts: its subscriber may not exist yet, and the history of the observation topic only
    /// reaches a new subscriber with the publisher's next send.
    pub fn observe_until_counted(&mut self) -> PlannerStatus {
        let before = self.seen.status.map_or(0, |s| s.observations);
        self.until_ticking(
            "the planner to take in a good observation",
            Duration::from_secs(10),
            Duration::from_millis(50),
            |p: &mut Peer| {
                let seq = p.next_seq();
                p.send_obs(&table1(p.fp, seq, 0));
            },
            |s| s.status.filter(|st| st.observations > before),
        )
    }

    /// Lets `dur` pass while taking in what arrives.
    pub fn pump(&mut self, dur: Duration) {
        let until = Instant::now() + dur;
        self.until_ticking(
            "nothing",
            dur + Duration::from_secs(1),
            Duration::from_millis(20),
            |_| {},
            |_| (Instant::now() >= until).then_some(()),
        );
    }
}

/// Whether `s` is in state `st`.
pub fn is(s: &PlannerStatus, st: PlannerState) -> bool {
    s.state() == Ok(st)
}
