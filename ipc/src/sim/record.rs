//! The simulated robot's record (`sim control --record FILE`, `sim perception --record FILE`):
//! the simulated world in one place. Control appends every action it completes, before it
//! reports the end; perception shows the files' world with the recorded actions done, read
//! again whenever the file changes. So a restarted perception (or control) sees the table as
//! control left it, whoever restarted in between; and the record is what the robot really did,
//! to check a run against (tests/ipc_faults.rs).
//!
//! A text file, rewritten whole on every change (a `.tmp` file synced, then renamed over it):
//!
//! ```text
//! spatula-record 1
//! done pick cup1 table1 @ 0 5
//! done place cup1 tray1 @ 5 10
//! ```
//!
//! (the steps as in the planner's journal, [`crate::serve::journal::step_text`]).

use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::SystemTime;

use spatula_core::model::Program;
use spatula_core::world::World;

use crate::serve::journal::{parse_step, step_text, Put, Step};
use crate::{IpcError, PlannedAction};

const MAGIC: &str = "spatula-record 1";

/// A record file and the steps it held when last read.
#[derive(Debug)]
pub struct Record {
    path: PathBuf,
    steps: Vec<Step>,
    /// Length and modification time when last read or written.
    stamp: Option<(u64, SystemTime)>,
}

fn failed(path: &Path, reason: impl std::fmt::Display) -> IpcError {
    IpcError::Record {
        path: path.display().to_string(),
        reason: reason.to_string(),
    }
}

/// The step a planned action is: its name, arguments, schedule and placement.
pub fn step_of(a: &PlannedAction) -> Step {
    let args: Vec<String> = a
        .args()
        .iter()
        .map(|n| n.as_str().unwrap_or("?").to_string())
        .collect();
    let put = (a.has_placement == 1).then(|| Put {
        object: args.first().cloned().unwrap_or_default(),
        support: a.support.as_str().unwrap_or("?").to_string(),
        rect: a.rect,
    });
    Step {
        op: a.name.as_str().unwrap_or("?").to_string(),
        args,
        at: (a.scheduled[0], a.scheduled[1]),
        put,
    }
}

/// `op(arg, ...)` of a step, as control's log writes it.
pub fn step_call(s: &Step) -> String {
    format!("{}({})", s.op, s.args.join(", "))
}

/// Records that `step` succeeded in `world` (a step the domain has not changes nothing).
pub fn apply(program: &Program, world: &mut World, s: &Step) {
    let Some(op) = program.operators.iter().position(|o| o.name == s.op) else {
        return;
    };
    let Some(args) = s
        .args
        .iter()
        .map(|a| program.object(a))
        .collect::<Option<Vec<_>>>()
    else {
        return;
    };
    let placed: Vec<_> = s
        .put
        .iter()
        .filter_map(|p| world.placement(&p.object, &p.support, p.rect))
        .collect();
    world.action_succeeded(spatula_core::model::OperatorId(op as u32), &args, &placed);
}

/// The files' world with `steps` done.
pub fn world_of(program: &Program, steps: &[Step]) -> World {
    let mut world = World::new(program);
    for s in steps {
        apply(program, &mut world, s);
    }
    world
}

impl Record {
    /// The record at `path`, read if it exists (empty otherwise).
    ///
    /// # Errors
    /// [`IpcError::Record`] when it exists and cannot be read, or is not a record.
    pub fn open(path: &Path) -> Result<Record, IpcError> {
        let mut r = Record {
            path: path.to_path_buf(),
            steps: Vec::new(),
            stamp: None,
        };
        r.reload()?;
        Ok(r)
    }

    /// The actions recorded, in order.
    pub fn steps(&self) -> &[Step] {
        &self.steps
    }

    fn stamp_now(&self) -> Option<(u64, SystemTime)> {
        let m = std::fs::metadata(&self.path).ok()?;
        Some((m.len(), m.modified().ok()?))
    }

    /// Reads the file again if it changed since; true if it did.
    ///
    /// # Errors
    /// [`IpcError::Record`] when it cannot be read, or is not a record.
    pub fn reload(&mut self) -> Result<bool, IpcError> {
        let stamp = self.stamp_now();
        if stamp.is_none() || stamp == self.stamp {
            return Ok(false);
        }
        let text = match std::fs::read_to_string(&self.path) {
            Ok(t) => t,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(false),
            Err(e) => return Err(failed(&self.path, e)),
        };
        self.steps = parse(&text).map_err(|e| failed(&self.path, e))?;
        self.stamp = stamp;
        Ok(true)
    }

    /// Appends `step` and writes the file (atomically).
    ///
    /// # Errors
    /// [`IpcError::Record`] when it cannot be written.
    pub fn push(&mut self, step: Step) -> Result<(), IpcError> {
        self.steps.push(step);
        let mut text = format!("{MAGIC}\n");
        for s in &self.steps {
            text.push_str(&format!("done {}\n", step_text(s)));
        }
        let tmp = self.path.with_extension("record.tmp");
        {
            let mut f = std::fs::File::create(&tmp).map_err(|e| failed(&tmp, e))?;
            f.write_all(text.as_bytes()).map_err(|e| failed(&tmp, e))?;
            // On disk before it replaces the old one: a crash leaves one or the other whole.
            f.sync_all().map_err(|e| failed(&tmp, e))?;
        }
        std::fs::rename(&tmp, &self.path).map_err(|e| failed(&self.path, e))?;
        self.stamp = self.stamp_now();
        Ok(())
    }
}

/// The steps of a record's text.
///
/// # Errors
/// The first line that is not as [`Record::push`] writes it.
pub fn parse(text: &str) -> Result<Vec<Step>, String> {
    let mut lines = text.lines().enumerate();
    if lines.next().map(|(_, l)| l) != Some(MAGIC) {
        return Err(format!("line 1: not `{MAGIC}`"));
    }
    let mut steps = Vec::new();
    for (n, line) in lines {
        match line.split_once(' ') {
            Some(("done", rest)) => {
                steps.push(parse_step(rest).map_err(|e| format!("line {}: {e}", n + 1))?)
            }
            _ if line.is_empty() => {}
            _ => return Err(format!("line {}: not `done ACTION`", n + 1)),
        }
    }
    Ok(steps)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_record_reads_back_and_a_second_reader_sees_each_change() {
        let dir = std::env::temp_dir().join(crate::services::unique_prefix("record"));
        std::fs::create_dir_all(&dir).expect("dir");
        let path = dir.join("robot.record");
        let mut writer = Record::open(&path).expect("none yet");
        let mut reader = Record::open(&path).expect("none yet");
        assert!(writer.steps().is_empty());
        let step = Step {
            op: "pick".into(),
            args: vec!["cup1".into(), "table1".into()],
            at: (0, 5),
            put: None,
        };
        writer.push(step.clone()).expect("written");
        assert!(reader.reload().expect("read"));
        assert_eq!(reader.steps(), &[step][..]);
        assert!(!reader.reload().expect("read"), "unchanged");
        assert_eq!(Record::open(&path).expect("again").steps().len(), 1);
        std::fs::write(&path, "nonsense\n").expect("spoilt");
        assert!(Record::open(&path).is_err());
        let _ = std::fs::remove_dir_all(&dir);
    }
}
