//! The writer thread: items from the planning thread → messages of an MCAP file, one channel
//! per topic, each with its JSON Schema ([`super::schema`]); the domain files attached, their
//! fingerprint and the session's knobs in the metadata.
//!
//! The thread runs at a lower priority ([`NICE`]) and takes the items in batches, every
//! [`BATCH_PERIOD`]. Messages are written in chunks of [`CHUNK_SIZE`] bytes, and the chunk
//! under way is closed once [`FLUSH_PERIOD`] has passed since the last close: a file cut by
//! `kill -9` is readable up to its last complete chunk. When the
//! planner's end of the channel closes (the process ends, SIGTERM included), the file is
//! finished: the last chunk, the summary and its index, and a `recorder` metadata record
//! with how many records were made and dropped. With a size limit, a file that reaches it is
//! finished and the next one begun: `RUN.mcap`, `RUN.1.mcap`, `RUN.2.mcap`, ...

use std::collections::BTreeMap;
use std::fs::File;
use std::io::{BufWriter, Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Arc;
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use crossbeam_channel::{Receiver, TryRecvError};
use serde_json::Value;
use spatula_core::model::Program;

use super::encode::encode;
use super::scene::Scene;
use super::schema::Channel;
use super::{Item, Recorder, Tally, QUEUE};
use crate::serve::session::SessionConfig;

/// The target size of a chunk (uncompressed): small, so that a cut file loses little.
pub const CHUNK_SIZE: u64 = 64 * 1024;

/// How long the chunk under way stays open at most.
pub const FLUSH_PERIOD: Duration = Duration::from_millis(500);

/// How often the writer takes what the planning thread handed it (at most [`QUEUE`] items:
/// 4096, four seconds of a 1 kHz perception with its status and steps).
pub const BATCH_PERIOD: Duration = Duration::from_millis(20);

/// The writer thread's nice value: below the planner's, so that on a busy machine the
/// scheduler gives the cores to the planner and its peers first.
pub const NICE: libc::c_int = 10;

/// Lowers the calling thread's priority to [`NICE`] (Linux: a thread has its own nice value);
/// a refusal is logged and changes nothing else.
fn lower_priority() {
    // SAFETY: gettid(2) and setpriority(2) on the calling thread only; no memory is passed.
    let r = unsafe {
        let tid = libc::gettid();
        libc::setpriority(libc::PRIO_PROCESS, tid as libc::id_t, NICE)
    };
    if r != 0 {
        tracing::debug!(
            "the recorder's thread keeps its priority: {}",
            std::io::Error::last_os_error()
        );
    }
}

/// Why a recording could not be written.
#[derive(Debug, thiserror::Error)]
pub enum RecordError {
    /// The file could not be made or written.
    #[error("recording {path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// Why.
        #[source]
        source: std::io::Error,
    },
    /// The MCAP writer failed.
    #[error("recording {path}: {source}")]
    Mcap {
        /// The file.
        path: String,
        /// Why.
        #[source]
        source: mcap::McapError,
    },
    /// The writer thread could not be started, or panicked.
    #[error("the recorder's thread: {0}")]
    Thread(String),
}

/// A domain file, attached to the recording.
#[derive(Clone, Debug)]
pub struct DomainFile {
    /// Its name as given on the command line.
    pub name: String,
    /// Its bytes.
    pub bytes: Vec<u8>,
}

/// What to record, and where (`serve --record`).
#[derive(Clone, Debug)]
pub struct RecordConfig {
    /// The first file; the next ones are numbered ([`part_path`]).
    pub path: PathBuf,
    /// Roll over to the next file past this many bytes (`--record-max-mib`).
    pub max_bytes: Option<u64>,
    /// The domain files, attached.
    pub files: Vec<DomainFile>,
}

/// What a recording says of the run in its `spatula` metadata.
#[derive(Clone, Debug)]
pub struct Header {
    /// The robot's name.
    pub robot: String,
    /// The domain's fingerprint.
    pub fingerprint: u64,
    /// The planner's incarnation.
    pub incarnation: u64,
    /// The session's knobs.
    pub session: SessionConfig,
}

impl Header {
    /// The metadata record's entries.
    fn metadata(&self, files: &[DomainFile], part: u32) -> BTreeMap<String, String> {
        let s = &self.session;
        let names: Vec<&str> = files.iter().map(|f| f.name.as_str()).collect();
        let mut m = BTreeMap::new();
        let mut put = |k: &str, v: String| {
            m.insert(k.to_string(), v);
        };
        put("robot", self.robot.clone());
        put("fingerprint", format!("{:#018x}", self.fingerprint));
        put("incarnation", self.incarnation.to_string());
        put("files", Value::from(names).to_string());
        put("part", part.to_string());
        put("units_per_metre", s.units_per_metre.to_string());
        put("tolerance", s.tolerance.to_string());
        put("confirmations", s.confirmations.to_string());
        put(
            "planning_timeout_us",
            s.planning_timeout
                .map_or(String::new(), |d| d.as_micros().to_string()),
        );
        put(
            "action_timeout_us",
            s.action_timeout.as_micros().to_string(),
        );
        put(
            "tick_us",
            s.tick.map_or(String::new(), |d| d.as_micros().to_string()),
        );
        put("spatula", env!("CARGO_PKG_VERSION").to_string());
        m
    }
}

