//! Whether some plan brings a layout about: the witness that a repair with fewer objects than
//! the plan's is not only a layout but a plan (`language.md`, Extension 2: plans are judged by
//! the objects re-placed over every plan). A layout can be out of reach: two blocks that must
//! swap on a table with no room to put either down have a final layout and no plan.
//!
//! The argument is constructive and of this module's own: the objects to re-place go to their
//! final rectangles one at a time, each when nothing is in its way; when every one is blocked,
//! one of them waits on a free part of the support (apart from everything there and from every
//! final rectangle still to be taken), or on an unbounded support when the program has one.
//! Every step is a pick and a place; the steps must fit in the horizon at the operators' least
//! durations. Found: a plan exists. Not found: nothing is concluded (the caller says
//! "undecided"), since another order or another layout might do.

use spatula_lang::allen::UnaryKind;
use spatula_lang::model::{ObjectId, Part, Program};

/// A rectangle `[x1, x2, y1, y2]`.
pub type Rect = [i64; 4];

/// One object to re-place: where it is on the support now (`None`: brought from elsewhere),
/// its size and its final rectangle.
#[derive(Clone, Copy, Debug)]
pub struct Move {
    /// Where it was seen on the support, if there.
    pub seen: Option<Rect>,
    /// Its final rectangle.
    pub to: Rect,
}

/// The rectangle of bounded support `support` (the whole space when its `at` leaves it open).
pub fn area(program: &Program, support: ObjectId) -> Rect {
    program.objects[support.ix()]
        .at
        .map_or([0, program.space, 0, program.space], |a| a.map(|r| r.lo))
}

fn intersects(a: &Rect, b: &Rect) -> bool {
    a[0] < b[1] && b[0] < a[1] && a[2] < b[3] && b[2] < a[3]
}

/// Whether some sequence of picks and places takes every object of `moves` to its final
/// rectangle on `support` (`area`: its rectangle) while the objects at `staying` keep theirs,
/// within the horizon.
pub fn reachable(program: &Program, area: Rect, staying: &[Rect], moves: &[Move]) -> bool {
    reach(program, area, staying, moves).is_some_and(|r| fits_in_time(program, r.steps))
}

/// The moves [`reach`] found.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Reached {
    /// Steps, each a pick and a place: one per object to its place, one per wait.
    pub steps: usize,
    /// Waits on a free part of the support: transit placements (a wait on a support without
    /// bounds is none).
    pub waits: usize,
}

/// The sequence of [`reachable`], if this module's argument finds one, whatever its length.
pub fn reach(program: &Program, area: Rect, staying: &[Rect], moves: &[Move]) -> Option<Reached> {
    let tray = has_unbounded_support(program);
    let mut waits = 0;
    let mut now: Vec<Option<Rect>> = moves.iter().map(|m| m.seen).collect();
    let mut done = vec![false; moves.len()];
    let mut steps = 0usize;
    // Each object waits at most twice: past that the order is not one this argument finds.
    let mut waits_left = 2 * moves.len();
    let in_the_way = |r: &Rect, me: usize, now: &[Option<Rect>], done: &[bool]| {
        staying.iter().any(|s| intersects(r, s))
            || (0..moves.len()).any(|j| {
                j != me && {
                    let at = if done[j] { Some(moves[j].to) } else { now[j] };
                    at.is_some_and(|a| intersects(r, &a))
                }
            })
    };
    while done.iter().any(|d| !d) {
        let ready =
            (0..moves.len()).find(|&i| !done[i] && !in_the_way(&moves[i].to, i, &now, &done));
        if let Some(i) = ready {
            done[i] = true;
            now[i] = None;
            steps += 1;
            continue;
        }
        if waits_left == 0 {
            return None;
        }
        waits_left -= 1;
        // Some blocked object on the support waits elsewhere.
        let waited = (0..moves.len()).find_map(|i| {
            let here = now[i].filter(|_| !done[i])?;
            if tray {
                return Some((i, None));
            }
            let size = (here[1] - here[0], here[3] - here[2]);
            let edges: Vec<Rect> = staying
                .iter()
                .copied()
                .chain(now.iter().flatten().copied())
                .chain(moves.iter().map(|m| m.to))
                .collect();
            let spot = free_spot(area, size, &edges, |r| {
                in_the_way(r, i, &now, &done)
                    || (0..moves.len()).any(|j| j != i && !done[j] && intersects(r, &moves[j].to))
            })?;
            Some((i, Some(spot)))
        });
        let (i, spot) = waited?;
        waits += usize::from(spot.is_some());
        now[i] = spot;
        steps += 1;
    }
    Some(Reached { steps, waits })
}

