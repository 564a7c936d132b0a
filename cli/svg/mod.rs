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
//!
//! This module lays the page out ([`render`]); the parts:
//! - [`colours`]: each object's colour, and the ink;
//! - [`text`]: escaping and the rough width of text;
//! - [`scale`]: support coordinates and times to pixels, and tick steps;
//! - picture 1: [`tables`](mod@tables) gathers what stands on each support, [`panels`] draws
//!   a support before and after, [`objects`] the objects, ghosts and arrows in a panel,
//!   [`legend`] the legend under it;
//! - picture 2: [`rows`] gathers the timeline's rows, [`bars`] places and draws one bar,
//!   [`timeline`] draws the rows, the grid and the axis.

mod bars;
mod colours;
mod legend;
mod objects;
mod panels;
mod rows;
mod scale;
mod tables;
mod text;
mod timeline;

#[cfg(test)]
mod tests;

use std::fmt::Write;

use spatula_core::model::Program;
use spatula_core::plan::Plan;

use colours::{Colours, INK};
use panels::draw_table;
use tables::tables;
use timeline::draw_timeline;

/// Width of the whole picture, in pixels.
const WIDTH: f64 = 1000.0;
/// Outer margin.
const MARGIN: f64 = 24.0;
/// Body text size.
const FONT: f64 = 11.0;
/// Largest panel of a support, in pixels.
const PANEL_W: f64 = 380.0;
/// Tallest panel of a support, in pixels.
const PANEL_H: f64 = 340.0;
/// The fonts asked for, in order of preference.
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
