//! One bar of the timeline: where it and its label go (inside, right or left of it), how a
//! row's bars share lanes, and how a bar is drawn.

use std::fmt::Write;

use super::colours::{darker, INK};
use super::scale::TimeScale;
use super::text::{esc, text_w};
use super::MARGIN;

/// One bar of the timeline.
pub(super) struct Bar {
    /// When it starts.
    pub(super) start: i64,
    /// When it ends.
    pub(super) end: i64,
    /// Cut at the right edge: it goes on past it.
    pub(super) open: bool,
    /// The label on one line, and the same on two lines if it has a natural break.
    pub(super) label: String,
    /// Labels on several lines to try inside the bar, in order of preference.
    pub(super) stacks: Vec<Vec<String>>,
    /// Fill colour.
    pub(super) fill: &'static str,
    /// Fill opacity.
    pub(super) opacity: f64,
    /// Outline colour.
    pub(super) stroke: String,
    /// The SVG class: `action` or `fluent`.
    pub(super) class: &'static str,
    /// The tooltip.
    pub(super) title: String,
}

impl Bar {
    /// Room right of the bar for the mark of an open end.
    fn tail(&self) -> f64 {
        if self.open {
            10.0
        } else {
            0.0
        }
    }
}

/// Where a bar's label goes.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Side {
    Inside,
    Right,
    Left,
}

/// Where a bar and its label go; `lo..hi` is the room they take on their lane.
pub(super) struct Placed {
    x0: f64,
    x1: f64,
    lines: Vec<String>,
    side: Side,
    lo: f64,
    hi: f64,
}

/// Text size inside the timeline's bars.
const BAR_FONT: f64 = 10.0;

/// Places a bar and its label: inside on one line, inside on two, else right of the bar, or
/// left of it when the right would run off the picture.
fn place_bar(b: &Bar, ts: &TimeScale, max_lines: usize) -> Placed {
    let x0 = ts.x(b.start);
    let x1 = ts.x(b.end).max(x0 + 3.0);
    let w = x1 - x0;
    let tail = b.tail();
    let inside = |lines: Vec<String>| Placed {
        x0,
        x1,
        lines,
        side: Side::Inside,
        lo: x0,
        hi: x1 + tail,
    };
    for stack in b.stacks.iter().filter(|st| st.len() <= max_lines) {
        let widest = stack
            .iter()
            .map(|l| text_w(l, BAR_FONT))
            .fold(0.0, f64::max);
        if widest + 5.0 <= w {
            return inside(stack.clone());
        }
    }
    let tw = text_w(&b.label, BAR_FONT);
    let right = x1 + tail + 4.0 + tw;
    if right <= ts.x0 + ts.w + MARGIN - 4.0 || x0 - 4.0 - tw < ts.x0 {
        Placed {
            x0,
            x1,
            lines: vec![b.label.clone()],
            side: Side::Right,
            lo: x0,
            hi: right + 6.0,
        }
    } else {
        Placed {
            x0,
            x1,
            lines: vec![b.label.clone()],
            side: Side::Left,
            lo: x0 - 4.0 - tw - 6.0,
            hi: x1 + tail,
        }
    }
}

/// Lays `bars` out on lanes, in order of time: each bar and its label on the first lane with
/// room for them. Returns each bar's place and lane, in the order of `bars`, and how many
/// lanes (at least one).
pub(super) fn lay_out(
    bars: &[Bar],
    ts: &TimeScale,
    max_lines: usize,
) -> (Vec<(Placed, usize)>, usize) {
    let mut order: Vec<usize> = (0..bars.len()).collect();
    order.sort_by_key(|&i| (bars[i].start, bars[i].end, i));
    // Each lane: the room taken on it so far; a bar goes on the first lane where it fits.
    let mut lanes: Vec<Vec<(f64, f64)>> = Vec::new();
    let mut placed = Vec::new();
    for i in order {
        let p = place_bar(&bars[i], ts, max_lines);
        let free = |lane: &Vec<(f64, f64)>| {
            lane.iter()
                .all(|&(lo, hi)| hi <= p.lo + 0.01 || p.hi <= lo + 0.01)
        };
        let lane = match lanes.iter().position(free) {
            Some(l) => l,
            None => {
                lanes.push(Vec::new());
                lanes.len() - 1
            }
        };
        lanes[lane].push((p.lo, p.hi));
        placed.push((p, lane, i));
    }
    placed.sort_by_key(|&(_, _, i)| i);
    let n = lanes.len().max(1);
    (placed.into_iter().map(|(p, l, _)| (p, l)).collect(), n)
}

/// Draws bar `b` placed at `p`, `h` high from `y` down, with its label and tooltip.
pub(super) fn draw_bar(out: &mut String, b: &Bar, p: &Placed, y: f64, h: f64) {
    let w = p.x1 - p.x0;
    let _ = writeln!(
        out,
        r#"<g class="{}"><title>{}</title><rect x="{:.1}" y="{y:.1}" width="{w:.1}" height="{h:.1}" rx="2" fill="{}" fill-opacity="{}" stroke="{}" stroke-width="1"/>"#,
        b.class,
        esc(&b.title),
        p.x0,
        b.fill,
        b.opacity,
        b.stroke
    );
    if b.open {
        let (x, m) = (p.x1 + 1.0, y + h / 2.0);
        let _ = writeln!(
            out,
            r#"<path d="M{x:.1},{:.1} L{:.1},{m:.1} L{x:.1},{:.1} z" fill="{}"/>"#,
            y + 2.0,
            x + 7.0,
            y + h - 2.0,
            darker(b.fill, 0.7)
        );
    }
    let size = BAR_FONT;
    let n = p.lines.len() as f64;
    let tail = b.tail();
    let (x, anchor) = match p.side {
        Side::Inside => ((p.x0 + p.x1) / 2.0, "middle"),
        Side::Right => (p.x1 + tail + 4.0, "start"),
        Side::Left => (p.x0 - 4.0, "end"),
    };
    for (k, line) in p.lines.iter().enumerate() {
        let base = y + h / 2.0 + size * 0.35 + (k as f64 - (n - 1.0) / 2.0) * (size + 0.5);
        let _ = writeln!(
            out,
            r#"<text x="{x:.1}" y="{base:.1}" font-size="{size}" text-anchor="{anchor}" fill="{INK}">{}</text>"#,
            esc(line)
        );
    }
    let _ = writeln!(out, "</g>");
}
