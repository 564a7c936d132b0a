//! The planner's journal (`serve --state DIR`): what the planner knows that no peer can tell a
//! restarted planner. Perception shows the bounded supports, and control the action it ran;
//! but only the planner knows which actions of which plans have succeeded (so what the arm
//! holds and what is on the unbounded supports), the goals it was given, and the plan it was
//! executing, how far it got and which action was running.
//!
//! The journal is a small text file, `DIR/<robot>.journal`, rewritten whole after every change
//! (written to `<robot>.journal.tmp`, flushed, then renamed over the old one: a reader sees the
//! old journal or the new one, never half of one) and read back at start. Every name in it is
//! a name of the domain, so a journal made for another domain is refused (its fingerprint
//! differs first).
//!
//! ```text
//! spatula-journal 1
//! fingerprint 0x...
//! incarnation 0x...
//! done pick cup1 table1 @ 0 5
//! done place cup1 tray1 @ 5 10 ; put cup1 tray1 0 10 0 10
//! goal 0 on cup1 tray1
//! plan 0x... 3 2 110
//! action pick fork1 table1 @ 0 5
//! ...
//! ```
//!
//! `done` lines are the actions that succeeded, in order; `goal` lines the goals held;
//! `plan INCARNATION ID RUNNING DONE` a plan of that planner (`RUNNING`: the index of the action
//! reported started and not ended, or `-`; `DONE`: one `0`/`1` per action), followed by its
//! `action` lines.

use std::io::Write;
use std::path::{Path, PathBuf};

use crate::IpcError;

/// The first line of every journal.
const MAGIC: &str = "spatula-journal 1";

/// Where an action put an object down on a bounded support.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Put {
    /// The object.
    pub object: String,
    /// The bounded support.
    pub support: String,
    /// `[x1, x2, y1, y2]`, domain units.
    pub rect: [i64; 4],
}

/// One action, by names.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Step {
    /// The operator.
    pub op: String,
    /// Its arguments.
    pub args: Vec<String>,
    /// Its scheduled start and end, ticks.
    pub at: (i64, i64),
    /// Where it puts an object down, if it does.
    pub put: Option<Put>,
}

/// A plan the planner published, and how far control got with it.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct JournalPlan {
    /// The incarnation of the planner that made it.
    pub incarnation: u64,
    /// Its id.
    pub id: u64,
    /// The action reported started and not ended.
    pub running: Option<usize>,
    /// Which actions succeeded.
    pub done: Vec<bool>,
    /// Its actions.
    pub actions: Vec<Step>,
}

/// A goal, by names.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Goal {
    /// Its id.
    pub id: u64,
    /// The predicate.
    pub predicate: String,
    /// Its arguments.
    pub args: Vec<String>,
}

/// What the journal holds.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Journal {
    /// The fingerprint of the domain it was written for.
    pub fingerprint: u64,
    /// The incarnation of the planner that wrote it.
    pub incarnation: u64,
    /// The actions that succeeded since the problem file's world, in order.
    pub done: Vec<Step>,
    /// The goals held.
    pub goals: Vec<Goal>,
    /// The plans whose actions control may still report on.
    pub plans: Vec<JournalPlan>,
}

/// A step as one line's text (`pick cup1 table1 @ 0 5 ; put ...`).
pub fn step_text(s: &Step) -> String {
    let mut t = s.op.clone();
    for a in &s.args {
        t.push(' ');
        t.push_str(a);
    }
    t.push_str(&format!(" @ {} {}", s.at.0, s.at.1));
    if let Some(p) = &s.put {
        let [x1, x2, y1, y2] = p.rect;
        t.push_str(&format!(
            " ; put {} {} {x1} {x2} {y1} {y2}",
            p.object, p.support
        ));
    }
    t
}

fn int<T: std::str::FromStr>(word: Option<&str>, what: &str) -> Result<T, String> {
    let w = word.ok_or_else(|| format!("{what} missing"))?;
    w.parse()
        .map_err(|_| format!("{what} `{w}` is not a number"))
}

fn hex(word: Option<&str>, what: &str) -> Result<u64, String> {
    let w = word.ok_or_else(|| format!("{what} missing"))?;
    u64::from_str_radix(w.trim_start_matches("0x"), 16)
        .map_err(|_| format!("{what} `{w}` is not a hexadecimal number"))
}

