//! The calling thread's scheduling: SCHED_FIFO at a priority, and a CPU of its own.
//!
//! On a robot the planner's thread is given its own scheduling (`spatula serve --fifo PRIO
//! --cpu N`, [`Sched`]): woken under SCHED_FIFO it preempts the processes of the normal policy
//! at once, instead of waiting behind them for up to their time slice (about a millisecond),
//! and on a CPU the other work is kept off it finds its caches as it left them. The latency
//! example (`examples/latency.rs`) puts its own thread under the same with these functions, and
//! the planner's with serve's options.
//!
//! Both apply to the calling thread only (Linux schedules threads): threads started before keep
//! theirs. Threads and processes it starts later inherit its CPU, not SCHED_FIFO
//! (`SCHED_RESET_ON_FORK`): a recorder or a child started by a real-time thread runs under the
//! normal policy unless it asks for more itself.

use std::io;

/// Why the scheduling asked for was refused.
#[derive(Debug, thiserror::Error)]
pub enum SchedError {
    /// `sched_setscheduler` refused SCHED_FIFO (`EPERM`: the process has neither
    /// `CAP_SYS_NICE` nor an `RLIMIT_RTPRIO` of at least the priority; `EINVAL`: a priority out
    /// of 1–99).
    #[error(
        "cannot run under SCHED_FIFO at priority {priority}: {source}{}",
        fifo_hint(source)
    )]
    Fifo {
        /// The priority asked for.
        priority: i32,
        /// What the kernel said.
        source: io::Error,
    },
    /// `sched_setaffinity` refused the CPU (`EINVAL`: no such CPU, or not one this process may
    /// use: its cpuset, `taskset`).
    #[error("cannot pin to CPU {cpu}: {source}{}", pin_hint(source))]
    Pin {
        /// The CPU asked for.
        cpu: usize,
        /// What the kernel said.
        source: io::Error,
    },
}

fn fifo_hint(e: &io::Error) -> &'static str {
    match e.raw_os_error() {
        Some(libc::EPERM) => {
            " (it needs CAP_SYS_NICE, or an RLIMIT_RTPRIO of at least the priority: `ulimit -r`)"
        }
        Some(libc::EINVAL) => " (the priorities of SCHED_FIFO are 1-99)",
        _ => "",
    }
}

fn pin_hint(e: &io::Error) -> &'static str {
    match e.raw_os_error() {
        Some(libc::EINVAL) => " (no such CPU among those this process may use)",
        _ => "",
    }
}

/// Puts the calling thread under SCHED_FIFO at `priority` (1–99). Threads and processes it
/// starts later run under the normal policy (`SCHED_RESET_ON_FORK`).
///
/// # Errors
/// [`SchedError::Fifo`] when the kernel refuses (no right to it, a priority out of range).
pub fn run_fifo(priority: i32) -> Result<(), SchedError> {
    let param = libc::sched_param {
        sched_priority: priority,
    };
    // SAFETY: sched_setscheduler(0, ..) reads one sched_param through a valid pointer; 0 is the
    // calling thread.
    let r = unsafe {
        libc::sched_setscheduler(0, libc::SCHED_FIFO | libc::SCHED_RESET_ON_FORK, &param)
    };
    if r != 0 {
        return Err(SchedError::Fifo {
            priority,
            source: io::Error::last_os_error(),
        });
    }
    Ok(())
}

/// Restricts the calling thread (and the threads and processes it starts later) to `cpu`.
///
/// # Errors
/// [`SchedError::Pin`] when the kernel refuses (no such CPU, or one outside the process's
/// cpuset).
pub fn pin_to(cpu: usize) -> Result<(), SchedError> {
    let refused = |source| SchedError::Pin { cpu, source };
    // SAFETY: a zeroed cpu_set_t is the empty set; CPU_SET writes within it (`cpu` is checked
    // against its size first); sched_setaffinity(0, ..) reads it for the calling thread.
    unsafe {
        let mut set: libc::cpu_set_t = std::mem::zeroed();
        if cpu >= 8 * std::mem::size_of::<libc::cpu_set_t>() {
            return Err(refused(io::Error::from_raw_os_error(libc::EINVAL)));
        }
        libc::CPU_SET(cpu, &mut set);
        if libc::sched_setaffinity(0, std::mem::size_of::<libc::cpu_set_t>(), &set) != 0 {
            return Err(refused(io::Error::last_os_error()));
        }
    }
    Ok(())
}

/// The CPU the calling thread runs on now, if the kernel says.
pub fn current_cpu() -> Option<usize> {
    // SAFETY: sched_getcpu takes nothing and returns a CPU number or -1.
    usize::try_from(unsafe { libc::sched_getcpu() }).ok()
}

