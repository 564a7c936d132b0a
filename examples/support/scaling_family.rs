//! Two families of growing problems on a shelf. The scaling family ([`problem`]): `n` objects,
//! each lying one place off where the knowledge wants it (object `i` in the place of object
//! `i + 1`, the last in the first), so that every one must move and a one-armed robot needs its
//! tray to break the cycle. The crowded family ([`crowded`]): a packed row that half must shift
//! sideways to make room for one more object.

/// The whole program (domain and problem) for `n` objects and a robot with `arms` arms.
pub fn problem(n: usize, arms: u32) -> String {
    let mut s = header("scaling", n, arms, 10 * n + 10);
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

/// The crowded family: `n` objects in a row on a shelf, packed one unit apart, and a new
/// object (on the tray) whose place the knowledge puts in the middle of the row. There is
/// room at both ends but none in the middle: half the row must shift sideways, each object
/// into the spot its neighbour leaves, so the moves are ordered by spatial feasibility as
/// well as by the arm.
pub fn crowded(n: usize, arms: u32) -> String {
    let n = n.max(2);
    let mut s = header("crowded", n, arms, 5 * n + 20);
    let mid = n / 2;
    for i in 1..=n {
        s.push_str(&format!(
            "concept c{i}\nsize c{i} [4,4] x [4,4]\n\
             spatial c{i} <d[1,inf)[1,inf), d[8,8][1,inf)> shelf\nobject o{i} : c{i}\n"
        ));
    }
    s.push_str(
        "concept m\nsize m [4,4] x [4,4]\nspatial m <d[1,inf)[1,inf), d[8,8][1,inf)> shelf\n\
         object new1 : m\n",
    );
    // The row's order, with the new object between c{mid} and c{mid + 1}.
    let order: Vec<String> = (1..=mid)
        .map(|i| format!("c{i}"))
        .chain(std::iter::once("m".to_string()))
        .chain((mid + 1..=n).map(|i| format!("c{i}")))
        .collect();
    for w in order.windows(2) {
        s.push_str(&format!("spatial {} <b[1,inf), eq> {}\n", w[0], w[1]));
    }
    for i in 1..=n {
        let x = 10 + 5 * (i - 1);
        s.push_str(&format!(
            "fluent s{i}: on(o{i}, shelf1) [[0,0],[1,inf)] at [{x},{}] x [8,12] uses located(o{i}) 1\n",
            x + 4
        ));
    }
    s.push_str(
        "fluent t: on(new1, tray1) [[0,0],[1,inf)] uses located(new1) 1\n\
         goal g: on(new1, shelf1)\n",
    );
    s
}

/// The domain both families share: a shelf `width` long, a tray, pick and place.
fn header(family: &str, n: usize, arms: u32, width: usize) -> String {
    let mut s = format!(
        "# {family} family, n = {n}\nhorizon 100000\nspace 100000\n\
         resource arm = {arms}\nresource located(?obj) = 1\n\
         concept shelf support\nconcept tray support unbounded\n\
         object shelf1 : shelf at [0,{width}] x [0,20]\nobject tray1 : tray\n"
    );
    s.push_str(PICK_AND_PLACE);
    s
}

/// The operators both families use (as the paper's G5 domain has them).
pub const PICK_AND_PLACE: &str = "operator pick(?obj, ?loc)\n  duration [5, inf)\n  uses arm 1\n\
     \x20 requires o: on(?obj, ?loc) uses located(?obj) 1\n\
     \x20 achieves h: holding(?obj) uses arm 1, located(?obj) 1\n\
     \x20 this {overlapped-by, finishes} o\n  h met-by this\nend\n\
     operator place(?obj, ?loc)\n  duration [5, inf)\n  uses arm 1\n\
     \x20 requires h: holding(?obj) uses arm 1, located(?obj) 1\n\
     \x20 achieves o: on(?obj, ?loc) uses located(?obj) 1\n\
     \x20 this met-by h\n  this {starts, overlaps} o\nend\n";
