//! The open objects of one support in parts, for a bound and a search that go part by part.
//!
//! Pinning fewer objects never makes a final layout impossible. So a set `C` that would do
//! leaves, in each part `P`, a set `P \ C` that can stay on its own (every object outside `P`
//! free): `|C ∩ P|` is at least the least such count of `P`, and `|C|` at least the forced
//! objects plus those counts. When that bound reaches the plan's count, no smaller set exists
//! and nothing more is enumerated. Otherwise the candidate sets are the combinations of each
//! part's own sets, built part by part: a combination whose parts so far cannot stay together
//! ends there, with everything it would add.
//!
//! The parts decide only how much is searched, never the verdict: two open objects share a
//! part when they cannot both stay, when they could stand in the same instance of their group,
//! or when their concepts have one place each (one layout relates them all).

use super::{clique_bound, combinations, Scene, Spent};

/// What [`Parts::each_of_size`] asks of each candidate set of free objects: `true` stops.
pub(super) type Candidate<'f> = dyn FnMut(&mut Scene, &[usize]) -> Result<bool, Spent> + 'f;

/// The parts of a support's open objects and, per part, the sets of them that may be free.
pub(super) struct Parts {
    parts: Vec<Part>,
}

/// One part.
struct Part {
    /// Its objects (indices into the scene's objects), ascending.
    members: Vec<usize>,
    /// The pairs of them that cannot both stay.
    edges: Vec<(usize, usize)>,
    /// By size: the sets of members that, freed (with every object of the other parts), let
    /// the rest of the part stay; once listed.
    sets: Vec<Option<Vec<Vec<usize>>>>,
    /// The least size with a set, once known.
    least: Option<usize>,
}

impl Parts {
    /// Splits `open` (with `edges`, the pairs that cannot both stay) into parts.
    pub(super) fn new(
        sc: &mut Scene,
        open: &[usize],
        edges: &[(usize, usize)],
    ) -> Result<Parts, Spent> {
        let program = sc.cx.program;
        let mut root: Vec<usize> = (0..open.len()).collect();
        fn find(root: &mut [usize], mut a: usize) -> usize {
            while root[a] != a {
                root[a] = root[root[a]];
                a = root[a];
            }
            a
        }
        let join = |root: &mut Vec<usize>, a: usize, b: usize| {
            let (ra, rb) = (find(root, a), find(root, b));
            root[ra.max(rb)] = ra.min(rb);
        };
        let pos = |o: usize| open.iter().position(|&x| x == o);
        for &(a, b) in edges {
            if let (Some(a), Some(b)) = (pos(a), pos(b)) {
                join(&mut root, a, b);
            }
        }
        let concepts: Vec<_> = sc
            .objects
            .iter()
            .map(|o| program.objects[o.ix()].concept)
            .collect();
        let support = sc.support;
        let concept = |i: usize| concepts[i];
        let single = |i: usize| program.places_on(concept(i), support) <= 1;
        let mut first_single = None;
        for a in 0..open.len() {
            if single(open[a]) {
                match first_single {
                    Some(f) => join(&mut root, f, a),
                    None => first_single = Some(a),
                }
                continue;
            }
            for b in a + 1..open.len() {
                let (oa, ob) = (open[a], open[b]);
                let alike = program.group_of(concept(oa)) == program.group_of(concept(ob))
                    && concept(oa) != concept(ob)
                    && !single(ob);
                if alike && find(&mut root, a) != find(&mut root, b) && sc.share(oa, ob)? {
                    join(&mut root, a, b);
                }
            }
        }
        let mut parts: Vec<Part> = Vec::new();
        let mut index = vec![usize::MAX; open.len()];
        for (p, &o) in open.iter().enumerate() {
            let r = find(&mut root, p);
            if index[r] == usize::MAX {
                index[r] = parts.len();
                parts.push(Part {
                    members: Vec::new(),
                    edges: Vec::new(),
                    sets: Vec::new(),
                    least: None,
                });
            }
            parts[index[r]].members.push(o);
        }
        for part in &mut parts {
            part.edges = edges
                .iter()
                .copied()
                .filter(|(a, _)| part.members.contains(a))
                .collect();
            part.sets = vec![None; part.members.len() + 1];
        }
        Ok(Parts { parts })
    }

    /// How many parts there are.
    pub(super) fn count(&self) -> usize {
        self.parts.len()
    }

