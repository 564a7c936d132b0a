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
/// program with some lines dropped whether it fails for the same reason.
pub fn explain(
    sources: &[Source],
    decls: &[Decl],
    mut same: impl FnMut(&Program) -> Trial,
) -> Explanation {
    let candidates = relax::candidates(decls);
    let mut trials = 0;
    let kept = filter::filter(candidates.len(), |dropped| {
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
            relax::bare(&decls[candidates[i].decl]).is_some() && {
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
    explain(sources, decls, |program| {
        let left = deadline.saturating_duration_since(Instant::now());
        if left.is_zero() {
            return Trial::Unknown;
        }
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
    explain(sources, decls, |program| {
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
