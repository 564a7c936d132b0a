//! `spatula-monitor` in a real browser: two robots (each `spatula serve` + `spatula sim
//! perception` + `spatula sim control` + `spatula-bridge`, on their own iceoryx2 prefix and
//! loopback port), one monitor (`--allow-goals`), and headless Chromium driven over the
//! DevTools protocol. Every check reads the page's DOM in the browser.
//!
//! Needs the planner binary (`cargo build -p spatula`) and Chromium (`apt-get install
//! chromium`; `.ci/run` installs it). Without Chromium the test fails, unless
//! `SPATULA_SKIP_BROWSER=1`, when it says it skipped. It saves screenshots as
//! `<target>/monitor-screenshot.png` (at the end) and `monitor-screenshot-running.png`
//! (while robot A's plan runs).

mod common;

use std::io::{Read, Write};
use std::net::TcpStream;
use std::path::PathBuf;
use std::sync::Arc;
use std::time::{Duration, Instant};

use common::*;
use headless_chrome::protocol::cdp::Page::CaptureScreenshotFormatOption;
use headless_chrome::{Browser, LaunchOptions, Tab};
use serde_json::Value;
use zenoh::Wait;

/// Milliseconds of wall time per plan tick for control: a 36-tick plan runs ~5 s, so each
/// action is on screen long enough to be seen running.
const TICK_MS: u64 = 150;

/// The browser, or why there is none (`None`: skipped on purpose).
fn chromium() -> Option<PathBuf> {
    match headless_chrome::browser::default_executable() {
        Ok(p) => Some(p),
        Err(e) if std::env::var("SPATULA_SKIP_BROWSER").as_deref() == Ok("1") => {
            eprintln!("SKIPPED: the monitor's browser test (SPATULA_SKIP_BROWSER=1; {e})");
            None
        }
        Err(e) => panic!(
            "the monitor's browser test needs Chromium and found none ({e}). Install it with \
             `sudo apt-get install -y chromium` (Debian; .ci/run does this), or point $CHROME \
             at a Chrome/Chromium binary, or set SPATULA_SKIP_BROWSER=1 to skip this test"
        ),
    }
}

/// Runs `body` (a JS function body that `return`s something) in the page; its value as JSON.
fn eval(tab: &Tab, body: &str) -> Value {
    let js = format!("JSON.stringify((() => {{ {body} }})())");
    let r = tab
        .evaluate(&js, false)
        .unwrap_or_else(|e| panic!("evaluating {body}: {e}"));
    match r.value {
        Some(Value::String(s)) => serde_json::from_str(&s).unwrap_or(Value::Null),
        _ => Value::Null,
    }
}

/// Polls `body` every 50 ms until `pred` holds of its value; returns the value and when.
fn until(
    tab: &Tab,
    within: Duration,
    what: &str,
    body: &str,
    mut pred: impl FnMut(&Value) -> bool,
    rigs: &mut [&mut Rig],
) -> (Value, Duration) {
    let start = Instant::now();
    let mut last = Value::Null;
    while start.elapsed() < within {
        last = eval(tab, body);
        if pred(&last) {
            return (last, start.elapsed());
        }
        for r in rigs.iter_mut() {
            r.assert_running();
        }
        std::thread::sleep(Duration::from_millis(50));
    }
    let logs: String = rigs.iter().map(|r| r.logs()).collect();
    panic!("{what}: not within {within:?}; last seen {last}\n{logs}");
}

