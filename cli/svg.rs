//! `spatula plan --svg`: the plan drawn as one self-contained SVG picture.
//!
//! Two pictures, one above the other:
//! 1. every bounded support with objects on it, before the plan (the observations) and after it
//!    (the final placements), side by side and to scale, with y up as in the language's
//!    coordinates. Objects the plan moves have a thick dark outline, a dashed ghost where they
//!    stood and an arrow from there; each goal's or re-placement's region (its corner bounds) is
//!    tinted in its object's colour.
//! 2. the timeline: one row per resource instance that is not per-object (`arm`, `base`) with
//!    the actions that use it at their scheduled times, then one row per object with its fluents.
//!
//! Hand-written SVG: no fonts, scripts or styles from outside; the same plan gives the same bytes.

use std::fmt::Write;

use spatula_core::model::{ObjectId, Program};
use spatula_core::plan::extract::PlanFluent;
use spatula_core::plan::network::Origin;
use spatula_core::plan::Plan;
use spatula_core::temporal::allen::{INF, NEG_INF};

/// Width of the whole picture, in pixels.
const WIDTH: f64 = 1000.0;
/// Outer margin.
const MARGIN: f64 = 24.0;
/// Body text size.
const FONT: f64 = 11.0;
/// Largest panel of a support, in pixels.
const PANEL_W: f64 = 380.0;
const PANEL_H: f64 = 340.0;
/// Left column of the timeline (row names).
const LABEL_W: f64 = 130.0;
/// Object colours, in program order of the objects (Tableau 10).
const PALETTE: [&str; 10] = [
    "#4e79a7", "#f28e2b", "#59a14f", "#e15759", "#b07aa1", "#76b7b2", "#edc948", "#9c755f",
    "#ff9da7", "#bab0ac",
];
/// Colour of what belongs to no object.
const NEUTRAL: &str = "#a0a0a0";
/// Outline of moved objects, and ink.
const INK: &str = "#1a1a1a";
const FONT_FAMILY: &str = "DejaVu Sans, Verdana, Arial, Helvetica, sans-serif";

/// Draws `plan` of `program`: the supports before and after, and the timeline.
pub fn render(program: &Program, plan: &Plan) -> String {
    let colours = Colours::new(program, plan);
    let mut body = String::new();
    let span_end = plan.actions.iter().map(|a| a.at.1).max().unwrap_or(0);
    let mut y = MARGIN + 4.0;
    let _ = writeln!(
        body,
        r#"<text x="{MARGIN}" y="{:.1}" font-size="17" font-weight="bold">Spatula plan: {} action{}, done at t = {}</text>"#,
        y + 14.0,
        plan.actions.len(),
        if plan.actions.len() == 1 { "" } else { "s" },
        span_end
    );
    y += 30.0;
    let tables = tables(program, plan);
    let scale = tables
        .iter()
        .map(|t| (PANEL_W / t.width()).min(PANEL_H / t.height()))
        .fold(20.0_f64, f64::min);
    for t in &tables {
        y = draw_table(&mut body, t, scale, &colours, y);
    }
    y = draw_timeline(&mut body, program, plan, &colours, y);
    let height = (y + MARGIN).ceil();
    let mut s = String::new();
    let _ = writeln!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{WIDTH}" height="{height}" viewBox="0 0 {WIDTH} {height}" font-family="{FONT_FAMILY}" font-size="{FONT}">"#
    );
    let _ = writeln!(
        s,
        r#"<defs><marker id="arrow" viewBox="0 0 10 10" refX="9" refY="5" markerWidth="7" markerHeight="7" orient="auto-start-reverse"><path d="M0,0 L10,5 L0,10 z" fill="{INK}"/></marker></defs>"#
    );
    let _ = writeln!(
        s,
        r#"<rect x="0" y="0" width="{WIDTH}" height="{height}" fill="white"/>"#
    );
    s.push_str(&body);
    s.push_str("</svg>\n");
    s
}

