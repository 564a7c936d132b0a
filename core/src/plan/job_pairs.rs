//! The open pairs of one resource instance, scored.
//!
//! Each open pair stands for a pair of jobs ([`super::overlaps`] keeps one pair of users per
//! pair of jobs that may overlap), and its resolvers are the two job precedences
//! ([`super::chains`]). A survey asks the temporal network about them once per pair and per
//! survey; what it reports is then found from these scores.

use super::chains::Chains;
use super::network::Network;
use super::overlaps::PairSet;

/// An open pair and what its two job precedences leave.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct PairScore {
    /// The pair (local indices, `a < b`): the users that stand for its two jobs.
    pub pair: (u32, u32),
    /// How many of the two job precedences are admissible.
    pub count: u32,
    /// The most room an admissible one leaves; `i64::MIN` if none is.
    pub room: i64,
}

/// The scores of one survey, the buffer kept from survey to survey.
#[derive(Clone, Debug, Default)]
pub struct JobPairs {
    scores: Vec<PairScore>,
}

impl JobPairs {
    /// Scores each pair of `set` (an instance's, just refreshed) by
    /// [`Network::precedence_slack`] of the two precedences between its jobs (`chains`), whose
    /// admissibility the refresh found ([`PairSet::orders`]).
    pub fn survey(&mut self, net: &Network, chains: &Chains, set: &PairSet) {
        self.scores.clear();
        self.scores.extend(
            set.pairs()
                .iter()
                .zip(set.orders())
                .map(|(&(a, b), orders)| {
                    let (a_then_b, b_then_a) = (
                        chains.order(a as usize, b as usize),
                        chains.order(b as usize, a as usize),
                    );
                    let rooms = [
                        net.precedence_slack_if(a_then_b.0, a_then_b.1, orders[0].admissible()),
                        net.precedence_slack_if(b_then_a.0, b_then_a.1, orders[1].admissible()),
                    ];
                    debug_assert_eq!(
                        rooms,
                        [
                            net.precedence_slack(a_then_b.0, a_then_b.1),
                            net.precedence_slack(b_then_a.0, b_then_a.1)
                        ],
                        "the refresh's orders are the network's"
                    );
                    let count = rooms.iter().filter(|r| **r >= 0).count() as u32;
                    PairScore {
                        pair: (a, b),
                        count,
                        room: if count == 0 {
                            i64::MIN
                        } else {
                            rooms[0].max(rooms[1])
                        },
                    }
                }),
        );
    }

    /// The scores of the last survey, in the order of the pairs surveyed.
    pub fn scores(&self) -> &[PairScore] {
        &self.scores
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plan::fixtures::program;
    use crate::plan::Planner;
    use crate::temporal::allen::Range;

    #[test]
    fn one_pair_per_pair_of_jobs_scored_by_its_two_precedences() {
        // Six overlapping holdings; h0 meets h1 and h3 meets h4: four jobs, all overlapping.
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
        let mut jobs: Vec<_> = pairs
            .iter()
            .map(|&(a, b)| {
                let (ja, jb) = (chains.job(a as usize), chains.job(b as usize));
                (ja.min(jb), ja.max(jb))
            })
            .collect();
        jobs.sort_unstable();
        jobs.dedup();
        assert_eq!(jobs.len(), pairs.len(), "one pair per pair of jobs");
        assert_eq!(pairs.len(), 6, "every two of the four jobs may overlap");
        let mut jp = JobPairs::default();
        jp.survey(&p.net, &chains, &p.net.instances[0].pairs);
        assert_eq!(jp.scores().len(), pairs.len());
        for s in jp.scores() {
            let (a, b) = (s.pair.0 as usize, s.pair.1 as usize);
            let rooms =
                [chains.order(a, b), chains.order(b, a)].map(|(x, y)| p.net.precedence_slack(x, y));
            assert_eq!(s.count as usize, rooms.iter().filter(|r| **r >= 0).count());
            assert_eq!(s.room, rooms[0].max(rooms[1]));
        }
    }
}
