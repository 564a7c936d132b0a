//! Picture 1's panels: one support drawn before and after the plan, side by side and to scale,
//! with its surface, grid and ticks, and an arrow between the two.

use std::fmt::Write;

use super::colours::Colours;
use super::legend::draw_table_legend;
use super::objects::{draw_ghost, draw_move_arrow, draw_object, draw_transit};
use super::scale::{nice_step, Frame};
use super::tables::Table;
use super::text::esc;
use super::MARGIN;

/// Draws one support, before and after, and its legend; returns the y below it.
pub(super) fn draw_table(
    out: &mut String,
    t: &Table,
    scale: f64,
    colours: &Colours,
    y: f64,
) -> f64 {
    let pw = t.width() * scale;
    let ph = t.height() * scale;
    let gap = 100.0;
    let left = MARGIN + 28.0;
    let right = left + pw + gap;
    let top = y + 52.0;
    let _ = writeln!(
        out,
        r#"<g class="support" data-support="{}">"#,
        esc(&t.name)
    );
    let _ = writeln!(
        out,
        r##"<text x="{MARGIN}" y="{:.1}" font-size="15" font-weight="bold">{} <tspan font-weight="normal" fill="#555">({} × {}, to scale, y up)</tspan></text>"##,
        y + 16.0,
        esc(&t.name),
        t.width(),
        t.height()
    );
    for (x, caption) in [(left, "before: as observed"), (right, "after the plan")] {
        let _ = writeln!(
            out,
            r##"<text x="{x:.1}" y="{:.1}" font-size="12.5" font-weight="bold" fill="#333">{caption}</text>"##,
            y + 40.0
        );
    }
    let before = Frame {
        ox: left,
        oy: top,
        scale,
        bounds: t.bounds,
    };
    let after = Frame {
        ox: right,
        oy: top,
        scale,
        bounds: t.bounds,
    };
    // Before.
    let _ = writeln!(out, r#"<g class="panel before">"#);
    draw_support(out, &before);
    for it in &t.before {
        draw_object(out, &before, it, colours, false);
    }
    let _ = writeln!(out, "</g>");
    // The arrow between the panels.
    let (ax, ay, len) = (left + pw + 24.0, top + ph / 2.0, gap - 48.0);
    let _ = writeln!(
        out,
        r##"<path d="M{ax:.1},{:.1} h{:.1} v-5 l12,8 l-12,8 v-5 h-{:.1} z" fill="#9a9a9a"/><text x="{:.1}" y="{:.1}" text-anchor="middle" fill="#666">plan</text>"##,
        ay - 3.0,
        len - 12.0,
        len - 12.0,
        ax + len / 2.0,
        ay - 14.0
    );
    // After: instances, regions, ghosts, objects, arrows.
    let _ = writeln!(out, r#"<g class="panel after">"#);
    draw_support(out, &after);
    for (name, rect) in &t.instances {
        let (x, y, w, h) = after.rect(*rect);
        let _ = writeln!(
            out,
            r##"<rect class="instance" x="{x:.1}" y="{y:.1}" width="{w:.1}" height="{h:.1}" fill="none" stroke="#555" stroke-width="1.2" stroke-dasharray="6,3"><title>{}: an instance of a group, as laid out</title></rect>"##,
            esc(name)
        );
    }
    for r in &t.regions {
        let c = colours.or_neutral(&r.object);
        let (x, y, w, h) = after.rect(r.rect);
        if w <= 0.0 || h <= 0.0 {
            continue;
        }
        let _ = writeln!(
            out,
            r#"<rect class="region" data-object="{}" x="{x:.1}" y="{y:.1}" width="{w:.1}" height="{h:.1}" fill="{c}" fill-opacity="0.2" stroke="{c}" stroke-opacity="0.7" stroke-width="1" stroke-dasharray="2,2"><title>{}: region its place may take</title></rect>"#,
            esc(&r.object),
            esc(&r.object)
        );
    }
    let mut arrows = Vec::new();
    for (it, moved) in &t.after {
        if !moved {
            continue;
        }
        if let Some(old) = t.before.iter().find(|b| b.object == it.object) {
            draw_ghost(out, &after, old, colours, None);
            arrows.push((old.rect, it.rect));
        }
    }
    for (object, to) in &t.leaves_to {
        if let Some(old) = t.before.iter().find(|b| &b.object == object) {
            let note = match to {
                Some(s) => format!("→ {s}"),
                None => "taken away".to_string(),
            };
            draw_ghost(out, &after, old, colours, Some(&note));
        }
    }
    for (it, span) in &t.transits {
        draw_transit(out, &after, it, *span, colours);
    }
    // Arrows under the objects: their heads stop at the new rectangle's edge.
    for (from, to) in arrows {
        draw_move_arrow(out, &after, from, to);
    }
    for (it, moved) in &t.after {
        draw_object(out, &after, it, colours, *moved);
    }
    let _ = writeln!(out, "</g>");
    let y = draw_table_legend(out, t, colours, top + ph + 34.0);
    let _ = writeln!(out, "</g>");
    y + 18.0
}

/// The support's surface, a faint grid and the coordinate ticks.
fn draw_support(out: &mut String, f: &Frame) {
    let (x, y, w, h) = f.rect(f.bounds);
    let _ = writeln!(
        out,
        r##"<rect class="table" x="{x:.1}" y="{y:.1}" width="{w:.1}" height="{h:.1}" fill="#f4ecdc" stroke="#8b7752" stroke-width="1.5"/>"##
    );
    let b = f.bounds;
    let span = (b[1] - b[0]).max(b[3] - b[2]);
    let step = nice_step(span, 8);
    let first = |lo: i64| lo.div_euclid(step) * step + if lo % step == 0 { 0 } else { step };
    let mut v = first(b[0]);
    while v <= b[1] {
        let px = f.x(v);
        if v > b[0] && v < b[1] {
            let _ = writeln!(
                out,
                r##"<line x1="{px:.1}" y1="{y:.1}" x2="{px:.1}" y2="{:.1}" stroke="#e2d6bd" stroke-width="0.7"/>"##,
                y + h
            );
        }
        let _ = writeln!(
            out,
            r##"<line x1="{px:.1}" y1="{:.1}" x2="{px:.1}" y2="{:.1}" stroke="#8b7752"/><text x="{px:.1}" y="{:.1}" font-size="9" text-anchor="middle" fill="#776">{v}</text>"##,
            y + h,
            y + h + 4.0,
            y + h + 13.0
        );
        v += step;
    }
    let mut v = first(b[2]);
    while v <= b[3] {
        let py = f.y(v);
        if v > b[2] && v < b[3] {
            let _ = writeln!(
                out,
                r##"<line x1="{x:.1}" y1="{py:.1}" x2="{:.1}" y2="{py:.1}" stroke="#e2d6bd" stroke-width="0.7"/>"##,
                x + w
            );
        }
        let _ = writeln!(
            out,
            r##"<line x1="{:.1}" y1="{py:.1}" x2="{x:.1}" y2="{py:.1}" stroke="#8b7752"/><text x="{:.1}" y="{:.1}" font-size="9" text-anchor="end" fill="#776">{v}</text>"##,
            x - 4.0,
            x - 6.0,
            py + 3.0
        );
        v += step;
    }
}
