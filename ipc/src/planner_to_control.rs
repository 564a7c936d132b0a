//! Planner → control: the current plan.
//!
//! Service `spatula/<robot>/plan` (see [`crate::services`]); latched (history 1), each message
//! replaces the previous plan whole.

use iceoryx2::prelude::ZeroCopySend;

use crate::error::MessageError;
use crate::limits::{MAX_ACTIONS, MAX_ARGS};
use crate::name::Name;
use crate::perception_to_planner::{check_fingerprint, Pose};

/// One action of a plan, with its time bounds and, for an action that places an object, where.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, ZeroCopySend, bytemuck::Pod, bytemuck::Zeroable)]
#[type_name("spatula_PlannedAction_v1")]
pub struct PlannedAction {
    /// The operator (e.g. `pick`).
    pub name: Name,
    /// Its arguments (object names); entries past `n_args` are ignored.
    pub args: [Name; MAX_ARGS],
    /// How many entries of `args` are used.
    pub n_args: u32,
    /// 1 if `support`, `rect` and `target_in_robot` say where the action puts an object,
    /// 0 if they are unused.
    pub has_placement: u32,
    /// Bounds `[earliest, latest]` of the action's start, ticks.
    pub start: [i64; 2],
    /// Bounds `[earliest, latest]` of its end, ticks.
    pub end: [i64; 2],
    /// Its scheduled `[start, end]`, ticks (the earliest-time solution).
    pub scheduled: [i64; 2],
    /// The support the object is placed on.
    pub support: Name,
    /// The target rectangle `x1, x2, y1, y2` on the support, domain units.
    pub rect: [i64; 4],
    /// The centre of `rect` as a pose in the robot frame (orientation: the support's).
    pub target_in_robot: Pose,
}

const _: () = assert!(core::mem::size_of::<PlannedAction>() == 336);
const _: () = assert!(core::mem::align_of::<PlannedAction>() == 8);

impl PlannedAction {
    /// An action `name(args)` with the given time bounds and no placement.
    ///
    /// # Errors
    /// [`MessageError::TooMany`] past [`MAX_ARGS`] arguments.
    pub fn new(
        name: Name,
        args: &[Name],
        start: [i64; 2],
        end: [i64; 2],
        scheduled: [i64; 2],
    ) -> Result<PlannedAction, MessageError> {
        if args.len() > MAX_ARGS {
            return Err(MessageError::TooMany {
                field: "actions.n_args",
                index: 0,
                count: args.len() as u64,
                max: MAX_ARGS,
            });
        }
        let mut a: PlannedAction = bytemuck::Zeroable::zeroed();
        a.name = name;
        a.args[..args.len()].copy_from_slice(args);
        a.n_args = args.len() as u32;
        a.start = start;
        a.end = end;
        a.scheduled = scheduled;
        a.target_in_robot = Pose::IDENTITY;
        Ok(a)
    }

    /// The same action, placing its object in `rect` on `support`, at `target_in_robot`.
    pub fn with_placement(mut self, support: Name, rect: [i64; 4], target_in_robot: Pose) -> Self {
        self.has_placement = 1;
        self.support = support;
        self.rect = rect;
        self.target_in_robot = target_in_robot;
        self
    }

    /// The used arguments (at most [`MAX_ARGS`] even if `n_args` says more).
    pub fn args(&self) -> &[Name] {
        &self.args[..(self.n_args as usize).min(MAX_ARGS)]
    }

    /// Checks the action as `actions[index]`.
    fn check(&self, index: usize) -> Result<(), MessageError> {
        self.name.check("actions.name", index, true)?;
        if self.n_args as usize > MAX_ARGS {
            return Err(MessageError::TooMany {
                field: "actions.n_args",
                index,
                count: self.n_args.into(),
                max: MAX_ARGS,
            });
        }
        for (k, a) in self.args().iter().enumerate() {
            a.check("actions.args", index * MAX_ARGS + k, true)?;
        }
        for (field, [lo, hi]) in [
            ("actions.start", self.start),
            ("actions.end", self.end),
            ("actions.scheduled", self.scheduled),
        ] {
            if lo > hi {
                return Err(MessageError::BadInterval {
                    field,
                    index,
                    lo,
                    hi,
                });
            }
        }
        match self.has_placement {
            0 => {}
            1 => {
                self.support.check("actions.support", index, true)?;
                let [x1, x2, y1, y2] = self.rect;
                if x1 > x2 {
                    return Err(MessageError::BadInterval {
                        field: "actions.rect.x",
                        index,
                        lo: x1,
                        hi: x2,
                    });
                }
                if y1 > y2 {
                    return Err(MessageError::BadInterval {
                        field: "actions.rect.y",
                        index,
                        lo: y1,
                        hi: y2,
                    });
                }
                self.target_in_robot.check(
                    "actions.target_in_robot.translation",
                    "actions.target_in_robot.rotation",
                    index,
                )?;
            }
            value => {
                return Err(MessageError::BadEnum {
                    field: "actions.has_placement",
                    index,
                    value,
                })
            }
        }
        Ok(())
    }
}