/// Reads a step's text as [`step_text`] writes it.
///
/// # Errors
/// What is not as [`step_text`] writes it.
pub fn parse_step(text: &str) -> Result<Step, String> {
    let (action, put) = match text.split_once(" ; ") {
        Some((a, p)) => (a, Some(p)),
        None => (text, None),
    };
    let (call, at) = action
        .split_once(" @ ")
        .ok_or_else(|| format!("action `{text}` has no `@ START END`"))?;
    let mut words = call.split_whitespace();
    let op = words
        .next()
        .ok_or_else(|| format!("action `{text}` has no operator"))?
        .to_string();
    let args = words.map(str::to_string).collect();
    let mut at = at.split_whitespace();
    let at = (int(at.next(), "start")?, int(at.next(), "end")?);
    let put = match put {
        None => None,
        Some(p) => {
            let mut w = p.split_whitespace();
            if w.next() != Some("put") {
                return Err(format!("`{p}` is not `put OBJECT SUPPORT X1 X2 Y1 Y2`"));
            }
            let object = w.next().ok_or("put: object missing")?.to_string();
            let support = w.next().ok_or("put: support missing")?.to_string();
            let mut rect = [0i64; 4];
            for r in &mut rect {
                *r = int(w.next(), "put: rectangle")?;
            }
            Some(Put {
                object,
                support,
                rect,
            })
        }
    };
    Ok(Step { op, args, at, put })
}

impl Journal {
    /// The journal as text.
    pub fn to_text(&self) -> String {
        let mut t = format!(
            "{MAGIC}\nfingerprint {:#x}\nincarnation {:#x}\n",
            self.fingerprint, self.incarnation
        );
        for s in &self.done {
            t.push_str(&format!("done {}\n", step_text(s)));
        }
        for g in &self.goals {
            t.push_str(&format!("goal {} {}", g.id, g.predicate));
            for a in &g.args {
                t.push(' ');
                t.push_str(a);
            }
            t.push('\n');
        }
        for p in &self.plans {
            let done: String = p.done.iter().map(|&d| if d { '1' } else { '0' }).collect();
            let running = p.running.map_or("-".to_string(), |r| r.to_string());
            t.push_str(&format!(
                "plan {:#x} {} {running} {}\n",
                p.incarnation,
                p.id,
                if done.is_empty() { "-" } else { &done }
            ));
            for a in &p.actions {
                t.push_str(&format!("action {}\n", step_text(a)));
            }
        }
        t
    }

    /// Reads a journal's text.
    ///
    /// # Errors
    /// The first line that is not as [`to_text`](Self::to_text) writes it, with its number.
    pub fn parse(text: &str) -> Result<Journal, String> {
        let mut lines = text.lines().enumerate();
        match lines.next() {
            Some((_, l)) if l == MAGIC => {}
            _ => return Err(format!("line 1: not `{MAGIC}`")),
        }
        let mut j = Journal::default();
        for (n, line) in lines {
            let at = |e: String| format!("line {}: {e}", n + 1);
            let (key, rest) = line.split_once(' ').unwrap_or((line, ""));
            match key {
                "fingerprint" => j.fingerprint = hex(Some(rest), "fingerprint").map_err(at)?,
                "incarnation" => j.incarnation = hex(Some(rest), "incarnation").map_err(at)?,
                "done" => j.done.push(parse_step(rest).map_err(at)?),
                "goal" => {
                    let mut w = rest.split_whitespace();
                    let id = int(w.next(), "goal id").map_err(at)?;
                    let predicate = w
                        .next()
                        .ok_or_else(|| at("goal predicate missing".into()))?
                        .to_string();
                    j.goals.push(Goal {
                        id,
                        predicate,
                        args: w.map(str::to_string).collect(),
                    });
                }
                "plan" => {
                    let mut w = rest.split_whitespace();
                    let incarnation = hex(w.next(), "plan incarnation").map_err(at)?;
                    let id = int(w.next(), "plan id").map_err(at)?;
                    let running = match w.next() {
                        Some("-") => None,
                        r => Some(int(r, "running action").map_err(at)?),
                    };
                    let done = match w.next() {
                        Some("-") => Vec::new(),
                        Some(d) if d.bytes().all(|b| b == b'0' || b == b'1') => {
                            d.bytes().map(|b| b == b'1').collect()
                        }
                        _ => return Err(at("plan: done mask not 0s and 1s".into())),
                    };
                    j.plans.push(JournalPlan {
                        incarnation,
                        id,
                        running,
                        done,
                        actions: Vec::new(),
                    });
                }
                "action" => {
                    let step = parse_step(rest).map_err(at)?;
                    j.plans
                        .last_mut()
                        .ok_or_else(|| at("an action before any plan".into()))?
                        .actions
                        .push(step);
                }
                "" => {}
                other => return Err(at(format!("unknown line kind `{other}`"))),
            }
        }
        for p in &j.plans {
            if p.done.len() != p.actions.len() || p.running.is_some_and(|r| r >= p.actions.len()) {
                return Err(format!(
                    "plan {}: {} actions but {} done marks (running {:?})",
                    p.id,
                    p.actions.len(),
                    p.done.len(),
                    p.running
                ));
            }
        }
        Ok(j)
    }
}