/// A thread's scheduling, as asked (`spatula serve --fifo PRIO --cpu N`): `None`s leave it as
/// it is.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Sched {
    /// SCHED_FIFO at this priority ([`run_fifo`]).
    pub fifo: Option<i32>,
    /// Pinned to this CPU ([`pin_to`]).
    pub cpu: Option<usize>,
}

impl Sched {
    /// Whether anything is asked.
    pub fn is_default(&self) -> bool {
        *self == Sched::default()
    }

    /// Applies it to the calling thread: the CPU first (a thread woken under SCHED_FIFO then
    /// wakes where it stays).
    ///
    /// # Errors
    /// The first refusal; a CPU that was set stays set.
    pub fn apply(&self) -> Result<(), SchedError> {
        if let Some(cpu) = self.cpu {
            pin_to(cpu)?;
        }
        if let Some(priority) = self.fifo {
            run_fifo(priority)?;
        }
        Ok(())
    }
}

impl std::fmt::Display for Sched {
    /// `SCHED_FIFO 10 on CPU 1`, `SCHED_OTHER on any CPU`.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self.fifo {
            Some(p) => write!(f, "SCHED_FIFO {p}")?,
            None => f.write_str("SCHED_OTHER")?,
        }
        match self.cpu {
            Some(c) => write!(f, " on CPU {c}"),
            None => f.write_str(" on any CPU"),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Runs `f` on a thread of its own, so that what it sets ends with it.
    fn on_own_thread<T: Send + 'static>(f: impl FnOnce() -> T + Send + 'static) -> T {
        std::thread::spawn(f).join().expect("the thread ran")
    }

    #[test]
    fn a_cpu_pinned_is_the_one_run_on() {
        let cpu = current_cpu().expect("sched_getcpu");
        let (ran_on, r) = on_own_thread(move || {
            let r = pin_to(cpu);
            (current_cpu(), r.map_err(|e| e.to_string()))
        });
        assert_eq!(r, Ok(()));
        assert_eq!(ran_on, Some(cpu));
    }

    #[test]
    fn no_such_cpu_is_a_typed_error() {
        for cpu in [100_000, 1023] {
            let e = on_own_thread(move || pin_to(cpu)).unwrap_err();
            assert!(
                matches!(e, SchedError::Pin { cpu: c, .. } if c == cpu),
                "{e:?}"
            );
            assert!(e
                .to_string()
                .starts_with(&format!("cannot pin to CPU {cpu}: ")));
            assert!(e.to_string().contains("no such CPU"), "{e}");
        }
    }

    #[test]
    fn a_priority_out_of_range_is_a_typed_error() {
        for priority in [0, 100] {
            let e = on_own_thread(move || run_fifo(priority)).unwrap_err();
            assert!(
                matches!(e, SchedError::Fifo { priority: p, .. } if p == priority),
                "{e:?}"
            );
            assert!(e.to_string().contains("1-99"), "{e}");
        }
    }

    #[test]
    fn fifo_is_the_thread_s_alone_and_not_inherited() {
        // Permitted or not (CAP_SYS_NICE, RLIMIT_RTPRIO), the answer says so: no panic.
        let (mine, child) = on_own_thread(|| match run_fifo(1) {
            Ok(()) => {
                // SAFETY: sched_getscheduler(0) reads the calling thread's policy.
                let mine = unsafe { libc::sched_getscheduler(0) };
                let child = std::thread::spawn(|| unsafe { libc::sched_getscheduler(0) })
                    .join()
                    .expect("the thread ran");
                (Some(mine), Some(child))
            }
            Err(SchedError::Fifo { source, .. }) => {
                assert_eq!(source.raw_os_error(), Some(libc::EPERM));
                (None, None)
            }
            Err(e) => panic!("{e}"),
        });
        if let (Some(mine), Some(child)) = (mine, child) {
            assert_eq!(mine & !libc::SCHED_RESET_ON_FORK, libc::SCHED_FIFO);
            assert_eq!(child, libc::SCHED_OTHER);
        }
        // SAFETY: as above, for this test's thread, which stayed as it was.
        assert_eq!(unsafe { libc::sched_getscheduler(0) }, libc::SCHED_OTHER);
    }

    #[test]
    fn shown_as_asked() {
        let s = Sched {
            fifo: Some(10),
            cpu: Some(1),
        };
        assert_eq!(s.to_string(), "SCHED_FIFO 10 on CPU 1");
        assert_eq!(Sched::default().to_string(), "SCHED_OTHER on any CPU");
        assert!(Sched::default().is_default() && !s.is_default());
    }
}
