//! A participant's DDS threads survive an interrupted wait (third_party/rustdds/PATCHED.md, twelfth
//! change). `epoll_wait` fails with EINTR when the waiting thread handles a signal, and also, with no
//! handler at all, when the process is stopped and continued (SIGSTOP or a shell's Ctrl-Z, then SIGCONT:
//! signal(7), "Interruption of system calls and library functions by stop signals"). rustdds 0.15.1's
//! event loop and discovery thread ended on that error: found when an arm process stalled for 50 ms by
//! SIGSTOP came back deaf (both threads gone from /proc, no sample in or out) and the team was stopped
//! for its silence.
//! Here the test process handles SIGUSR1 (a no-op, without SA_RESTART) and sends it to each of its own
//! threads several times, then checks that every participant still has its two DDS threads, that a
//! sample written after the signals arrives, and that a participant created after them is discovered.
//! Two participants on loopback, rustdds directly (no ROS layer). ROS_DOMAIN_ID 86 (fixed, this test
//! only).

#[path = "rustdds_direct/mod.rs"]
mod rustdds_direct;

use std::time::{Duration, Instant};

use ros2_client::dds::rustdds::no_key::{DataReaderCdr, DataWriterCdr};
use rustdds_direct::{participant, reader, reliable, topic, writer, Sample};

const DOMAIN: u16 = 86;
const TOPIC: &str = "coop_test_signals";

/// Writes `n` until `reader` has a sample numbered `n` (a loaded machine: up to `within`).
fn arrives(
    writer: &DataWriterCdr<Sample>,
    reader: &mut DataReaderCdr<Sample>,
    n: i32,
    within: Duration,
) -> bool {
    let t0 = Instant::now();
    while t0.elapsed() < within {
        writer.write(Sample { n }, None).unwrap();
        std::thread::sleep(Duration::from_millis(20));
        while let Ok(Some(s)) = reader.take_next_sample() {
            if s.into_value().n == n {
                return true;
            }
        }
    }
    false
}

/// The names of this process's threads that rustdds started ("RustDDS Participant N event loop" and
/// "RustDDS discovery thread", cut to the kernel's 15 characters).
fn dds_threads() -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir("/proc/self/task")
        .unwrap()
        .filter_map(|t| std::fs::read_to_string(t.ok()?.path().join("comm")).ok())
        .map(|c| c.trim().to_string())
        .filter(|c| c.starts_with("RustDDS"))
        .collect();
    names.sort();
    names
}

extern "C" fn ignore(_: libc::c_int) {}

/// Sends SIGUSR1 (handled by a no-op, no SA_RESTART: every blocked `epoll_wait` fails with EINTR) to each
/// thread of this process.
fn interrupt_every_thread() {
    let pid = std::process::id() as libc::pid_t;
    for t in std::fs::read_dir("/proc/self/task").unwrap() {
        let tid: libc::pid_t = t.unwrap().file_name().to_str().unwrap().parse().unwrap();
        // SAFETY: tgkill with this process's id and one of its thread ids; SIGUSR1 is handled
        unsafe { libc::syscall(libc::SYS_tgkill, pid, tid, libc::SIGUSR1) };
    }
}

#[test]
fn dds_threads_survive_interrupted_waits() {
    // SAFETY: installs a handler that does nothing, before any thread of this test waits on a signal
    unsafe {
        let mut sa: libc::sigaction = std::mem::zeroed();
        sa.sa_sigaction = ignore as *const () as usize;
        sa.sa_flags = 0;
        libc::sigemptyset(&mut sa.sa_mask);
        assert_eq!(libc::sigaction(libc::SIGUSR1, &sa, std::ptr::null_mut()), 0);
    }
    let qos = reliable();
    let (a, b) = (participant(DOMAIN), participant(DOMAIN));
    let w = writer(&a, &topic(&a, TOPIC, &qos), &qos);
    let mut r = reader(&b, &topic(&b, TOPIC, &qos), &qos);
    assert!(
        arrives(&w, &mut r, -1, Duration::from_secs(60)),
        "B's reader did not match A's writer within 60 s"
    );
    let threads = dds_threads();
    assert_eq!(
        threads.len(),
        4,
        "two DDS threads per participant: {threads:?}"
    );

    // the DDS threads wait in epoll_wait nearly all the time (a few samples, then idle): each round
    // interrupts them there
    for _ in 0..5 {
        interrupt_every_thread();
        std::thread::sleep(Duration::from_millis(50));
    }

    assert_eq!(
        dds_threads(),
        threads,
        "every participant's event loop and discovery thread still run after EINTR"
    );
    assert!(
        arrives(&w, &mut r, 1, Duration::from_secs(30)),
        "a sample written after the signals reached B"
    );
    // discovery still works: a participant created now is found by A and matches its writer
    let c = participant(DOMAIN);
    let mut rc = reader(&c, &topic(&c, TOPIC, &qos), &qos);
    assert!(
        arrives(&w, &mut rc, 2, Duration::from_secs(60)),
        "a participant created after the signals was discovered and matched"
    );
}
