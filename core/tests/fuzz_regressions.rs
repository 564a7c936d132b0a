//! Every input the fuzz campaigns of the reader and the planner found (`fuzz/regressions/`),
//! replayed exactly as its target ran it: reading, checking and planning return, they never
//! panic. See `fuzz/README.md`.

#[path = "../../fuzz/src/regressions.rs"]
mod regressions;
#[path = "../../fuzz/src/sources.rs"]
mod sources;

#[test]
fn inputs_split_into_at_most_three_sources() {
    let s = sources::sources(b"horizon 5\xffspace 7\xffobject a : b").unwrap();
    let names: Vec<&str> = s.iter().map(|s| s.name.as_str()).collect();
    assert_eq!(names, sources::SOURCE_NAMES);
    assert_eq!(s[1].text, "space 7");
    // a fourth part stays in the third source, whose 0xff is then not UTF-8
    assert!(sources::sources(b"a\xffb\xffc\xffd").is_err());
    assert_eq!(sources::sources(b"").unwrap().len(), 1);
}

#[test]
fn reader_regressions() {
    regressions::replay("read", |data| {
        let _ = sources::read_input(data);
    });
}

#[test]
fn planner_regressions() {
    regressions::replay("plan", sources::plan_input);
    regressions::replay("plan_gen", sources::plan_input);
}
