//! The most-centred placement (the paper, Section IV-A).
//!
//! After propagation, the placements of one interval `(s, e)` of an axis form a convex polygon
//! in the `(s, e)` plane: `s` and `e` within their bounds and `e − s` within the bounds of the
//! length. Its centre of mass is the placement farthest from failure; fixing one rectangle there
//! and propagating before the next keeps every later choice consistent.

use super::layout::{Axis, Layout, RectVars};
use crate::temporal::allen::Range;
use crate::temporal::sparse::SparseStn;
use crate::temporal::stn::{Inconsistent, TimePoint};

/// At most 4 box corners plus 2 per clipping line.
const MAX_VERTICES: usize = 8;

#[derive(Clone, Copy)]
struct Polygon {
    v: [(f64, f64); MAX_VERTICES],
    n: usize,
}

impl Polygon {
    /// Keeps the part where `a·s + b·e <= c`.
    fn clip(&self, a: f64, b: f64, c: f64) -> Polygon {
        let mut out = Polygon {
            v: [(0.0, 0.0); MAX_VERTICES],
            n: 0,
        };
        let inside = |p: (f64, f64)| a * p.0 + b * p.1 <= c + 1e-9;
        for i in 0..self.n {
            let p = self.v[i];
            let q = self.v[(i + 1) % self.n];
            let (pin, qin) = (inside(p), inside(q));
            if pin && out.n < MAX_VERTICES {
                out.v[out.n] = p;
                out.n += 1;
            }
            if pin != qin && out.n < MAX_VERTICES {
                let fp = a * p.0 + b * p.1 - c;
                let fq = a * q.0 + b * q.1 - c;
                let t = fp / (fp - fq);
                out.v[out.n] = (p.0 + t * (q.0 - p.0), p.1 + t * (q.1 - p.1));
                out.n += 1;
            }
        }
        out
    }

    /// Centre of mass; for a degenerate polygon (a segment or a point), the mean of its vertices.
    fn centroid(&self) -> Option<(f64, f64)> {
        if self.n == 0 {
            return None;
        }
        let (mut a, mut cx, mut cy) = (0.0, 0.0, 0.0);
        for i in 0..self.n {
            let (x0, y0) = self.v[i];
            let (x1, y1) = self.v[(i + 1) % self.n];
            let cross = x0 * y1 - x1 * y0;
            a += cross;
            cx += (x0 + x1) * cross;
            cy += (y0 + y1) * cross;
        }
        if a.abs() < 1e-9 {
            let n = self.n as f64;
            let sx: f64 = self.v[..self.n].iter().map(|p| p.0).sum();
            let sy: f64 = self.v[..self.n].iter().map(|p| p.1).sum();
            return Some((sx / n, sy / n));
        }
        Some((cx / (3.0 * a), cy / (3.0 * a)))
    }
}

/// The most-centred integer placement `(s, e)` of an interval of a consistent network.
pub fn most_centred(stn: &SparseStn, s: TimePoint, e: TimePoint) -> (i64, i64) {
    let (ls, us) = stn.bounds(s);
    let (le, ue) = stn.bounds(e);
    let lmin = -stn.distance(e, s);
    let lmax = stn.distance(s, e);
    let f = |v: i64| v as f64;
    let boxed = Polygon {
        v: {
            let mut v = [(0.0, 0.0); MAX_VERTICES];
            v[..4].copy_from_slice(&[
                (f(ls), f(le)),
                (f(us), f(le)),
                (f(us), f(ue)),
                (f(ls), f(ue)),
            ]);
            v
        },
        n: 4,
    };
    // e − s <= lmax  and  s − e <= −lmin.
    let poly = boxed.clip(-1.0, 1.0, f(lmax)).clip(1.0, -1.0, -f(lmin));
    let (cs, ce) = poly.centroid().unwrap_or((f(ls), f(le)));
    // Round, then stay inside: any s within its bounds extends to an e (the network is
    // decomposable), and e is clamped to what that s allows.
    let s_val = (cs.round() as i64).clamp(ls, us);
    let e_lo = le.max(s_val + lmin);
    let e_hi = ue.min(s_val + lmax);
    let e_val = (ce.round() as i64).clamp(e_lo, e_hi.max(e_lo));
    (s_val, e_val)
}

/// Fixes `r` at its most-centred placement and propagates; returns `[x1, x2, y1, y2]`.
pub fn place_most_centred(layout: &mut Layout, r: RectVars) -> Result<[i64; 4], Inconsistent> {
    let (x1, x2) = most_centred(layout.axis(Axis::X), r.x1, r.x2);
    let (y1, y2) = most_centred(layout.axis(Axis::Y), r.y1, r.y2);
    let x = layout.axis_mut(Axis::X);
    x.bound(r.x1, Range::exact(x1))?;
    x.bound(r.x2, Range::exact(x2))?;
    let y = layout.axis_mut(Axis::Y);
    y.bound(r.y1, Range::exact(y1))?;
    y.bound(r.y2, Range::exact(y2))?;
    Ok([x1, x2, y1, y2])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_free_interval_is_centred_in_its_window() {
        let mut stn = SparseStn::new(100);
        let s = stn.add_point();
        let e = stn.add_point();
        stn.bound(s, Range::new(10, 20)).unwrap();
        stn.constrain(s, e, Range::new(4, 4)).unwrap();
        assert_eq!(most_centred(&stn, s, e), (15, 19));
    }

    #[test]
    fn a_triangle_window_gives_its_centroid() {
        // s, e in [0, 30], e − s >= 0: the triangle (0,0), (30,30), (0,30); centroid (10, 20).
        let mut stn = SparseStn::new(30);
        let s = stn.add_point();
        let e = stn.add_point();
        stn.constrain(s, e, Range::at_least(0)).unwrap();
        assert_eq!(most_centred(&stn, s, e), (10, 20));
    }
}
