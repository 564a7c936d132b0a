//! What the `ipc` fuzz target does with one input, shared with its regression test
//! (`ipc/tests/fuzz_regressions.rs` includes this file).
//!
//! An input is a selector byte and the bytes of one robot message, laid over a zeroed message
//! of that type as they would sit in shared memory (short inputs leave the rest zero, longer
//! ones are cut). The selector's bits 0-2 choose the message (modulo 5: observation, goal,
//! feedback, plan, status); unless bit 3 is set, the fingerprint is overwritten with the
//! domain's, so that the fuzzer reaches the checks past it.
//!
//! Each message goes through its `validate` against the domain of experiment 1 (g5 +
//! layout-right + exp1), and the three the planner receives also through
//! [`Reader`](spatula_ipc::serve::inputs::Reader), which resolves their names in the domain.
//! Besides "no panic", the target asserts that the reader accepts only messages that validate,
//! that an accepted observation keeps all its objects with ordered footprints, and that a
//! message that validates has names and text that decode.

use std::sync::LazyLock;
use std::time::Instant;

use spatula_core::lang::{read, Source};
use spatula_core::model::Program;
use spatula_ipc::fingerprint::fingerprint;
use spatula_ipc::serve::inputs::Reader;
use spatula_ipc::serve::session::Input;
use spatula_ipc::{ActionFeedback, GoalRequest, Observation, PlanMessage, PlannerStatus};

/// Domain units per metre of the domain (centimetres).
pub const UNITS_PER_METRE: f64 = 100.0;

/// The selector bit that keeps the input's own fingerprint.
pub const KEEP_FINGERPRINT: u8 = 0x08;

/// The domain the messages are checked against, and its fingerprint.
pub struct Domain {
    /// Experiment 1 of the paper.
    pub program: Program,
    /// Its fingerprint.
    pub fingerprint: u64,
}

/// The domain, read once.
pub static DOMAIN: LazyLock<Domain> = LazyLock::new(|| {
    let sources = [
        Source::new("g5.spl", include_str!("../../examples/domains/g5.spl")),
        Source::new(
            "layout-right.spl",
            include_str!("../../examples/domains/layout-right.spl"),
        ),
        Source::new("exp1.spl", include_str!("../../examples/domains/exp1.spl")),
    ];
    let program = match read(&sources) {
        Ok(p) => p,
        Err(e) => panic!("the example domain does not read: {e}"),
    };
    let fingerprint = fingerprint(&program);
    Domain {
        program,
        fingerprint,
    }
});

/// A message of type `M` with `bytes` laid over a zeroed one.
fn lay<M: bytemuck::Pod>(bytes: &[u8]) -> M {
    let mut m = M::zeroed();
    let dst = bytemuck::bytes_of_mut(&mut m);
    let n = dst.len().min(bytes.len());
    dst[..n].copy_from_slice(&bytes[..n]);
    m
}

/// The `ipc` target: whether the message was valid (and, for the three the planner reads,
/// accepted by its reader).
pub fn message_input(data: &[u8]) -> bool {
    let Some((&selector, body)) = data.split_first() else {
        return false;
    };
    let domain = &*DOMAIN;
    let fp = (selector & KEEP_FINGERPRINT == 0).then_some(domain.fingerprint);
    let reader = Reader {
        program: &domain.program,
        fingerprint: domain.fingerprint,
        units_per_metre: UNITS_PER_METRE,
        tolerance: 1,
    };
    match (selector & 0x07) % 5 {
        0 => {
            let mut m: Observation = lay(body);
            m.fingerprint = fp.unwrap_or(m.fingerprint);
            let valid = m.validate(domain.fingerprint).is_ok();
            let input = reader.observation(&m, Instant::now());
            if let Input::Observation(s) = &input {
                assert!(valid, "the reader accepted an invalid observation");
                assert_eq!(s.seen.len(), m.objects().len(), "objects were dropped");
                for seen in &s.seen {
                    let [x1, x2, y1, y2] = seen.rect;
                    assert!(x1 <= x2 && y1 <= y2, "footprint {:?}", seen.rect);
                }
            }
            accepted_only_if(valid, &input)
        }
        1 => {
            let mut m: GoalRequest = lay(body);
            m.fingerprint = fp.unwrap_or(m.fingerprint);
            let valid = m.validate(domain.fingerprint).is_ok();
            accepted_only_if(valid, &reader.goal(&m, Instant::now()))
        }
        2 => {
            let mut m: ActionFeedback = lay(body);
            m.fingerprint = fp.unwrap_or(m.fingerprint);
            let valid = m.validate(domain.fingerprint).is_ok();
            accepted_only_if(valid, &reader.feedback(&m))
        }
        3 => {
            let mut m: PlanMessage = lay(body);
            m.fingerprint = fp.unwrap_or(m.fingerprint);
            let valid = m.validate(domain.fingerprint).is_ok();
            if valid {
                for a in m.actions() {
                    assert!(a.name.as_str().is_ok() && !a.name.is_empty());
                    assert!(a.args().iter().all(|n| n.as_str().is_ok()));
                    assert!(a.has_placement == 0 || a.support.as_str().is_ok());
                }
            }
            valid
        }
        _ => {
            let mut m: PlannerStatus = lay(body);
            m.fingerprint = fp.unwrap_or(m.fingerprint);
            let valid = m.validate(domain.fingerprint).is_ok();
            if valid {
                assert!(m.state().is_ok() && m.last_reason.as_str().is_ok());
            }
            valid
        }
    }
}

/// Whether the reader accepted the message, which it may only if the message validated; a
/// refusal says why.
fn accepted_only_if(valid: bool, input: &Input) -> bool {
    match input {
        Input::Rejected { reason } => {
            assert!(!reason.is_empty(), "a refusal says why");
            false
        }
        _ => {
            assert!(valid, "the reader accepted an invalid message");
            true
        }
    }
}
