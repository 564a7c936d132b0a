//! Families of growing problems. The scaling family ([`problem`]): `n` objects on a shelf,
//! each lying one place off where the knowledge wants it (object `i` in the place of object
//! `i + 1`, the last in the first), so that every one must move and a one-armed robot needs its
//! tray to break the cycle. The crowded family ([`crowded`]): a packed row that half must shift
//! sideways to make room for one more object. The held family ([`held`]): the object in hand
//! can only go where an object lies that adheres where it is, so the fewest moves that
//! adherence asks for are never enough. Random crowded tables ([`random_table`]): objects of
//! random sizes seen at random on a small table, each with a random region the knowledge allows
//! it, and one more in hand to put down. A resource no order fixes, behind independent
//! choices ([`behind_choices`]). Place settings ([`settings`]): `k` settings of a cup, a fork
//! and a knife on one table that holds `k` instances of a group, each knife seen left of its
//! fork; or the same scene written out as `k` tables of one setting each, with no group.

/// The whole program (domain and problem) for `n` objects and a robot with `arms` arms.
pub fn problem(n: usize, arms: u32) -> String {
    let mut s = header("scaling", n, arms, 10 * n + 10, 20);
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
    let mut s = header("crowded", n, arms, 5 * n + 20, 20);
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

/// The held family: `n` objects on a 100 × 100 shelf and a cup in hand, whose place (10 wide,
/// between two walls) is taken by a plate that adheres where it lies. Three objects lie where
/// the knowledge does not want them: adherence asks for those three to move, but every plan
/// moves the plate too (the cup has nowhere else to go); the other `n - 6` objects adhere and
/// play no part (up to 30 objects fit).
pub fn held(n: usize, arms: u32) -> String {
    let n = n.max(6);
    let mut s = header("held", n, arms, 100, 100);
    let mut object = |name: &str, size: (i64, i64), knowledge: &str, seen: (i64, i64)| {
        s.push_str(&format!(
            "concept {name}\nsize {name} [{w},{w}] x [{h},{h}]\n\
             spatial {name} <{knowledge}> shelf\nobject {name}1 : {name}\n\
             fluent s_{name}: on({name}1, shelf1) [[0,0],[1,inf)] at [{x},{}] x [{y},{}] uses located({name}1) 1\n",
            seen.0 + size.0,
            seen.1 + size.1,
            w = size.0,
            h = size.1,
            x = seen.0,
            y = seen.1,
        ));
    };
    // The plate may lie anywhere 10 from the edges; it is seen over the cup's place.
    object(
        "plate",
        (20, 20),
        "d[10,inf)[10,inf), d[10,inf)[10,inf)",
        (40, 40),
    );
    // The walls: the cup's place is between them.
    object(
        "wall_l",
        (18, 16),
        "d[20,20][1,inf), d[42,42][1,inf)",
        (20, 42),
    );
    object(
        "wall_r",
        (18, 16),
        "d[62,62][1,inf), d[42,42][1,inf)",
        (62, 42),
    );
    // Three objects whose places are along the top, seen lower down.
    for i in 0..3 {
        let x = 10 + 12 * i;
        let k = format!("d[{x},{x}][1,inf), d[85,85][1,inf)");
        object(&format!("stray{i}"), (6, 6), &k, (x, 15));
    }
    // The others adhere, along the bottom.
    for j in 0..n - 6 {
        let x = 2 + 8 * j as i64 % 96;
        let y = 2 + 22 * (8 * j as i64 / 96);
        let k = format!("d[{x},{x}][1,inf), d[{y},{y}][1,inf)");
        object(&format!("still{j}"), (6, 6), &k, (x, y));
    }
    s.push_str(
        "concept cup\nsize cup [10,10] x [10,10]\n\
         spatial cup <d[30,inf)[30,inf), d[45,45][1,inf)> shelf\nobject cup1 : cup\n\
         fluent held: holding(cup1) [[0,0],[1,inf)] uses arm 1, located(cup1) 1\n\
         goal g: on(cup1, shelf1)\n",
    );
    s
}

/// The family made to defeat chronological backtracking on a resource: `k` people to greet,
/// each in one of two ways (`wave`, `nod`: independent choices, taken first since they have
/// the fewest resolvers), and a box to lift in one of three ways, each with the arm, which a
/// holding keeps busy to the horizon: no order fixes it. There is no plan; the failure rests
/// on none of the `k` choices, and a chronological search tries all `2^k` combinations of
/// them under each of the three lifts.
pub fn behind_choices(k: usize) -> String {
    let mut s = String::from("horizon 1000\nresource arm = 1\n");
    for op in ["wave", "nod"] {
        s.push_str(&format!(
            "operator {op}(?who)\n  duration [2, inf)\n  achieves g: greeted(?who)\n  this meets g\nend\n"
        ));
    }
    for op in ["lift", "heave", "hoist"] {
        s.push_str(&format!(
            "operator {op}(?x)\n  duration [5, 5]\n  uses arm 1\n  achieves l: lifted(?x)\n  this meets l\nend\n"
        ));
    }
    s.push_str(
        "concept person\nconcept box\nobject box1 : box\n\
         fluent busy: holding(box1) [[0,0],[1000,1000]] uses arm 1\ngoal up: lifted(box1)\n",
    );
    for i in 0..k {
        s.push_str(&format!(
            "object p{i} : person\ngoal hello{i}: greeted(p{i})\n"
        ));
    }
    s
}

/// A random crowded table, the same for the same `seed`, for a robot with `arms` arms: `n` objects (`n - 1` seen where they
/// do not overlap, one in hand with a goal on the table), each `5..=max` on a side, on a table
/// `width` square, each concept's place anywhere at least a random margin (up to a third of
/// the table) from every edge. `None` when the objects could not be laid out without overlap.
pub fn random_table(seed: u64, n: usize, arms: u32, width: i64, max: i64) -> Option<String> {
    // xorshift64*: no dependency, the same numbers everywhere.
    let mut state = seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1;
    let mut draw = |lo: i64, hi: i64| -> i64 {
        state ^= state >> 12;
        state ^= state << 25;
        state ^= state >> 27;
        let r = state.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11;
        lo + (r % (hi - lo + 1) as u64) as i64
    };
    let mut s = header("random table", n, arms, width as usize, width as usize);
    let mut seen: Vec<(i64, i64, i64, i64)> = Vec::new();
    for i in 0..n {
        let (w, h) = (draw(5, max), draw(5, max));
        let mut m: Vec<i64> = (0..4).map(|_| draw(1, width / 3)).collect();
        // Room for the object between its margins.
        m[1] = m[1].min((width - m[0] - w).max(1));
        m[3] = m[3].min((width - m[2] - h).max(1));
        s.push_str(&format!(
            "concept c{i}\nsize c{i} [{w},{w}] x [{h},{h}]\n\
             spatial c{i} <d[{},inf)[{},inf), d[{},inf)[{},inf)> shelf\nobject o{i} : c{i}\n",
            m[0], m[1], m[2], m[3]
        ));
        if i + 1 == n {
            s.push_str(&format!(
                "fluent hand: holding(o{i}) [[0,0],[1,inf)] uses arm 1, located(o{i}) 1\n\
                 goal g: on(o{i}, shelf1)\n"
            ));
            break;
        }
        let free = |x: i64, y: i64, seen: &[(i64, i64, i64, i64)]| {
            seen.iter()
                .all(|&(a, b, c, d)| x + w <= a || c <= x || y + h <= b || d <= y)
        };
        let spot = (0..500)
            .map(|_| (draw(0, width - w), draw(0, width - h)))
            .find(|&(x, y)| free(x, y, &seen))?;
        let (x, y) = spot;
        seen.push((x, y, x + w, y + h));
        s.push_str(&format!(
            "fluent s{i}: on(o{i}, shelf1) [[0,0],[1,inf)] at [{x},{}] x [{y},{}] uses located(o{i}) 1\n",
            x + w,
            y + h
        ));
    }
    Some(s)
}

/// `k` place settings (a cup, a fork and a knife, the knife seen left of the fork where the
/// knowledge wants it right) side by side, 50 apart: on one table 50·k × 40 that holds `k`
/// instances of a group `setting` (each 40–48 × 28–34, 2 from the table's edges), or with
/// `separate`, each on a table 50 × 40 of its own with the concepts placed in the table as
/// they are in a setting (no group).
pub fn settings(k: usize, arms: u32, separate: bool) -> String {
    settings_disturbed(k, arms, separate, false)
}

/// How one setting of [`mixed_settings`] is disturbed.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Disturbed {
    /// The knife seen left of its fork.
    KnifeLeft,
    /// The cup in hand (only as many as there are arms), wanted on the table.
    CupInHand,
    /// The fork on the tray, wanted on the table.
    ForkOnTray,
    /// No knife at all (its place stays empty).
    KnifeMissing,
    /// The cup seen on the far side of the fork.
    CupFarSide,
}

