//! The monitor's Zenoh side: one session (the bridge's configuration rules), a liveliness
//! subscriber on `spatula/*/alive` (with history: bridges already up are found at once), a
//! subscriber on `spatula/*/*` for the messages, and a `state` query for each robot that
//! appears, and again every [`REFRESH`] for the bridge's counters (which are on no key).
//! Everything goes into the [`Hub`] as [`Input`]s.

use std::sync::Arc;
use std::time::Duration;

use zenoh::bytes::Encoding;
use zenoh::pubsub::Subscriber;
use zenoh::sample::{Sample, SampleKind};
use zenoh::{Session, Wait};

use super::error::MonitorError;
use super::fleet::{Input, Topic};
use super::hub::Hub;
use super::routes::GoalSink;
use super::MonitorConfig;

/// How long a `state` query waits for the bridge.
const STATE_TIMEOUT: Duration = Duration::from_secs(3);

/// How often each robot's `state` is asked again (its bridge's counters).
pub const REFRESH: Duration = Duration::from_secs(5);

/// The Zenoh session and what is declared on it; dropping it undeclares them.
pub struct Watch {
    session: Session,
    _alive: Subscriber<()>,
    _data: Subscriber<()>,
    /// Dropped to stop the refresh thread.
    stop: Option<std::sync::mpsc::Sender<()>>,
    refresh: Option<std::thread::JoinHandle<()>>,
}

/// Asks every live robot's `state` every [`REFRESH`] until `stop` is dropped.
fn start_refresh(
    session: &Session,
    hub: &Arc<Hub>,
) -> Result<(std::sync::mpsc::Sender<()>, std::thread::JoinHandle<()>), MonitorError> {
    let (tx, rx) = std::sync::mpsc::channel::<()>();
    let (session, hub) = (session.clone(), hub.clone());
    let handle = std::thread::Builder::new()
        .name("state-refresh".into())
        .spawn(move || {
            while let Err(std::sync::mpsc::RecvTimeoutError::Timeout) = rx.recv_timeout(REFRESH) {
                for robot in hub.alive() {
                    ask_state(&session, &hub, &robot);
                }
            }
        })
        .map_err(|source| MonitorError::Thread {
            name: "state-refresh",
            source,
        })?;
    Ok((tx, handle))
}

fn zerr(what: &str) -> impl FnOnce(zenoh::Error) -> MonitorError + '_ {
    move |source| MonitorError::Zenoh {
        what: what.to_string(),
        source,
    }
}

/// `spatula/<robot>/<chunk>` → (robot, chunk).
fn split_key(key: &str) -> Option<(&str, &str)> {
    let mut parts = key.split('/');
    match (parts.next(), parts.next(), parts.next(), parts.next()) {
        (Some("spatula"), Some(robot), Some(chunk), None) => Some((robot, chunk)),
        _ => None,
    }
}

/// The Zenoh configuration of the monitor: the bridge's rules
/// ([`crate::config::session_config`]), and, unless a file says otherwise, a connect retry of
/// at most a second, so that a bridge started after the monitor is found quickly.
///
/// # Errors
/// [`MonitorError::Config`] as [`crate::config::session_config`].
pub fn zenoh_config(config: &MonitorConfig) -> Result<zenoh::Config, MonitorError> {
    let mut c = crate::config::session_config(&config.endpoints())?;
    if config.config_file.is_none() {
        let (key, value) = (
            "connect/retry",
            "{ period_init_ms: 250, period_max_ms: 1000, period_increase_factor: 2 }",
        );
        c.insert_json5(key, value)
            .map_err(|source| crate::BridgeError::ZenohConfig {
                what: format!("{key} = {value}"),
                source,
            })?;
    }
    Ok(c)
}

