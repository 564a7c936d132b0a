//! Test rig: the planner (`spatula serve`), the perception simulator and the bridge as child
//! processes on a unique iceoryx2 prefix, a Zenoh session on loopback with scouting off, and
//! a guard that ends the children (SIGTERM, then SIGKILL) and removes `/dev/shm/<prefix>*`.

#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Child, Command, ExitStatus, Stdio};
use std::sync::{Mutex, MutexGuard};
use std::time::{Duration, Instant};

use serde_json::Value;
use spatula_ipc::services::{remove_shm_files, unique_prefix};
use zenoh::handlers::FifoChannelHandler;
use zenoh::pubsub::Subscriber;
use zenoh::sample::Sample;
use zenoh::{Session, Wait};

/// The tests run one at a time: each starts three or four processes, and the machine has two
/// cores.
static SERIAL: Mutex<()> = Mutex::new(());

/// Takes the test lock (a failed test does not block the others).
pub fn serial() -> MutexGuard<'static, ()> {
    SERIAL.lock().unwrap_or_else(|e| e.into_inner())
}

/// Port `k` (0-9) of this test process: 20000 + (pid % 1200) * 10 + k. Each process gets a
/// block of ten ports, so parallel runs (other pids) and the tests of this run (other k) do
/// not collide; all below 32768, where Linux picks the local ports of outgoing connections.
pub fn port(k: u16) -> u16 {
    assert!(k < 10, "port index {k} out of the block");
    20000 + (std::process::id() % 1200) as u16 * 10 + k
}

/// `tcp/127.0.0.1:<port>`.
pub fn endpoint(port: u16) -> String {
    format!("tcp/127.0.0.1:{port}")
}

/// The domain files of experiment 1 (cup held; fork and knife on table1; goal: cup on table).
pub fn domain_files() -> Vec<String> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples/domains");
    ["g5.spl", "layout-right.spl", "exp1.spl"]
        .iter()
        .map(|f| dir.join(f).to_string_lossy().into_owned())
        .collect()
}

/// The bridge binary.
pub fn bridge_bin() -> PathBuf {
    PathBuf::from(env!("CARGO_BIN_EXE_spatula-bridge"))
}

/// The monitor binary.
pub fn monitor_bin() -> PathBuf {
    PathBuf::from(env!("CARGO_BIN_EXE_spatula-monitor"))
}

/// The planner binary, `target/debug/spatula` beside the bridge (or `$SPATULA_BIN`).
pub fn spatula_bin() -> PathBuf {
    let path = std::env::var_os("SPATULA_BIN")
        .map_or_else(|| bridge_bin().with_file_name("spatula"), PathBuf::from);
    assert!(
        path.is_file(),
        "the planner binary {} is missing: build it first with `cargo build -p spatula` \
         (or run `cargo test --workspace`, which builds it)",
        path.display()
    );
    path
}

/// Child processes on one iceoryx2 prefix, ended and cleaned up on drop.
pub struct Rig {
    /// The iceoryx2 prefix.
    pub prefix: String,
    /// The robot name.
    pub robot: String,
    dir: PathBuf,
    children: Vec<(String, Child)>,
}

impl Rig {
    /// A rig for robot `robot` on a fresh prefix.
    pub fn new(tag: &str, robot: &str) -> Rig {
        let prefix = unique_prefix(tag);
        let dir = std::env::temp_dir().join(format!("spatula-bridge-tests-{prefix}"));
        std::fs::create_dir_all(&dir).expect("temp dir");
        Rig {
            prefix,
            robot: robot.into(),
            dir,
            children: Vec::new(),
        }
    }

    /// Starts `program args` as `name`; its output goes to `<name>.log`.
    pub fn spawn(&mut self, name: &str, program: &Path, args: &[String]) {
        let log = std::fs::File::create(self.dir.join(format!("{name}.log"))).expect("log file");
        let err = log.try_clone().expect("log file");
        let child = Command::new(program)
            .args(args)
            .stdin(Stdio::null())
            .stdout(log)
            .stderr(err)
            .spawn()
            .unwrap_or_else(|e| panic!("cannot start {}: {e}", program.display()));
        self.children.push((name.into(), child));
    }

