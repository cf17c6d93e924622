//! Real-time scheduling for the threads of the 1 kHz path (the sim's stepping thread, the
//! arms' and coordinators' loops): `SCHED_FIFO` at a given priority when the process may
//! (root or `CAP_SYS_NICE`, or an `RLIMIT_RTPRIO` that allows it), otherwise the thread
//! stays on the normal scheduler and the caller gets the reason to warn with.
//!
//! ```no_run
//! let prio = coop_runtime::realtime::priority::CONTROL;
//! match coop_runtime::realtime::set_current_thread_fifo(prio) {
//!     Ok(()) => {}
//!     Err(e) => eprintln!("running without real-time priority: {e}"),
//! }
//! ```

/// Priorities used by the suite (Linux `SCHED_FIFO` range 1..=99; the kernel's own
/// threaded interrupts run at 50, so the suite's threads sit above them).
///
/// Every thread of the suite runs at ONE priority, on purpose. The in-process queues
/// (crossbeam channels) are lock-free: a reader that finds a slot claimed but not yet written
/// spins with `sched_yield` until the writer finishes. Under `SCHED_FIFO` a higher-priority
/// reader that preempted a lower-priority writer on the same core then spins forever (the
/// writer never runs again: priority inversion); this froze an arm thread at 100 % of a core
/// in realtime runs with the arms at 70 and the coordinators at 60. Threads of equal FIFO
/// priority never preempt each other, and a yielding one hands the core to them.
pub mod priority {
    const SUITE: i32 = 70;
    /// The simulated world's stepping thread (it clocks everyone).
    pub const SIM: i32 = SUITE;
    /// Arm loops (sensor -> joint reference, the critical path).
    pub const CONTROL: i32 = SUITE;
    /// Base coordinators and other per-step nodes.
    pub const COORDINATION: i32 = SUITE;
    /// The DDS event loop and the container's pump (every sample between processes).
    pub const DDS: i32 = SUITE;
}

/// Why a real-time priority could not be set.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum RealtimeError {
    #[error("SCHED_FIFO priority {priority} outside the allowed range {min}..={max}")]
    Range { priority: i32, min: i32, max: i32 },
    #[error("SCHED_FIFO priority {priority} refused by the kernel: {reason} (needs root, CAP_SYS_NICE or an RLIMIT_RTPRIO of at least {priority})")]
    Refused { priority: i32, reason: String },
    #[error("real-time scheduling is only implemented on Linux")]
    Unsupported,
}

/// Puts the calling thread on `SCHED_FIFO` at `priority`.
#[cfg(target_os = "linux")]
pub fn set_current_thread_fifo(priority: i32) -> Result<(), RealtimeError> {
    // SAFETY: plain libc calls on the current thread with a fully initialised argument.
    let (min, max) = unsafe {
        (
            libc::sched_get_priority_min(libc::SCHED_FIFO),
            libc::sched_get_priority_max(libc::SCHED_FIFO),
        )
    };
    if priority < min || priority > max {
        return Err(RealtimeError::Range { priority, min, max });
    }
    let param = libc::sched_param {
        sched_priority: priority,
    };
    // SAFETY: pthread_self() is always valid for the calling thread; param outlives the call.
    let rc = unsafe { libc::pthread_setschedparam(libc::pthread_self(), libc::SCHED_FIFO, &param) };
    if rc == 0 {
        Ok(())
    } else {
        Err(RealtimeError::Refused {
            priority,
            reason: std::io::Error::from_raw_os_error(rc).to_string(),
        })
    }
}

#[cfg(not(target_os = "linux"))]
pub fn set_current_thread_fifo(_priority: i32) -> Result<(), RealtimeError> {
    Err(RealtimeError::Unsupported)
}

/// Puts the calling thread on `SCHED_BATCH` (no privilege needed): a thread woken by a message
/// then no longer preempts the thread that sent it. For lockstep, where throughput counts and
/// latency does not: the sender (the sim publishing a step's outputs, a node publishing to
/// several others) hands everything over before the receivers run, so each receiver finds all
/// of its inputs on one wake-up instead of being woken, run and put back to sleep once per
/// message on the sender's own core.
#[cfg(target_os = "linux")]
pub fn set_current_thread_batch() -> Result<(), RealtimeError> {
    let param = libc::sched_param { sched_priority: 0 };
    // SAFETY: pthread_self() is valid for the calling thread; param outlives the call.
    let rc =
        unsafe { libc::pthread_setschedparam(libc::pthread_self(), libc::SCHED_BATCH, &param) };
    if rc == 0 {
        Ok(())
    } else {
        Err(RealtimeError::Refused {
            priority: 0,
            reason: std::io::Error::from_raw_os_error(rc).to_string(),
        })
    }
}

