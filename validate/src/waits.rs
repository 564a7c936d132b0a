//! The fewest transit placements (`language.md`, Extension 2): among the plans that re-place
//! the fewest objects, one with the fewest transit placements. A transit placement is a spatial
//! fluent on a bounded support that an action brings and a later one ends (the object put down
//! and picked up again); an observation that ends is none, nor is a placement on a support
//! without bounds.
//!
//! The check refutes, it does not prove: it looks for a plan that re-places the same objects to
//! the same final rectangles (so the same repair, of the same rigidity) with fewer transit
//! placements, by the moves of [`crate::reach`] on every support, one support after the other.
//! It finds one only where every object the plan re-places was seen on the support it ends on
//! (an object held at the start, or brought from elsewhere, needs moves that argument does not
//! make); a plan it finds none against passes, however many it makes.

use crate::ctx::Ctx;
use crate::finals::{observations, Final};
use crate::reach::{area, fits_in_time, reach, Move, Rect};
use crate::Violation;

/// How many transit placements the plan makes.
pub fn count(cx: &Ctx) -> usize {
    let program = cx.program;
    cx.doc
        .fluents
        .iter()
        .enumerate()
        .filter(|&(i, f)| {
            cx.problem[i].is_none()
                && f.at.1 < cx.doc.horizon
                && cx.atoms[i]
                    .as_ref()
                    .and_then(|a| program.spatial_args(a))
                    .is_some_and(|(_, s)| program.is_bounded_support(s))
        })
        .count()
}

/// Reports [`Violation::NotFewestTransits`] when the moves of [`reach`] take every object the
/// plan re-places to its final rectangle with fewer waits than the plan's transit placements.
pub fn check(cx: &mut Ctx, finals: &[Final]) {
    let transits = count(cx);
    if transits == 0 {
        return;
    }
    if let Some((steps, fewer)) = witness(cx, finals) {
        if fewer < transits && fits_in_time(cx.program, steps) {
            cx.out
                .push(Violation::NotFewestTransits { transits, fewer });
        }
    }
}

/// The steps and the waits of moves that take the plan's final layouts about, support by
/// support; `None` where [`reach`] finds none, or an object re-placed was not seen where it
/// ends, or one seen on a bounded support ends elsewhere.
fn witness(cx: &Ctx, finals: &[Final]) -> Option<(usize, usize)> {
    let program = cx.program;
    let seen = observations(cx);
    let sighting = |o, s| {
        seen.iter()
            .find(|&&(_, x, y)| x == o && y == s)
            .and_then(|&(k, ..)| program.fluents[k].at)
            .map(|at| -> Rect { at.map(|b| b.lo) })
    };
    let ends_where_seen = seen.iter().all(|&(_, o, s)| {
        finals
            .iter()
            .any(|f| f.support == s && f.objects.iter().any(|x| x.0 == o))
    });
    if !ends_where_seen {
        return None;
    }
    let (mut steps, mut waits) = (0, 0);
    for f in finals {
        let mut staying = Vec::new();
        let mut moves = Vec::new();
        for &(o, _, rect) in &f.objects {
            if f.moved(cx, o) {
                moves.push(Move {
                    seen: Some(sighting(o, f.support)?),
                    to: rect,
                });
            } else {
                staying.push(rect);
            }
        }
        if moves.is_empty() {
            continue;
        }
        let r = reach(program, area(program, f.support), &staying, &moves)?;
        steps += r.steps;
        waits += r.waits;
    }
    Some((steps, waits))
}