    fn common(&self) -> Vec<String> {
        let mut a = domain_files();
        a.extend([
            "--robot".into(),
            self.robot.clone(),
            "--prefix".into(),
            self.prefix.clone(),
        ]);
        a
    }

    /// Starts `spatula serve` for the rig's robot.
    pub fn planner(&mut self) {
        let mut args = vec!["serve".to_string()];
        args.extend(self.common());
        self.spawn("planner", &spatula_bin(), &args);
    }

    /// Starts `spatula sim perception` at `rate_hz`.
    pub fn perception(&mut self, rate_hz: u32) {
        let mut args = vec!["sim".to_string(), "perception".to_string()];
        args.extend(self.common());
        args.extend(["--rate".into(), rate_hz.to_string()]);
        self.spawn("perception", &spatula_bin(), &args);
    }

    /// Starts `spatula sim control` with `tick_ms` milliseconds per plan tick.
    pub fn control(&mut self, tick_ms: u64) {
        let mut args = vec!["sim".to_string(), "control".to_string()];
        args.extend(self.common());
        args.extend(["--tick-ms".into(), tick_ms.to_string()]);
        self.spawn("control", &spatula_bin(), &args);
    }

    /// Ends child `name` at once (SIGKILL, as a crash would), and reaps it.
    pub fn kill(&mut self, name: &str) {
        let mut child = self.take(name);
        let _ = child.kill();
        let _ = child.wait();
    }

    /// Starts the bridge as `name`, listening on `port`, with `extra` arguments.
    pub fn bridge(&mut self, name: &str, port: u16, extra: &[&str]) {
        let mut args = self.common();
        args.extend(["--listen".into(), endpoint(port)]);
        args.extend(extra.iter().map(|s| s.to_string()));
        self.spawn(name, &bridge_bin(), &args);
    }

    /// The pid of child `name`.
    pub fn pid(&self, name: &str) -> u32 {
        self.children
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, c)| c.id())
            .unwrap_or_else(|| panic!("no child {name}"))
    }

    /// Sends SIGTERM to `name` and waits (at most 10 s) for it to exit.
    pub fn stop(&mut self, name: &str) -> ExitStatus {
        let mut child = self.take(name);
        terminate(&mut child, Duration::from_secs(10))
    }

    /// Takes child `name` out of the children (panics if there is none).
    fn take(&mut self, name: &str) -> Child {
        let i = self
            .children
            .iter()
            .position(|(n, _)| n == name)
            .unwrap_or_else(|| panic!("no child {name}"));
        self.children.remove(i).1
    }

    /// Panics unless every child is still running (a bridge that could not bind its port,
    /// say).
    pub fn assert_running(&mut self) {
        let mut dead = Vec::new();
        for (name, c) in &mut self.children {
            if let Ok(Some(status)) = c.try_wait() {
                dead.push(format!("{name} exited with {status}"));
            }
        }
        assert!(dead.is_empty(), "{}\n{}", dead.join("; "), self.logs());
    }

    /// What every child printed so far.
    pub fn logs(&self) -> String {
        let mut out = String::new();
        if let Ok(entries) = std::fs::read_dir(&self.dir) {
            let mut paths: Vec<PathBuf> =
                entries.filter_map(|e| e.ok().map(|e| e.path())).collect();
            paths.sort();
            for p in paths {
                let text = std::fs::read_to_string(&p).unwrap_or_default();
                let tail: Vec<&str> = text.lines().rev().take(40).collect();
                out.push_str(&format!("--- {} ---\n", p.display()));
                for l in tail.iter().rev() {
                    out.push_str(l);
                    out.push('\n');
                }
            }
        }
        out
    }
}

