//! Log lines of the robot processes: `[role] message` on standard output, so that the three
//! processes of `spatula demo` read as one story.

use std::io::Write;

struct Prefixed(&'static str);

impl Write for Prefixed {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        let mut out = std::io::stdout().lock();
        out.write_all(b"[")?;
        out.write_all(self.0.as_bytes())?;
        out.write_all(b"] ")?;
        out.write_all(buf)?;
        Ok(buf.len())
    }

    fn flush(&mut self) -> std::io::Result<()> {
        std::io::stdout().flush()
    }
}

/// Sends `tracing` events to standard output as `[role] message`.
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