/// Asks `robot`'s `state` queryable, on a thread of its own (a Zenoh callback must not wait).
fn ask_state(session: &Session, hub: &Arc<Hub>, robot: &str) {
    let (session, hub, robot) = (session.clone(), hub.clone(), robot.to_string());
    let spawned = std::thread::Builder::new()
        .name("state-query".into())
        .spawn(move || {
            let key = format!("spatula/{robot}/state");
            let answer = match session.get(key.clone()).timeout(STATE_TIMEOUT).wait() {
                Ok(replies) => match replies.recv() {
                    Ok(reply) => match reply.result() {
                        Ok(s) => Ok(s.payload().to_bytes().to_vec()),
                        Err(e) => Err(format!("the bridge answered an error: {e:?}")),
                    },
                    Err(_) => Err(format!("no answer on {key} within {STATE_TIMEOUT:?}")),
                },
                Err(e) => Err(e.to_string()),
            };
            hub.apply(Input::State { robot, answer });
        });
    if let Err(e) = spawned {
        tracing::warn!("cannot start a state query: {e}");
    }
}

impl Watch {
    /// Opens the session and declares the subscribers.
    ///
    /// # Errors
    /// [`MonitorError`] if the configuration is wrong or Zenoh fails.
    pub fn start(config: &MonitorConfig, hub: Arc<Hub>) -> Result<Watch, MonitorError> {
        let session = zenoh::open(zenoh_config(config)?)
            .wait()
            .map_err(zerr("open the Zenoh session"))?;
        let alive = {
            let (hub, session2) = (hub.clone(), session.clone());
            session
                .liveliness()
                .declare_subscriber("spatula/*/alive")
                .history(true)
                .callback(move |sample: Sample| {
                    let key = sample.key_expr().as_str();
                    let Some((robot, _)) = split_key(key) else {
                        return;
                    };
                    match sample.kind() {
                        SampleKind::Put => {
                            tracing::info!("robot `{robot}` is up");
                            hub.apply(Input::Alive(robot.to_string()));
                            ask_state(&session2, &hub, robot);
                        }
                        SampleKind::Delete => {
                            tracing::info!("robot `{robot}` is gone");
                            hub.apply(Input::Gone(robot.to_string()));
                        }
                    }
                })
                .wait()
                .map_err(zerr("declare the liveliness subscriber on spatula/*/alive"))?
        };
        let data = {
            let hub = hub.clone();
            session
                .declare_subscriber("spatula/*/*")
                .callback(move |sample: Sample| {
                    if sample.kind() != SampleKind::Put {
                        return;
                    }
                    let key = sample.key_expr().as_str();
                    let Some((robot, topic)) =
                        split_key(key).and_then(|(r, c)| Some((r, Topic::of(c)?)))
                    else {
                        return;
                    };
                    hub.apply(Input::Sample {
                        robot: robot.to_string(),
                        topic,
                        payload: sample.payload().to_bytes().to_vec(),
                    });
                })
                .wait()
                .map_err(zerr("declare the subscriber on spatula/*/*"))?
        };
        let (stop, refresh) = start_refresh(&session, &hub)?;
        Ok(Watch {
            session,
            _alive: alive,
            _data: data,
            stop: Some(stop),
            refresh: Some(refresh),
        })
    }

    /// What puts the page's goals on Zenoh, through this session.
    pub fn goal_sink(&self) -> GoalPutter {
        GoalPutter {
            session: self.session.clone(),
        }
    }

    /// Stops the refresh and closes the session.
    pub fn close(mut self) {
        drop(self.stop.take());
        if let Some(h) = self.refresh.take() {
            let _ = h.join();
        }
        if let Err(e) = self.session.close().wait() {
            tracing::warn!("closing the Zenoh session: {e}");
        }
    }
}

/// Puts goals on `spatula/<robot>/goal`, as the bridge takes them ([`GoalSink`]).
pub struct GoalPutter {
    session: Session,
}

impl GoalSink for GoalPutter {
    fn put_goal(&self, robot: &str, goal: &serde_json::Value) -> Result<(), String> {
        self.session
            .put(format!("spatula/{robot}/goal"), goal.to_string())
            .encoding(Encoding::APPLICATION_JSON)
            .wait()
            .map_err(|e| e.to_string())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keys_split_into_robot_and_chunk() {
        assert_eq!(split_key("spatula/r1/plan"), Some(("r1", "plan")));
        assert_eq!(split_key("spatula/r1/plan/x"), None);
        assert_eq!(split_key("other/r1/plan"), None);
    }
}
