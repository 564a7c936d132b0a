//! `spatula demo`: planner, perception and control as three processes on one iceoryx2 bus,
//! watched until the table is set.

use std::path::PathBuf;
use std::process::{Child, Command};
use std::time::{Duration, Instant};

use iceoryx2::prelude::*;
use spatula_ipc::services::{config_with_prefix, node, remove_shm_files, unique_prefix, Transport};
use spatula_ipc::{Inbox, PlannerState, PlannerStatus};

use crate::{EXIT_BAD_INPUT, EXIT_NO, EXIT_OK};

/// One of the paper's experiments.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Experiment {
    /// G5: the robot holds the cup; fork and knife lie too close together for it
    Exp1,
    /// G5: fork and knife swapped, far enough apart for the cup
    Exp2,
    /// G5: the knowledge wants both utensils left of the cup; the knife lies right of it
    Exp3,
    /// PR2: the cup goes to table2, where the fork lies out of the layout
    Exp4,
    /// PR2: as exp4, with fork and knife too close together
    Exp5,
}

impl Experiment {
    /// `exp1` .. `exp5`, as on the command line.
    fn name(self) -> String {
        clap::ValueEnum::to_possible_value(&self)
            .map_or_else(String::new, |v| v.get_name().to_string())
    }
}

/// What `demo` was asked.
#[derive(Clone, Debug, PartialEq, Eq, clap::Args)]
pub struct DemoArgs {
    /// Which experiment to run
    #[arg(long, value_name = "EXP", value_enum, default_value_t = Experiment::Exp1)]
    pub experiment: Experiment,
    /// Let control fail, once, the first action written so, e.g. "pick(knife1, table1)"
    #[arg(long, value_name = "ACTION")]
    pub fail: Option<String>,
    /// Give up when the table is not set after this many milliseconds
    #[arg(long, value_name = "MS", default_value_t = 60_000)]
    pub timeout_ms: u64,
    /// Record the planner's run to this MCAP file (`serve --record`); `spatula replay`
    /// plays it back
    #[arg(long, value_name = "RUN.mcap")]
    pub record: Option<PathBuf>,
    /// Also run `spatula-bridge` (beside this executable) listening on ENDPOINT, e.g.
    /// tcp/127.0.0.1:7447, to watch the run with `spatula-monitor --connect ENDPOINT`
    #[arg(long, value_name = "ENDPOINT")]
    pub bridge: Option<String>,
    /// Wall time of one plan tick for control, in milliseconds (slower is easier to watch)
    #[arg(long, value_name = "MS")]
    pub tick_ms: Option<u64>,
}

/// The files of an experiment, found under `examples/domains/` of the working directory or of
/// the source tree the binary was built from.
fn experiment_files(exp: Experiment) -> Result<Vec<String>, String> {
    let names: &[&str] = match exp {
        Experiment::Exp1 | Experiment::Exp2 => &["g5.spl", "layout-right.spl"],
        Experiment::Exp3 => &["g5.spl", "layout-left.spl"],
        Experiment::Exp4 | Experiment::Exp5 => &["pr2.spl"],
    };
    let exp = exp.name();
    let dirs = [
        PathBuf::from("examples/domains"),
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("examples/domains"),
    ];
    let dir = dirs
        .iter()
        .find(|d| d.join("g5.spl").is_file())
        .ok_or("cannot find examples/domains/: run the demo from the repository")?;
    Ok(names
        .iter()
        .map(|n| dir.join(n))
        .chain(std::iter::once(dir.join(format!("{exp}.spl"))))
        .map(|p| p.to_string_lossy().into_owned())
        .collect())
}

fn terminate(children: &mut [Child]) {
    for c in children.iter() {
        // SIGTERM lets each process leave its iceoryx2 resources behind cleanly.
        // SAFETY: kill(2) on the pid of a child we spawned and have not reaped.
        unsafe {
            libc::kill(c.id() as libc::pid_t, libc::SIGTERM);
        }
    }
    let until = Instant::now() + Duration::from_secs(3);
    for c in children.iter_mut() {
        while Instant::now() < until {
            if let Ok(Some(_)) = c.try_wait() {
                break;
            }
            std::thread::sleep(Duration::from_millis(20));
        }
        if let Ok(None) = c.try_wait() {
            let _ = c.kill();
            let _ = c.wait();
        }
    }
}