/// One colour per object, the same in both pictures.
struct Colours {
    by_name: Vec<(String, &'static str)>,
}

impl Colours {
    /// Colours the non-support objects that the plan mentions, in program order.
    fn new(program: &Program, plan: &Plan) -> Colours {
        let mentioned = |name: &str| {
            plan.fluents
                .iter()
                .any(|f| f.args.iter().any(|a| a == name))
                || plan
                    .actions
                    .iter()
                    .any(|a| a.args.iter().any(|x| x == name))
                || plan.placements.iter().any(|p| p.object == name)
        };
        let mut by_name = Vec::new();
        for (i, o) in program.objects.iter().enumerate() {
            if !program.is_support(ObjectId(i as u32)) && mentioned(&o.name) {
                let c = PALETTE[by_name.len() % PALETTE.len()];
                by_name.push((o.name.clone(), c));
            }
        }
        Colours { by_name }
    }

    /// The object's colour, if it has one (supports have none).
    fn of(&self, name: &str) -> Option<&'static str> {
        self.by_name
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, c)| *c)
    }

    /// The object's colour, or the neutral grey.
    fn or_neutral(&self, name: &str) -> &'static str {
        self.of(name).unwrap_or(NEUTRAL)
    }
}

/// `s` with the XML specials escaped.
fn esc(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            c => out.push(c),
        }
    }
    out
}

/// Rough width of `s` at font size `size` (no font metrics without a font).
fn text_w(s: &str, size: f64) -> f64 {
    s.chars().count() as f64 * size * 0.55
}

/// `#rrggbb` scaled towards black by `k` (0 black, 1 unchanged).
fn darker(hex: &str, k: f64) -> String {
    let v = u32::from_str_radix(hex.trim_start_matches('#'), 16).unwrap_or(0x808080);
    let ch = |shift: u32| (((v >> shift) & 0xff) as f64 * k).round() as u32;
    format!("#{:02x}{:02x}{:02x}", ch(16), ch(8), ch(0))
}

/// A step among 1, 2, 5, 10, 20, 50, ... giving at most `target` steps over `span`.
fn nice_step(span: i64, target: i64) -> i64 {
    let mut step: i64 = 1;
    loop {
        for m in [1, 2, 5] {
            if span <= (step * m).saturating_mul(target) {
                return step * m;
            }
        }
        step = step.saturating_mul(10);
    }
}

// ---------------------------------------------------------------------------------------------
// Picture 1: the supports before and after.

/// A rectangle `[x1, x2, y1, y2]` of some object.
struct Item {
    object: String,
    rect: [i64; 4],
}

/// What is drawn of one bounded support.
struct Table {
    name: String,
    /// `[x1, x2, y1, y2]` of the support.
    bounds: [i64; 4],
    /// Observations on it.
    before: Vec<Item>,
    /// Final placements on it, and whether the plan moved each.
    after: Vec<(Item, bool)>,
    /// Regions of goals and re-placements: `[x1.lo, x2.hi, y1.lo, y2.hi]`.
    regions: Vec<Item>,
    /// For objects that leave it: where they end up (another support), if anywhere.
    leaves_to: Vec<(String, Option<String>)>,
    /// For moved objects that arrive from elsewhere: where they were seen, if anywhere.
    comes_from: Vec<(String, Option<String>)>,
    /// Transit placements on it (objects put down to be picked up again), with their
    /// scheduled time span.
    transits: Vec<(Item, (i64, i64))>,
    /// Instances of groups on it at the end: `(group #k, rectangle)`.
    instances: Vec<(String, [i64; 4])>,
}

impl Table {
    fn width(&self) -> f64 {
        (self.bounds[1] - self.bounds[0]).max(1) as f64
    }
    fn height(&self) -> f64 {
        (self.bounds[3] - self.bounds[2]).max(1) as f64
    }
}

/// Whether `f` is `on(_, support)`.
fn is_on(program: &Program, f: &PlanFluent, support: Option<&str>) -> bool {
    let on = program.on.map(|p| program.predicates[p.ix()].name.as_str());
    on == Some(f.predicate.as_str()) && f.args.len() == 2 && support.is_none_or(|s| f.args[1] == s)
}

