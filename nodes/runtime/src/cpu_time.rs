//! CPU time of the calling process: every thread of it, live or ended (`CLOCK_PROCESS_CPUTIME_ID`,
//! nanosecond resolution). In the team shape the whole team is one process, so this is the team's CPU.

/// CPU seconds this process has used since it started (0 where the clock is unreadable).
///
/// ```
/// let a = coop_runtime::cpu_time::process_cpu_seconds();
/// let mut x = 0u64;
/// for i in 0..2_000_000u64 {
///     x = std::hint::black_box(x.wrapping_mul(31).wrapping_add(i));
/// }
/// assert!(coop_runtime::cpu_time::process_cpu_seconds() > a);
/// ```
pub fn process_cpu_seconds() -> f64 {
    let mut ts = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: clock_gettime writes one timespec into the valid, exclusively borrowed `ts`.
    let rc = unsafe { libc::clock_gettime(libc::CLOCK_PROCESS_CPUTIME_ID, &mut ts) };
    if rc != 0 {
        return 0.0;
    }
    ts.tv_sec as f64 + ts.tv_nsec as f64 * 1e-9
}
