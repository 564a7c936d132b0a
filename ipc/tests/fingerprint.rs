//! Fingerprints of the example domains: stable within a domain, different across domains.

use spatula_core::lang::{read, Source};
use spatula_ipc::fingerprint::{canonical_text, fingerprint};

fn program(files: &[&str]) -> spatula_core::model::Program {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../examples/domains/");
    let sources: Vec<Source> = files
        .iter()
        .map(|f| {
            let text = std::fs::read_to_string(format!("{dir}{f}")).unwrap();
            Source::new(*f, text)
        })
        .collect();
    read(&sources).unwrap()
}

#[test]
fn same_domain_same_fingerprint() {
    // experiments 1 and 2 differ only in observed positions (fluents): same domain
    let a = program(&["g5.spl", "layout-right.spl", "exp1.spl"]);
    let b = program(&["g5.spl", "layout-right.spl", "exp2.spl"]);
    assert_eq!(canonical_text(&a), canonical_text(&b));
    assert_eq!(fingerprint(&a), fingerprint(&b));
    // the spatial knowledge is not part of the fingerprint either
    let c = program(&["g5.spl", "layout-left.spl", "exp3.spl"]);
    assert_eq!(fingerprint(&a), fingerprint(&c));
}

#[test]
fn other_robot_other_fingerprint() {
    let g5 = program(&["g5.spl", "layout-right.spl", "exp1.spl"]);
    let pr2 = program(&["pr2.spl", "exp4.spl"]);
    assert_ne!(fingerprint(&g5), fingerprint(&pr2));
    let text = canonical_text(&g5);
    assert!(text.starts_with("spatula-domain-v1\n"), "{text}");
    assert!(text.contains("\nresource arm 0 1\n"), "{text}");
    assert!(text.contains("\nconcept tray support\n"), "{text}");
    assert!(text.contains("\nconcept table bounded-support\n"), "{text}");
    assert!(text.contains("\noperator pick obj loc\n"), "{text}");
}
