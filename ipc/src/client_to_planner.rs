//! Client → planner: add or withdraw a goal.
//!
//! Service `spatula/<robot>/goal` (see [`crate::services`]).

use iceoryx2::prelude::ZeroCopySend;

use crate::error::MessageError;
use crate::limits::MAX_ARGS;
use crate::name::Name;
use crate::perception_to_planner::check_fingerprint;

/// What a [`GoalRequest`] asks for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u32)]
pub enum GoalOp {
    /// Add the goal `predicate(args)` under `id`.
    Add = 1,
    /// Withdraw the goal added under `id` (predicate and args are ignored).
    Withdraw = 2,
}

impl GoalOp {
    /// The operation for a wire value.
    ///
    /// # Errors
    /// [`MessageError::BadEnum`] (`field: "op"`).
    pub fn from_u32(value: u32) -> Result<GoalOp, MessageError> {
        match value {
            1 => Ok(GoalOp::Add),
            2 => Ok(GoalOp::Withdraw),
            _ => Err(MessageError::BadEnum {
                field: "op",
                index: 0,
                value,
            }),
        }
    }
}

/// Adds or withdraws a goal `predicate(args...)`.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, ZeroCopySend, bytemuck::Pod, bytemuck::Zeroable)]
#[type_name("spatula_GoalRequest_v2")]
pub struct GoalRequest {
    /// Domain fingerprint ([`crate::fingerprint::fingerprint`]).
    pub fingerprint: u64,
    /// The client's id for this goal (a withdraw names the add it cancels).
    pub id: u64,
    /// Sequence number of the sending publisher: one more for every request it sends (any
    /// start; wraps). The planner counts the gaps as requests lost in transport. (New in `_v2`.)
    pub seq: u64,
    /// [`GoalOp`]: 1 add, 2 withdraw.
    pub op: u32,
    /// How many entries of `args` are used.
    pub n_args: u32,
    /// The goal's predicate (e.g. `on`).
    pub predicate: Name,
    /// Its arguments (object names); entries past `n_args` are ignored.
    pub args: [Name; MAX_ARGS],
}

const _: () = assert!(core::mem::size_of::<GoalRequest>() == 192);
const _: () = assert!(core::mem::align_of::<GoalRequest>() == 8);

impl GoalRequest {
    /// A request to add the goal `predicate(args)` under `id`.
    ///
    /// # Errors
    /// [`MessageError::TooMany`] past [`MAX_ARGS`] arguments.
    pub fn add(
        fingerprint: u64,
        id: u64,
        predicate: Name,
        args: &[Name],
    ) -> Result<GoalRequest, MessageError> {
        if args.len() > MAX_ARGS {
            return Err(MessageError::TooMany {
                field: "n_args",
                index: 0,
                count: args.len() as u64,
                max: MAX_ARGS,
            });
        }
        let mut g: GoalRequest = bytemuck::Zeroable::zeroed();
        g.fingerprint = fingerprint;
        g.id = id;
        g.op = GoalOp::Add as u32;
        g.n_args = args.len() as u32;
        g.predicate = predicate;
        g.args[..args.len()].copy_from_slice(args);
        Ok(g)
    }

    /// A request to withdraw the goal added under `id`.
    pub fn withdraw(fingerprint: u64, id: u64) -> GoalRequest {
        let mut g: GoalRequest = bytemuck::Zeroable::zeroed();
        g.fingerprint = fingerprint;
        g.id = id;
        g.op = GoalOp::Withdraw as u32;
        g
    }

    /// The same request with sequence number `seq` (see [`seq`](Self::seq)).
    #[must_use]
    pub fn with_seq(mut self, seq: u64) -> GoalRequest {
        self.seq = seq;
        self
    }

    /// The operation.
    ///
    /// # Errors
    /// [`MessageError::BadEnum`] for an unknown value.
    pub fn op(&self) -> Result<GoalOp, MessageError> {
        GoalOp::from_u32(self.op)
    }

    /// The used arguments (at most [`MAX_ARGS`] even if `n_args` says more).
    pub fn args(&self) -> &[Name] {
        &self.args[..(self.n_args as usize).min(MAX_ARGS)]
    }

    /// Checks the request: fingerprint, `op`, `n_args`; for an add, the predicate and the used
    /// arguments (decodable, non-empty). A withdraw's predicate and arguments are ignored.
    ///
    /// # Errors
    /// The first fault found, as a [`MessageError`].
    pub fn validate(&self, expected_fingerprint: u64) -> Result<(), MessageError> {
        check_fingerprint(expected_fingerprint, self.fingerprint)?;
        let op = self.op()?;
        if self.n_args as usize > MAX_ARGS {
            return Err(MessageError::TooMany {
                field: "n_args",
                index: 0,
                count: self.n_args.into(),
                max: MAX_ARGS,
            });
        }
        if op == GoalOp::Add {
            self.predicate.check("predicate", 0, true)?;
            for (k, a) in self.args().iter().enumerate() {
                a.check("args", k, true)?;
            }
        }
        Ok(())
    }
}
