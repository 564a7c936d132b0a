//! A flood of bad messages (issue 10, item 10): every one is refused and counted, but the log
//! carries only the first few of each kind per second and then one summary line, "N similar
//! rejected in the last second", so that the logged and the summarised add up to the count.

use std::time::Duration;

use crate::ipc_util::*;

const SECS: fn(u64) -> Duration = Duration::from_secs;

/// The number in "... N similar rejected in the last second" (digits grouped by spaces).
fn summarised(line: &str) -> Option<u64> {
    let head = line.split(" similar rejected in the last second").next()?;
    if head.len() == line.len() {
        return None;
    }
    let digits: String = head
        .rsplit(|c: char| !(c.is_ascii_digit() || c == ' '))
        .next()?
        .chars()
        .filter(char::is_ascii_digit)
        .collect();
    digits.parse().ok()
}

#[test]
fn ipc_flood_rejections_are_logged_at_a_bounded_rate_with_a_summary() {
    let files = exp1();
    let fp = fingerprint_of(&files);
    let mut bus = Bus::new("flrj");
    let mut peer = Peer::new(&bus, fp);
    let serve = bus.serve(&files, &[]);
    peer.plan_after(0, SECS(10));
    peer.observe_until_counted();
    // 300 observations of another domain, in bursts of 3 the subscriber buffer holds.
    for i in 0..300 {
        let seq = peer.next_seq();
        peer.send_obs(&table1(fp ^ 1, seq, 0));
        if i % 3 == 2 {
            std::thread::sleep(Duration::from_millis(1));
        }
    }
    let s = peer.status_where("the flood to be counted", SECS(10), |s| s.rejected >= 100);
    // A second later, one more: it closes the flood's window, whose summary is logged then.
    peer.pump(Duration::from_millis(1100));
    let seq = peer.next_seq();
    peer.send_obs(&table1(fp ^ 1, seq, 0));
    let last = peer.status_where("the last one to be counted", SECS(10), |t| {
        t.rejected > s.rejected && t.seq > s.seq
    });
    peer.pump(Duration::from_millis(300));
    let total = peer.seen.status.map_or(last.rejected, |t| t.rejected);
    let log = bus.proc(serve).log();
    let logged = log.lines().filter(|l| l.contains("rejected: ")).count() as u64;
    let summed: u64 = log.lines().filter_map(summarised).sum();
    assert!(
        logged <= 10,
        "{logged} rejections logged one by one, out of {total}"
    );
    assert_eq!(
        logged + summed,
        total,
        "every rejection is logged or summarised:\n{log}"
    );
    bus.assert_alive(serve);
}