/// The planner's current plan for one robot.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, ZeroCopySend, bytemuck::Pod, bytemuck::Zeroable)]
#[type_name("spatula_PlanMessage_v2")]
pub struct PlanMessage {
    /// Domain fingerprint ([`crate::fingerprint::fingerprint`]).
    pub fingerprint: u64,
    /// Identifies this plan; feedback names it. Increases with every new plan.
    pub plan_id: u64,
    /// `seq` of the last observation the plan accounts for.
    pub observation_seq: u64,
    /// How many entries of `actions` are used.
    pub n_actions: u32,
    /// Explicit padding, zero.
    pub _pad: u32,
    /// The planner's incarnation: a number drawn when the planner process starts. Plan ids
    /// start at 1 again in a restarted planner; a peer tells its plans apart by this.
    pub incarnation: u64,
    /// The actions, by earliest start; entries past `n_actions` are ignored.
    pub actions: [PlannedAction; MAX_ACTIONS],
}

const _: () = assert!(core::mem::size_of::<PlanMessage>() == 21544);
const _: () = assert!(core::mem::align_of::<PlanMessage>() == 8);

impl PlanMessage {
    /// An empty plan.
    pub fn new(fingerprint: u64, plan_id: u64, observation_seq: u64) -> Self {
        let mut p: PlanMessage = bytemuck::Zeroable::zeroed();
        p.head(fingerprint, plan_id, observation_seq);
        p
    }

    /// [`PlanMessage::new`] made on the heap, zeroed there (no 21 KB copy from the stack).
    pub fn boxed(fingerprint: u64, plan_id: u64, observation_seq: u64) -> Box<Self> {
        let mut p: Box<PlanMessage> = bytemuck::zeroed_box();
        p.head(fingerprint, plan_id, observation_seq);
        p
    }

    /// Writes the header of plan `plan_id` over this message: for one written in place (a
    /// loaned sample, [`crate::services::Outbox::loan`]).
    pub fn head(&mut self, fingerprint: u64, plan_id: u64, observation_seq: u64) {
        self.fingerprint = fingerprint;
        self.plan_id = plan_id;
        self.observation_seq = observation_seq;
    }

    /// Makes the message all zeros again, writing only its header and the actions it holds:
    /// past them, a message filled by [`push`](Self::push) from all zeros is zero already (as
    /// every message the planner writes is). One whose `n_actions` is past [`MAX_ACTIONS`] is
    /// zeroed whole. For a message written in place, in a loaned sample that held the last one
    /// ([`crate::services::Outbox::loan`]): for a plan of 7 actions, 2.4 KB written, not 21.5 KB.
    pub fn clear(&mut self) {
        let n = self.n_actions as usize;
        let used = if n > MAX_ACTIONS {
            &mut self.actions[..]
        } else {
            &mut self.actions[..n]
        };
        bytemuck::fill_zeroes(used);
        self.fingerprint = 0;
        self.plan_id = 0;
        self.observation_seq = 0;
        self.n_actions = 0;
        self._pad = 0;
        self.incarnation = 0;
    }

    /// The used actions (at most [`MAX_ACTIONS`] even if `n_actions` says more).
    pub fn actions(&self) -> &[PlannedAction] {
        &self.actions[..(self.n_actions as usize).min(MAX_ACTIONS)]
    }

    /// Appends an action.
    ///
    /// # Errors
    /// [`MessageError::TooMany`] when [`MAX_ACTIONS`] are already there.
    pub fn push(&mut self, action: PlannedAction) -> Result<(), MessageError> {
        let n = self.n_actions as usize;
        if n >= MAX_ACTIONS {
            return Err(MessageError::TooMany {
                field: "n_actions",
                index: 0,
                count: n as u64 + 1,
                max: MAX_ACTIONS,
            });
        }
        self.actions[n] = action;
        self.n_actions += 1;
        Ok(())
    }

    /// Checks the plan: fingerprint, `n_actions`, and for each used action its names
    /// (non-empty), `n_args`, `lo <= hi` of `start`, `end` and `scheduled`, `has_placement`
    /// (0 or 1) and, when placed, the support's name, `x1 <= x2`, `y1 <= y2` and the target
    /// pose (finite, unit quaternion).
    ///
    /// # Errors
    /// The first fault found, as a [`MessageError`].
    pub fn validate(&self, expected_fingerprint: u64) -> Result<(), MessageError> {
        check_fingerprint(expected_fingerprint, self.fingerprint)?;
        if self.n_actions as usize > MAX_ACTIONS {
            return Err(MessageError::TooMany {
                field: "n_actions",
                index: 0,
                count: self.n_actions.into(),
                max: MAX_ACTIONS,
            });
        }
        for (i, a) in self.actions().iter().enumerate() {
            a.check(i)?;
        }
        Ok(())
    }
}
