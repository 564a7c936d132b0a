//! Space during the plan: every spatial fluent on a bounded support has a placement inside its
//! printed bounds, inside the support, of a size the knowledge allows; and two objects on one
//! support never intersect while both are there (touching rectangles do not intersect, and
//! intervals that meet do not overlap).

use spatula_lang::model::ObjectId;

use crate::allen;
use crate::ctx::Ctx;
use crate::violation::Violation;

const CORNERS: [&str; 4] = ["x1", "x2", "y1", "y2"];

/// Whether two rectangles `[x1, x2, y1, y2]` intersect (share interior).
pub fn intersect(a: &[i64; 4], b: &[i64; 4]) -> bool {
    a[0] < b[1] && b[0] < a[1] && a[2] < b[3] && b[2] < a[3]
}

/// The outermost rectangle a support's `at` allows, `[0, space]` where it says nothing.
pub fn support_box(cx: &Ctx, s: ObjectId) -> [i64; 4] {
    let space = cx.program.space;
    let mut b = [0, space, 0, space];
    if let Some(at) = &cx.program.objects[s.ix()].at {
        let (lo, _) = allen::ends(at[0]);
        b[0] = lo.unwrap_or(0).max(0);
        let (_, hi) = allen::ends(at[1]);
        b[1] = hi.unwrap_or(space).min(space);
        let (lo, _) = allen::ends(at[2]);
        b[2] = lo.unwrap_or(0).max(0);
        let (_, hi) = allen::ends(at[3]);
        b[3] = hi.unwrap_or(space).min(space);
    }
    b
}

/// Whether `(w, h)` is a size the object's concept allows; the allowed size as text if not.
pub fn size_ok(cx: &Ctx, object: ObjectId, p: &[i64; 4]) -> Result<(), String> {
    let (w, h) = (
        i128::from(p[1]) - i128::from(p[0]),
        i128::from(p[3]) - i128::from(p[2]),
    );
    match cx.program.concept_of(object).size {
        Some((rw, rh)) => {
            let (wl, wh) = allen::ends(rw);
            let (hl, hh) = allen::ends(rh);
            if allen::within(w, wl, wh) && allen::within(h, hl, hh) && w >= 0 && h >= 0 {
                Ok(())
            } else {
                Err(format!(
                    "{} x {}",
                    allen::bounds_text(wl, wh),
                    allen::bounds_text(hl, hh)
                ))
            }
        }
        None if w >= 0 && h >= 0 => Ok(()),
        None => Err("[0,inf) x [0,inf)".into()),
    }
}

/// Checks every spatial fluent's placement, then every pair that holds at once.
pub fn check(cx: &mut Ctx) {
    let mut placed: Vec<(usize, ObjectId, ObjectId, [i64; 4])> = Vec::new();
    let mut out = Vec::new();
    for (i, f) in cx.doc.fluents.iter().enumerate() {
        let Some((obj, sup)) = cx.on_bounded(i) else {
            continue;
        };
        let Some(p) = f.placement else {
            out.push(Violation::NoPlacement { fluent: f.text() });
            continue;
        };
        if let Some(rect) = &f.rect {
            for k in 0..4 {
                if !(rect[k].0..=rect[k].1).contains(&p[k]) {
                    out.push(Violation::OutsideBounds {
                        item: f.text(),
                        what: CORNERS[k],
                        value: p[k],
                        bounds: rect[k],
                    });
                }
            }
        }
        let b = support_box(cx, sup);
        if p[0] < b[0] || p[1] > b[1] || p[2] < b[2] || p[3] > b[3] {
            out.push(Violation::OutsideSupport {
                fluent: f.text(),
                support: cx.name(sup).to_string(),
            });
        }
        if let Err(allowed) = size_ok(cx, obj, &p) {
            out.push(Violation::WrongSize {
                item: f.text(),
                size: (p[1].saturating_sub(p[0]), p[3].saturating_sub(p[2])),
                allowed,
            });
        }
        placed.push((i, obj, sup, p));
    }
    for (k, a) in placed.iter().enumerate() {
        for b in &placed[k + 1..] {
            if a.1 == b.1 || a.2 != b.2 || !intersect(&a.3, &b.3) {
                continue;
            }
            let (ia, ib) = (cx.doc.fluents[a.0].at, cx.doc.fluents[b.0].at);
            if ia.0 < ib.1 && ib.0 < ia.1 {
                out.push(Violation::Clash {
                    a: cx.doc.fluents[a.0].text(),
                    b: cx.doc.fluents[b.0].text(),
                    time: (ia.0.max(ib.0), ia.1.min(ib.1)),
                });
            }
        }
    }
    cx.out.extend(out);
}
