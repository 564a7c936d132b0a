//! The fluent nodes of the network by their atom.
//!
//! A goal unifies only with a fluent of its very atom, and conflict selection asks for those
//! of every open goal at every search node: a scan of every node each time. The index keeps,
//! per hash of an atom, the fluent nodes made with it in the order they were made (nodes are
//! only ever added at the end and undone from the end, through the index's own trail), so a lookup gives them in the order of
//! a scan; atoms that share a hash are told apart by the caller's comparison.

use std::collections::HashMap;
use std::hash::{DefaultHasher, Hash, Hasher};

use crate::backtrack::{Backtrack, Level, Trail};
use crate::model::GroundAtom;
use crate::plan::net::ids::NodeId;

/// The index: node ids by hash of their atom, undone through a trail of the keys added to.
#[derive(Clone, Debug, Default)]
pub struct FluentIndex {
    by_key: HashMap<u64, Vec<NodeId>>,
    trail: Trail<u64>,
}

fn key(atom: &GroundAtom) -> u64 {
    let mut h = DefaultHasher::new();
    atom.hash(&mut h);
    h.finish()
}

impl FluentIndex {
    /// Notes that node `id`, the newest, is a fluent of `atom`.
    pub fn add(&mut self, atom: &GroundAtom, id: NodeId) {
        let k = key(atom);
        self.by_key.entry(k).or_default().push(id);
        self.trail.push(k);
    }

    /// The fluent nodes that may be of `atom` (those of every atom of its hash), oldest
    /// first.
    pub fn candidates(&self, atom: &GroundAtom) -> &[NodeId] {
        self.by_key.get(&key(atom)).map_or(&[], Vec::as_slice)
    }
}

impl Backtrack for FluentIndex {
    fn save_state(&mut self) -> Level {
        self.trail.save_state()
    }

    fn num_saved(&self) -> usize {
        self.trail.num_saved()
    }

    fn restore(&mut self, level: Level) {
        let by_key = &mut self.by_key;
        self.trail.restore_with(level, |k| {
            if let Some(ids) = by_key.get_mut(&k) {
                ids.pop();
            }
        });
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
        ix.add(&on(1, 2), NodeId::new(0));
        ix.add(&on(3, 2), NodeId::new(1));
        let level = ix.save_state();
        ix.add(&on(1, 2), NodeId::new(2));
        assert_eq!(ix.candidates(&on(1, 2)), &[NodeId::new(0), NodeId::new(2)]);
        ix.restore(level);
        assert_eq!(ix.candidates(&on(1, 2)), &[NodeId::new(0)]);
        assert_eq!(ix.candidates(&on(3, 2)), &[NodeId::new(1)]);
        assert!(ix.candidates(&on(2, 1)).is_empty());
    }
}
