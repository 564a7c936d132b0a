//! "Did you mean `cup`?": the declared name closest to a misspelt one, by edit distance.
//!
//! The distance is Levenshtein's (insert, delete or replace one character) with the swap of two
//! neighbours also counted as one edit (the optimal string alignment distance), so `cpu` is one
//! edit from `cup`. A name is suggested only when it is within a third of the misspelt name's
//! length (at least one edit) and fewer edits than that name has characters: `cup2` → `cup1`,
//! `tabel` → `table`, but nothing for `mug` among `cup` and `fork`.

use super::error::Hint;

/// The edit distance between `a` and `b`, counted in characters.
pub(crate) fn distance(a: &str, b: &str) -> usize {
    let a: Vec<char> = a.chars().collect();
    let b: Vec<char> = b.chars().collect();
    // Three rows of the dynamic programme: two back (for swaps), one back, and this one.
    let mut before: Vec<usize> = vec![0; b.len() + 1];
    let mut prev: Vec<usize> = (0..=b.len()).collect();
    let mut row: Vec<usize> = vec![0; b.len() + 1];
    for i in 1..=a.len() {
        row[0] = i;
        for j in 1..=b.len() {
            let replace = usize::from(a[i - 1] != b[j - 1]);
            let mut d = (prev[j] + 1).min(row[j - 1] + 1).min(prev[j - 1] + replace);
            if i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1] {
                d = d.min(before[j - 2] + 1);
            }
            row[j] = d;
        }
        std::mem::swap(&mut before, &mut prev);
        std::mem::swap(&mut prev, &mut row);
    }
    prev[b.len()]
}

/// The most edits a suggestion for `name` may be away from it.
fn threshold(name: &str) -> usize {
    let n = name.chars().count();
    (n / 3).max(1).min(n.saturating_sub(1))
}

/// The candidate closest to `name` within the threshold, the first in name order among equals;
/// `None` when nothing is close. Candidates equal to `name` are skipped.
pub(crate) fn closest<'a>(
    name: &str,
    candidates: impl IntoIterator<Item = &'a str>,
) -> Option<&'a str> {
    let limit = threshold(name);
    candidates
        .into_iter()
        .filter(|c| *c != name)
        .map(|c| (distance(name, c), c))
        .filter(|&(d, _)| d <= limit)
        .min()
        .map(|(_, c)| c)
}

/// [`closest`] as a hint, the suggestion written as `show` makes it (`?obj` for a variable).
pub(crate) fn did_you_mean<'a>(
    name: &str,
    candidates: impl IntoIterator<Item = &'a str>,
    show: impl Fn(&str) -> String,
) -> Option<Hint> {
    closest(name, candidates).map(|c| Hint::DidYouMean(show(c)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn distance_counts_inserts_deletes_replacements_and_swaps() {
        assert_eq!(distance("", ""), 0);
        assert_eq!(distance("cup", "cup"), 0);
        assert_eq!(distance("", "cup"), 3);
        assert_eq!(distance("cup", ""), 3);
        assert_eq!(distance("cup", "cups"), 1);
        assert_eq!(distance("cup1", "cup"), 1);
        assert_eq!(distance("cup", "cap"), 1);
        assert_eq!(
            distance("cpu", "cup"),
            1,
            "a swap of neighbours is one edit"
        );
        assert_eq!(distance("tabel1", "table1"), 1);
        assert_eq!(distance("kitten", "sitting"), 3);
        assert_eq!(distance("mug", "cup"), 2);
        assert_eq!(distance("é", "e"), 1, "characters, not bytes");
        // Symmetric.
        for (a, b) in [("located", "locate_d"), ("support", "suport"), ("ab", "ba")] {
            assert_eq!(distance(a, b), distance(b, a), "{a} / {b}");
        }
    }

    #[test]
    fn a_misspelt_name_gets_the_closest_declared_one() {
        let names = ["cup", "fork", "knife", "table"];
        assert_eq!(closest("cpu", names), Some("cup"));
        assert_eq!(closest("cups", names), Some("cup"));
        assert_eq!(closest("frok", names), Some("fork"));
        assert_eq!(closest("tabel", names), Some("table"));
        assert_eq!(closest("knif", names), Some("knife"));
        // Ties go to the first in name order, whatever the order given.
        assert_eq!(closest("cup3", ["cup2", "cup1"]), Some("cup1"));
        assert_eq!(closest("cup3", ["cup1", "cup2"]), Some("cup1"));
    }

    #[test]
    fn an_unrelated_name_gets_no_suggestion() {
        let names = ["cup", "fork", "knife", "table"];
        assert_eq!(closest("mug", names), None);
        assert_eq!(closest("spoon", names), None);
        assert_eq!(closest("sideways", ["before", "after", "during"]), None);
        // One-letter names are never "one edit away" from another letter.
        assert_eq!(closest("h", ["b", "d", "m"]), None);
        assert_eq!(closest("zz", ["f", "g"]), None);
        assert_eq!(closest("cup", []), None);
        // A declared name is not misspelt.
        assert_eq!(closest("cup", names), None);
    }

    #[test]
    fn the_threshold_grows_with_the_name() {
        assert_eq!(threshold("a"), 0);
        assert_eq!(threshold("ab"), 1);
        assert_eq!(threshold("cup"), 1);
        assert_eq!(threshold("located"), 2);
        assert_eq!(threshold("overlapped_by"), 4);
        assert_eq!(closest("locatd_ob", ["located_obj"]), Some("located_obj"));
        assert_eq!(
            did_you_mean("ob", ["obj"], |c| format!("?{c}")),
            Some(Hint::DidYouMean("?obj".to_string()))
        );
    }
}
