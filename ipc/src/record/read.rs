//! A recording read back: its records in order, its metadata and attachments. A file cut short
//! (a `kill -9`) is read up to its last complete chunk; the parts of a recording that rolled
//! over (`RUN.1.mcap`, ...) are read after the first.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use mcap::read::Options;
use serde_json::Value;

use super::schema::Channel;
use super::writer::part_path;

/// Why a recording could not be read.
#[derive(Debug, thiserror::Error)]
pub enum ReadError {
    /// The file could not be read.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// Why.
        #[source]
        source: std::io::Error,
    },
    /// Not an MCAP file, or damaged before its first chunk.
    #[error("{path}: not a readable MCAP file: {source}")]
    Mcap {
        /// The file.
        path: String,
        /// Why.
        #[source]
        source: mcap::McapError,
    },
    /// A record is not the recorder's JSON.
    #[error("{path}: a message on {topic} is not a record of the recorder: {reason}")]
    Record {
        /// The file.
        path: String,
        /// The topic.
        topic: String,
        /// What is wrong.
        reason: String,
    },
    /// The file has no `spatula` metadata: not made by `spatula serve --record`.
    #[error("{0}: no `spatula` metadata (not a recording of `spatula serve --record`)")]
    NotOurs(String),
}

/// One record: its channel and its JSON (the envelope of [`super::schema`]).
#[derive(Clone, Debug)]
pub struct Record {
    /// Its number.
    pub record: u64,
    /// When (the planner's clock, ns since the Unix epoch).
    pub t_ns: u64,
    /// Its channel.
    pub channel: Channel,
    /// Its JSON.
    pub json: Value,
}

/// A recording, read.
#[derive(Clone, Debug, Default)]
pub struct Recording {
    /// The files read.
    pub files: Vec<PathBuf>,
    /// The metadata of the first file (`spatula`: the run; `recorder`: the counts, when the
    /// file was finished), by name.
    pub metadata: BTreeMap<String, BTreeMap<String, String>>,
    /// The domain files attached: name, bytes.
    pub attachments: Vec<(String, Vec<u8>)>,
    /// Every record except the scene's, by number.
    pub records: Vec<Record>,
    /// Files that ended before their summary (cut short).
    pub cut: Vec<PathBuf>,
}

impl Recording {
    /// A `spatula` metadata entry.
    pub fn meta(&self, key: &str) -> Option<&str> {
        self.metadata
            .get("spatula")
            .and_then(|m| m.get(key))
            .map(String::as_str)
    }

    /// The records dropped: those the `recorder` metadata counts, or the gaps in the numbers.
    pub fn dropped(&self) -> u64 {
        let counted = self
            .metadata
            .get("recorder")
            .and_then(|m| m.get("dropped"))
            .and_then(|d| d.parse().ok())
            .unwrap_or(0);
        let mut gaps = 0;
        for w in self.records.windows(2) {
            gaps += w[1].record.saturating_sub(w[0].record + 1);
        }
        let first = self.records.first().map_or(0, |r| r.record);
        counted.max(gaps + first)
    }
}

/// Reads the recording at `path`, and its later parts.
///
/// # Errors
/// [`ReadError`].
pub fn read(path: &Path) -> Result<Recording, ReadError> {
    let mut recording = Recording::default();
    let mut n = 0;
    loop {
        let part = part_path(path, n);
        if n > 0 && !part.exists() {
            break;
        }
        read_part(&part, &mut recording, n == 0)?;
        n += 1;
    }
    if !recording.metadata.contains_key("spatula") {
        return Err(ReadError::NotOurs(path.display().to_string()));
    }
    recording.records.sort_by_key(|r| r.record);
    Ok(recording)
}

fn read_part(path: &Path, into: &mut Recording, first: bool) -> Result<(), ReadError> {
    let shown = path.display().to_string();
    let bytes = std::fs::read(path).map_err(|source| ReadError::Io {
        path: shown.clone(),
        source,
    })?;
    let lenient = Options::IgnoreEndMagic.into();
    let mcap_error = |source| ReadError::Mcap {
        path: shown.clone(),
        source,
    };
    let records =
        mcap::read::LinearReader::new_with_options(&bytes, lenient).map_err(mcap_error)?;
    let mut finished = false;
    for r in records {
        match r {
            Ok(mcap::records::Record::Attachment { header, data, .. }) if first => {
                into.attachments.push((header.name, data.into_owned()));
            }
            Ok(mcap::records::Record::Metadata(m)) => {
                if first || m.name == "recorder" {
                    into.metadata.insert(m.name, m.metadata);
                }
            }
            Ok(mcap::records::Record::DataEnd(_)) => finished = true,
            Ok(_) => {}
            Err(_) => break, // cut short: what came before stands
        }
    }
    if !finished {
        into.cut.push(path.to_path_buf());
    }
    let messages = mcap::MessageStream::new_with_options(&bytes, lenient).map_err(mcap_error)?;
    for m in messages {
        let m = match m {
            Ok(m) => m,
            // The chunk cut short: what came before stands.
            Err(_) if !finished => break,
            // A whole file that does not read (a chunk compressed with zstd or lz4, which this
            // build does not read: the recorder writes none).
            Err(source) => return Err(mcap_error(source)),
        };
        let Some(channel) = Channel::of_topic(&m.channel.topic) else {
            continue;
        };
        if channel == Channel::Scene {
            continue;
        }
        let bad = |reason: String| ReadError::Record {
            path: shown.clone(),
            topic: m.channel.topic.clone(),
            reason,
        };
        let json: Value = serde_json::from_slice(&m.data).map_err(|e| bad(e.to_string()))?;
        let field = |k: &str| json.get(k).and_then(Value::as_u64);
        let (Some(record), Some(t_ns)) = (field("record"), field("t_ns")) else {
            return Err(bad("no `record` or `t_ns`".into()));
        };
        into.records.push(Record {
            record,
            t_ns,
            channel,
            json,
        });
    }
    into.files.push(path.to_path_buf());
    Ok(())
}