/// The card of `robot` in JS.
fn card(robot: &str) -> String {
    format!(r#"document.querySelector('section.card[data-robot="{robot}"]')"#)
}

/// What the page shows of `robot`'s table1 and plan.
fn view(robot: &str) -> String {
    format!(
        r#"const c = {};
        if (!c) return null;
        const rect = (g) => ({{ object: g.dataset.object, action: g.dataset.action,
            x1: +g.dataset.x1, x2: +g.dataset.x2, y1: +g.dataset.y1, y2: +g.dataset.y2 }});
        const t = c.querySelector('svg.table[data-support="table1"]');
        return {{
          alive: c.dataset.alive === "true",
          gone: c.classList.contains("gone"),
          objects: t ? [...t.querySelectorAll("g.object")].map(rect) : [],
          placements: t ? [...t.querySelectorAll("g.placement")].map(rect) : [],
          actions: [...c.querySelectorAll("svg.plan g.action")].map((g) => [g.dataset.id, g.dataset.state]),
          errors: [...c.querySelectorAll("ul.errors li")].map((l) => l.textContent),
          p99: (c.querySelector('dd[data-field="p99"]') || {{}}).textContent,
        }};"#,
        card(robot)
    )
}

fn objects(v: &Value) -> Vec<&str> {
    let mut o: Vec<&str> = v["objects"]
        .as_array()
        .map(|a| a.iter().filter_map(|x| x["object"].as_str()).collect())
        .unwrap_or_default();
    o.sort();
    o
}

fn states(v: &Value) -> Vec<(String, String)> {
    v["actions"]
        .as_array()
        .map(|a| {
            a.iter()
                .map(|x| {
                    (
                        x[0].as_str().unwrap_or("?").to_string(),
                        x[1].as_str().unwrap_or("?").to_string(),
                    )
                })
                .collect()
        })
        .unwrap_or_default()
}

fn centre(r: &Value) -> (f64, f64) {
    let f = |k: &str| r[k].as_f64().unwrap_or(f64::NAN);
    ((f("x1") + f("x2")) / 2.0, (f("y1") + f("y2")) / 2.0)
}

/// Saves a PNG of the page as `<target>/<name>`; returns its path.
fn screenshot(tab: &Tab, name: &str) -> PathBuf {
    let png = tab
        .capture_screenshot(CaptureScreenshotFormatOption::Png, None, None, true)
        .expect("a screenshot");
    let tmp = PathBuf::from(env!("CARGO_TARGET_TMPDIR"));
    let path = tmp
        .parent()
        .map_or_else(|| tmp.clone(), PathBuf::from)
        .join(name);
    std::fs::write(&path, &png).expect("write the screenshot");
    path
}

/// One raw HTTP request to the monitor; the status code of its answer.
fn raw_status(port: u16, request: &[u8]) -> u16 {
    let mut s = TcpStream::connect(("127.0.0.1", port)).expect("connect to the monitor");
    s.set_read_timeout(Some(Duration::from_secs(5))).ok();
    let _ = s.write_all(request);
    let mut answer = String::new();
    let _ = s.read_to_string(&mut answer);
    answer
        .split(' ')
        .nth(1)
        .and_then(|c| c.parse().ok())
        .unwrap_or(0)
}

fn wait_for_http(port: u16, monitor: &mut Rig) {
    let until = Instant::now() + Duration::from_secs(20);
    while Instant::now() < until {
        if TcpStream::connect(("127.0.0.1", port)).is_ok() {
            return;
        }
        monitor.assert_running();
        std::thread::sleep(Duration::from_millis(50));
    }
    panic!("the monitor does not serve on {port}\n{}", monitor.logs());
}

fn robot(tag: &str, name: &str) -> Rig {
    let mut r = Rig::new(tag, name);
    r.planner();
    r.perception(20);
    r
}

/// The scenario of the monitor's issue, end to end in Chromium.
#[test]
fn the_page_follows_two_robots_live() {
    let Some(chrome) = chromium() else {
        return;
    };
    let _serial = serial();
    let started = Instant::now();
    let (port_a, port_b, http, extra) = (port(1), port(2), port(3), port(4));
    let mut a = robot("mon_a", "mon_a");
    let mut b = robot("mon_b", "mon_b");
    a.bridge("bridge", port_a, &[]);
    let mut monitor = Rig::new("mon_m", "monitor");
    monitor.spawn(
        "monitor",
        &monitor_bin(),
        &[
            "--connect".into(),
            endpoint(port_a),
            "--connect".into(),
            endpoint(port_b),
            // For this test's own session, which plays a broken robot.
            "--listen".into(),
            endpoint(extra),
            "--http".into(),
            format!("127.0.0.1:{http}"),
            "--allow-goals".into(),
        ],
    );
    wait_for_http(http, &mut monitor);

    let browser = Browser::new(
        LaunchOptions::default_builder()
            .path(Some(chrome))
            .headless(true)
            // Root in CI: Chromium's sandbox needs a user namespace it may not get.
            .sandbox(false)
            .window_size(Some((1600, 1500)))
            .idle_browser_timeout(Duration::from_secs(120))
            .build()
            .expect("launch options"),
    )
    .expect("start Chromium");
    let tab: Arc<Tab> = browser.new_tab().expect("a tab");
    tab.set_default_timeout(Duration::from_secs(20));
    let url = format!("http://127.0.0.1:{http}/");
    tab.navigate_to(&url).expect("navigate");
    tab.wait_until_navigated().expect("the page loads");

    // Robot B's bridge comes after the page: it appears too. Both within 3 s. (B takes
    // goals, A does not.)
    b.bridge("bridge", port_b, &["--allow-goals"]);
    let (_, t) = until(
        &tab,
        Duration::from_secs(3),
        "both robots listed, alive",
        r#"return [...document.querySelectorAll("section.card")]
             .filter((c) => c.dataset.alive === "true").map((c) => c.dataset.robot).sort();"#,
        |v| v == &serde_json::json!(["mon_a", "mon_b"]),
        &mut [&mut a, &mut b, &mut monitor],
    );
    println!(
        "both robots listed {:.2} s after B's bridge started (right after the page opened)",
        t.as_secs_f64()
    );

    // Each card: table1 with the fork and the knife where perception sees them, and the plan
    // (nothing done: no control yet), with its latency figures.
    for r in ["mon_a", "mon_b"] {
        let (v, _) = until(
            &tab,
            Duration::from_secs(5),
            &format!("{r}: table1's objects and the plan"),
            &view(r),
            |v| objects(v) == ["fork1", "knife1"] && !states(v).is_empty(),
            &mut [&mut a, &mut b, &mut monitor],
        );
        let s = states(&v);
        assert!(s.iter().all(|(_, st)| st == "todo"), "{r}: {s:?}");
        assert!(
            v["placements"].as_array().is_some_and(|p| !p.is_empty()),
            "{r}: no placement drawn: {v}"
        );
        assert!(v["p99"].as_str().is_some_and(|t| t.ends_with(" ms")), "{v}");
        let fork = &v["objects"][0];
        let (fx, _) = centre(fork);
        assert!((fx - 0.26).abs() < 0.01, "{r}: fork at {fork}");
    }

    // A goal from B's form that the domain has not: sent, refused by the bridge, and the
    // reason shown on B's card.
    let submitted = eval(
        &tab,
        &format!(
            r#"const f = {}.querySelector("form.goal-form");
            f.querySelector('[name="id"]').value = "42";
            f.querySelector('[name="predicate"]').value = "under";
            f.querySelector('[name="args"]').value = "cup1 table1";
            f.requestSubmit();
            return true;"#,
            card("mon_b")
        ),
    );
    assert_eq!(submitted, true);
    let goal_view = format!(
        r#"const c = {};
        return {{ sent: c.querySelector(".goal-result").textContent,
                  refused: [...c.querySelectorAll("ul.refusals li")].map((l) => l.textContent) }};"#,
        card("mon_b")
    );
    let (v, t) = until(
        &tab,
        Duration::from_secs(5),
        "mon_b: the refusal of goal 42 on its card",
        &goal_view,
        |v| {
            v["refused"].as_array().is_some_and(|r| {
                r.iter().any(|x| {
                    x.as_str()
                        .is_some_and(|x| x.contains("goal 42 refused") && x.contains("under"))
                })
            })
        },
        &mut [&mut a, &mut b, &mut monitor],
    );
    assert!(
        v["sent"]
            .as_str()
            .is_some_and(|s| s.contains("sent on spatula/mon_b/goal")),
        "{v}"
    );
    println!(
        "goal 42 refused on mon_b's card {:.0} ms after the form was sent: {}",
        t.as_secs_f64() * 1000.0,
        v["refused"][0]
    );

    // A broken robot: bad JSON on its keys shows on its card; the others go on.
    let session = session_connecting_to(extra);
    let _token = session
        .liveliness()
        .declare_token("spatula/mon_bad/alive")
        .wait()
        .expect("a token");
    for bad in ["{not json", r#"{"plan_id": "seven"}"#] {
        session
            .put("spatula/mon_bad/plan", bad)
            .wait()
            .expect("put");
    }
    until(
        &tab,
        Duration::from_secs(3),
        "the broken robot's card shows its errors",
        &view("mon_bad"),
        |v| v["errors"].as_array().is_some_and(|e| e.len() >= 2),
        &mut [&mut a, &mut b, &mut monitor],
    );
    // Bad HTTP is refused, and the page goes on.
    let host = format!("Host: 127.0.0.1:{http}\r\n");
    let big = format!("GET / HTTP/1.1\r\n{host}X: {}\r\n\r\n", "a".repeat(10_000));
    assert_eq!(raw_status(http, big.as_bytes()), 431);
    let brew = format!("BREW / HTTP/1.1\r\n{host}\r\n");
    assert_eq!(raw_status(http, brew.as_bytes()), 405);
    assert_eq!(raw_status(http, b"nonsense\r\n\r\n"), 400);
    let rebound = "GET /api/fleet HTTP/1.1\r\nHost: evil.example\r\n\r\n";
    assert_eq!(raw_status(http, rebound.as_bytes()), 403);
    let post = "POST /api/goal HTTP/1.1\r\nContent-Type: application/json\r\n\
                Content-Length: 99999\r\n\r\n";
    assert_eq!(raw_status(http, post.as_bytes()), 413);

    // Control starts: the running action is highlighted, done ones ticked.
    a.control(TICK_MS);
    b.control(TICK_MS);
    until(
        &tab,
        Duration::from_secs(5),
        "mon_a: an action running",
        &view("mon_a"),
        |v| states(v).iter().any(|(_, s)| s == "running"),
        &mut [&mut a, &mut b, &mut monitor],
    );
    let running_shot = screenshot(&tab, "monitor-screenshot-running.png");
    // The first placement on table1 not done yet: when its action is ticked, the object is
    // seen in its new place within 1 s.
    let (v, _) = until(
        &tab,
        Duration::from_secs(5),
        "mon_a: a placement on table1 ahead",
        &view("mon_a"),
        |v| v["placements"].as_array().is_some_and(|p| !p.is_empty()),
        &mut [&mut a, &mut b, &mut monitor],
    );
    let done: Vec<String> = states(&v)
        .into_iter()
        .filter(|(_, s)| s == "done")
        .map(|(id, _)| id)
        .collect();
    let target = v["placements"]
        .as_array()
        .and_then(|p| {
            p.iter().find(|x| {
                !done
                    .iter()
                    .any(|d| Some(d.as_str()) == x["action"].as_str())
            })
        })
        .cloned()
        .unwrap_or_else(|| panic!("no placement ahead: {v}"));
    let object = target["object"].as_str().unwrap_or("?").to_string();
    let action = target["action"].as_str().unwrap_or("?").to_string();
    until(
        &tab,
        Duration::from_secs(15),
        &format!("mon_a: {action} (placing {object}) ticked"),
        &view("mon_a"),
        |v| states(v).iter().any(|(id, s)| *id == action && s == "done"),
        &mut [&mut a, &mut b, &mut monitor],
    );
    let (tx, ty) = centre(&target);
    let (seen, moved_in) = until(
        &tab,
        Duration::from_secs(1),
        &format!("mon_a: {object} seen at its placement {target}"),
        &view("mon_a"),
        |v| {
            v["objects"].as_array().is_some_and(|o| {
                o.iter().any(|x| {
                    let (cx, cy) = centre(x);
                    x["object"] == object.as_str() && (cx - tx).hypot(cy - ty) < 0.01
                })
            })
        },
        &mut [&mut a, &mut b, &mut monitor],
    );
    println!(
        "{object} seen in its new place {:.0} ms after {action} was ticked",
        moved_in.as_secs_f64() * 1000.0
    );
    drop(seen);
    let (v, t) = until(
        &tab,
        Duration::from_secs(20),
        "mon_a: every action ticked, the cup seen on the table",
        &view("mon_a"),
        |v| {
            let s = states(v);
            !s.is_empty() && s.iter().all(|(_, st)| st == "done") && objects(v).len() == 3
        },
        &mut [&mut a, &mut b, &mut monitor],
    );
    println!(
        "mon_a: all {} actions ticked {:.1} s later",
        states(&v).len(),
        t.as_secs_f64()
    );

    // Robot A's bridge dies: its card is greyed within 2 s, its last state kept.
    a.kill("bridge");
    let (v, t) = until(
        &tab,
        Duration::from_secs(2),
        "mon_a greyed after its bridge was killed",
        &view("mon_a"),
        |v| v["gone"] == true,
        &mut [&mut b, &mut monitor],
    );
    println!(
        "mon_a shown gone {:.0} ms after its bridge was killed",
        t.as_secs_f64() * 1000.0
    );
    assert_eq!(objects(&v).len(), 3, "its tables are kept: {v}");
    let b_view = eval(&tab, &view("mon_b"));
    assert_eq!(b_view["alive"], true, "{b_view}");

    let shot = screenshot(&tab, "monitor-screenshot.png");
    println!(
        "screenshots: {} (robot A gone, B done) and {} (A running); the whole test took {:.1} s",
        shot.display(),
        running_shot.display(),
        started.elapsed().as_secs_f64()
    );
    let _ = session.close().wait();
}