/// Runs the demo; returns the exit status.
pub fn run(args: &DemoArgs) -> u8 {
    let exp = args.experiment.name();
    let files = match experiment_files(args.experiment) {
        Ok(f) => f,
        Err(msg) => {
            eprintln!("spatula: {msg}");
            return EXIT_BAD_INPUT;
        }
    };
    let timeout = Duration::from_millis(args.timeout_ms);
    let Ok(exe) = std::env::current_exe() else {
        eprintln!("spatula: cannot find my own executable");
        return EXIT_NO;
    };
    let prefix = unique_prefix("demo");
    let common = ["--robot", "demo", "--prefix", prefix.as_str()];
    let spawn = |args: Vec<&str>| Command::new(&exe).args(args).spawn();
    let mut serve_args = vec!["serve"];
    serve_args.extend(files.iter().map(String::as_str));
    serve_args.extend(common);
    let record = args
        .record
        .as_ref()
        .map(|p| p.to_string_lossy().into_owned());
    if let Some(r) = &record {
        serve_args.extend(["--record", r.as_str()]);
    }
    let mut perception_args = vec!["sim", "perception"];
    perception_args.extend(files.iter().map(String::as_str));
    perception_args.extend(common);
    perception_args.extend(["--rate", "20"]);
    let mut control_args = vec!["sim", "control"];
    control_args.extend(files.iter().map(String::as_str));
    control_args.extend(common);
    if let Some(f) = &args.fail {
        control_args.extend(["--fail", f.as_str()]);
    }
    let tick = args.tick_ms.map(|t| t.to_string());
    if let Some(t) = &tick {
        control_args.extend(["--tick-ms", t.as_str()]);
    }
    // The bridge: its own binary (the CLI has no Zenoh), beside ours.
    let bridge = exe.with_file_name("spatula-bridge");
    let mut bridge_args: Vec<&str> = files.iter().map(String::as_str).collect();
    bridge_args.extend(common);
    if let Some(endpoint) = &args.bridge {
        if !bridge.is_file() {
            eprintln!(
                "spatula: --bridge needs {} (cargo build -p spatula-bridge-zenoh)",
                bridge.display()
            );
            return EXIT_BAD_INPUT;
        }
        bridge_args.extend(["--listen", endpoint.as_str()]);
    }
    println!("[demo] {exp}: planner, perception and control on prefix `{prefix}`");
    let mut children = Vec::new();
    for args in [serve_args, perception_args, control_args] {
        match spawn(args) {
            Ok(c) => children.push(c),
            Err(e) => {
                eprintln!("spatula: cannot start a process: {e}");
                terminate(&mut children);
                return EXIT_NO;
            }
        }
    }
    if let Some(endpoint) = &args.bridge {
        match Command::new(&bridge).args(&bridge_args).spawn() {
            Ok(c) => children.push(c),
            Err(e) => {
                eprintln!("spatula: cannot start {}: {e}", bridge.display());
                terminate(&mut children);
                return EXIT_NO;
            }
        }
        println!(
            "[demo] bridge on {endpoint}: `spatula-monitor --connect {endpoint}` shows the run"
        );
    }
    let outcome = watch(&prefix, timeout);
    if args.bridge.is_some() {
        // The last status and feedback reach the bridge's watchers before it stops.
        std::thread::sleep(Duration::from_secs(1));
    }
    terminate(&mut children);
    let _ = remove_shm_files(&prefix);
    match outcome {
        Ok(true) => {
            println!("[demo] the table is set");
            if let Some(r) = &record {
                println!("[demo] recorded in {r}: `spatula replay {r}` plays it back");
            }
            EXIT_OK
        }
        Ok(false) => EXIT_NO,
        Err(e) => {
            eprintln!("[demo] error: {e}");
            EXIT_NO
        }
    }
}

/// Follows the planner's status until every goal holds (true), no plan exists or time is up
/// (false).
fn watch(prefix: &str, timeout: Duration) -> Result<bool, String> {
    let iox = config_with_prefix(prefix).map_err(|e| e.to_string())?;
    let node = node("spatula_demo", &iox).map_err(|e| e.to_string())?;
    let status = Inbox::<PlannerStatus>::open(&node, "demo").map_err(|e| e.to_string())?;
    let waitset = WaitSetBuilder::new()
        .create::<Transport>()
        .map_err(|e| format!("{e:?}"))?;
    let _guard = waitset
        .attach_notification(status.listener())
        .map_err(|e| format!("{e:?}"))?;
    let _tick = waitset
        .attach_interval(Duration::from_millis(100))
        .map_err(|e| format!("{e:?}"))?;
    let started = Instant::now();
    let mut last: Option<(u32, u64)> = None;
    let mut verdict: Option<bool> = None;
    waitset
        .wait_and_process(|_id| {
            {
                let _ = status.drain(|s| {
                    let key = (s.state, s.plan_id);
                    if last != Some(key) {
                        last = Some(key);
                        let state = s.state().map_or("?".into(), |st| format!("{st:?}"));
                        println!(
                            "[demo] planner: {state}, plan {}, {} observations, {} replans, {} kept, last plan in {} µs; latency {}",
                            s.plan_id, s.observations, s.replans, s.plans_kept, s.last_planning_us, s.latency()
                        );
                    }
                    match s.state() {
                        Ok(PlannerState::Done) if s.plan_id > 0 => verdict = Some(true),
                        Ok(PlannerState::Infeasible) => {
                            println!("[demo] no plan: {}", s.last_reason.as_str().unwrap_or("?"));
                            verdict = Some(false);
                        }
                        _ => {}
                    }
                });
            }
            if started.elapsed() >= timeout {
                println!("[demo] time is up before the table was set");
                verdict.get_or_insert(false);
            }
            if verdict.is_some() {
                CallbackProgression::Stop
            } else {
                CallbackProgression::Continue
            }
        })
        .map_err(|e| format!("{e:?}"))?;
    Ok(verdict.unwrap_or(false))
}