/// The bounded supports with objects, in program order.
fn tables(program: &Program, plan: &Plan) -> Vec<Table> {
    let mut out = Vec::new();
    for (i, o) in program.objects.iter().enumerate() {
        if !program.is_bounded_support(ObjectId(i as u32)) {
            continue;
        }
        let here = Some(o.name.as_str());
        let before: Vec<Item> = plan
            .fluents
            .iter()
            .filter(|f| f.origin == Origin::Observed && is_on(program, f, here))
            .filter_map(|f| {
                f.placement.map(|rect| Item {
                    object: f.args[0].clone(),
                    rect,
                })
            })
            .collect();
        let after: Vec<(Item, bool)> = plan
            .placements
            .iter()
            .filter(|p| p.support == o.name)
            .map(|p| {
                let item = Item {
                    object: p.object.clone(),
                    rect: p.rect,
                };
                (item, p.moved)
            })
            .collect();
        let transits: Vec<(Item, (i64, i64))> = plan
            .fluents
            .iter()
            .filter(|f| f.origin == Origin::Transit && is_on(program, f, here))
            .filter_map(|f| {
                let item = Item {
                    object: f.args[0].clone(),
                    rect: f.placement?,
                };
                Some((item, f.at))
            })
            .collect();
        if before.is_empty() && after.is_empty() && transits.is_empty() {
            continue;
        }
        let regions = plan
            .fluents
            .iter()
            .filter(|f| matches!(f.origin, Origin::Goal | Origin::Replacement))
            .filter(|f| is_on(program, f, here))
            .filter_map(|f| {
                f.rect.map(|b| Item {
                    object: f.args[0].clone(),
                    rect: [b[0].0, b[1].1, b[2].0, b[3].1],
                })
            })
            .collect();
        let finite = |v: i64| v != INF && v != NEG_INF;
        let bounds = match &o.at {
            Some(at) if at.iter().all(|r| finite(r.lo) && finite(r.hi)) => {
                [at[0].lo, at[1].hi, at[2].lo, at[3].hi]
            }
            _ => {
                // No geometry given: the extent of what stands on it, with a margin.
                let rects = before
                    .iter()
                    .chain(after.iter().map(|(it, _)| it))
                    .chain(transits.iter().map(|(it, _)| it));
                let mut b = [i64::MAX, i64::MIN, i64::MAX, i64::MIN];
                for it in rects {
                    b[0] = b[0].min(it.rect[0]);
                    b[1] = b[1].max(it.rect[1]);
                    b[2] = b[2].min(it.rect[2]);
                    b[3] = b[3].max(it.rect[3]);
                }
                [b[0] - 5, b[1] + 5, b[2] - 5, b[3] + 5]
            }
        };
        let leaves_to = before
            .iter()
            .filter(|b| !after.iter().any(|(a, _)| a.object == b.object))
            .map(|b| {
                let to = plan
                    .placements
                    .iter()
                    .find(|p| p.object == b.object)
                    .map(|p| p.support.clone());
                (b.object.clone(), to)
            })
            .collect();
        let comes_from = after
            .iter()
            .filter(|(a, moved)| *moved && !before.iter().any(|b| b.object == a.object))
            .map(|(a, _)| {
                let from = plan
                    .fluents
                    .iter()
                    .filter(|f| matches!(f.origin, Origin::Observed | Origin::Initial))
                    .find(|f| is_on(program, f, None) && f.args[0] == a.object)
                    .map(|f| f.args[1].clone());
                (a.object.clone(), from)
            })
            .collect();
        let instances = plan
            .instances
            .iter()
            .filter(|i| i.support == o.name)
            .map(|i| (format!("{} #{}", i.group, i.instance), i.rect))
            .collect();
        out.push(Table {
            name: o.name.clone(),
            bounds,
            before,
            after,
            regions,
            leaves_to,
            comes_from,
            transits,
            instances,
        });
    }
    out
}

/// Maps support coordinates (y up) to pixels (y down) in one panel.
struct Frame {
    ox: f64,
    oy: f64,
    scale: f64,
    bounds: [i64; 4],
}

impl Frame {
    fn x(&self, x: i64) -> f64 {
        self.ox + (x - self.bounds[0]) as f64 * self.scale
    }
    fn y(&self, y: i64) -> f64 {
        self.oy + (self.bounds[3] - y) as f64 * self.scale
    }
    /// `(x, y, w, h)` in pixels of `[x1, x2, y1, y2]`, clipped to the support.
    fn rect(&self, r: [i64; 4]) -> (f64, f64, f64, f64) {
        let b = self.bounds;
        let (x1, x2) = (r[0].max(b[0]), r[1].min(b[1]));
        let (y1, y2) = (r[2].max(b[2]), r[3].min(b[3]));
        let (x1, y2) = (x1.min(x2), y2.max(y1));
        (
            self.x(x1),
            self.y(y2),
            (x2 - x1) as f64 * self.scale,
            (y2 - y1) as f64 * self.scale,
        )
    }
}