fn terminate(child: &mut Child, patience: Duration) -> ExitStatus {
    // SAFETY: kill(2) on the pid of a child we spawned and have not reaped.
    unsafe {
        libc::kill(child.id() as libc::pid_t, libc::SIGTERM);
    }
    let until = Instant::now() + patience;
    while Instant::now() < until {
        if let Ok(Some(status)) = child.try_wait() {
            return status;
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    let _ = child.kill();
    child.wait().expect("wait for a killed child")
}

impl Drop for Rig {
    fn drop(&mut self) {
        // The bridge first, then the planner and the simulator.
        self.children.sort_by_key(|(n, _)| !n.starts_with("bridge"));
        for (_, c) in &mut self.children {
            terminate(c, Duration::from_secs(5));
        }
        if std::thread::panicking() {
            eprintln!("{}", self.logs());
        }
        let _ = remove_shm_files(&self.prefix);
        let _ = std::fs::remove_dir_all(&self.dir);
    }
}

/// A Zenoh session on loopback, peer mode, scouting off, connecting to `port`, listening
/// nowhere.
pub fn session_connecting_to(port: u16) -> Session {
    let mut c = zenoh::Config::default();
    let set = |c: &mut zenoh::Config, k: &str, v: &str| {
        c.insert_json5(k, v)
            .unwrap_or_else(|e| panic!("config {k} = {v}: {e}"))
    };
    set(&mut c, "mode", r#""peer""#);
    set(&mut c, "scouting/multicast/enabled", "false");
    set(&mut c, "scouting/gossip/enabled", "false");
    set(&mut c, "listen/endpoints", "[]");
    set(
        &mut c,
        "connect/endpoints",
        &format!(r#"["{}"]"#, endpoint(port)),
    );
    zenoh::open(c).wait().expect("open a zenoh session")
}

/// A subscriber on `key`.
pub fn subscribe(session: &Session, key: &str) -> Subscriber<FifoChannelHandler<Sample>> {
    session
        .declare_subscriber(key.to_string())
        .wait()
        .expect("declare a subscriber")
}

/// The samples waiting on `sub`, as JSON.
pub fn drain(sub: &Subscriber<FifoChannelHandler<Sample>>) -> Vec<Value> {
    let mut out = Vec::new();
    while let Ok(Some(s)) = sub.try_recv() {
        out.push(parse(&s));
    }
    out
}

/// A sample's payload as JSON.
pub fn parse(s: &Sample) -> Value {
    serde_json::from_slice(&s.payload().to_bytes())
        .unwrap_or_else(|e| panic!("{} is not JSON: {e}", s.key_expr()))
}

/// The first sample on `sub` within `timeout` for which `pred` holds.
pub fn wait_for(
    rig: &mut Rig,
    sub: &Subscriber<FifoChannelHandler<Sample>>,
    timeout: Duration,
    what: &str,
    mut pred: impl FnMut(&Value) -> bool,
) -> Value {
    let until = Instant::now() + timeout;
    let mut seen = Vec::new();
    while Instant::now() < until {
        if let Ok(Some(s)) = sub.recv_timeout(Duration::from_millis(200)) {
            let v = parse(&s);
            if pred(&v) {
                return v;
            }
            if seen.len() < 5 {
                seen.push(v);
            }
        }
        rig.assert_running();
    }
    panic!(
        "no {what} on {} within {timeout:?}; first others seen: {seen:?}\n{}",
        sub.key_expr(),
        rig.logs()
    );
}

/// Asks the bridge's `state` queryable; `None` if nobody answered.
pub fn query_state(session: &Session, robot: &str) -> Option<Value> {
    let replies = session
        .get(format!("spatula/{robot}/state"))
        .timeout(Duration::from_secs(3))
        .wait()
        .ok()?;
    while let Ok(r) = replies.recv() {
        if let Ok(s) = r.result() {
            return serde_json::from_slice(&s.payload().to_bytes()).ok();
        }
    }
    None
}

/// How many liveliness tokens `spatula/<robot>/alive` there are.
pub fn alive_tokens(session: &Session, robot: &str) -> usize {
    let Ok(replies) = session
        .liveliness()
        .get(format!("spatula/{robot}/alive"))
        .timeout(Duration::from_secs(2))
        .wait()
    else {
        return 0;
    };
    let mut n = 0;
    while let Ok(r) = replies.recv() {
        n += usize::from(r.result().is_ok());
    }
    n
}
