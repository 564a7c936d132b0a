//! The schedule as printed: every time inside the action's or fluent's printed bounds, in
//! `[0, horizon]`, and no interval ending before it starts.

use crate::ctx::Ctx;
use crate::doc::Bounds;
use crate::violation::Violation;

/// Checks every action's and fluent's scheduled start and end.
pub fn check(cx: &mut Ctx) {
    let h = cx.doc.horizon.min(cx.program.horizon);
    let items = cx
        .doc
        .actions
        .iter()
        .map(|a| (a.text(), a.start, a.end, a.at))
        .chain(
            cx.doc
                .fluents
                .iter()
                .map(|f| (f.text(), f.start, f.end, f.at)),
        );
    let mut out = Vec::new();
    for (item, start, end, at) in items {
        interval(&item, (start, end), at, h, &mut out);
    }
    cx.out.extend(out);
}

fn interval(
    item: &str,
    printed: (Bounds, Bounds),
    at: (i64, i64),
    h: i64,
    out: &mut Vec<Violation>,
) {
    for (what, value, bounds) in [("start", at.0, printed.0), ("end", at.1, printed.1)] {
        if !(bounds.0..=bounds.1).contains(&value) {
            out.push(Violation::OutsideBounds {
                item: item.to_string(),
                what,
                value,
                bounds,
            });
        }
        if !(0..=h).contains(&value) {
            out.push(Violation::OutsideHorizon {
                item: item.to_string(),
                value,
                limit: h,
            });
        }
    }
    if at.1 < at.0 {
        out.push(Violation::EndsBeforeStart {
            item: item.to_string(),
            start: at.0,
            end: at.1,
        });
    }
}
