//! What the monitor serves (its [`Handler`]):
//!
//! | path | method | what |
//! |---|---|---|
//! | `/`, `/app.js`, `/style.css` | GET, HEAD | the page ([`super::page`]) |
//! | `/events` | GET | the live updates ([`super::events`]) |
//! | `/api/fleet` | GET, HEAD | every robot's card, `{"robots": [...]}` |
//! | `/api/config` | GET, HEAD | `{"allow_goals", "units_per_metre"}` |
//! | `/api/goal` | POST | a goal (`application/json`, [`super::goal`]); 403 unless `--allow-goals` |
//!
//! Any other path is 404; a known path with another method 405 (with `Allow`). Served on
//! loopback, a request must name the monitor's own address in `Host` (403 otherwise, 400
//! without one): a page of another site that got its name pointed at 127.0.0.1 (DNS
//! rebinding) reads nothing and sends no goal.

use std::net::TcpStream;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Arc;

use serde_json::json;

use super::http::{Handler, Request, Response};
use super::hub::Hub;
use super::{events, goal, page};

/// Event streams served at once, at most (each holds a connection and a thread).
pub const MAX_STREAMS: usize = 16;

/// Where the page's goals go: `spatula/<robot>/goal` on Zenoh, in the monitor.
pub trait GoalSink: Send + Sync + 'static {
    /// Puts `goal` (the bridge's JSON) for `robot`.
    ///
    /// # Errors
    /// Why it could not be sent.
    fn put_goal(&self, robot: &str, goal: &serde_json::Value) -> Result<(), String>;
}

/// The monitor's routes.
pub struct Routes {
    hub: Arc<Hub>,
    goals: Option<Arc<dyn GoalSink>>,
    units_per_metre: f64,
    streams: AtomicUsize,
    hosts: Option<Vec<String>>,
}

impl Routes {
    /// Routes over `hub`; goals go to `goals` (`None`: read-only, `POST /api/goal` is 403).
    pub fn new(hub: Arc<Hub>, goals: Option<Arc<dyn GoalSink>>, units_per_metre: f64) -> Routes {
        Routes {
            hub,
            goals,
            units_per_metre,
            streams: AtomicUsize::new(0),
            hosts: None,
        }
    }

    /// Only requests whose `Host` is one of `hosts` (compared without case) are served.
    pub fn only_hosts(mut self, hosts: Vec<String>) -> Routes {
        self.hosts = Some(hosts.into_iter().map(|h| h.to_ascii_lowercase()).collect());
        self
    }

    /// The `Host` names a monitor on loopback `addr` answers to.
    pub fn loopback_hosts(addr: std::net::SocketAddr) -> Vec<String> {
        let p = addr.port();
        vec![
            format!("127.0.0.1:{p}"),
            format!("localhost:{p}"),
            format!("[::1]:{p}"),
            addr.to_string(),
        ]
    }

    /// The answer to `request`, or `None` for the event stream.
    pub fn answer(&self, request: &Request) -> Option<Response> {
        if let Some(hosts) = &self.hosts {
            match request.header("host") {
                None => return Some(Response::error(400, "no Host header")),
                Some(h) if !hosts.contains(&h.to_ascii_lowercase()) => {
                    return Some(Response::error(
                        403,
                        &format!("Host {h:?} is not this monitor's address"),
                    ))
                }
                Some(_) => {}
            }
        }
        let get = matches!(request.method.as_str(), "GET" | "HEAD");
        let not_allowed = |allow: &str| {
            Response::error(405, &format!("{} is not allowed here", request.method))
                .with("Allow", allow)
        };
        if let Some(a) = page::asset(&request.path) {
            return Some(if get {
                Response::new(200, a.content_type, a.body)
                    .with("Content-Security-Policy", page::CSP)
            } else {
                not_allowed("GET, HEAD")
            });
        }
        Some(match request.path.as_str() {
            "/events" if request.method == "GET" => return None,
            "/events" => not_allowed("GET"),
            "/api/fleet" if get => Response::json(200, &json!({"robots": self.hub.cards()})),
            "/api/config" if get => Response::json(
                200,
                &json!({"allow_goals": self.goals.is_some(), "units_per_metre": self.units_per_metre}),
            ),
            "/api/fleet" | "/api/config" => not_allowed("GET, HEAD"),
            "/api/goal" if request.method == "POST" => self.goal(request),
            "/api/goal" => not_allowed("POST"),
            _ => Response::error(404, "no such page"),
        })
    }

    fn goal(&self, request: &Request) -> Response {
        let Some(sink) = &self.goals else {
            return Response::error(
                403,
                "read-only: start spatula-monitor (and the bridge) with --allow-goals",
            );
        };
        let json_type = request.header("content-type").is_some_and(|t| {
            t.split(';')
                .next()
                .is_some_and(|m| m.trim() == "application/json")
        });
        if !json_type {
            // Also keeps other sites' plain form posts out (they cannot send this type
            // without asking first, and nobody answers their asking).
            return Response::error(415, "send the goal as application/json");
        }
        let g = match goal::from_form(&request.body) {
            Ok(g) => g,
            Err(e) => return Response::error(400, &e.to_string()),
        };
        if !self.hub.knows(&g.robot) {
            return Response::error(404, &format!("no robot {:?} seen", g.robot));
        }
        match sink.put_goal(&g.robot, &g.json) {
            Ok(()) => {
                tracing::info!("goal for `{}` sent: {}", g.robot, g.json);
                Response::json(
                    202,
                    &json!({"sent": g.json, "key": format!("spatula/{}/goal", g.robot)}),
                )
            }
            Err(e) => Response::error(502, &format!("cannot put the goal on Zenoh: {e}")),
        }
    }
}

