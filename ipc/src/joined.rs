//! "A subscriber joined": how a publisher learns that a process subscribed to a topic with
//! history (the planner's plans and status, perception's observations), so that it hands the
//! history at once instead of polling for late joiners.
//!
//! iceoryx2 0.10 hands a new subscriber the history only when the publisher updates its
//! connections (`update_connections`, also part of every send), and nothing tells the
//! publisher a subscriber appeared. So every [`Inbox`] of a topic with history, once its
//! subscriber exists, notifies the event service `spatula/<robot>/joined` (no payload); the
//! planner and perception listen to it in their WaitSets and, woken, update the connections of
//! their outboxes and notify their listeners (`Outbox::hand_history`). They thus sleep for as
//! long as nothing arrives, and a restarted planner gets perception's last observations without
//! perception publishing again. A peer in another language does the same (`announce_joined` in
//! `ipc/python/spatula_iox.py`); a publisher that does not listen hands its history with its
//! next send only.
//!
//! [`Inbox`]: crate::Inbox

use iceoryx2::port::listener::Listener;
use iceoryx2::prelude::*;

use crate::services::{is_robot_name, IpcError, Transport};

/// The last part of the service name.
pub const SUFFIX: &str = "joined";

/// Notifiers the service allows at once (each joining process holds one only while it
/// announces itself).
const MAX_NOTIFIERS: usize = 16;

/// Listeners the service allows: the planner (and a second one while a restarted planner
/// replaces a dead one), perception processes, test peers.
const MAX_LISTENERS: usize = 8;

/// Nodes the service allows.
const MAX_NODES: usize = 32;

type Event = iceoryx2::service::port_factory::event::PortFactory<Transport>;

fn open(node: &Node<Transport>, robot: &str) -> Result<Event, IpcError> {
    if !is_robot_name(robot) {
        return Err(IpcError::BadRobotName(robot.to_string()));
    }
    let path = format!("spatula/{robot}/{SUFFIX}");
    let name = ServiceName::new(&path).map_err(|e| IpcError::BadName {
        what: "service name",
        name: path.clone(),
        reason: format!("{e:?}"),
    })?;
    node.service_builder(&name)
        .event()
        .max_notifiers(MAX_NOTIFIERS)
        .max_listeners(MAX_LISTENERS)
        .max_nodes(MAX_NODES)
        .open_or_create()
        .map_err(|source| IpcError::EventService {
            service: path,
            source,
        })
}

/// Tells the publishers of `robot` that a subscriber of a topic with history joined.
///
/// # Errors
/// [`IpcError`] from the service, the notifier or the notification.
pub fn announce(node: &Node<Transport>, robot: &str) -> Result<(), IpcError> {
    let event = open(node, robot)?;
    let notifier = event.notifier_builder().create()?;
    notifier.notify()?;
    Ok(())
}

/// A publisher's end (the planner's, perception's): a listener woken when a subscriber joined.
pub struct Joined {
    listener: Listener<Transport>,
    _event: Event,
}

impl Joined {
    /// Opens the service of `robot` and a listener on it.
    ///
    /// # Errors
    /// [`IpcError`] from the service or the listener.
    pub fn open(node: &Node<Transport>, robot: &str) -> Result<Joined, IpcError> {
        let event = open(node, robot)?;
        let listener = event.listener_builder().create()?;
        Ok(Joined {
            listener,
            _event: event,
        })
    }

    /// The listener, to attach to a WaitSet.
    pub fn listener(&self) -> &Listener<Transport> {
        &self.listener
    }

    /// Consumes the pending events; true if there were any.
    ///
    /// # Errors
    /// [`IpcError::Wait`].
    pub fn take(&self) -> Result<bool, IpcError> {
        let mut any = false;
        self.listener.try_wait(|_| any = true)?;
        Ok(any)
    }
}