/// Draws one support, before and after, and its legend; returns the y below it.
fn draw_table(out: &mut String, t: &Table, scale: f64, colours: &Colours, y: f64) -> f64 {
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

/// An object as a labelled rectangle; a moved one with a thick dark outline.
fn draw_object(out: &mut String, f: &Frame, it: &Item, colours: &Colours, moved: bool) {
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
fn draw_ghost(out: &mut String, f: &Frame, old: &Item, colours: &Colours, note: Option<&str>) {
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
fn draw_transit(out: &mut String, f: &Frame, it: &Item, span: (i64, i64), colours: &Colours) {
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
fn draw_move_arrow(out: &mut String, f: &Frame, from: [i64; 4], to: [i64; 4]) {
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

/// The support's legend under its panels: each object's fate, then the symbols; returns the y
/// below it.
fn draw_table_legend(out: &mut String, t: &Table, colours: &Colours, y: f64) -> f64 {
    let mut names: Vec<&str> = Vec::new();
    for n in t
        .before
        .iter()
        .map(|b| b.object.as_str())
        .chain(t.after.iter().map(|(a, _)| a.object.as_str()))
    {
        if !names.contains(&n) {
            names.push(n);
        }
    }
    let order = |n: &str| colours.by_name.iter().position(|(m, _)| m == n);
    names.sort_by_key(|n| (order(n), n.to_string()));
    let mut flow = Flow::new(MARGIN, y, WIDTH - MARGIN);
    for n in names {
        let c = colours.or_neutral(n);
        let moved = t.after.iter().any(|(a, m)| a.object == n && *m);
        let fate = if let Some((_, to)) = t.leaves_to.iter().find(|(o, _)| o == n) {
            match to {
                Some(s) => format!("taken to {s}"),
                None => "taken away".to_string(),
            }
        } else if let Some((_, from)) = t.comes_from.iter().find(|(o, _)| o == n) {
            match from {
                Some(s) => format!("brought from {s}"),
                None => "placed by the plan".to_string(),
            }
        } else if moved {
            "moved by the plan".to_string()
        } else if t.after.iter().any(|(a, _)| a.object == n) {
            "stays".to_string()
        } else {
            "seen here".to_string()
        };
        let label = format!("{n}: {fate}");
        let (x, ly) = flow.place(18.0 + text_w(&label, FONT) + 18.0);
        let (stroke, sw) = if moved {
            (INK.to_string(), 2.0)
        } else {
            (darker(c, 0.6), 1.0)
        };
        let _ = writeln!(
            out,
            r#"<rect x="{x:.1}" y="{:.1}" width="12" height="12" fill="{c}" fill-opacity="0.85" stroke="{stroke}" stroke-width="{sw}"/><text x="{:.1}" y="{:.1}">{}</text>"#,
            ly - 10.0,
            x + 18.0,
            ly,
            esc(&label)
        );
    }
    flow.newline();
    let dotted = (
        r##"fill="#888" fill-opacity="0.06" stroke="#666" stroke-width="1.3" stroke-dasharray="1,2""##,
        "dotted: put down in transit (when)",
    );
    let keys: [(&str, &str); 3] = [
        (
            r##"fill="#ddd" stroke="#1a1a1a" stroke-width="2""##,
            "thick outline: moved by the plan",
        ),
        (
            r##"fill="#888" fill-opacity="0.1" stroke="#666" stroke-width="1.3" stroke-dasharray="4,3""##,
            "dashed: where it stood before",
        ),
        (
            r##"fill="#888" fill-opacity="0.2" stroke="#888" stroke-dasharray="2,2""##,
            "tint: where the knowledge lets its goal's rectangle lie",
        ),
    ];
    let transit = (!t.transits.is_empty()).then_some(dotted);
    for (style, label) in keys.into_iter().chain(transit) {
        let (x, ly) = flow.place(18.0 + text_w(label, FONT) + 18.0);
        let _ = writeln!(
            out,
            r##"<rect x="{x:.1}" y="{:.1}" width="12" height="12" {style}/><text x="{:.1}" y="{:.1}" fill="#444">{}</text>"##,
            ly - 10.0,
            x + 18.0,
            ly,
            esc(label)
        );
    }
    flow.bottom()
}

/// Lays out legend entries left to right, wrapping at `right`.
struct Flow {
    left: f64,
    right: f64,
    x: f64,
    y: f64,
}

impl Flow {
    fn new(left: f64, y: f64, right: f64) -> Flow {
        Flow {
            left,
            right,
            x: left,
            y,
        }
    }
    /// The baseline position for an entry `w` wide.
    fn place(&mut self, w: f64) -> (f64, f64) {
        if self.x > self.left && self.x + w > self.right {
            self.newline();
        }
        let at = (self.x, self.y);
        self.x += w;
        at
    }
    fn newline(&mut self) {
        if self.x > self.left {
            self.x = self.left;
            self.y += 18.0;
        }
    }
    fn bottom(&self) -> f64 {
        if self.x > self.left {
            self.y + 8.0
        } else {
            self.y - 10.0
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Picture 2: the timeline.

/// One bar of the timeline.
struct Bar {
    start: i64,
    end: i64,
    /// Cut at the right edge: it goes on past it.
    open: bool,
    /// The label on one line, and the same on two lines if it has a natural break.
    label: String,
    /// Labels on several lines to try inside the bar, in order of preference.
    stacks: Vec<Vec<String>>,
    fill: &'static str,
    opacity: f64,
    stroke: String,
    class: &'static str,
    title: String,
}

/// One row of the timeline.
struct Row {
    name: String,
    swatch: Option<&'static str>,
    bars: Vec<Bar>,
    bar_h: f64,
}

/// Horizontal scale of the timeline.
struct TimeScale {
    t0: i64,
    cap: i64,
    x0: f64,
    w: f64,
}

impl TimeScale {
    fn x(&self, t: i64) -> f64 {
        let t = t.clamp(self.t0, self.cap);
        self.x0 + (t - self.t0) as f64 / (self.cap - self.t0) as f64 * self.w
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
struct Placed {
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
    let tail = if b.open { 10.0 } else { 0.0 };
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

/// The rows: resource instances that are not per-object, actions using none, then objects.
fn timeline_rows(program: &Program, plan: &Plan, colours: &Colours, cap: i64) -> Vec<Row> {
    let mut rows: Vec<Row> = Vec::new();
    // Resource instances from what the actions use, in declaration order, then by name.
    let per_object = |key: &str| match key.split_once('(') {
        Some((_, args)) => args
            .trim_end_matches(')')
            .split(',')
            .any(|a| colours.of(a.trim()).is_some()),
        None => false,
    };
    let mut keys: Vec<(usize, String)> = Vec::new();
    for a in &plan.actions {
        for (k, _) in &a.uses {
            if per_object(k) || keys.iter().any(|(_, m)| m == k) {
                continue;
            }
            let base = k.split('(').next().unwrap_or(k);
            let ix = program
                .resources
                .iter()
                .position(|r| r.name == base)
                .unwrap_or(usize::MAX);
            keys.push((ix, k.clone()));
        }
    }
    keys.sort();
    let action_bar = |a: &spatula_core::plan::extract::PlanAction| {
        let fill = a.args.iter().find_map(|x| colours.of(x)).unwrap_or(NEUTRAL);
        let label = format!("{}({})", a.name, a.args.join(", "));
        Bar {
            start: a.at.0,
            end: a.at.1,
            open: false,
            stacks: {
                let mut one_per_arg = vec![a.name.clone()];
                one_per_arg.extend(a.args.iter().cloned());
                vec![
                    vec![a.name.clone(), a.args.join(", ")],
                    vec![label.clone()],
                    one_per_arg,
                ]
            },
            title: format!(
                "{label}: {} → {} (start in [{}, {}], end in [{}, {}])",
                a.at.0, a.at.1, a.start.0, a.start.1, a.end.0, a.end.1
            ),
            label,
            fill,
            opacity: 0.85,
            stroke: darker(fill, 0.55),
            class: "action",
        }
    };
    for (ix, key) in &keys {
        let capacity = program.resources.get(*ix).map_or(1, |r| r.capacity);
        let name = if capacity > 1 {
            format!("{key} (×{capacity})")
        } else {
            key.clone()
        };
        let bars = plan
            .actions
            .iter()
            .filter(|a| a.uses.iter().any(|(k, _)| k == key))
            .map(action_bar)
            .collect();
        rows.push(Row {
            name,
            swatch: None,
            bars,
            bar_h: 34.0,
        });
    }
    let unused: Vec<Bar> = plan
        .actions
        .iter()
        .filter(|a| !a.uses.iter().any(|(k, _)| keys.iter().any(|(_, m)| m == k)))
        .map(action_bar)
        .collect();
    if !unused.is_empty() {
        rows.push(Row {
            name: "other actions".to_string(),
            swatch: None,
            bars: unused,
            bar_h: 34.0,
        });
    }
    // Fluents: per object, then those about supports only (the robot's place, ...).
    let fluent_bar = |f: &PlanFluent, about: Option<&str>| {
        let others: Vec<&str> = f
            .args
            .iter()
            .map(String::as_str)
            .filter(|a| Some(*a) != about)
            .collect();
        let label = match (about, others.is_empty()) {
            (Some(_), true) => f.predicate.clone(),
            (Some(_), false) => format!("{} {}", f.predicate, others.join(", ")),
            (None, _) => format!("{}({})", f.predicate, f.args.join(", ")),
        };
        let fill = about.and_then(|o| colours.of(o)).unwrap_or(NEUTRAL);
        let (opacity, stroke) = match f.origin {
            Origin::Goal | Origin::Replacement => (0.75, INK.to_string()),
            Origin::Observed | Origin::Initial => (0.35, darker(fill, 0.6)),
            _ => (0.55, darker(fill, 0.6)),
        };
        let until = if f.at.1 >= plan.horizon {
            format!("the horizon ({})", f.at.1)
        } else {
            f.at.1.to_string()
        };
        Bar {
            start: f.at.0,
            end: f.at.1,
            open: f.at.1 > cap,
            title: format!(
                "{}({}) [{}, {}]: {} → {until}",
                f.predicate,
                f.args.join(", "),
                f.label,
                f.origin.name(),
                f.at.0
            ),
            stacks: vec![vec![label.clone()]],
            label,
            fill,
            opacity,
            stroke,
            class: "fluent",
        }
    };
    for (name, c) in &colours.by_name {
        let bars: Vec<Bar> = plan
            .fluents
            .iter()
            .filter(|f| f.args.iter().any(|a| a == name))
            .map(|f| fluent_bar(f, Some(name)))
            .collect();
        if !bars.is_empty() {
            rows.push(Row {
                name: name.clone(),
                swatch: Some(c),
                bars,
                bar_h: 17.0,
            });
        }
    }
    let rest: Vec<Bar> = plan
        .fluents
        .iter()
        .filter(|f| !f.args.iter().any(|a| colours.of(a).is_some()))
        .map(|f| fluent_bar(f, None))
        .collect();
    if !rest.is_empty() {
        rows.push(Row {
            name: "other fluents".to_string(),
            swatch: None,
            bars: rest,
            bar_h: 17.0,
        });
    }
    rows
}

/// Draws the timeline; returns the y below it.
fn draw_timeline(
    out: &mut String,
    program: &Program,
    plan: &Plan,
    colours: &Colours,
    y: f64,
) -> f64 {
    let t0 = plan
        .actions
        .iter()
        .map(|a| a.at.0)
        .chain(plan.fluents.iter().map(|f| f.at.0))
        .min()
        .unwrap_or(0)
        .min(0);
    let last = plan
        .actions
        .iter()
        .map(|a| a.at.1)
        .max()
        .unwrap_or_else(|| plan.fluents.iter().map(|f| f.at.0).max().unwrap_or(0));
    let last = last.max(t0 + 1);
    let margin = ((last - t0) / 10).max(2);
    let cap = last + margin;
    let ts = TimeScale {
        t0,
        cap,
        x0: MARGIN + LABEL_W,
        w: WIDTH - 2.0 * MARGIN - LABEL_W - 12.0,
    };
    let rows = timeline_rows(program, plan, colours, cap);
    let _ = writeln!(out, r#"<g class="timeline">"#);
    let _ = writeln!(
        out,
        r##"<text x="{MARGIN}" y="{:.1}" font-size="15" font-weight="bold">Timeline <tspan font-weight="normal" fill="#555">(scheduled times; resources, then each object's fluents)</tspan></text>"##,
        y + 16.0
    );
    let top = y + 30.0;
    // Lay out every row's lanes first, to know the height for the grid.
    let mut laid: Vec<(Vec<(Placed, usize)>, usize)> = Vec::new();
    for row in &rows {
        let max_lines = if row.bar_h >= 28.0 { 3 } else { 1 };
        let mut order: Vec<usize> = (0..row.bars.len()).collect();
        order.sort_by_key(|&i| (row.bars[i].start, row.bars[i].end, i));
        // Each lane: the room taken on it so far; a bar goes on the first lane where it fits.
        let mut lanes: Vec<Vec<(f64, f64)>> = Vec::new();
        let mut placed = Vec::new();
        for i in order {
            let p = place_bar(&row.bars[i], &ts, max_lines);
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
        laid.push((placed.into_iter().map(|(p, l, _)| (p, l)).collect(), n));
    }
    let heights: Vec<f64> = rows
        .iter()
        .zip(&laid)
        .map(|(r, (_, n))| *n as f64 * (r.bar_h + 4.0) + 8.0)
        .collect();
    let total: f64 = heights.iter().sum();
    // Row backgrounds and names.
    let mut ry = top;
    let first_fluent_row = rows.iter().position(|r| r.bar_h < 28.0);
    for (k, (row, h)) in rows.iter().zip(&heights).enumerate() {
        let bg = if k % 2 == 0 { "#f6f6f6" } else { "#ffffff" };
        let _ = writeln!(
            out,
            r##"<rect x="{MARGIN}" y="{ry:.1}" width="{:.1}" height="{h:.1}" fill="{bg}"/>"##,
            WIDTH - 2.0 * MARGIN
        );
        if Some(k) == first_fluent_row && k > 0 {
            let _ = writeln!(
                out,
                r##"<line x1="{MARGIN}" y1="{ry:.1}" x2="{:.1}" y2="{ry:.1}" stroke="#999" stroke-width="1"/>"##,
                WIDTH - MARGIN
            );
        }
        let mid = ry + h / 2.0 + FONT * 0.35;
        let mut x = MARGIN + 6.0;
        if let Some(c) = row.swatch {
            let _ = writeln!(
                out,
                r#"<rect x="{x:.1}" y="{:.1}" width="11" height="11" fill="{c}" stroke="{}"/>"#,
                mid - 9.5,
                darker(c, 0.6)
            );
            x += 16.0;
        }
        let weight = if row.swatch.is_some() {
            "bold"
        } else {
            "normal"
        };
        let _ = writeln!(
            out,
            r#"<text x="{x:.1}" y="{mid:.1}" font-weight="{weight}">{}</text>"#,
            esc(&row.name)
        );
        ry += h;
    }
    // Time grid and axis.
    let step = nice_step(cap - t0, 12);
    let axis_y = top + total;
    let mut t = t0.div_euclid(step) * step;
    if t < t0 {
        t += step;
    }
    while t <= cap {
        let x = ts.x(t);
        let _ = writeln!(
            out,
            r##"<line x1="{x:.1}" y1="{top:.1}" x2="{x:.1}" y2="{axis_y:.1}" stroke="#dddddd" stroke-width="0.8"/><line x1="{x:.1}" y1="{axis_y:.1}" x2="{x:.1}" y2="{:.1}" stroke="#444"/><text x="{x:.1}" y="{:.1}" font-size="10" text-anchor="middle" fill="#333">{t}</text>"##,
            axis_y + 5.0,
            axis_y + 17.0
        );
        t += step;
    }
    let _ = writeln!(
        out,
        r##"<line x1="{:.1}" y1="{axis_y:.1}" x2="{:.1}" y2="{axis_y:.1}" stroke="#444"/>"##,
        ts.x0,
        ts.x0 + ts.w
    );
    let lx = ts.x(last);
    let _ = writeln!(
        out,
        r##"<line x1="{lx:.1}" y1="{top:.1}" x2="{lx:.1}" y2="{axis_y:.1}" stroke="#777" stroke-dasharray="3,3"/>"##
    );
    // Bars.
    let mut ry = top;
    for ((row, (placed, _)), h) in rows.iter().zip(&laid).zip(&heights) {
        let _ = writeln!(out, r#"<g class="row" data-row="{}">"#, esc(&row.name));
        for (i, (p, lane)) in placed.iter().enumerate() {
            draw_bar(
                out,
                &row.bars[i],
                p,
                ry + 6.0 + *lane as f64 * (row.bar_h + 4.0),
                row.bar_h,
            );
        }
        let _ = writeln!(out, "</g>");
        ry += h;
    }
    let note = format!(
        "time (ticks); the dashed line marks the end of the last action (t = {last}); bars ending in ▸ go on past t = {cap}, up to the horizon ({})",
        plan.horizon
    );
    let _ = writeln!(
        out,
        r##"<text x="{:.1}" y="{:.1}" font-size="10" fill="#555">{}</text>"##,
        ts.x0,
        axis_y + 32.0,
        esc(&note)
    );
    let _ = writeln!(out, "</g>");
    axis_y + 36.0
}

fn draw_bar(out: &mut String, b: &Bar, p: &Placed, y: f64, h: f64) {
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
    let tail = if b.open { 10.0 } else { 0.0 };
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

#[cfg(test)]
mod tests {
    use super::*;
    use spatula_core::lang::{read, Source};
    use spatula_core::plan::{plan, Options, Outcome};

    fn planned(files: &[(&str, &str)]) -> (Program, Plan) {
        let sources: Vec<Source> = files.iter().map(|(n, t)| Source::new(*n, *t)).collect();
        let program = read(&sources).expect("the example reads");
        let report = plan(&program, &Options::default());
        let Outcome::Plan(p) = report.outcome else {
            panic!("the example has a plan");
        };
        (program, p)
    }

    fn exp1() -> (Program, Plan) {
        planned(&[
            ("g5.spl", include_str!("../examples/domains/g5.spl")),
            (
                "layout-right.spl",
                include_str!("../examples/domains/layout-right.spl"),
            ),
            ("exp1.spl", include_str!("../examples/domains/exp1.spl")),
        ])
    }

    fn exp4() -> (Program, Plan) {
        planned(&[
            ("pr2.spl", include_str!("../examples/domains/pr2.spl")),
            ("exp4.spl", include_str!("../examples/domains/exp4.spl")),
        ])
    }

    fn well_formed(svg: &str) {
        assert!(svg.starts_with("<svg"));
        assert!(svg.trim_end().ends_with("</svg>"));
        let opened = svg.matches("<g>").count() + svg.matches("<g ").count();
        assert_eq!(opened, svg.matches("</g>").count());
        assert_eq!(svg.matches("<text").count(), svg.matches("</text>").count());
        assert_eq!(
            svg.matches("<title>").count(),
            svg.matches("</title>").count()
        );
    }

    #[test]
    fn exp1_is_well_formed_and_names_everything() {
        let (program, p) = exp1();
        let svg = render(&program, &p);
        well_formed(&svg);
        for o in &program.objects {
            assert!(svg.contains(&o.name), "{} is missing", o.name);
        }
        for a in &p.actions {
            let label = format!("{}({})", a.name, a.args.join(", "));
            assert!(svg.contains(&label), "{label} is missing");
        }
    }

    #[test]
    fn exp1_marks_moved_objects() {
        let (program, p) = exp1();
        let svg = render(&program, &p);
        assert!(p.placements.iter().any(|pl| pl.moved));
        for pl in &p.placements {
            let marker = format!(r#"class="object moved" data-object="{}""#, pl.object);
            assert_eq!(svg.contains(&marker), pl.moved, "{}", pl.object);
        }
        // Fork and knife move on the same table: a ghost and an arrow each.
        for o in ["fork1", "knife1"] {
            assert!(svg.contains(&format!(r#"class="ghost" data-object="{o}""#)));
        }
        assert_eq!(svg.matches(r#"class="move-arrow""#).count(), 2);
        // The cup's goal region is shaded.
        assert!(svg.contains(r#"class="region" data-object="cup1""#));
    }

    #[test]
    fn exp4_draws_both_tables_and_the_base() {
        let (program, p) = exp4();
        let svg = render(&program, &p);
        well_formed(&svg);
        assert!(svg.contains(r#"data-support="table1""#));
        assert!(svg.contains(r#"data-support="table2""#));
        assert!(svg.contains("cup1 → table2"));
        assert!(svg.contains(r#"data-row="base""#));
        assert!(svg.contains(r#"data-row="arm (×2)""#));
        assert!(svg.contains("sense(table1)"));
    }

    #[test]
    fn rendering_is_deterministic() {
        let (program, p) = exp4();
        assert_eq!(render(&program, &p), render(&program, &p));
    }

    #[test]
    fn text_is_escaped() {
        assert_eq!(
            esc(r#"a<b & "c">'"#),
            "a&lt;b &amp; &quot;c&quot;&gt;&apos;"
        );
    }
}