    /// The sets of `r` members of part `p` that, freed, let the others of it stay (with
    /// `always` pinned and every other part free).
    fn sets(
        &mut self,
        sc: &mut Scene,
        always: &[usize],
        p: usize,
        r: usize,
    ) -> Result<&[Vec<usize>], Spent> {
        if self.parts[p].sets[r].is_none() {
            let part = &self.parts[p];
            let mut found = Vec::new();
            combinations(&part.members, r, &mut |free: &[usize]| {
                if !part
                    .edges
                    .iter()
                    .all(|(a, b)| free.contains(a) || free.contains(b))
                {
                    return Ok(false);
                }
                let mut pinned: Vec<usize> = always.to_vec();
                pinned.extend(part.members.iter().filter(|m| !free.contains(m)));
                if sc.stays(&pinned)? {
                    found.push(free.to_vec());
                }
                Ok(false)
            })?;
            self.parts[p].sets[r] = Some(found);
        }
        Ok(self.parts[p].sets[r].as_deref().unwrap_or_default())
    }

    /// The least number of members of part `p` any set that would do frees.
    fn least(&mut self, sc: &mut Scene, always: &[usize], p: usize) -> Result<usize, Spent> {
        if let Some(least) = self.parts[p].least {
            return Ok(least);
        }
        let n = self.parts[p].members.len();
        let start = clique_bound(&self.parts[p].members, &self.parts[p].edges);
        let mut least = n + 1;
        for r in start..=n {
            if !self.sets(sc, always, p, r)?.is_empty() {
                least = r;
                break;
            }
        }
        self.parts[p].least = Some(least);
        Ok(least)
    }

    /// A lower bound on how many open objects any set that would do frees: each part's least,
    /// summed; it stops adding once the sum passes `enough`.
    pub(super) fn bound(
        &mut self,
        sc: &mut Scene,
        always: &[usize],
        enough: usize,
    ) -> Result<usize, Spent> {
        let mut sum = 0;
        for p in 0..self.parts.len() {
            sum += self.least(sc, always, p)?;
            if sum > enough {
                break;
            }
        }
        Ok(sum)
    }

    /// Calls `f(scene, free)` for every set of exactly `r` open objects made of one set of each
    /// part whose parts so far can stay together, until it returns `true`; returns that set.
    pub(super) fn each_of_size(
        &mut self,
        sc: &mut Scene,
        always: &[usize],
        r: usize,
        f: &mut Candidate<'_>,
    ) -> Result<Option<Vec<usize>>, Spent> {
        let mut least = Vec::with_capacity(self.parts.len());
        for p in 0..self.parts.len() {
            least.push(self.least(sc, always, p)?);
        }
        let mut free = Vec::new();
        let mut pinned = always.to_vec();
        let found = self.pick(sc, always, &least, 0, r, &mut free, &mut pinned, f)?;
        Ok(found.then_some(free))
    }

    /// Picks a set for parts `p..` with `left` objects still to free between them.
    #[allow(clippy::too_many_arguments)]
    fn pick(
        &mut self,
        sc: &mut Scene,
        always: &[usize],
        least: &[usize],
        p: usize,
        left: usize,
        free: &mut Vec<usize>,
        pinned: &mut Vec<usize>,
        f: &mut Candidate<'_>,
    ) -> Result<bool, Spent> {
        if p == self.parts.len() {
            return if left == 0 { f(sc, free) } else { Ok(false) };
        }
        let rest: usize = least[p + 1..].iter().sum();
        let room: usize = self.parts[p + 1..].iter().map(|q| q.members.len()).sum();
        let Some(top) = left.checked_sub(rest) else {
            return Ok(false);
        };
        let n = self.parts[p].members.len();
        for r in least[p]..=top.min(n) {
            if left - r > room {
                continue;
            }
            let sets = self.sets(sc, always, p, r)?.to_vec();
            for set in sets {
                let marks = (free.len(), pinned.len());
                free.extend_from_slice(&set);
                pinned.extend(self.parts[p].members.iter().filter(|m| !set.contains(m)));
                let go = sc.stays(pinned)?;
                let found = go && self.pick(sc, always, least, p + 1, left - r, free, pinned, f)?;
                if found {
                    return Ok(true);
                }
                free.truncate(marks.0);
                pinned.truncate(marks.1);
            }
        }
        Ok(false)
    }
}