/// A rectangle of `size` inside `area` that `taken` does not refuse, if any. Slid left and
/// down as far as it goes, a free rectangle touches the area's edge or the far edge of one of
/// `edges` on each axis: those are the corners tried.
fn free_spot(
    area: Rect,
    size: (i64, i64),
    edges: &[Rect],
    taken: impl Fn(&Rect) -> bool,
) -> Option<Rect> {
    let (w, h) = size;
    let mut xs: Vec<i64> = std::iter::once(area[0])
        .chain(edges.iter().map(|r| r[1]))
        .collect();
    let mut ys: Vec<i64> = std::iter::once(area[2])
        .chain(edges.iter().map(|r| r[3]))
        .collect();
    xs.sort_unstable();
    xs.dedup();
    ys.sort_unstable();
    ys.dedup();
    for &x in xs.iter().filter(|&&x| x >= area[0] && x + w <= area[1]) {
        for &y in ys.iter().filter(|&&y| y >= area[2] && y + h <= area[3]) {
            let r = [x, x + w, y, y + h];
            if !taken(&r) {
                return Some(r);
            }
        }
    }
    None
}

/// Whether the program has a support without bounds that an operator can put things on.
fn has_unbounded_support(program: &Program) -> bool {
    let puts_on = program
        .operators
        .iter()
        .any(|op| op.achieves.iter().any(|e| Some(e.predicate) == program.on));
    puts_on
        && (0..program.objects.len()).any(|o| {
            let o = ObjectId(o as u32);
            program.is_support(o) && !program.is_bounded_support(o)
        })
}

/// Whether `steps` picks and places, one after another at the operators' least durations,
/// end within the horizon.
pub fn fits_in_time(program: &Program, steps: usize) -> bool {
    let longest = program
        .operators
        .iter()
        .filter_map(|op| {
            op.unary
                .iter()
                .filter(|(k, p, _)| *k == UnaryKind::Duration && *p == Part::This)
                .map(|(_, _, r)| r.lo.max(1))
                .max()
        })
        .max()
        .unwrap_or(1);
    (2 * steps as i64).saturating_mul(longest) < program.horizon
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_free_spot_avoids_what_is_taken() {
        let blocked = [0, 4, 0, 2];
        let taken = |r: &Rect| intersects(r, &blocked);
        assert_eq!(
            free_spot([0, 6, 0, 2], (2, 2), &[blocked], taken),
            Some([4, 6, 0, 2])
        );
        assert_eq!(free_spot([0, 5, 0, 2], (2, 2), &[blocked], taken), None);
    }

    #[test]
    fn two_blocks_in_each_others_places_swap_with_one_wait_where_there_is_room() {
        let text = "resource arm = 1\n\
            operator pick(?obj, ?loc)\n duration [5, inf)\n uses arm 1\n\
             requires o: on(?obj, ?loc)\n achieves h: holding(?obj)\nend\n\
            operator place(?obj, ?loc)\n duration [5, inf)\n uses arm 1\n\
             requires h: holding(?obj)\n achieves o: on(?obj, ?loc)\nend\n\
            concept table support\nobject table1 : table at [0,40] x [0,45]\n";
        let program = spatula_lang::read(&[spatula_lang::Source::new("p.spl", text)]).unwrap();
        let (left, right) = ([0, 20, 0, 20], [20, 40, 0, 20]);
        let swap = [
            Move {
                seen: Some(left),
                to: right,
            },
            Move {
                seen: Some(right),
                to: left,
            },
        ];
        let room = [0, 40, 0, 45];
        assert_eq!(
            reach(&program, room, &[], &swap),
            Some(Reached { steps: 3, waits: 1 })
        );
        assert!(reachable(&program, room, &[], &swap));
        assert_eq!(reach(&program, [0, 40, 0, 20], &[], &swap), None);
    }
}