#[cfg(not(target_os = "linux"))]
pub fn set_current_thread_batch() -> Result<(), RealtimeError> {
    Err(RealtimeError::Unsupported)
}

/// Is the calling thread on `SCHED_BATCH`?
#[cfg(target_os = "linux")]
pub fn current_thread_is_batch() -> bool {
    let mut policy = 0;
    let mut param = libc::sched_param { sched_priority: 0 };
    // SAFETY: valid out-pointers for the calling thread.
    let rc = unsafe { libc::pthread_getschedparam(libc::pthread_self(), &mut policy, &mut param) };
    rc == 0 && policy == libc::SCHED_BATCH
}

#[cfg(not(target_os = "linux"))]
pub fn current_thread_is_batch() -> bool {
    false
}

/// The calling thread's policy and priority: `Some(priority)` under `SCHED_FIFO`, `None`
/// otherwise.
#[cfg(target_os = "linux")]
pub fn current_thread_fifo_priority() -> Option<i32> {
    let mut policy = 0;
    let mut param = libc::sched_param { sched_priority: 0 };
    // SAFETY: valid out-pointers for the calling thread.
    let rc = unsafe { libc::pthread_getschedparam(libc::pthread_self(), &mut policy, &mut param) };
    (rc == 0 && policy == libc::SCHED_FIFO).then_some(param.sched_priority)
}

#[cfg(not(target_os = "linux"))]
pub fn current_thread_fifo_priority() -> Option<i32> {
    None
}

/// Tries `SCHED_FIFO` at `priority` for the calling thread; on refusal logs one warning on
/// `logger` naming the reason and carries on at normal priority. Returns whether the
/// thread now runs at the real-time priority.
pub fn try_realtime(logger: &crate::Logger, priority: i32) -> bool {
    match set_current_thread_fifo(priority) {
        Ok(()) => {
            crate::log_info!(logger, "running at SCHED_FIFO priority {priority}");
            true
        }
        Err(e) => {
            crate::log_warn!(logger, "running at normal priority: {e}");
            false
        }
    }
}

/// Environment variable with a node binary's real-time policy (`auto`, `off`, `always`), the
/// `--rt` of `coop_container` for the one-process-per-node shape.
pub const ENV_RT: &str = "COOP_RT";

/// The real-time policy of a node binary (the process shape), as `coop_container --rt`: with
/// `COOP_RT` unset or `auto`, when the node's `mode` parameter is `realtime`, the calling thread
/// (the node's loop) goes to `SCHED_FIFO` at `priority`, and so do the DDS threads of the process
/// (rustdds event loop, pump) at [`priority::DDS`], since every message of this shape crosses
/// them; `always` does it whatever the mode, `off` never; `batch` as `auto`, and a lockstep
/// node's loop goes to `SCHED_BATCH` (see [`set_current_thread_batch`]: it helps on an idle
/// machine, it hurts beside other CPU load). A refusal is logged once with the
/// kernel's reason and the node runs at normal priority. Call it on the node's loop thread,
/// after the node and its topics exist. Returns whether the loop thread is now real-time.
pub fn apply_for_binary(node: &crate::NodeHandle, priority: i32) -> bool {
    let policy = std::env::var(ENV_RT).unwrap_or_default();
    let wanted = match policy.trim() {
        "off" => false,
        "always" => true,
        "" | "auto" | "batch" => matches!(
            node.params().get("mode"),
            Some(crate::params::ParamValue::String(m)) if m == "realtime"
        ),
        other => {
            crate::log_warn!(
                node.logger(),
                "{ENV_RT}={other}: expected auto, off, always or batch; using auto"
            );
            matches!(
                node.params().get("mode"),
                Some(crate::params::ParamValue::String(m)) if m == "realtime"
            )
        }
    };
    let lockstep = matches!(
        node.params().get("mode"),
        Some(crate::params::ParamValue::String(m)) if m == "lockstep"
    );
    if !wanted {
        if lockstep && policy.trim() == "batch" {
            if let Err(e) = set_current_thread_batch() {
                crate::log_warn!(node.logger(), "SCHED_BATCH refused: {e}");
            }
        }
        return false;
    }
    if !try_realtime(node.logger(), priority) {
        return false;
    }
    match set_dds_threads_fifo(priority::DDS) {
        Ok(n) => crate::log_info!(
            node.logger(),
            "{n} DDS threads at SCHED_FIFO priority {}",
            priority::DDS
        ),
        Err(e) => crate::log_warn!(node.logger(), "DDS threads at normal priority: {e}"),
    }
    true
}