/// Where a robot's journal lives, and the last text written there.
#[derive(Debug)]
pub struct Store {
    path: PathBuf,
    written: String,
}

fn journal_error(path: &Path, reason: impl std::fmt::Display) -> IpcError {
    IpcError::Journal {
        path: path.display().to_string(),
        reason: reason.to_string(),
    }
}

impl Store {
    /// The journal of `robot` in directory `dir` (made if missing).
    ///
    /// # Errors
    /// [`IpcError::Journal`] when the directory cannot be made.
    pub fn open(dir: &Path, robot: &str) -> Result<Store, IpcError> {
        std::fs::create_dir_all(dir).map_err(|e| journal_error(dir, e))?;
        Ok(Store {
            path: dir.join(format!("{robot}.journal")),
            written: String::new(),
        })
    }

    /// The journal file.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Reads the journal, if there is one.
    ///
    /// # Errors
    /// [`IpcError::Journal`] when it cannot be read or is not a journal.
    pub fn read(&mut self) -> Result<Option<Journal>, IpcError> {
        let text = match std::fs::read_to_string(&self.path) {
            Ok(t) => t,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
            Err(e) => return Err(journal_error(&self.path, e)),
        };
        let j = Journal::parse(&text).map_err(|e| journal_error(&self.path, e))?;
        self.written = text;
        Ok(Some(j))
    }

    /// Writes `journal` atomically, unless it says what the file says already; returns
    /// whether it wrote.
    ///
    /// # Errors
    /// [`IpcError::Journal`] when the file cannot be written.
    pub fn write(&mut self, journal: &Journal) -> Result<bool, IpcError> {
        let text = journal.to_text();
        if text == self.written {
            return Ok(false);
        }
        let tmp = self.path.with_extension("journal.tmp");
        let failed = |e| journal_error(&tmp, e);
        {
            let mut f = std::fs::File::create(&tmp).map_err(failed)?;
            f.write_all(text.as_bytes()).map_err(failed)?;
            f.sync_data().map_err(failed)?;
        }
        std::fs::rename(&tmp, &self.path).map_err(|e| journal_error(&self.path, e))?;
        self.written = text;
        Ok(true)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample() -> Journal {
        let step = |op: &str, args: &[&str], put: Option<Put>| Step {
            op: op.into(),
            args: args.iter().map(|s| s.to_string()).collect(),
            at: (0, 5),
            put,
        };
        Journal {
            fingerprint: 0xabc,
            incarnation: 0x1234,
            done: vec![
                step("pick", &["cup1", "table1"], None),
                step(
                    "place",
                    &["cup1", "tray1"],
                    Some(Put {
                        object: "cup1".into(),
                        support: "tray1".into(),
                        rect: [0, 10, -2, 8],
                    }),
                ),
            ],
            goals: vec![Goal {
                id: 77,
                predicate: "on".into(),
                args: vec!["cup1".into(), "table1".into()],
            }],
            plans: vec![JournalPlan {
                incarnation: 0x1234,
                id: 3,
                running: Some(1),
                done: vec![true, false],
                actions: vec![
                    step("pick", &["fork1", "table1"], None),
                    step("place", &["fork1", "tray1"], None),
                ],
            }],
        }
    }

    #[test]
    fn a_journal_reads_back_as_written() {
        let j = sample();
        assert_eq!(Journal::parse(&j.to_text()), Ok(j));
    }

    #[test]
    fn a_torn_or_foreign_journal_is_refused_with_the_line() {
        let text = sample().to_text();
        let cut = &text[..text.len() - 20];
        assert!(Journal::parse(cut).is_err(), "{cut}");
        assert!(Journal::parse("hello\n").unwrap_err().contains("line 1"));
        let bad = text.replace("plan 0x1234 3 1 10", "plan 0x1234 3 7 10");
        assert!(Journal::parse(&bad).unwrap_err().contains("plan 3"));
    }

    #[test]
    fn the_store_writes_atomically_and_only_changes() {
        let dir = std::env::temp_dir().join(crate::services::unique_prefix("journal"));
        let mut store = Store::open(&dir, "r1").expect("dir");
        assert_eq!(store.read().expect("none yet"), None);
        let j = sample();
        assert!(store.write(&j).expect("written"));
        assert!(
            !store.write(&j).expect("same"),
            "the same journal is not rewritten"
        );
        assert!(!dir.join("r1.journal.tmp").exists());
        let mut again = Store::open(&dir, "r1").expect("dir");
        assert_eq!(again.read().expect("read"), Some(j));
        let _ = std::fs::remove_dir_all(&dir);
    }
}