/// What the writer wrote, when it is done.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Written {
    /// The files, in order.
    pub files: Vec<PathBuf>,
    /// Records written.
    pub records: u64,
    /// Records dropped (the writer was behind).
    pub dropped: u64,
}

/// The writer thread, running.
pub struct Writing {
    thread: JoinHandle<Result<Written, RecordError>>,
}

impl Writing {
    /// Waits for the writer to finish its file (once every [`Recorder`] is dropped).
    ///
    /// # Errors
    /// What the writer met.
    pub fn finish(self) -> Result<Written, RecordError> {
        self.thread
            .join()
            .map_err(|_| RecordError::Thread("panicked".into()))?
    }
}

/// The `n`th file of a recording at `path`: `path` itself, then `RUN.1.mcap`, `RUN.2.mcap`...
pub fn part_path(path: &Path, n: u32) -> PathBuf {
    if n == 0 {
        return path.to_path_buf();
    }
    let stem = path
        .file_stem()
        .map_or_else(String::new, |s| s.to_string_lossy().into_owned());
    let name = match path.extension() {
        Some(ext) => format!("{stem}.{n}.{}", ext.to_string_lossy()),
        None => format!("{stem}.{n}"),
    };
    path.with_file_name(name)
}

/// Opens the first file and starts the writer thread; returns the planning thread's end.
///
/// # Errors
/// The first file cannot be made.
pub fn start(
    config: RecordConfig,
    header: Header,
    program: Arc<Program>,
) -> Result<(Recorder, Writing), RecordError> {
    let (recorder, rx) = Recorder::channel(QUEUE);
    let tally = recorder.tally();
    let scene = Scene::new(&program, header.session.units_per_metre);
    let file = Part::open(&config, &header, 0)?;
    let thread = std::thread::Builder::new()
        .name("recorder".into())
        .spawn(move || {
            let mut w = Writer {
                config,
                header,
                part: file,
                parts: 0,
                scene,
                written: Written::default(),
            };
            w.run(&rx, &tally)
        })
        .map_err(|e| RecordError::Thread(e.to_string()))?;
    Ok((recorder, Writing { thread }))
}

/// A file that counts its size (shared: `mcap::Writer` gives its stream back only whole).
struct Counted {
    file: BufWriter<File>,
    len: Arc<AtomicU64>,
    pos: u64,
}

impl Write for Counted {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        let n = self.file.write(buf)?;
        self.pos += n as u64;
        self.len.fetch_max(self.pos, Ordering::Relaxed);
        Ok(n)
    }

    fn flush(&mut self) -> std::io::Result<()> {
        self.file.flush()
    }
}

impl Seek for Counted {
    fn seek(&mut self, to: SeekFrom) -> std::io::Result<u64> {
        self.pos = self.file.seek(to)?;
        Ok(self.pos)
    }
}

/// One file of the recording, open.
struct Part {
    path: PathBuf,
    mcap: mcap::Writer<Counted>,
    channels: BTreeMap<Channel, u16>,
    len: Arc<AtomicU64>,
}

impl Part {
    fn open(config: &RecordConfig, header: &Header, n: u32) -> Result<Part, RecordError> {
        let path = part_path(&config.path, n);
        let shown = path.display().to_string();
        let io = |source| RecordError::Io {
            path: shown.clone(),
            source,
        };
        let m = |source| RecordError::Mcap {
            path: shown.clone(),
            source,
        };
        let file = File::create(&path).map_err(io)?;
        let len = Arc::new(AtomicU64::new(0));
        let counted = Counted {
            file: BufWriter::new(file),
            len: len.clone(),
            pos: 0,
        };
        let options = mcap::WriteOptions::new()
            .profile("")
            .library(concat!("spatula-", env!("CARGO_PKG_VERSION")))
            .chunk_size(Some(CHUNK_SIZE));
        let mut mcap = options.create(counted).map_err(m)?;
        let mut channels = BTreeMap::new();
        for c in Channel::ALL {
            let schema = c.schema().to_string();
            let id = mcap
                .add_schema(c.schema_name(), "jsonschema", schema.as_bytes())
                .map_err(m)?;
            let ch = mcap
                .add_channel(id, &c.topic(&header.robot), "json", &BTreeMap::new())
                .map_err(m)?;
            channels.insert(c, ch);
        }
        let now = crate::sim::now_ns();
        for f in &config.files {
            mcap.attach(&mcap::Attachment {
                log_time: now,
                create_time: now,
                name: f.name.clone(),
                media_type: "text/plain".into(),
                data: std::borrow::Cow::Borrowed(&f.bytes),
            })
            .map_err(m)?;
        }
        mcap.write_metadata(&mcap::records::Metadata {
            name: "spatula".into(),
            metadata: header.metadata(&config.files, n),
        })
        .map_err(m)?;
        mcap.flush().map_err(m)?;
        Ok(Part {
            path,
            mcap,
            channels,
            len,
        })
    }