impl Handler for Routes {
    fn handle(&self, request: Request, mut stream: TcpStream) {
        match self.answer(&request) {
            Some(r) => {
                let _ = r.write_to(&mut stream, request.method != "HEAD");
            }
            None => {
                if self.streams.fetch_add(1, Ordering::SeqCst) >= MAX_STREAMS {
                    let _ =
                        Response::error(503, "too many event streams").write_to(&mut stream, true);
                } else {
                    events::stream(&self.hub, stream);
                }
                self.streams.fetch_sub(1, Ordering::SeqCst);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::Mutex;

    #[derive(Default)]
    struct Sink(Mutex<Vec<(String, serde_json::Value)>>);

    impl GoalSink for Sink {
        fn put_goal(&self, robot: &str, goal: &serde_json::Value) -> Result<(), String> {
            self.0
                .lock()
                .map_err(|e| e.to_string())?
                .push((robot.into(), goal.clone()));
            Ok(())
        }
    }

    fn req(method: &str, path: &str, body: &str, json: bool) -> Request {
        let mut headers = Vec::new();
        if json {
            headers.push(("content-type".into(), "application/json".into()));
        }
        Request {
            method: method.into(),
            path: path.into(),
            headers,
            body: body.as_bytes().to_vec(),
        }
    }

    fn status(r: &Routes, m: &str, p: &str, body: &str) -> Option<u16> {
        r.answer(&req(m, p, body, true)).map(|x| x.status)
    }

    #[test]
    fn routes_and_refusals() {
        let hub = Arc::new(Hub::new());
        let r = Routes::new(hub.clone(), None, 100.0);
        assert_eq!(status(&r, "GET", "/", ""), Some(200));
        assert_eq!(status(&r, "HEAD", "/app.js", ""), Some(200));
        assert_eq!(status(&r, "POST", "/", ""), Some(405));
        assert_eq!(status(&r, "GET", "/events", ""), None);
        assert_eq!(status(&r, "DELETE", "/events", ""), Some(405));
        assert_eq!(status(&r, "GET", "/nope", ""), Some(404));
        assert_eq!(status(&r, "GET", "/api/fleet", ""), Some(200));
        assert_eq!(status(&r, "GET", "/api/goal", ""), Some(405));
        assert_eq!(status(&r, "POST", "/api/goal", "{}"), Some(403));
        let page = r.answer(&req("GET", "/", "", false)).unwrap();
        assert!(page
            .headers
            .iter()
            .any(|(n, _)| *n == "Content-Security-Policy"));
    }

    #[test]
    fn on_loopback_only_its_own_host() {
        let addr: std::net::SocketAddr = "127.0.0.1:8080".parse().unwrap();
        let r =
            Routes::new(Arc::new(Hub::new()), None, 100.0).only_hosts(Routes::loopback_hosts(addr));
        let with_host = |h: Option<&str>| {
            let mut q = req("GET", "/api/fleet", "", false);
            if let Some(h) = h {
                q.headers.push(("host".into(), h.into()));
            }
            r.answer(&q).map(|x| x.status)
        };
        assert_eq!(with_host(Some("127.0.0.1:8080")), Some(200));
        assert_eq!(with_host(Some("LOCALHOST:8080")), Some(200));
        assert_eq!(with_host(Some("evil.example:8080")), Some(403));
        assert_eq!(with_host(Some("127.0.0.1:9999")), Some(403));
        assert_eq!(with_host(None), Some(400));
    }

    #[test]
    fn goals_only_when_allowed_and_well_formed() {
        let hub = Arc::new(Hub::new());
        hub.apply(super::super::fleet::Input::Alive("r1".into()));
        let sink = Arc::new(Sink::default());
        let r = Routes::new(hub, Some(sink.clone()), 100.0);
        let form = r#"{"robot": "r1", "id": 5, "predicate": "on", "args": ["cup1", "table1"]}"#;
        assert_eq!(status(&r, "POST", "/api/goal", form), Some(202));
        assert_eq!(
            r.answer(&req("POST", "/api/goal", form, false))
                .map(|x| x.status),
            Some(415)
        );
        assert_eq!(status(&r, "POST", "/api/goal", "{oops"), Some(400));
        let stranger = form.replace("r1", "r9");
        assert_eq!(status(&r, "POST", "/api/goal", &stranger), Some(404));
        let sent = sink.0.lock().unwrap();
        assert_eq!(sent.len(), 1);
        assert_eq!(sent[0].0, "r1");
        assert_eq!(sent[0].1["predicate"], "on");
    }
}
