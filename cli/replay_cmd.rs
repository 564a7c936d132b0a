//! `spatula replay`: a recording of `spatula serve --record` played back through the same
//! session code, each plan compared with the one recorded (see `spatula_ipc::record::replay`).

use std::path::PathBuf;

use serde_json::Value;
use spatula_core::lang::Source;
use spatula_core::model::Program;
use spatula_ipc::fingerprint::fingerprint;
use spatula_ipc::record::{read, replay};

use crate::{inputs, EXIT_BAD_INPUT, EXIT_NO, EXIT_OK};

/// What `replay` was asked.
#[derive(Clone, Debug, PartialEq, Eq, clap::Args)]
pub struct ReplayArgs {
    /// The recording (its later parts, RUN.1.mcap ..., are read after it)
    #[arg(value_name = "RUN.mcap")]
    pub recording: PathBuf,
    /// The domain and problem files [default: the ones attached to the recording]
    #[arg(value_name = "FILE")]
    pub files: Vec<String>,
    /// Stop after the record numbered SEQ (the `record` field of every message)
    #[arg(long, value_name = "SEQ")]
    pub until: Option<u64>,
    /// Print each plan the replay makes, as JSON, one per line
    #[arg(long)]
    pub json: bool,
}

/// The program of the files given, or of the ones attached.
fn program(args: &ReplayArgs, rec: &read::Recording) -> Result<Program, String> {
    if !args.files.is_empty() {
        return inputs::read_program(&args.files).map_err(|e| e.to_string());
    }
    if rec.attachments.is_empty() {
        return Err("the recording has no domain files attached: name them".into());
    }
    let sources = rec
        .attachments
        .iter()
        .map(|(name, bytes)| {
            Source::from_bytes(name.clone(), bytes.clone())
                .map_err(|e| format!("attached {name}: {e}"))
        })
        .collect::<Result<Vec<_>, _>>()?;
    spatula_core::lang::read(&sources).map_err(|e| format!("the attached files: {e}"))
}

/// `a1 pick(knife1, table1)` for each action of a plan's JSON.
fn action_lines(plan: Option<&Value>) -> Vec<String> {
    let actions = plan
        .and_then(|p| p["actions"].as_array())
        .map_or(&[][..], Vec::as_slice);
    actions
        .iter()
        .map(|a| {
            let args: Vec<&str> = a["args"]
                .as_array()
                .map_or(&[][..], Vec::as_slice)
                .iter()
                .filter_map(Value::as_str)
                .collect();
            format!(
                "{} {}({})",
                a["id"].as_str().unwrap_or("?"),
                a["name"].as_str().unwrap_or("?"),
                args.join(", ")
            )
        })
        .collect()
}

/// The recorded and the replayed plan, their actions side by side (`*` where they differ).
fn side_by_side(d: &replay::Difference) -> String {
    let left = action_lines(d.recorded.as_ref());
    let right = action_lines(d.replayed.as_ref());
    let mut out = format!("  {:<36}   {}\n", "recorded", "replayed");
    for i in 0..left.len().max(right.len()) {
        let l = left.get(i).map_or("", String::as_str);
        let r = right.get(i).map_or("", String::as_str);
        let mark = if l == r { ' ' } else { '*' };
        out.push_str(&format!("{mark} {l:<36}   {r}\n"));
    }
    if let (Some(Value::Object(rec)), Some(rep)) = (&d.recorded, &d.replayed) {
        for (k, v) in rec {
            if k != "actions" && rep.get(k) != Some(v) {
                let other = rep
                    .get(k)
                    .map_or_else(|| "nothing".into(), Value::to_string);
                out.push_str(&format!("  {k}: recorded {v}\n  {k}: replayed {other}\n"));
            }
        }
    }
    out
}

/// Runs the command; returns the exit status.
pub fn run(args: &ReplayArgs) -> u8 {
    let rec = match read::read(&args.recording) {
        Ok(r) => r,
        Err(e) => {
            eprintln!("error: {e}");
            return EXIT_BAD_INPUT;
        }
    };
    for f in &rec.cut {
        eprintln!(
            "note: {} ends before its summary (cut short): replayed up to its last complete chunk",
            f.display()
        );
    }
    let program = match program(args, &rec) {
        Ok(p) => p,
        Err(msg) => {
            eprintln!("error: {msg}");
            return EXIT_BAD_INPUT;
        }
    };
    let fp = fingerprint(&program);
    let json = args.json;
    let replayed = replay::replay(&program, fp, &rec, args.until, |plan| {
        if json {
            println!("{plan}");
        }
    });
    match replayed {
        Err(e) => {
            eprintln!("error: {e}");
            EXIT_BAD_INPUT
        }
        Ok(r) => match r.difference {
            None => {
                println!("same: {} plans", r.same);
                EXIT_OK
            }
            Some(d) => {
                println!(
                    "differs at record {} (after {} same plans): {}",
                    d.record, r.same, d.what
                );
                if d.recorded.is_some() || d.replayed.is_some() {
                    print!("{}", side_by_side(&d));
                }
                EXIT_NO
            }
        },
    }
}
