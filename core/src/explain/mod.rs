//! Why a program has no plan, as the few lines of it that cannot hold together.
//!
//! The explanation is found by trials ([`filter`]): the program is planned again with lines
//! dropped ([`relax`]); a line that can go while the program still fails for the same reason
//! plays no part. What is left is minimal in this sense: dropping any one of its lines from
//! the program that is left makes a plan possible or changes the reason. Each line comes with
//! its file, line number, text, and one sentence on its part ([`role`]).

pub mod filter;
pub mod relax;
pub mod role;

use std::time::{Duration, Instant};

use crate::budget::Budget;
use crate::check::{check, CheckReport};
use crate::lang::ast::Decl;
use crate::lang::{resolve, Source};
use crate::model::Program;
use crate::plan::{plan, Options, Outcome};
use filter::Trial;

/// One line of an explanation.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Line {
    /// The file's name as given.
    pub file: String,
    /// The line, from 1.
    pub line: u32,
    /// Its text, trimmed.
    pub text: String,
    /// The part it plays, in a sentence.
    pub role: String,
}

/// The lines a failure needs.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Explanation {
    /// In program order.
    pub lines: Vec<Line>,
    /// False when the time ran out before every line was tried: the lines may then include
    /// some that play no part (never fewer than the failure needs).
    pub proven: bool,
    /// How many programs were tried.
    pub trials: usize,
}

/// Explains a failure of the program read from `sources` as `decls`: `same` says of a
/// program with some lines dropped whether it fails for the same reason. No trial starts
/// after `deadline` (reading a program again takes time of its own: a trial past it is
/// [`Trial::Unknown`] at once).
pub fn explain(
    sources: &[Source],
    decls: &[Decl],
    deadline: Instant,
    mut same: impl FnMut(&Program) -> Trial,
) -> Explanation {
    let candidates = relax::candidates(decls);
    let mut trials = 0;
    let out_of_time = || Instant::now() >= deadline;
    let kept = filter::filter(candidates.len(), |dropped| {
        if out_of_time() {
            return Trial::Unknown;
        }
        trials += 1;
        let started = Instant::now();
        let verdict =
            match resolve::resolve(sources, &relax::without(decls, &candidates, dropped, None)) {
                Ok(program) => same(&program),
                // Another line names it: it cannot go alone.
                Err(_) => Trial::Differs,
            };
        tracing::debug!(
            trial = trials,
            dropped = dropped.iter().filter(|d| **d).count(),
            ?verdict,
            micros = started.elapsed().as_micros() as u64,
            "explanation trial"
        );
        verdict
    });
    // A fact kept only because other kept lines name it (without it they do not read), whose
    // bare form fails alike, is named, not a reason: it is not listed.
    let mut dropped: Vec<bool> = (0..candidates.len())
        .map(|i| !kept.lines.contains(&i))
        .collect();
    let named_only: Vec<usize> = kept
        .lines
        .iter()
        .copied()
        .filter(|&i| {
            !out_of_time() && relax::bare(&decls[candidates[i].decl]).is_some() && {
                dropped[i] = true;
                let unread =
                    resolve::resolve(sources, &relax::without(decls, &candidates, &dropped, None))
                        .is_err();
                dropped[i] = false;
                unread
                    && resolve::resolve(
                        sources,
                        &relax::without(decls, &candidates, &dropped, Some(i)),
                    )
                    .is_ok_and(|program| {
                        trials += 1;
                        same(&program) == Trial::Same
                    })
            }
        })
        .collect();
    let lines = kept
        .lines
        .iter()
        .filter(|i| !named_only.contains(i))
        .map(|&i| {
            let c = candidates[i];
            let source = sources.get(c.span.file as usize);
            let text = source
                .and_then(|s| s.text.lines().nth((c.span.line as usize).saturating_sub(1)))
                .unwrap_or_default();
            Line {
                file: source.map_or_else(String::new, |s| s.name.clone()),
                line: c.span.line,
                text: text.trim().to_string(),
                role: role::role(&decls[c.decl]),
            }
        })
        .collect();
    Explanation {
        lines,
        proven: kept.proven,
        trials,
    }
}

/// The least time a trial gets, however fast the failure was found.
pub const MIN_TRIAL: Duration = Duration::from_millis(100);

/// Explains why `plan` found no plan for the reason `reason` (after `spent` planning),
/// planning each trial with `options` until `deadline`. A trial gets ten times `spent` (at
/// least [`MIN_TRIAL`]): dropping lines can turn a failure found at once into a long search,
/// and one such trial must not take the time of all the others.
pub fn no_plan(
    sources: &[Source],
    decls: &[Decl],
    reason: &str,
    spent: Duration,
    options: &Options,
    deadline: Instant,
) -> Explanation {
    let cap = (spent * 10).max(MIN_TRIAL);
    explain(sources, decls, deadline, |program| {
        let left = deadline.saturating_duration_since(Instant::now());
        let trial = Options {
            timeout: Some(left.min(cap)),
            ..options.clone()
        };
        match plan(program, &trial).outcome {
            Outcome::Infeasible { reason: r } if r == reason => Trial::Same,
            Outcome::Stopped(..) => Trial::Unknown,
            _ => Trial::Differs,
        }
    })
}

