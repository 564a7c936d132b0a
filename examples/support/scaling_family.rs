//! The scaling family: `n` objects on a shelf, each lying one place off where the knowledge
//! wants it (object `i` in the place of object `i + 1`, the last in the first), so that every
//! one must move and a one-armed robot needs its tray to break the cycle.

/// The whole program (domain and problem) for `n` objects and a robot with `arms` arms.
pub fn problem(n: usize, arms: u32) -> String {
    let mut s = String::new();
    let width = 10 * n + 10;
    s.push_str(&format!(
        "# scaling family, n = {n}\nhorizon 100000\nspace 100000\n\
         resource arm = {arms}\nresource located(?obj) = 1\n\
         concept shelf support\nconcept tray support unbounded\n\
         object shelf1 : shelf at [0,{width}] x [0,20]\nobject tray1 : tray\n"
    ));
    s.push_str(
        "operator pick(?obj, ?loc)\n  duration [5, inf)\n  uses arm 1\n\
         \x20 requires o: on(?obj, ?loc) uses located(?obj) 1\n\
         \x20 achieves h: holding(?obj) uses arm 1, located(?obj) 1\n\
         \x20 this {overlapped-by, finishes} o\n  h met-by this\nend\n\
         operator place(?obj, ?loc)\n  duration [5, inf)\n  uses arm 1\n\
         \x20 requires h: holding(?obj) uses arm 1, located(?obj) 1\n\
         \x20 achieves o: on(?obj, ?loc) uses located(?obj) 1\n\
         \x20 this met-by h\n  this {starts, overlaps} o\nend\n",
    );
    for i in 1..=n {
        s.push_str(&format!(
            "concept c{i}\nsize c{i} [4,4] x [4,4]\n\
             spatial c{i} <d[{x},{x}][1,inf), d[8,8][1,inf)> shelf\nobject o{i} : c{i}\n",
            x = 10 * i
        ));
    }
    for i in 1..=n {
        let seen = if i == n { 1 } else { i + 1 };
        let x = 10 * seen;
        s.push_str(&format!(
            "fluent s{i}: on(o{i}, shelf1) [[0,0],[1,inf)] at [{x},{}] x [8,12] uses located(o{i}) 1\n",
            x + 4
        ));
    }
    s
}
