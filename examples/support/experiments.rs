//! The paper's five experiments and the tidy-up, as programs, for benches and tests.

use spatula_core::lang::{read, Source};
use spatula_core::model::Program;

const G5: &str = include_str!("../domains/g5.spl");
const PR2: &str = include_str!("../domains/pr2.spl");
const RIGHT: &str = include_str!("../domains/layout-right.spl");
const LEFT: &str = include_str!("../domains/layout-left.spl");

/// Reads texts as one program.
pub fn program(texts: &[&str]) -> Program {
    let sources: Vec<Source> = texts
        .iter()
        .enumerate()
        .map(|(i, t)| Source::new(format!("f{i}.spl"), *t))
        .collect();
    read(&sources).expect("the example files read")
}

/// `exp1` .. `exp5` and `tidy7`, by name.
pub fn cases() -> Vec<(&'static str, Program)> {
    vec![
        (
            "exp1",
            program(&[G5, RIGHT, include_str!("../domains/exp1.spl")]),
        ),
        (
            "exp2",
            program(&[G5, RIGHT, include_str!("../domains/exp2.spl")]),
        ),
        (
            "exp3",
            program(&[G5, LEFT, include_str!("../domains/exp3.spl")]),
        ),
        ("exp4", program(&[PR2, include_str!("../domains/exp4.spl")])),
        ("exp5", program(&[PR2, include_str!("../domains/exp5.spl")])),
        (
            "tidy7",
            program(&[G5, RIGHT, include_str!("../domains/tidy.spl")]),
        ),
    ]
}
