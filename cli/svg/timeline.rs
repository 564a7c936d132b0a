//! Picture 2, the timeline: the time scale, the rows' backgrounds and names, the time grid and
//! axis, and each row's bars on their lanes.

use std::fmt::Write;

use spatula_core::model::Program;
use spatula_core::plan::Plan;

use super::bars::{draw_bar, lay_out, Placed};
use super::colours::{darker, Colours};
use super::rows::timeline_rows;
use super::scale::{nice_step, TimeScale};
use super::text::esc;
use super::{FONT, MARGIN, WIDTH};

/// Left column of the timeline (row names).
const LABEL_W: f64 = 130.0;

/// Draws the timeline; returns the y below it.
pub(super) fn draw_timeline(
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
    let laid: Vec<(Vec<(Placed, usize)>, usize)> = rows
        .iter()
        .map(|row| {
            let max_lines = if row.of_actions() { 3 } else { 1 };
            lay_out(&row.bars, &ts, max_lines)
        })
        .collect();
    let heights: Vec<f64> = rows
        .iter()
        .zip(&laid)
        .map(|(r, (_, n))| *n as f64 * (r.bar_h + 4.0) + 8.0)
        .collect();
    let total: f64 = heights.iter().sum();
    // Row backgrounds and names.
    let mut ry = top;
    let first_fluent_row = rows.iter().position(|r| !r.of_actions());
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
