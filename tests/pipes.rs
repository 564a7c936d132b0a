//! Output into a pipe that closes early (`spatula plan ... | head -1`): no panic, no error.

use std::process::{Command, Stdio};

use crate::util;

#[test]
fn a_reader_that_stops_early_does_not_make_spatula_panic() {
    let files = util::experiment(1);
    for cmd in ["plan", "check"] {
        let mut child = Command::new(env!("CARGO_BIN_EXE_spatula"))
            .arg(cmd)
            .args(&files)
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .expect("spatula runs");
        // Close our end of the pipe before spatula writes: its first write meets a broken pipe.
        drop(child.stdout.take());
        let out = child.wait_with_output().expect("spatula ends");
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(!stderr.contains("panicked"), "{cmd}: {stderr}");
        assert!(
            stderr.is_empty(),
            "{cmd}: nothing to say about a closed pipe: {stderr}"
        );
    }
}
