//! The open pairs of one resource instance grouped by the two jobs they belong to, each pair
//! of jobs scored once.
//!
//! The resolvers of a clash between parts of two jobs are the two job precedences
//! ([`super::chains`]): the nine open pairs of users of two three-part jobs (pick, holding,
//! place) have the same ones, with the same room. So a survey groups the open pairs by pair of
//! jobs (one pass, each pair linked to the others of its group) and asks the temporal network
//! about each group's two precedences once, instead of once per pair of users; what the survey
//! reports is then found from the groups, the pairs of a group listed only where they are
//! needed one by one. A group's score is that of every pair in it.

use super::chains::Chains;
use super::network::Network;
use super::pair_table::PairTable;

const NONE: u32 = u32::MAX;

/// The open pairs of two jobs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Group {
    /// Its first open pair in the users' order (local indices, `a < b`).
    pub first: (u32, u32),
    /// How many of the two job precedences are admissible.
    pub count: u32,
    /// The most room an admissible one leaves; `i64::MIN` if none is.
    pub room: i64,
    /// Its latest pair (index into the instance's pairs); the others follow by link.
    head: u32,
}

/// The groups of one survey, with their tables kept from survey to survey.
#[derive(Clone, Debug, Default)]
pub struct JobPairs {
    /// The group of each pair of jobs.
    table: PairTable<u32>,
    groups: Vec<Group>,
    /// Per open pair: the next pair of its group, or `NONE`.
    link: Vec<u32>,
}

impl JobPairs {
    /// Groups `pairs` (the open pairs of an instance, local indices) by the jobs of `chains`
    /// and scores each group by [`Network::precedence_slack`] of its two job precedences.
    pub fn survey(&mut self, net: &Network, chains: &Chains, pairs: &[(u32, u32)]) {
        self.table.begin(chains.jobs());
        self.group(net, chains, pairs);
    }

    fn group(&mut self, net: &Network, chains: &Chains, pairs: &[(u32, u32)]) {
        self.groups.clear();
        self.link.clear();
        self.link.resize(pairs.len(), NONE);
        for (ix, &(a, b)) in pairs.iter().enumerate() {
            let (ja, jb) = (chains.job(a as usize), chains.job(b as usize));
            let next = self.groups.len() as u32;
            let g = self.table.get_or_put(ja, jb, || next);
            if g == next {
                self.groups.push(Group {
                    first: (a, b),
                    count: 0,
                    room: i64::MIN,
                    head: NONE,
                });
            }
            let group = &mut self.groups[g as usize];
            self.link[ix] = group.head;
            group.head = ix as u32;
            group.first = group.first.min((a, b));
        }
        for group in &mut self.groups {
            let (a, b) = (group.first.0 as usize, group.first.1 as usize);
            let (a_then_b, b_then_a) = (chains.order(a, b), chains.order(b, a));
            let rooms = [
                net.precedence_slack(a_then_b.0, a_then_b.1),
                net.precedence_slack(b_then_a.0, b_then_a.1),
            ];
            group.count = rooms.iter().filter(|r| **r >= 0).count() as u32;
            group.room = if group.count == 0 {
                i64::MIN
            } else {
                rooms[0].max(rooms[1])
            };
        }
    }

    /// The groups of the last survey, in the order in which a pair of each first came in the
    /// pairs surveyed (each group's [`Group::first`] is its least pair, which may come later).
    pub fn groups(&self) -> &[Group] {
        &self.groups
    }

    /// The open pairs of `group` (from the `pairs` surveyed), latest first.
    pub fn members<'a>(
        &'a self,
        group: &Group,
        pairs: &'a [(u32, u32)],
    ) -> impl Iterator<Item = (u32, u32)> + 'a {
        let mut at = group.head;
        std::iter::from_fn(move || {
            let pair = *pairs.get(at as usize)?;
            at = self.link[at as usize];
            Some(pair)
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plan::fixtures::program;
    use crate::plan::Planner;
    use crate::temporal::allen::Range;

    #[test]
    fn groups_partition_the_open_pairs_by_jobs_with_or_without_the_table() {
        // Six overlapping holdings; h0 meets h1 and h3 meets h4: four jobs.
        let mut text = String::from("resource arm = 1\nconcept thing\n");
        for i in 0..6 {
            text += &format!(
                "object t{i} : thing\nfluent h{i}: holding(t{i}) [[0,50],[10,90]] uses arm 1\n"
            );
        }
        let prog = program(&[("p.spl", &text)]);
        let Ok(mut p) = Planner::new(&prog) else {
            panic!("the holdings fit");
        };
        let users: Vec<_> = p.net.instances[0].users.iter().map(|u| u.0).collect();
        for (a, b) in [(0, 1), (3, 4)] {
            let (end, start) = (
                p.net.nodes[users[a] as usize].end,
                p.net.nodes[users[b] as usize].start,
            );
            assert!(p.net.stn.constrain(end, start, Range::exact(0)).is_ok());
            p.net.note_meets(users[a], users[b]);
        }
        p.net.refresh();
        let mut chains = Chains::default();
        chains.build(&p.net, &p.net.instances[0]);
        assert_eq!(chains.jobs(), 4);
        let pairs = p.net.instances[0].pairs.pairs().to_vec();
        assert!(!pairs.is_empty());
        let mut seen = Vec::new();
        for most in [1 << 20, 0] {
            let mut jp = JobPairs::default();
            jp.table.begin_within(chains.jobs(), most);
            jp.group(&p.net, &chains, &pairs);
            let mut listed = Vec::new();
            for g in jp.groups() {
                let members: Vec<_> = jp.members(g, &pairs).collect();
                let job = |k: u32| chains.job(k as usize);
                let jobs = (
                    job(g.first.0).min(job(g.first.1)),
                    job(g.first.0).max(job(g.first.1)),
                );
                for &(a, b) in &members {
                    assert_eq!((job(a).min(job(b)), job(a).max(job(b))), jobs);
                }
                assert_eq!(members.iter().min(), Some(&g.first));
                // Scored as its first pair's two precedences are.
                let (x, y) = (
                    chains.order(g.first.0 as usize, g.first.1 as usize),
                    chains.order(g.first.1 as usize, g.first.0 as usize),
                );
                let rooms = [
                    p.net.precedence_slack(x.0, x.1),
                    p.net.precedence_slack(y.0, y.1),
                ];
                assert_eq!(g.count as usize, rooms.iter().filter(|r| **r >= 0).count());
                listed.extend(members);
            }
            listed.sort_unstable();
            let mut all = pairs.clone();
            all.sort_unstable();
            assert_eq!(listed, all, "every open pair in exactly one group");
            seen.push(jp.groups().to_vec());
        }
        assert_eq!(seen[0], seen[1], "the table and the map group alike");
        assert!(seen[0].len() < pairs.len(), "some group has several pairs");
    }
}
