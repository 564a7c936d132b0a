//! The robot's processes as iceoryx2 nodes: each names its node for its role and its robot
//! (`spatula_control:<robot>`), so that a process can tell whether another one runs, and which
//! process it is, from the node list (iceoryx2 tells a dead node from a live one by a lock its
//! process held: a process killed with SIGKILL is seen dead at once).

use iceoryx2::config::Config;
use iceoryx2::node::NodeView;
use iceoryx2::prelude::*;

use crate::services::Transport;

/// A role of a robot process.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Role {
    /// `spatula serve`.
    Planner,
    /// Perception (`spatula sim perception`, or the robot's own).
    Perception,
    /// Control (`spatula sim control`, or the robot's own).
    Control,
}

impl Role {
    fn word(self) -> &'static str {
        match self {
            Role::Planner => "planner",
            Role::Perception => "perception",
            Role::Control => "control",
        }
    }
}

/// The node name of `role` for `robot`: `spatula_<role>:<robot>`.
pub fn node_name(role: Role, robot: &str) -> String {
    format!("spatula_{}:{robot}", role.word())
}

/// What the node list shows of one role.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Seen {
    /// The process ids of its live nodes.
    pub alive: Vec<u32>,
    /// How many of its nodes are dead (their process ended without removing them).
    pub dead: usize,
}

/// The nodes of `role` for `robot` under `config`'s prefix, live and dead; a node whose
/// details cannot be read counts as neither.
///
/// # Errors
/// iceoryx2 could not list the nodes (its directory is unreadable).
pub fn look(config: &Config, role: Role, robot: &str) -> Result<Seen, crate::IpcError> {
    let name = node_name(role, robot);
    let mut seen = Seen::default();
    let named = |d: &Option<iceoryx2::node::NodeDetails>| {
        d.as_ref().is_some_and(|d| d.name().as_str() == name)
    };
    Node::<Transport>::list(config, |state| {
        match &state {
            NodeState::Alive(v) if named(v.details()) => {
                if let Some(d) = v.details() {
                    seen.alive.push(d.process_id().value() as u32);
                }
            }
            NodeState::Dead(v) if named(v.details()) => seen.dead += 1,
            _ => {}
        }
        CallbackProgression::Continue
    })
    .map_err(|e| crate::IpcError::NodeList(format!("{e:?}")))?;
    Ok(seen)
}

/// After a clean exit: when no live node is left under `config`'s prefix, removes what
/// iceoryx2 keeps of the prefix in `/dev/shm` by design (its node counter,
/// `<prefix>…global_mgmt`), so that the last process to leave leaves nothing there. Returns how
/// many files went. Call it once this process' own node is dropped.
pub fn tidy_shm(config: &Config, prefix: &str) -> usize {
    let mut live = 0usize;
    let listed = Node::<Transport>::list(config, |state| {
        if let NodeState::Dead(v) = state {
            let _ = v.try_remove_stale_resources();
        } else {
            live += 1;
        }
        CallbackProgression::Continue
    });
    if listed.is_err() || live > 0 || prefix.is_empty() {
        return 0;
    }
    let Ok(dir) = std::fs::read_dir("/dev/shm") else {
        return 0;
    };
    let mut n = 0;
    for entry in dir.flatten() {
        let name = entry.file_name();
        let name = name.as_encoded_bytes();
        if name.starts_with(prefix.as_bytes())
            && name.ends_with(b"global_mgmt")
            && std::fs::remove_file(entry.path()).is_ok()
        {
            n += 1;
        }
    }
    n
}
