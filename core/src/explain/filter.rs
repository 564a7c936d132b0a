//! The deletion filter: which of `n` candidate lines a failure needs.
//!
//! A trial drops a set of lines and says whether the program still fails for the same reason.
//! Lines are dropped in halves first (most lines of a program play no part in a failure, so
//! whole stretches go at once), then one by one; a last pass re-tries every kept line against
//! the final program, so that each kept line is needed there: dropping it makes a plan possible
//! or changes the reason. Dropping a line is not always a relaxation (a fact dropped can make a
//! goal unreachable), which is why "the same reason", not "still no plan", decides.

/// What a trial found.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Trial {
    /// The program without the dropped lines fails for the same reason: they play no part.
    Same,
    /// It has a plan, fails for another reason, or does not read: the lines stay.
    Differs,
    /// The trial was cut short (time, cancellation): the lines stay, unproven.
    Unknown,
}

/// The lines kept, and whether every one of them was proven needed.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Kept {
    /// Indices of the lines kept, ascending.
    pub lines: Vec<usize>,
    /// False when some trial was cut short: the set may then hold lines that play no part.
    pub proven: bool,
}

/// Filters `n` lines with `trial` (given which lines are dropped, `true` = dropped).
pub fn filter(n: usize, mut trial: impl FnMut(&[bool]) -> Trial) -> Kept {
    let mut dropped = vec![false; n];
    let mut stack = vec![(0, n)];
    while let Some((lo, hi)) = stack.pop() {
        if lo == hi {
            continue;
        }
        dropped[lo..hi].fill(true);
        if trial(&dropped) == Trial::Same {
            continue;
        }
        dropped[lo..hi].fill(false);
        if hi - lo > 1 {
            let mid = lo + (hi - lo) / 2;
            // The left half is tried first: pushed last.
            stack.push((mid, hi));
            stack.push((lo, mid));
        }
    }
    // Lines kept early may have become unneeded as later ones went, and a line kept because
    // its trial was cut short may be proven needed now that the program is smaller: re-try
    // each against the program that is left, until a round drops none.
    loop {
        let mut changed = false;
        let mut proven = true;
        for i in 0..n {
            if dropped[i] {
                continue;
            }
            dropped[i] = true;
            match trial(&dropped) {
                Trial::Same => changed = true,
                Trial::Unknown => {
                    proven = false;
                    dropped[i] = false;
                }
                Trial::Differs => dropped[i] = false,
            }
        }
        if !changed {
            return Kept {
                lines: (0..n).filter(|&i| !dropped[i]).collect(),
                proven,
            };
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// "The same failure" while every line of one of `causes` is kept: a monotone failure with
    /// these minimal sets.
    fn fails(causes: &[Vec<usize>], dropped: &[bool]) -> bool {
        causes.iter().any(|c| c.iter().all(|&i| !dropped[i]))
    }

    proptest! {
        #[test]
        fn the_kept_lines_cause_the_failure_and_each_is_needed(
            n in 1usize..12,
            raw in proptest::collection::vec(proptest::collection::vec(0usize..12, 1..4), 1..4),
        ) {
            let causes: Vec<Vec<usize>> =
                raw.into_iter().map(|c| c.into_iter().map(|i| i % n).collect()).collect();
            let mut trials = 0;
            let kept = filter(n, |d| {
                trials += 1;
                if fails(&causes, d) { Trial::Same } else { Trial::Differs }
            });
            prop_assert!(kept.proven);
            let dropped: Vec<bool> = (0..n).map(|i| !kept.lines.contains(&i)).collect();
            prop_assert!(fails(&causes, &dropped), "the kept lines still fail");
            for &i in &kept.lines {
                let mut d = dropped.clone();
                d[i] = true;
                prop_assert!(!fails(&causes, &d), "line {} is needed", i);
            }
            // Brute force: the kept set is one of the minimal causes.
            let minimal = causes.iter().any(|c| {
                let mut c = c.clone();
                c.sort_unstable();
                c.dedup();
                c == kept.lines
            });
            prop_assert!(minimal, "{:?} is a minimal cause of {:?}", kept.lines, causes);
            prop_assert!(trials <= 4 * n + 2, "{} trials for {} lines", trials, n);
        }

        #[test]
        fn cut_short_trials_keep_their_lines_and_say_so(
            n in 1usize..12, cause in proptest::collection::vec(0usize..12, 1..4), cut in 0usize..30,
        ) {
            let cause: Vec<usize> = cause.into_iter().map(|i| i % n).collect();
            let mut trials = 0;
            let kept = filter(n, |d| {
                trials += 1;
                if trials > cut { Trial::Unknown }
                else if fails(std::slice::from_ref(&cause), d) { Trial::Same }
                else { Trial::Differs }
            });
            for i in &cause {
                prop_assert!(kept.lines.contains(i), "a needed line is never dropped");
            }
            if kept.proven {
                let mut c = cause.clone();
                c.sort_unstable();
                c.dedup();
                prop_assert_eq!(kept.lines, c);
            }
        }
    }

    #[test]
    fn few_trials_when_few_lines_matter() {
        let mut trials = 0;
        let kept = filter(1000, |d| {
            trials += 1;
            if !d[10] && !d[700] {
                Trial::Same
            } else {
                Trial::Differs
            }
        });
        assert_eq!(kept.lines, vec![10, 700]);
        assert!(trials < 60, "{trials} trials");
    }
}
