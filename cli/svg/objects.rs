//! Objects in a panel: filled and labelled where they are, dashed ghosts where they were,
//! dotted outlines where they waited in transit, and arrows for the moves.

use std::fmt::Write;

use super::colours::{darker, Colours, INK};
use super::scale::Frame;
use super::tables::Item;
use super::text::{esc, text_w};
use super::FONT;

/// An object as a labelled rectangle; a moved one with a thick dark outline.
pub(super) fn draw_object(out: &mut String, f: &Frame, it: &Item, colours: &Colours, moved: bool) {
    let c = colours.or_neutral(&it.object);
    let (x, y, w, h) = f.rect(it.rect);
    let [x1, x2, y1, y2] = it.rect;
    let (class, stroke, sw) = if moved {
        ("object moved", INK.to_string(), 2.5)
    } else {
        ("object", darker(c, 0.6), 1.0)
    };
    let _ = writeln!(
        out,
        r#"<g class="{class}" data-object="{}"><title>{}{}: x [{x1}, {x2}], y [{y1}, {y2}]</title>"#,
        esc(&it.object),
        esc(&it.object),
        if moved { " (moved by the plan)" } else { "" }
    );
    let _ = writeln!(
        out,
        r#"<rect x="{x:.1}" y="{y:.1}" width="{w:.1}" height="{h:.1}" rx="1.5" fill="{c}" fill-opacity="0.85" stroke="{stroke}" stroke-width="{sw}"/>"#
    );
    draw_label(out, &it.object, (x, y, w, h), INK, "bold");
    let _ = writeln!(out, "</g>");
}

/// How an outline of an object that is not there at the end is drawn.
struct Outline<'a> {
    /// The SVG class: `ghost` or `transit`.
    class: &'a str,
    /// What the tooltip says after the object's name.
    title: String,
    fill_opacity: f64,
    dash: &'a str,
    /// A label inside it, after the object's name.
    note: Option<String>,
}

/// An object's rectangle as an outline, with its tooltip and note.
fn draw_outline(out: &mut String, f: &Frame, it: &Item, colours: &Colours, o: &Outline) {
    let c = colours.or_neutral(&it.object);
    let (x, y, w, h) = f.rect(it.rect);
    let _ = writeln!(
        out,
        r#"<g class="{}" data-object="{}"><title>{}: {}</title><rect x="{x:.1}" y="{y:.1}" width="{w:.1}" height="{h:.1}" fill="{c}" fill-opacity="{}" stroke="{}" stroke-width="1.3" stroke-dasharray="{}"/>"#,
        o.class,
        esc(&it.object),
        esc(&it.object),
        esc(&o.title),
        o.fill_opacity,
        darker(c, 0.7),
        o.dash
    );
    if let Some(note) = &o.note {
        draw_label(
            out,
            &format!("{} {note}", it.object),
            (x, y, w, h),
            "#555",
            "normal",
        );
    }
    let _ = writeln!(out, "</g>");
}

/// Where an object stood before the plan moved it: a dashed outline, with a note if it left.
pub(super) fn draw_ghost(
    out: &mut String,
    f: &Frame,
    old: &Item,
    colours: &Colours,
    note: Option<&str>,
) {
    let outline = Outline {
        class: "ghost",
        title: "where it was before the plan".into(),
        fill_opacity: 0.10,
        dash: "4,3",
        note: note.map(str::to_string),
    };
    draw_outline(out, f, old, colours, &outline);
}

/// Where an object waited during the plan (a transit placement): a dotted outline with its
/// time span.
pub(super) fn draw_transit(
    out: &mut String,
    f: &Frame,
    it: &Item,
    span: (i64, i64),
    colours: &Colours,
) {
    let outline = Outline {
        class: "transit",
        title: format!("put down here in transit, from {} to {}", span.0, span.1),
        fill_opacity: 0.06,
        dash: "1,2",
        note: Some(format!("t {}–{}", span.0, span.1)),
    };
    draw_outline(out, f, it, colours, &outline);
}

/// An arrow from the old rectangle's edge to the new one's.
pub(super) fn draw_move_arrow(out: &mut String, f: &Frame, from: [i64; 4], to: [i64; 4]) {
    let centre = |r: [i64; 4]| {
        let (x, y, w, h) = f.rect(r);
        (x + w / 2.0, y + h / 2.0, w / 2.0, h / 2.0)
    };
    let (x0, y0, hw0, hh0) = centre(from);
    let (x1, y1, hw1, hh1) = centre(to);
    let (dx, dy) = (x1 - x0, y1 - y0);
    if dx.abs() < 0.5 && dy.abs() < 0.5 {
        return;
    }
    // Fraction of the segment inside a rectangle of half sizes (hw, hh) at one end.
    let inside = |hw: f64, hh: f64| {
        let tx = if dx.abs() > 1e-9 {
            hw / dx.abs()
        } else {
            f64::INFINITY
        };
        let ty = if dy.abs() > 1e-9 {
            hh / dy.abs()
        } else {
            f64::INFINITY
        };
        tx.min(ty)
    };
    let (mut t0, mut t1) = (inside(hw0, hh0), 1.0 - inside(hw1, hh1));
    if t1 - t0 < 0.15 {
        (t0, t1) = (0.0, 1.0);
    }
    // Bent a little to the left of the way it goes, so that two objects swapping places get
    // two arrows apart.
    let (sx, sy) = (x0 + dx * t0, y0 + dy * t0);
    let (ex, ey) = (x0 + dx * t1, y0 + dy * t1);
    let (mx, my) = ((sx + ex) / 2.0, (sy + ey) / 2.0);
    let bend = 0.15;
    let (cx, cy) = (mx + (ey - sy) * bend, my - (ex - sx) * bend);
    let _ = writeln!(
        out,
        r#"<path class="move-arrow" d="M{sx:.1},{sy:.1} Q{cx:.1},{cy:.1} {ex:.1},{ey:.1}" fill="none" stroke="{INK}" stroke-width="1.8" marker-end="url(#arrow)"/>"#
    );
}

/// A label inside the rectangle if it fits (turned upright for a tall, narrow one), else above.
fn draw_label(
    out: &mut String,
    text: &str,
    (x, y, w, h): (f64, f64, f64, f64),
    fill: &str,
    weight: &str,
) {
    let size = FONT;
    let tw = text_w(text, size) * if weight == "bold" { 1.12 } else { 1.0 };
    let (cx, cy) = (x + w / 2.0, y + h / 2.0);
    let t = esc(text);
    if tw + 4.0 <= w && size + 2.0 <= h {
        let _ = writeln!(
            out,
            r#"<text x="{cx:.1}" y="{:.1}" text-anchor="middle" font-weight="{weight}" fill="{fill}">{t}</text>"#,
            cy + size * 0.35
        );
    } else if tw + 4.0 <= h && size + 2.0 <= w {
        let _ = writeln!(
            out,
            r#"<text transform="translate({cx:.1},{cy:.1}) rotate(-90)" y="{:.1}" text-anchor="middle" font-weight="{weight}" fill="{fill}">{t}</text>"#,
            size * 0.35
        );
    } else {
        let _ = writeln!(
            out,
            r#"<text x="{cx:.1}" y="{:.1}" text-anchor="middle" font-weight="{weight}" fill="{fill}">{t}</text>"#,
            y - 3.0
        );
    }
}
