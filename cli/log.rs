//! Log lines of the robot processes: `[role] message` on standard error (standard output is
//! left to what a process reports), so that the three processes of `spatula demo` read as one
//! story.

use std::io::Write;

struct Prefixed(&'static str);

impl Write for Prefixed {
    /// Every line of `buf` prefixed, in one write: an event of several lines (a plan and its
    /// actions) costs one system call, not one per line.
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        let mut text = Vec::with_capacity(buf.len() + 16);
        for line in buf.split_inclusive(|b| *b == b'\n') {
            text.extend_from_slice(b"[");
            text.extend_from_slice(self.0.as_bytes());
            text.extend_from_slice(b"] ");
            text.extend_from_slice(line);
        }
        std::io::stderr().lock().write_all(&text)?;
        Ok(buf.len())
    }

    fn flush(&mut self) -> std::io::Result<()> {
        std::io::stderr().flush()
    }
}

/// Sends `tracing` events to standard error as `[role] message`.
pub fn init(role: &str) {
    let role: &'static str = Box::leak(role.to_string().into_boxed_str());
    let _ = tracing_subscriber::fmt()
        .with_target(false)
        .with_level(false)
        .without_time()
        .with_ansi(false)
        .with_writer(move || Prefixed(role))
        .try_init();
}