/// `k` place settings on one table that holds `k` instances of `setting`, as [`settings`],
/// each disturbed its own way in turn: the knife left of its fork, the cup in hand (while an
/// arm is free; else as the last), the fork on the tray, the knife missing, the cup on the far
/// side of the fork.
pub fn mixed_settings(k: usize, arms: u32) -> String {
    settings_disturbed(k, arms, false, true)
}

fn settings_disturbed(k: usize, arms: u32, separate: bool, mixed: bool) -> String {
    let mut s = format!(
        "# settings family, k = {k}{}\nhorizon 1000\nspace 1000\n\
         resource arm = {arms}\nresource located(?obj) = 1\n\
         concept table support\nconcept tray support unbounded\n\
         concept cup\nconcept fork\nconcept knife\n\
         size cup [5,7] x [5,7]\nsize fork [4,5] x [15,18]\nsize knife [4,5] x [15,18]\n\
         spatial fork <b[3,15], d[0,inf)[0,inf)> knife\nobject tray1 : tray\n",
        if separate { ", one table each" } else { "" }
    );
    let within = if separate { "table" } else { "setting" };
    for (c, rx, ry) in [
        ("cup", "d[12,inf)[12,inf)", "d[3,inf)[3,inf)"),
        ("fork", "d[2,inf)[2,inf)", "d[2,inf)[2,inf)"),
        ("knife", "d[2,inf)[2,inf)", "d[2,inf)[2,inf)"),
    ] {
        s.push_str(&format!("spatial {c} <{rx}, {ry}> {within}\n"));
    }
    if separate {
        s.push_str("size table [50,50] x [40,40]\n");
    } else {
        s.push_str(&format!(
            "concept setting group\nsize table [{w},{w}] x [40,40]\n\
             size setting [40,48] x [28,34]\n\
             spatial setting <d[2,inf)[2,inf), d[2,inf)[2,inf)> table\n\
             object table1 : table at [0,{w}] x [0,40] holds {k} setting\n",
            w = 50 * k
        ));
    }
    s.push_str(PICK_AND_PLACE);
    let mut held = 0;
    for i in 1..=k {
        let (table, x) = if separate {
            s.push_str(&format!("object table{i} : table at [0,50] x [0,40]\n"));
            (format!("table{i}"), 0)
        } else {
            ("table1".to_string(), 50 * (i - 1))
        };
        let seen = |s: &mut String, what: &str, label: &str, x1: usize, y: (usize, usize)| {
            s.push_str(&format!(
                "object {what}{i} : {what}\nfluent {label}{i}: on({what}{i}, {table}) [[0,0],[1,inf)] \
                 at [{x1},{}] x [{},{}] uses located({what}{i}) 1\n",
                x1 + if what == "cup" { 5 } else { 4 },
                y.0,
                y.1
            ));
        };
        use Disturbed::*;
        let kinds = [KnifeLeft, CupInHand, ForkOnTray, KnifeMissing, CupFarSide];
        let mut kind = if mixed {
            kinds[(i - 1) % kinds.len()]
        } else {
            KnifeLeft
        };
        if kind == CupInHand && held >= arms as usize {
            kind = CupFarSide;
        }
        let tidy_knife = if kind == KnifeLeft { x + 8 } else { x + 24 };
        let tidy_cup = if kind == CupFarSide { x + 1 } else { x + 32 };
        match kind {
            CupInHand => {
                held += 1;
                s.push_str(&format!(
                    "object cup{i} : cup
fluent c{i}: holding(cup{i}) [[0,0],[1,inf)] uses arm 1, located(cup{i}) 1
                     goal gc{i}: on(cup{i}, {table})
"
                ));
            }
            _ => seen(
                &mut s,
                "cup",
                "c",
                if mixed { tidy_cup } else { x + 22 },
                (18, 23),
            ),
        }
        match kind {
            ForkOnTray => s.push_str(&format!(
                "object fork{i} : fork
fluent f{i}: on(fork{i}, tray1) [[0,0],[1,inf)] uses located(fork{i}) 1
                 goal gf{i}: on(fork{i}, {table})
"
            )),
            _ => seen(&mut s, "fork", "f", x + 16, (10, 26)),
        }
        if kind != KnifeMissing {
            seen(
                &mut s,
                "knife",
                "k",
                if mixed { tidy_knife } else { x + 8 },
                (10, 26),
            );
        }
    }
    s
}

/// The domain the families share: a shelf `width` × `height`, a tray, pick and place.
fn header(family: &str, n: usize, arms: u32, width: usize, height: usize) -> String {
    let mut s = format!(
        "# {family} family, n = {n}\nhorizon 100000\nspace 100000\n\
         resource arm = {arms}\nresource located(?obj) = 1\n\
         concept shelf support\nconcept tray support unbounded\n\
         object shelf1 : shelf at [0,{width}] x [0,{height}]\nobject tray1 : tray\n"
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