    fn mcap_error(&self, source: mcap::McapError) -> RecordError {
        RecordError::Mcap {
            path: self.path.display().to_string(),
            source,
        }
    }

    fn write(
        &mut self,
        channel: Channel,
        record: u64,
        log: u64,
        publish: u64,
        data: &Value,
    ) -> Result<(), RecordError> {
        let Some(&channel_id) = self.channels.get(&channel) else {
            return Ok(());
        };
        let header = mcap::records::MessageHeader {
            channel_id,
            sequence: record as u32,
            log_time: log,
            publish_time: publish,
        };
        let bytes = data.to_string();
        self.mcap
            .write_to_known_channel(&header, bytes.as_bytes())
            .map_err(|e| self.mcap_error(e))
    }

    /// Closes the chunk under way and flushes it to the file.
    fn flush(&mut self) -> Result<(), RecordError> {
        self.mcap.flush().map_err(|e| self.mcap_error(e))
    }

    /// Writes the `recorder` metadata, the summary and the footer.
    fn finish(&mut self, tally: &Tally, written: &Written) -> Result<(), RecordError> {
        let mut m = BTreeMap::new();
        m.insert("records".to_string(), tally.made().to_string());
        m.insert("written".to_string(), written.records.to_string());
        m.insert("dropped".to_string(), tally.dropped().to_string());
        let meta = mcap::records::Metadata {
            name: "recorder".into(),
            metadata: m,
        };
        self.mcap
            .write_metadata(&meta)
            .and_then(|()| self.mcap.finish().map(drop))
            .map_err(|e| self.mcap_error(e))
    }

    /// Bytes in the file so far (the chunk under way not included).
    fn size(&self) -> u64 {
        self.len.load(Ordering::Relaxed)
    }
}

struct Writer {
    config: RecordConfig,
    header: Header,
    part: Part,
    parts: u32,
    scene: Scene,
    written: Written,
}

impl Writer {
    fn run(&mut self, rx: &Receiver<Item>, tally: &Tally) -> Result<Written, RecordError> {
        lower_priority();
        let mut flushed = Instant::now();
        let mut pending = false;
        let mut open = true;
        while open {
            // In batches: woken every BATCH_PERIOD, not by every item, the writer does not
            // run at the moments the planner and its subscribers do.
            std::thread::sleep(BATCH_PERIOD);
            loop {
                match rx.try_recv() {
                    Ok(item) => {
                        self.write(&item)?;
                        self.roll_over(tally)?;
                        pending = true;
                    }
                    Err(TryRecvError::Empty) => break,
                    Err(TryRecvError::Disconnected) => {
                        open = false;
                        break;
                    }
                }
            }
            if pending && flushed.elapsed() >= FLUSH_PERIOD {
                self.part.flush()?;
                flushed = Instant::now();
                pending = false;
            }
        }
        self.part.finish(tally, &self.written)?;
        self.written.files.push(self.part.path.clone());
        self.written.dropped = tally.dropped();
        if self.written.dropped > 0 {
            tracing::warn!(
                "the recorder dropped {} of {} records: the writer fell behind",
                self.written.dropped,
                tally.made()
            );
        }
        Ok(std::mem::take(&mut self.written))
    }

    fn write(&mut self, item: &Item) -> Result<(), RecordError> {
        let (channel, publish, record) = encode(item);
        self.part
            .write(channel, item.record, item.t_ns, publish, &record)?;
        self.written.records += 1;
        if let Some(update) = self.scene.update(item) {
            self.part
                .write(Channel::Scene, item.record, item.t_ns, item.t_ns, &update)?;
        }
        Ok(())
    }

    /// Past the size limit: finishes this file and begins the next.
    fn roll_over(&mut self, tally: &Tally) -> Result<(), RecordError> {
        let Some(max) = self.config.max_bytes else {
            return Ok(());
        };
        if self.part.size() + CHUNK_SIZE < max {
            return Ok(());
        }
        self.parts += 1;
        let next = Part::open(&self.config, &self.header, self.parts)?;
        let mut done = std::mem::replace(&mut self.part, next);
        done.finish(tally, &self.written)?;
        tracing::info!(
            "recording: {} is full ({} MiB), going on in {}",
            done.path.display(),
            done.size() >> 20,
            self.part.path.display()
        );
        self.written.files.push(done.path);
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_parts_of_a_recording_are_numbered_before_the_extension() {
        let p = Path::new("/tmp/x/run.mcap");
        assert_eq!(part_path(p, 0), PathBuf::from("/tmp/x/run.mcap"));
        assert_eq!(part_path(p, 1), PathBuf::from("/tmp/x/run.1.mcap"));
        assert_eq!(part_path(p, 12), PathBuf::from("/tmp/x/run.12.mcap"));
        assert_eq!(part_path(Path::new("run"), 2), PathBuf::from("run.2"));
    }
}