/// What `check` found that no re-placement mends, in a line: a temporal fault, or the
/// supports whose layout breaks the knowledge with no repair; `None` when there is none.
pub fn unrepairable(r: &CheckReport) -> Option<String> {
    if r.temporal_fault.is_some() {
        // Any temporal fault: which constraint is met first as failing depends on the order
        // of the lines, not on which lines cannot hold together.
        return Some("time: the problem's constraints cannot all hold".to_string());
    }
    let stuck: Vec<&str> = r
        .layouts
        .iter()
        .filter(|l| !l.consistent && l.repairs.is_empty())
        .map(|l| l.support.as_str())
        .collect();
    (!stuck.is_empty()).then(|| {
        format!(
            "no re-placement restores the layout on {}",
            stuck.join(", ")
        )
    })
}

/// Explains why `check` found `failure` ([`unrepairable`]), checking each trial until
/// `deadline`.
pub fn no_repair(
    sources: &[Source],
    decls: &[Decl],
    failure: &str,
    deadline: Instant,
) -> Explanation {
    explain(sources, decls, deadline, |program| {
        let budget = Budget {
            deadline: Some(deadline),
            ..Budget::default()
        };
        match check(program, &budget) {
            Ok(r) if unrepairable(&r).as_deref() == Some(failure) => Trial::Same,
            Ok(_) => Trial::Differs,
            Err(_) => Trial::Unknown,
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// Holdings pinned to `[s, e]`, all using one arm of capacity `cap`.
    fn holdings(cap: u32, spans: &[(i64, i64)]) -> String {
        let mut s = format!(
            "resource arm = {cap}\nconcept thing\nfluent ready: ready() [[0,0],[1,inf)]\ngoal g: ready()\n"
        );
        for (i, (a, b)) in spans.iter().enumerate() {
            s.push_str(&format!(
                "object o{i} : thing\nfluent h{i}: holding(o{i}) [[{a},{a}],[{b},{b}]] uses arm 1\n"
            ));
        }
        s
    }

    /// Two pinned holdings that no order separates.
    fn clash(x: (i64, i64), y: (i64, i64)) -> bool {
        x.0 < y.1 && y.0 < x.1
    }

    /// Brute force: some `cap + 1` holdings clash pairwise.
    fn over_used(cap: usize, spans: &[(i64, i64)]) -> bool {
        (0u32..1 << spans.len()).any(|set| {
            let members: Vec<usize> = (0..spans.len()).filter(|i| set & (1 << i) != 0).collect();
            members.len() == cap + 1
                && members
                    .iter()
                    .all(|&i| members.iter().all(|&j| i == j || clash(spans[i], spans[j])))
        })
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(48))]
        #[test]
        fn an_over_used_arm_is_explained_by_its_capacity_and_one_clashing_set(
            cap in 1u32..3,
            spans in proptest::collection::vec((0i64..8, 1i64..6), 2..6),
        ) {
            let spans: Vec<(i64, i64)> = spans.into_iter().map(|(s, d)| (s, s + d)).collect();
            let source = Source::new("h.spl", holdings(cap, &spans));
            let sources = [source];
            let (decls, program) = crate::lang::read_with_decls(&sources).expect("reads");
            let report = plan(&program, &Options::default());
            let infeasible = over_used(cap as usize, &spans);
            let Outcome::Infeasible { reason } = report.outcome else {
                prop_assert!(!infeasible, "a plan, though some {} holdings clash", cap + 1);
                return Ok(());
            };
            prop_assert!(infeasible, "no plan, though no {} holdings clash: {}", cap + 1, reason);
            let deadline = Instant::now() + Duration::from_secs(20);
            let e = no_plan(&sources, &decls, &reason, Duration::ZERO, &Options::default(), deadline);
            prop_assert!(e.proven);
            prop_assert_eq!(e.lines[0].text.as_str(), format!("resource arm = {cap}"));
            let held: Vec<usize> = e.lines[1..]
                .iter()
                .map(|l| l.text.strip_prefix("fluent h").and_then(|t| t.split(':').next()).and_then(|i| i.parse().ok()))
                .collect::<Option<_>>()
                .unwrap_or_default();
            prop_assert_eq!(held.len(), cap as usize + 1, "{:?}", e.lines);
            for &i in &held {
                for &j in &held {
                    prop_assert!(i == j || clash(spans[i], spans[j]), "{:?} clash pairwise", held);
                }
            }
        }
    }
}
