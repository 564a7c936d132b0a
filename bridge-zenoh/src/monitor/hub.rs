//! The fleet shared between Zenoh's callbacks (which change it) and the page's event streams
//! (which wait for changes): a [`Fleet`] under a lock, a version bumped at every change and a
//! condition variable to wake the streams.

use std::collections::HashMap;
use std::sync::{Condvar, Mutex, MutexGuard, PoisonError};
use std::time::Duration;

use super::fleet::{Fleet, Input};

struct Inner {
    fleet: Fleet,
    version: u64,
}

/// The shared fleet.
pub struct Hub {
    inner: Mutex<Inner>,
    changed: Condvar,
}

impl Default for Hub {
    fn default() -> Hub {
        Hub::new()
    }
}

/// Milliseconds since the Unix epoch.
pub fn now_ms() -> u64 {
    std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| u64::try_from(d.as_millis()).unwrap_or(u64::MAX))
}

impl Hub {
    /// An empty fleet.
    pub fn new() -> Hub {
        Hub {
            inner: Mutex::new(Inner {
                fleet: Fleet::new(),
                version: 0,
            }),
            changed: Condvar::new(),
        }
    }

    fn lock(&self) -> MutexGuard<'_, Inner> {
        self.inner.lock().unwrap_or_else(PoisonError::into_inner)
    }

    /// Takes `input` now, and wakes the streams if it changed a robot.
    pub fn apply(&self, input: Input) {
        let mut g = self.lock();
        if g.fleet.apply(input, now_ms()).is_some() {
            g.version += 1;
            self.changed.notify_all();
        }
    }

    /// The version now.
    pub fn version(&self) -> u64 {
        self.lock().version
    }

    /// Waits until the version is past `seen` or `timeout` passes; returns the version then.
    pub fn wait_past(&self, seen: u64, timeout: Duration) -> u64 {
        let g = self.lock();
        let (g, _) = self
            .changed
            .wait_timeout_while(g, timeout, |i| i.version <= seen)
            .unwrap_or_else(PoisonError::into_inner);
        g.version
    }

    /// The cards of the robots changed since `sent` (robot → version sent), and notes their
    /// versions in it.
    pub fn cards_since(&self, sent: &mut HashMap<String, u64>) -> Vec<serde_json::Value> {
        let g = self.lock();
        let mut cards = Vec::new();
        for r in g.fleet.robots() {
            if sent.get(&r.name) != Some(&r.version) {
                sent.insert(r.name.clone(), r.version);
                cards.push(Fleet::card(r));
            }
        }
        cards
    }

    /// Every robot's card, by name.
    pub fn cards(&self) -> Vec<serde_json::Value> {
        self.lock().fleet.robots().map(Fleet::card).collect()
    }

    /// The robots whose bridge is up, by name.
    pub fn alive(&self) -> Vec<String> {
        self.lock()
            .fleet
            .robots()
            .filter(|r| r.alive)
            .map(|r| r.name.clone())
            .collect()
    }

    /// Whether `robot` has been seen.
    pub fn knows(&self, robot: &str) -> bool {
        self.lock().fleet.robot(robot).is_some()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn streams_get_what_changed() {
        let hub = Hub::new();
        let mut sent = HashMap::new();
        assert!(hub.cards_since(&mut sent).is_empty());
        hub.apply(Input::Alive("a".into()));
        hub.apply(Input::Alive("b".into()));
        assert_eq!(hub.cards_since(&mut sent).len(), 2);
        assert!(hub.cards_since(&mut sent).is_empty());
        let v = hub.version();
        hub.apply(Input::Gone("b".into()));
        assert_eq!(hub.wait_past(v, Duration::from_millis(1)), v + 1);
        let changed = hub.cards_since(&mut sent);
        assert_eq!(changed.len(), 1);
        assert_eq!(changed[0]["name"], "b");
        assert_eq!(changed[0]["alive"], false);
        assert!(hub.knows("a") && !hub.knows("c"));
        assert_eq!(hub.alive(), ["a"]);
    }
}
