//! Programs the planner's unit tests share: the paper's experiments and small domains.

use crate::lang::{read, Source};
use crate::model::Program;

/// Reads `(name, text)` sources as one program.
pub fn program(files: &[(&str, &str)]) -> Program {
    let sources: Vec<Source> = files.iter().map(|(n, t)| Source::new(*n, *t)).collect();
    match read(&sources) {
        Ok(p) => p,
        Err(e) => panic!("test program does not read: {e}"),
    }
}

/// The g5 domain with the right-hand layout and experiment `exp`'s problem text.
pub fn g5_right(problem: &str) -> Program {
    program(&[
        ("g5.spl", include_str!("../../../examples/domains/g5.spl")),
        (
            "layout-right.spl",
            include_str!("../../../examples/domains/layout-right.spl"),
        ),
        ("problem.spl", problem),
    ])
}

/// A program of holdings of one resource `arm` of capacity `capacity`, one per window (its
/// start's range, its end's), each of its own object and using one unit: `h0`, `h1`, ...
pub fn holdings(capacity: i64, windows: impl IntoIterator<Item = [(i64, i64); 2]>) -> String {
    let mut text = format!("resource arm = {capacity}\nconcept thing\n");
    for (i, [(lo, hi), (elo, ehi)]) in windows.into_iter().enumerate() {
        text += &format!(
            "object t{i} : thing\nfluent h{i}: holding(t{i}) [[{lo},{hi}],[{elo},{ehi}]] uses arm 1\n"
        );
    }
    text
}

/// Experiment 1 of the paper.
pub fn exp1() -> Program {
    g5_right(include_str!("../../../examples/domains/exp1.spl"))
}

/// Experiment 5 of the paper (PR2, two arms).
pub fn exp5() -> Program {
    program(&[
        ("pr2.spl", include_str!("../../../examples/domains/pr2.spl")),
        (
            "exp5.spl",
            include_str!("../../../examples/domains/exp5.spl"),
        ),
    ])
}
