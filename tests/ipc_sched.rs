//! The planning thread's own scheduling (`serve --fifo PRIO --cpu N`, `spatula_ipc::sched`):
//! set on that thread alone, and refused with a clear error (exit 1), not a panic.

use std::time::Duration;

use crate::ipc_util::*;
use crate::util::BIN;

const SECS: fn(u64) -> Duration = Duration::from_secs;

/// `name: value` of `/proc/PID/task/TID/FILE`, the value's first word.
fn task_field(pid: libc::pid_t, tid: &str, file: &str, name: &str) -> Option<String> {
    let text = std::fs::read_to_string(format!("/proc/{pid}/task/{tid}/{file}")).ok()?;
    let line = text.lines().find(|l| l.starts_with(name))?;
    Some(
        line.split(':')
            .nth(1)?
            .split_whitespace()
            .next()?
            .to_string(),
    )
}

/// The first CPU this process may run on, if SCHED_FIFO is permitted here (tried on a thread
/// of its own): a machine or container without CAP_SYS_NICE cannot run the test.
fn fifo_cpu() -> Option<usize> {
    let permitted = std::thread::spawn(|| spatula_ipc::sched::run_fifo(1).is_ok());
    if !permitted.join().unwrap_or(false) {
        return None;
    }
    // SAFETY: a zeroed cpu_set_t is a valid empty set; sched_getaffinity writes at most its
    // size through the valid pointer, and CPU_ISSET reads it below CPU_SETSIZE.
    unsafe {
        let mut set: libc::cpu_set_t = std::mem::zeroed();
        let size = std::mem::size_of::<libc::cpu_set_t>();
        if libc::sched_getaffinity(0, size, &mut set) != 0 {
            return None;
        }
        (0..libc::CPU_SETSIZE as usize).find(|&c| libc::CPU_ISSET(c, &set))
    }
}

#[test]
fn ipc_sched_the_planning_thread_alone_runs_under_fifo_on_its_cpu() {
    let Some(cpu) = fifo_cpu() else {
        eprintln!("SCHED_FIFO is not permitted here: not tried");
        return;
    };
    let cpu_arg = cpu.to_string();
    let files = exp1();
    let fp = fingerprint_of(&files);
    let mut bus = Bus::new("schd");
    let mut peer = Peer::new(&bus, fp);
    let serve = bus.serve(&files, &["--fifo", "1", "--cpu", &cpu_arg]);
    let _ = peer.plan_after(0, SECS(10));
    let pid = bus.proc(serve).pid();
    // The log comes through a pipe, read by another thread: it may follow the plan.
    let said = bus.proc(serve).wait_log(
        &format!("the planning thread runs under SCHED_FIFO 1 on CPU {cpu}"),
        SECS(5),
    );
    assert!(said, "{}", bus.logs());
    // The planning thread is the process's first; no other is real-time.
    let tasks: Vec<String> = std::fs::read_dir(format!("/proc/{pid}/task"))
        .expect("the planner's tasks")
        .flatten()
        .map(|t| t.file_name().to_string_lossy().into_owned())
        .collect();
    for tid in &tasks {
        // `policy : 1` is SCHED_FIFO.
        let policy = task_field(pid, tid, "sched", "policy").unwrap_or_default();
        let cpus = task_field(pid, tid, "status", "Cpus_allowed_list").unwrap_or_default();
        if *tid == pid.to_string() {
            assert_eq!(policy, "1", "the planning thread's policy\n{}", bus.logs());
            assert_eq!(cpus, cpu_arg, "the planning thread's CPUs\n{}", bus.logs());
        } else {
            assert_eq!(policy, "0", "thread {tid} of the planner\n{}", bus.logs());
        }
    }
    bus.assert_alive(serve);
}

/// Starts serve with `extra` (through `wrapper`, if given) and waits for it to exit.
fn refused(tag: &str, wrapper: &[&str], extra: &[&str]) -> (Option<i32>, String) {
    let files = exp1();
    let mut bus = Bus::new(tag);
    let mut args: Vec<String> = wrapper.iter().map(|s| s.to_string()).collect();
    let program = if wrapper.is_empty() {
        BIN.to_string()
    } else {
        args.push(BIN.to_string());
        args.remove(0)
    };
    args.push("serve".into());
    args.extend(files.iter().map(|f| f.to_string_lossy().into_owned()));
    args.extend(bus.common());
    args.extend(extra.iter().map(|s| s.to_string()));
    let serve = bus.spawn("serve", program, &args);
    let status = bus.proc(serve).wait_exit(SECS(10));
    bus.proc(serve).wait_output(SECS(5));
    (status.and_then(|s| s.code()), bus.proc(serve).log())
}

#[test]
fn ipc_sched_a_cpu_refused_stops_the_planner_with_exit_1() {
    let (code, log) = refused("schcpu", &[], &["--cpu", "1023"]);
    assert_eq!(code, Some(1), "{log}");
    assert!(
        log.contains(
            "error: the planning thread: cannot pin to CPU 1023: Invalid argument (os error 22) \
             (no such CPU among those this process may use)"
        ),
        "{log}"
    );
    assert!(!log.contains("panicked"), "{log}");
}

#[test]
fn ipc_sched_fifo_refused_stops_the_planner_with_exit_1() {
    // Without CAP_SYS_NICE (and with RLIMIT_RTPRIO 0, the default) SCHED_FIFO is refused.
    let setpriv = [
        "/usr/bin/setpriv",
        "--bounding-set=-sys_nice",
        "--inh-caps=-sys_nice",
    ];
    let mut rtprio = libc::rlimit {
        rlim_cur: 0,
        rlim_max: 0,
    };
    // SAFETY: getrlimit writes one rlimit through a valid pointer.
    let limited = unsafe { libc::getrlimit(libc::RLIMIT_RTPRIO, &mut rtprio) } == 0;
    if !std::path::Path::new(setpriv[0]).exists() || !limited || rtprio.rlim_cur >= 10 {
        eprintln!(
            "no {} or an RLIMIT_RTPRIO of 10 or more: not tried",
            setpriv[0]
        );
        return;
    }
    let (code, log) = refused("schfifo", &setpriv, &["--fifo", "10"]);
    assert_eq!(code, Some(1), "{log}");
    assert!(
        log.contains(
            "error: the planning thread: cannot run under SCHED_FIFO at priority 10: Operation \
             not permitted (os error 1) (it needs CAP_SYS_NICE, or an RLIMIT_RTPRIO of at least \
             the priority: `ulimit -r`)"
        ),
        "{log}"
    );
    assert!(!log.contains("panicked"), "{log}");
}

#[test]
fn ipc_sched_priorities_out_of_range_are_bad_input() {
    for p in ["0", "100"] {
        let (code, log) = refused("schprio", &[], &["--fifo", p]);
        assert_eq!(code, Some(2), "--fifo {p}: {log}");
    }
}
