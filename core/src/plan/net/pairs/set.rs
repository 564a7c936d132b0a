//! One pair set, and what is kept of each of its pairs: the evidence that showed it open and
//! what is known of its two job precedences.

use std::cell::Cell;

use crate::temporal::moves::{Apart, Lane};

/// The open pairs of one set of members (local indices, `a < b`) and how many members have
/// been paired so far.
#[derive(Clone, Debug, Default)]
pub struct PairSet {
    pub(super) pairs: Vec<(u32, u32)>,
    /// Per pair: what showed it open when it was last looked at.
    pub(super) evidence: Vec<Evidence>,
    /// Per pair of a resource set: its two job precedences, as far as they have been asked
    /// since the last refresh ([`super::PairSets::job_orders`]).
    pub(super) orders: Vec<[Cell<Order>; 2]>,
    pub(super) scanned: u32,
    /// Members scanned while open (unsupported goals), not paired yet.
    pub(super) waiting: Vec<u32>,
}

impl PairSet {
    /// The pairs that may still overlap, as local member indices.
    pub fn pairs(&self) -> &[(u32, u32)] {
        &self.pairs
    }

    /// Whether members `a` and `b` (local indices) form an open pair.
    pub fn contains(&self, a: u32, b: u32) -> bool {
        let key = (a.min(b), a.max(b));
        self.pairs.contains(&key)
    }
}

/// What is known of one of the two job precedences of a resource pair. Asked only when a
/// survey needs it ([`super::PairSets::job_orders`]), and kept from refresh to refresh while
/// a solution the network keeps shows it or, with no restore between, while no edge posted
/// since may have changed it (`openings.rs`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Order {
    /// Admissible, shown by a solution the network keeps: it stands while neither the one
    /// job's end nor the other's start moves in it (admissible only ever turns inadmissible
    /// as a branch posts constraints, and the solution keeps showing it).
    Shown(Lane),
    /// Admissible, shown by a search or kept from an earlier refresh.
    Searched,
    /// Not admissible.
    Refused,
    /// Not asked since the last refresh.
    Unasked,
}

impl Order {
    pub(super) fn of(shown: Option<Apart>) -> Order {
        match shown {
            Some(Apart::In(lane)) => Order::Shown(lane),
            Some(Apart::Searched) => Order::Searched,
            None => Order::Refused,
        }
    }
}

/// What kept a pair open when it was last looked at.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Evidence {
    /// Both sides of the overlap shown in solutions the temporal network keeps: it stands
    /// while neither member moves in them.
    Lanes(Lane, Lane),
    /// No kept solution to trust later (a search's answer, a layout's, an answer kept from
    /// an earlier refresh, or a pair put back by a restore): asked again at the next refresh
    /// unless no edge posted since may have changed it (`openings.rs`).
    Ask,
}

impl Evidence {
    pub(super) fn of(shown: [Apart; 2]) -> Evidence {
        match shown {
            [Apart::In(a), Apart::In(b)] => Evidence::Lanes(a, b),
            _ => Evidence::Ask,
        }
    }
}