/// Puts the DDS plumbing threads of this process on `SCHED_FIFO` at `priority`: the
/// rustdds participant event loop (`RustDDS Partici...`, which moves every sample between
/// sockets and readers/writers) and the container's pump (`coop_dds_pump`). On the 1 kHz path
/// a message between two processes crosses both; at normal priority they queue behind any
/// other load of the machine. Returns how many threads were changed; the first refusal ends
/// the attempt with its reason.
#[cfg(target_os = "linux")]
pub fn set_dds_threads_fifo(priority: i32) -> Result<usize, RealtimeError> {
    let mut n = 0;
    let dir = std::fs::read_dir("/proc/self/task").map_err(|e| RealtimeError::Refused {
        priority,
        reason: format!("/proc/self/task: {e}"),
    })?;
    for e in dir.flatten() {
        let Some(tid) = e.file_name().to_str().and_then(|t| t.parse::<i32>().ok()) else {
            continue;
        };
        let comm = std::fs::read_to_string(e.path().join("comm")).unwrap_or_default();
        let comm = comm.trim_end();
        if !(comm.starts_with("RustDDS Partici") || comm == "coop_dds_pump") {
            continue;
        }
        let param = libc::sched_param {
            sched_priority: priority,
        };
        // SAFETY: a thread id of this process read from /proc; param outlives the call.
        let rc = unsafe { libc::sched_setscheduler(tid, libc::SCHED_FIFO, &param) };
        if rc != 0 {
            return Err(RealtimeError::Refused {
                priority,
                reason: std::io::Error::last_os_error().to_string(),
            });
        }
        n += 1;
    }
    Ok(n)
}

#[cfg(not(target_os = "linux"))]
pub fn set_dds_threads_fifo(_priority: i32) -> Result<usize, RealtimeError> {
    Err(RealtimeError::Unsupported)
}

/// Locks the process's current and future pages in RAM (`mlockall`), so the 1 kHz path
/// never takes a page fault to disk. Same permission rules as [`set_current_thread_fifo`].
#[cfg(target_os = "linux")]
pub fn lock_memory() -> Result<(), RealtimeError> {
    // SAFETY: flags only.
    let rc = unsafe { libc::mlockall(libc::MCL_CURRENT | libc::MCL_FUTURE) };
    if rc == 0 {
        Ok(())
    } else {
        Err(RealtimeError::Refused {
            priority: 0,
            reason: format!("mlockall: {}", std::io::Error::last_os_error()),
        })
    }
}

#[cfg(not(target_os = "linux"))]
pub fn lock_memory() -> Result<(), RealtimeError> {
    Err(RealtimeError::Unsupported)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn out_of_range_priority_is_refused_with_the_range() {
        let e = std::thread::spawn(|| set_current_thread_fifo(1000))
            .join()
            .unwrap()
            .unwrap_err();
        assert!(
            matches!(
                e,
                RealtimeError::Range {
                    priority: 1000,
                    min: 1,
                    max: 99
                }
            ),
            "{e}"
        );
    }

    #[test]
    fn batch_policy_needs_no_privilege() {
        let (r, batch) = std::thread::spawn(|| {
            let r = set_current_thread_batch();
            (r, current_thread_is_batch())
        })
        .join()
        .unwrap();
        assert_eq!(r, Ok(()));
        assert!(batch);
        assert!(!current_thread_is_batch() || current_thread_fifo_priority().is_none());
    }

    #[test]
    fn fifo_is_set_or_refused_with_a_reason() {
        // On a fresh thread, so the test runner's threads keep their policy.
        let (r, now) = std::thread::spawn(|| {
            let r = set_current_thread_fifo(priority::CONTROL);
            (r, current_thread_fifo_priority())
        })
        .join()
        .unwrap();
        match r {
            Ok(()) => assert_eq!(now, Some(priority::CONTROL)),
            Err(RealtimeError::Refused { reason, .. }) => {
                assert!(!reason.is_empty());
                assert_eq!(now, None, "a refused request leaves the normal policy");
            }
            Err(e) => panic!("unexpected: {e}"),
        }
    }
}
