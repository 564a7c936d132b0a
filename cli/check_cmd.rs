//! `spatula check`: print what the core's check found, as text or JSON.

use std::time::{Duration, Instant};

use serde_json::{json, Value};
use spatula_core::budget::Budget;
use spatula_core::check::{check, CheckReport};
use spatula_core::explain;
use spatula_core::spatial::layout::CornerBounds;

use crate::command_line::CheckArgs;
use crate::{inputs, EXIT_BAD_INPUT, EXIT_NO, EXIT_OK, EXIT_TIMEOUT};

/// Runs the command; returns the exit status.
pub fn run(args: &CheckArgs) -> u8 {
    let as_json = args.json;
    let started = Instant::now();
    let input = match inputs::read_input(&args.files) {
        Ok(i) => i,
        Err(e) => {
            e.report(as_json);
            return EXIT_BAD_INPUT;
        }
    };
    let limit = args.timeout_ms.map(Duration::from_millis);
    let budget = Budget {
        deadline: limit.map(|t| started + t),
        ..Budget::default()
    };
    let report = match check(&input.program, &budget) {
        Ok(r) => r,
        Err(limit) => {
            if as_json {
                println!(
                    "{}",
                    json!({"consistent": null, "timeout": limit.to_string()})
                );
            } else {
                println!("timeout: {limit} before the check was done");
            }
            return EXIT_TIMEOUT;
        }
    };
    let explanation = explain::unrepairable(&report).and_then(|failure| {
        let deadline = args.explain.deadline(started, limit)?;
        Some(explain::no_repair(
            &input.sources,
            &input.decls,
            &failure,
            deadline,
        ))
    });
    if as_json {
        let mut v = to_json(&report);
        if let Some(e) = &explanation {
            v["explanation"] = crate::explanation::json(e);
            v["explanation_proven"] = e.proven.into();
        }
        println!("{v}");
    } else {
        print!("{}", to_text(&report));
        if let Some(e) = &explanation {
            print!("\n{}", crate::explanation::text(e));
        }
    }
    if report.consistent {
        EXIT_OK
    } else {
        EXIT_NO
    }
}

/// The `rect` object of the JSON output.
pub fn rect_json(r: &CornerBounds) -> Value {
    json!({"x1": [r[0].0, r[0].1], "x2": [r[1].0, r[1].1], "y1": [r[2].0, r[2].1], "y2": [r[3].0, r[3].1]})
}

fn to_json(r: &CheckReport) -> Value {
    let fluents: Vec<Value> = r
        .fluents
        .iter()
        .map(|f| {
            let mut v = json!({"label": f.label, "start": [f.start.0, f.start.1], "end": [f.end.0, f.end.1]});
            if let Some(rect) = &f.rect {
                v["rect"] = rect_json(rect);
            }
            v
        })
        .collect();
    let layouts: Vec<Value> = r
        .layouts
        .iter()
        .map(|l| {
            let mut v = json!({
                "support": l.support,
                "consistent": l.consistent,
                "breaking": l.breaking,
                "replace": l.repairs.first().map(|(names, _)| names.clone()).unwrap_or_default(),
                "repairs": l.repairs.iter().map(|(names, rig)| json!({"objects": names, "rigidity": rig})).collect::<Vec<_>>(),
            });
            // Only where the support holds a group: the output without is as it was.
            if !l.instances.is_empty() {
                v["instances"] = l
                    .instances
                    .iter()
                    .map(|(group, k, rect)| {
                        json!({"group": group, "instance": k, "rect": rect_json(rect)})
                    })
                    .collect();
            }
            v
        })
        .collect();
    let mut out = json!({"consistent": r.consistent, "fluents": fluents, "layouts": layouts});
    if let Some(fault) = &r.temporal_fault {
        out["temporal_fault"] = json!(fault);
    }
    out
}

fn bounds(b: (i64, i64)) -> String {
    format!("[{}, {}]", b.0, b.1)
}

fn to_text(r: &CheckReport) -> String {
    use std::fmt::Write;
    let mut s = String::new();
    let _ = writeln!(
        s,
        "{}",
        if r.consistent {
            "consistent"
        } else {
            "NOT consistent"
        }
    );
    if let Some(fault) = &r.temporal_fault {
        let _ = writeln!(s, "time: {fault}");
    }
    for l in &r.layouts {
        if l.consistent {
            let _ = writeln!(s, "layout on {}: adheres to the knowledge", l.support);
        } else if let Some((names, _)) = l.repairs.first() {
            let (what, verb) = if l.breaking.len() == 1 {
                ("observation", "breaks")
            } else {
                ("observations", "break")
            };
            let _ = writeln!(
                s,
                "layout on {}: the {what} {} {verb} the knowledge; re-place {} to restore it",
                l.support,
                l.breaking.join(", "),
                names.join(" and ")
            );
            for (alt, rig) in &l.repairs[1..] {
                let _ = writeln!(
                    s,
                    "  (or re-place {}, rigidity {rig:.4})",
                    alt.join(" and ")
                );
            }
        } else {
            let _ = writeln!(
                s,
                "layout on {}: breaks the knowledge, and no re-placement restores it",
                l.support
            );
        }
    }
    let _ = writeln!(s, "\n{:<12} {:>16} {:>16}  place", "fluent", "start", "end");
    for f in &r.fluents {
        let rect = f.rect.map_or(String::new(), |r| {
            format!(
                "x1 {} x2 {} y1 {} y2 {}",
                bounds(r[0]),
                bounds(r[1]),
                bounds(r[2]),
                bounds(r[3])
            )
        });
        let _ = writeln!(
            s,
            "{:<12} {:>16} {:>16}  {rect}",
            f.label,
            bounds(f.start),
            bounds(f.end)
        );
    }
    s
}
