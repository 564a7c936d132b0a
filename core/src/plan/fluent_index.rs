//! The fluent nodes of the network by their atom.
//!
//! A goal unifies only with a fluent of its very atom, and conflict selection asks for those
//! of every open goal at every search node: a scan of every node each time. The index keeps,
//! per hash of an atom, the fluent nodes made with it in the order they were made (nodes are
//! only ever added at the end and undone from the end), so a lookup gives them in the order of
//! a scan; atoms that share a hash are told apart by the caller's comparison.

use std::collections::HashMap;
use std::hash::{DefaultHasher, Hash, Hasher};

use super::network::NodeId;
use crate::model::GroundAtom;

/// The index: node ids by hash of their atom.
#[derive(Clone, Debug, Default)]
pub struct FluentIndex {
    by_key: HashMap<u64, Vec<NodeId>>,
}

fn key(atom: &GroundAtom) -> u64 {
    let mut h = DefaultHasher::new();
    atom.hash(&mut h);
    h.finish()
}

impl FluentIndex {
    /// Notes that node `id`, the newest, is a fluent of `atom`.
    pub fn add(&mut self, atom: &GroundAtom, id: NodeId) {
        self.by_key.entry(key(atom)).or_default().push(id);
    }

    /// Forgets node `id`, the newest fluent of `atom` (its making undone).
    pub fn remove_newest(&mut self, atom: &GroundAtom, id: NodeId) {
        if let Some(ids) = self.by_key.get_mut(&key(atom)) {
            debug_assert_eq!(ids.last(), Some(&id), "undone out of order");
            ids.pop();
        }
    }

    /// The fluent nodes that may be of `atom` (those of every atom of its hash), oldest
    /// first.
    pub fn candidates(&self, atom: &GroundAtom) -> &[NodeId] {
        self.by_key.get(&key(atom)).map_or(&[], Vec::as_slice)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::{ObjectId, PredicateId};

    fn on(a: u32, b: u32) -> GroundAtom {
        GroundAtom {
            predicate: PredicateId(0),
            args: vec![ObjectId(a), ObjectId(b)],
        }
    }

    #[test]
    fn nodes_come_back_oldest_first_and_go_newest_first() {
        let mut ix = FluentIndex::default();
        ix.add(&on(1, 2), 0);
        ix.add(&on(3, 2), 1);
        ix.add(&on(1, 2), 2);
        assert_eq!(ix.candidates(&on(1, 2)), &[0, 2]);
        ix.remove_newest(&on(1, 2), 2);
        assert_eq!(ix.candidates(&on(1, 2)), &[0]);
        assert_eq!(ix.candidates(&on(3, 2)), &[1]);
        assert!(ix.candidates(&on(2, 1)).is_empty());
    }
}
