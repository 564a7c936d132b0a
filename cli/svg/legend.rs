//! The legend under a support's panels: each object's fate, then the symbols, in rows that wrap.

use std::fmt::Write;

use super::colours::{darker, Colours, INK};
use super::tables::Table;
use super::text::{esc, text_w};
use super::{FONT, MARGIN, WIDTH};

/// The support's legend under its panels: each object's fate, then the symbols; returns the y
/// below it.
pub(super) fn draw_table_legend(out: &mut String, t: &Table, colours: &Colours, y: f64) -> f64 {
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
        let (stroke, sw) = if moved {
            (INK.to_string(), 2.0)
        } else {
            (darker(c, 0.6), 1.0)
        };
        let swatch =
            format!(r#"fill="{c}" fill-opacity="0.85" stroke="{stroke}" stroke-width="{sw}""#);
        flow.entry(out, &swatch, "", &format!("{n}: {fate}"));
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
        flow.entry(out, style, r##" fill="#444""##, label);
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
    /// Entries from `left` at baseline `y`, wrapping at `right`.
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
    /// One entry at the next place: a 12-pixel square drawn with the attributes `swatch`, then
    /// `label` as text with the attributes `text_attrs` (empty, or each after a space).
    fn entry(&mut self, out: &mut String, swatch: &str, text_attrs: &str, label: &str) {
        let (x, ly) = self.place(18.0 + text_w(label, FONT) + 18.0);
        let _ = writeln!(
            out,
            r#"<rect x="{x:.1}" y="{:.1}" width="12" height="12" {swatch}/><text x="{:.1}" y="{:.1}"{text_attrs}>{}</text>"#,
            ly - 10.0,
            x + 18.0,
            ly,
            esc(label)
        );
    }
    /// Goes on to the next line, unless this one is empty.
    fn newline(&mut self) {
        if self.x > self.left {
            self.x = self.left;
            self.y += 18.0;
        }
    }
    /// The y below the last entry.
    fn bottom(&self) -> f64 {
        if self.x > self.left {
            self.y + 8.0
        } else {
            self.y - 10.0
        }
    }
}
