//! Robot processes with nothing to do sleep (issue 10, item 12): `spatula serve` after its plan
//! and `spatula sim control` without a plan are not woken at all while nothing arrives (no
//! receive time-out, no interval), and a process that subscribes late is still handed the
//! latched plan and status at once.

use std::time::Duration;

use crate::ipc_util::*;

const SECS: fn(u64) -> Duration = Duration::from_secs;

/// Context switches of every thread of `pid` so far (each one a wake-up or a preemption).
fn switches(pid: libc::pid_t) -> u64 {
    let Ok(tasks) = std::fs::read_dir(format!("/proc/{pid}/task")) else {
        return 0;
    };
    tasks
        .flatten()
        .filter_map(|t| std::fs::read_to_string(t.path().join("status")).ok())
        .flat_map(|s| {
            s.lines()
                .filter(|l| l.contains("ctxt_switches"))
                .filter_map(|l| l.split_whitespace().nth(1)?.parse::<u64>().ok())
                .collect::<Vec<_>>()
        })
        .sum()
}

/// How many times process `i` of `bus` was switched in while `quiet` passed with nothing sent.
fn wakeups_while_quiet(bus: &mut Bus, i: usize, quiet: Duration) -> u64 {
    let pid = bus.proc(i).pid();
    let before = switches(pid);
    std::thread::sleep(quiet);
    let n = switches(pid) - before;
    eprintln!(
        "{}: {n} context switches in {quiet:?} with nothing to do",
        bus.proc(i).name
    );
    n
}

/// At most this many wake-ups in a quiet second (the scheduler may still move a sleeping
/// process now and then). Before: the planner woke 6 times a second, control 200 times.
const QUIET: u64 = 2;

#[test]
fn ipc_idle_serve_sleeps_when_nothing_arrives() {
    serve_sleeps("idsv", &[], false);
}

/// `--spin-us`: the planner polls a millisecond after each input, then sleeps as before; the
/// input taken while it spins is taken in.
#[test]
fn ipc_idle_serve_spinning_after_an_input_sleeps_when_nothing_arrives() {
    serve_sleeps("idspin", &["--spin-us", "1000"], true);
}

/// Serve with `extra` (and, if `observe`, an observation taken in after the first plan) is not
/// woken in a quiet second, and hands its latched plan and status to a late joiner.
fn serve_sleeps(tag: &str, extra: &[&str], observe: bool) {
    let files = exp1();
    let fp = fingerprint_of(&files);
    let mut bus = Bus::new(tag);
    let mut peer = Peer::new(&bus, fp);
    let serve = bus.serve(&files, extra);
    let first = peer.plan_after(0, SECS(10));
    peer.status_where("the status of the first plan", SECS(10), |s| {
        s.plan_id == first.plan_id
    });
    if observe {
        peer.observe_until_counted();
    }
    peer.pump(Duration::from_millis(300));
    let n = wakeups_while_quiet(&mut bus, serve, SECS(1));
    assert!(n <= QUIET, "serve woke {n} times in a quiet second");
    // A late joiner still gets the latched plan and status, at once.
    let mut late = Peer::new(&bus, fp);
    let p = late.plan_after(0, SECS(5));
    assert_eq!(p.plan_id, first.plan_id);
    late.status_where("the latched status", SECS(5), |s| {
        s.plan_id == first.plan_id
    });
    bus.assert_alive(serve);
}

#[test]
fn ipc_idle_control_without_a_plan_sleeps() {
    let files = exp1();
    let mut bus = Bus::new("idct");
    let control = bus.sim("control", &files, &[]);
    // Let it start and settle.
    std::thread::sleep(Duration::from_millis(500));
    bus.assert_alive(control);
    let n = wakeups_while_quiet(&mut bus, control, SECS(1));
    assert!(n <= QUIET, "control woke {n} times in a quiet second");
}
