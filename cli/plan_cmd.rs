//! `spatula plan`: plan, then print the plan as a table or JSON, and draw it if asked.

use std::path::PathBuf;
use std::time::{Duration, Instant};

use spatula_core::explain::{self, Explanation};
use spatula_core::plan::output::json;
use spatula_core::plan::{plan, Options, Outcome, Plan, Report};

use crate::common_args::{ExplainArgs, ProgramFiles};
use crate::out_file::OutFile;
use crate::{inputs, EXIT_BAD_INPUT, EXIT_NO, EXIT_OK, EXIT_TIMEOUT};

/// What `plan` was asked.
#[derive(Clone, Debug, PartialEq, Eq, clap::Args)]
pub struct PlanArgs {
    #[command(flatten)]
    pub files: ProgramFiles,
    /// Print the plan as JSON (and nothing else on standard output)
    #[arg(long)]
    pub json: bool,
    /// Draw the table layout before and after, and the plan's timeline, to this SVG file
    #[arg(long, value_name = "OUT.svg")]
    pub svg: Option<PathBuf>,
    /// Time limit of the whole run (set-up included), in milliseconds [default: none]
    #[arg(long, value_name = "N")]
    pub timeout_ms: Option<u64>,
    /// Memory limit of the temporal network and its undo trail, in MiB [default: 1024]
    #[arg(long, value_name = "MIB", value_parser = clap::value_parser!(u64).range(1..=1 << 20))]
    pub memory_mib: Option<u64>,
    #[command(flatten)]
    pub explain: ExplainArgs,
}

/// Runs the command; returns the exit status.
pub fn run(args: &PlanArgs) -> u8 {
    let started = Instant::now();
    // The drawing's file is opened first: a path that cannot be written fails before any plan
    // is made or printed.
    let svg = match args.svg.as_deref().map(OutFile::claim).transpose() {
        Ok(f) => f,
        Err(msg) => {
            eprintln!("error: {msg}");
            return EXIT_BAD_INPUT;
        }
    };
    let input = match inputs::read_input(&args.files) {
        Ok(i) => i,
        Err(e) => {
            e.report(args.json);
            return EXIT_BAD_INPUT;
        }
    };
    let program = &input.program;
    // The limit is the whole run's: the time spent reading the files is gone from it.
    let limit = args.timeout_ms.map(Duration::from_millis);
    let options = Options {
        timeout: limit.map(|t| t.saturating_sub(started.elapsed())),
        memory: args.memory_mib.map(|m| (m as usize) << 20),
        ..Options::default()
    };
    let report = plan(program, &options);
    let explanation = match &report.outcome {
        Outcome::Infeasible { reason } => args.explain.deadline(started, limit).map(|deadline| {
            explain::no_plan(
                &input.sources,
                &input.decls,
                reason,
                Duration::from_micros(report.stats.micros),
                &options,
                deadline,
            )
        }),
        _ => None,
    };
    if args.json {
        match &explanation {
            Some(e) => {
                let mut v = json::report(&report);
                v["explanation"] = crate::explanation::json(e);
                v["explanation_proven"] = e.proven.into();
                println!("{v}");
            }
            // Written as it is serialized, with no tree of values built first.
            None => match serde_json::to_string(&json::ReportJson(&report)) {
                Ok(text) => println!("{text}"),
                Err(e) => {
                    eprintln!("error: the report could not be written: {e}");
                    return EXIT_BAD_INPUT;
                }
            },
        }
    } else {
        print!("{}", to_text(&report, explanation.as_ref()));
    }
    if let Some(out) = svg {
        let path = out.path().display().to_string();
        match &report.outcome {
            Outcome::Plan(p) => {
                if let Err(msg) = out.write(&crate::svg::render(program, p)) {
                    eprintln!("error: {msg}");
                    return EXIT_BAD_INPUT;
                }
            }
            Outcome::Infeasible { .. } => eprintln!("no plan: {path} not written"),
            Outcome::Stopped(..) => eprintln!("timeout: {path} not written"),
        }
    }
    match &report.outcome {
        Outcome::Plan(_) => EXIT_OK,
        Outcome::Infeasible { .. } => EXIT_NO,
        Outcome::Stopped(..) => EXIT_TIMEOUT,
    }
}

fn to_text(r: &Report, explanation: Option<&Explanation>) -> String {
    use std::fmt::Write;
    let mut s = String::new();
    let stats = format!(
        "{} search nodes, {} backtracks, {} µs",
        r.stats.nodes, r.stats.backtracks, r.stats.micros
    );
    match &r.outcome {
        Outcome::Infeasible { reason } => {
            let because = explanation
                .map(crate::explanation::text)
                .unwrap_or_default();
            let _ = writeln!(s, "infeasible: {reason}\n{because}({stats})");
        }
        Outcome::Stopped(limit @ spatula_core::budget::Limit::Transit { .. }, _) => {
            let _ = writeln!(s, "undecided: {limit}\n({stats})");
        }
        Outcome::Stopped(limit, progress) => {
            let _ = writeln!(
                s,
                "timeout: {limit} before a plan was found or refuted, {progress}\n({stats})"
            );
        }
        Outcome::Plan(plan) => {
            let stats = format!("{stats}; {}", r.stats.settled);
            write_plan(&mut s, plan, &stats)
        }
    }
    s
}

fn write_plan(s: &mut String, plan: &Plan, stats: &str) {
    use std::fmt::Write;
    let _ = writeln!(s, "plan: {} actions ({stats})\n", plan.actions.len());
    let _ = writeln!(
        s,
        "{:>4}  {:>7} {:>7}  {:<32} {:>15} {:>15}",
        "", "at", "until", "action", "start", "end"
    );
    for (i, a) in plan.actions.iter().enumerate() {
        let _ = writeln!(
            s,
            "{:>4}  {:>7} {:>7}  {:<32} {:>15} {:>15}",
            format!("a{}", i + 1),
            a.at.0,
            a.at.1,
            format!("{}({})", a.name, a.args.join(", ")),
            format!("[{}, {}]", a.start.0, a.start.1),
            format!("[{}, {}]", a.end.0, a.end.1),
        );
    }
    if !plan.placements.is_empty() {
        let _ = writeln!(s, "\nplacements at the end:");
        for p in &plan.placements {
            let _ = writeln!(
                s,
                "  {:<10} on {:<8} x [{:>3}, {:>3}]  y [{:>3}, {:>3}]{}",
                p.object,
                p.support,
                p.rect[0],
                p.rect[1],
                p.rect[2],
                p.rect[3],
                if p.moved {
                    "  (placed by the plan)"
                } else {
                    ""
                }
            );
        }
    }
}
