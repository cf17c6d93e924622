//! Node logging: to /rosout (rcl_interfaces/msg/Log) and to stderr in rclcpp's format
//! `[LEVEL] [sec.nanosec] [logger]: message`, with a minimum level and a rate-limited
//! variant. Use the macros: `log_info!(node.logger(), "x = {}", x)`,
//! `log_throttle!(node.logger(), LogLevel::Warn, Duration::from_secs(1), "late")`.

use std::io::Write;
use std::sync::atomic::{AtomicI64, AtomicU64, AtomicU8, AtomicUsize, Ordering};
use std::sync::Arc;
use std::time::Duration;

use ros2_client::rosout::{NodeLoggingHandle, RosoutRaw};

use crate::args::LogLevel;
use crate::clock::{to_sec_nanosec, Clock};

struct Inner {
    name: String,
    level: AtomicU8,
    rosout: Option<NodeLoggingHandle>,
    stderr: bool,
    clock: Clock,
    emitted: AtomicU64,
    /// The state of each `log_throttle!` call site for this logger, by [`ThrottleSite`] index.
    throttle: Box<[AtomicI64]>,
}

/// A node's logger (cheap to clone, usable from any thread).
#[derive(Clone)]
pub struct Logger {
    inner: Arc<Inner>,
}

fn to_rc(l: LogLevel) -> ros2_client::ros2::LogLevel {
    use ros2_client::ros2::LogLevel as R;
    match l {
        LogLevel::Debug => R::Debug,
        LogLevel::Info => R::Info,
        LogLevel::Warn => R::Warn,
        LogLevel::Error => R::Error,
        LogLevel::Fatal => R::Fatal,
    }
}

impl Logger {
    pub(crate) fn new(
        name: String,
        level: LogLevel,
        rosout: Option<NodeLoggingHandle>,
        stderr: bool,
        clock: Clock,
    ) -> Logger {
        Logger {
            inner: Arc::new(Inner {
                name,
                level: AtomicU8::new(level as u8),
                rosout,
                stderr,
                clock,
                emitted: AtomicU64::new(0),
                throttle: (0..THROTTLE_SITES)
                    .map(|_| AtomicI64::new(THROTTLE_INIT))
                    .collect(),
            }),
        }
    }

    /// Logger name (`ns.node`).
    pub fn name(&self) -> &str {
        &self.inner.name
    }

    pub fn level(&self) -> LogLevel {
        LogLevel::from_u8(self.inner.level.load(Ordering::Relaxed))
    }

    pub fn set_level(&self, l: LogLevel) {
        self.inner.level.store(l as u8, Ordering::Relaxed);
    }

    /// Records emitted so far (after level filtering and throttling).
    pub fn emitted(&self) -> u64 {
        self.inner.emitted.load(Ordering::Relaxed)
    }

    pub fn enabled(&self, l: LogLevel) -> bool {
        l as u8 >= self.inner.level.load(Ordering::Relaxed)
    }

    /// Logs a message (the macros fill in file and line).
    pub fn log(&self, level: LogLevel, file: &str, line: u32, msg: &str) {
        if !self.enabled(level) {
            return;
        }
        let now = self.inner.clock.now_nanos();
        self.inner.emitted.fetch_add(1, Ordering::Relaxed);
        if self.inner.stderr {
            let (s, ns) = to_sec_nanosec(now);
            let _ = writeln!(
                std::io::stderr().lock(),
                "[{}] [{}.{:09}] [{}]: {}",
                level.as_str(),
                s,
                ns,
                self.inner.name,
                msg
            );
        }
        if let Some(h) = &self.inner.rosout {
            h.rosout_raw(
                ros2_client::builtin_interfaces::Time::from_nanos(now),
                to_rc(level),
                &self.inner.name,
                msg,
                file,
                "",
                line,
            );
        }
    }

    /// Logs at most once per `period` for the call site whose state is `last` (the
    /// `log_throttle!` macro keeps one per call site and logger). Uses the node's clock, as rclcpp.
    pub fn log_throttle(
        &self,
        level: LogLevel,
        period: Duration,
        last: &AtomicI64,
        file: &str,
        line: u32,
        msg: impl FnOnce() -> String,
    ) {
        let now = self.inner.clock.now_nanos();
        self.log_throttle_at(now, level, period, last, file, line, msg);
    }

    /// As [`Logger::log_throttle`], on the wall clock (monotonic): for what a node reports while it
    /// waits, when sim time stands still (a lockstep node waiting for an input stops the clock, and a
    /// sim-time throttle would never let the report through again). `log_throttle_wall!`.
    pub fn log_throttle_wall(
        &self,
        level: LogLevel,
        period: Duration,
        last: &AtomicI64,
        file: &str,
        line: u32,
        msg: impl FnOnce() -> String,
    ) {
        static ORIGIN: std::sync::OnceLock<std::time::Instant> = std::sync::OnceLock::new();
        let now = ORIGIN
            .get_or_init(std::time::Instant::now)
            .elapsed()
            .as_nanos() as i64;
        self.log_throttle_at(now, level, period, last, file, line, msg);
    }

    #[allow(clippy::too_many_arguments)]
    fn log_throttle_at(
        &self,
        now: i64,
        level: LogLevel,
        period: Duration,
        last: &AtomicI64,
        file: &str,
        line: u32,
        msg: impl FnOnce() -> String,
    ) {
        if !self.enabled(level) {
            return;
        }
        let prev = last.load(Ordering::Relaxed);
        let due = prev == i64::MIN || now.saturating_sub(prev) >= period.as_nanos() as i64;
        if due
            && last
                .compare_exchange(prev, now, Ordering::AcqRel, Ordering::Relaxed)
                .is_ok()
        {
            self.log(level, file, line, &msg());
        }
    }
}

/// State of one `log_throttle!` call site.
pub const THROTTLE_INIT: i64 = i64::MIN;

/// Call sites of `log_throttle!` / `log_throttle_wall!` with a state of their own in every logger
/// (the workspace has about a dozen); later ones share one state per call site among the loggers.
pub const THROTTLE_SITES: usize = 64;

/// Call-site indices handed out so far.
static SITES: AtomicUsize = AtomicUsize::new(0);

/// One `log_throttle!` call site (a `static` of the macro). Its state is kept per logger, so that the
/// nodes of one container do not throttle each other: with one state per call site, as rclcpp's THROTTLE
/// macros keep, one arm's warning hid its partner's for the period.
pub struct ThrottleSite {
    index: AtomicUsize,
    shared: AtomicI64,
}

impl ThrottleSite {
    #[allow(clippy::new_without_default)]
    pub const fn new() -> ThrottleSite {
        ThrottleSite {
            index: AtomicUsize::new(usize::MAX),
            shared: AtomicI64::new(THROTTLE_INIT),
        }
    }

    /// This call site's state in `logger` (the shared state once [`THROTTLE_SITES`] are handed out).
    pub fn state<'a>(&'a self, logger: &'a Logger) -> &'a AtomicI64 {
        let mut i = self.index.load(Ordering::Relaxed);
        if i == usize::MAX {
            let mine = SITES.fetch_add(1, Ordering::Relaxed);
            i = match self.index.compare_exchange(
                usize::MAX,
                mine,
                Ordering::AcqRel,
                Ordering::Acquire,
            ) {
                Ok(_) => mine,
                Err(theirs) => theirs, // another thread named the site first
            };
        }
        logger.inner.throttle.get(i).unwrap_or(&self.shared)
    }
}

#[macro_export]
macro_rules! log_at {
    ($logger:expr, $lvl:expr, $($arg:tt)+) => {{
        let l: &$crate::Logger = &$logger;
        if l.enabled($lvl) {
            l.log($lvl, file!(), line!(), &format!($($arg)+));
        }
    }};
}
#[macro_export]
macro_rules! log_debug { ($logger:expr, $($arg:tt)+) => { $crate::log_at!($logger, $crate::LogLevel::Debug, $($arg)+) }; }
#[macro_export]
macro_rules! log_info { ($logger:expr, $($arg:tt)+) => { $crate::log_at!($logger, $crate::LogLevel::Info, $($arg)+) }; }
#[macro_export]
macro_rules! log_warn { ($logger:expr, $($arg:tt)+) => { $crate::log_at!($logger, $crate::LogLevel::Warn, $($arg)+) }; }
#[macro_export]
macro_rules! log_error { ($logger:expr, $($arg:tt)+) => { $crate::log_at!($logger, $crate::LogLevel::Error, $($arg)+) }; }
#[macro_export]
macro_rules! log_fatal { ($logger:expr, $($arg:tt)+) => { $crate::log_at!($logger, $crate::LogLevel::Fatal, $($arg)+) }; }

/// `log_throttle!(logger, level, period, "fmt", args...)`: at most once per period per
/// call site and logger ([`logging::ThrottleSite`](crate::logging::ThrottleSite)).
#[macro_export]
macro_rules! log_throttle {
    ($logger:expr, $lvl:expr, $period:expr, $($arg:tt)+) => {{
        static SITE: $crate::logging::ThrottleSite = $crate::logging::ThrottleSite::new();
        let l: &$crate::Logger = &$logger;
        l.log_throttle($lvl, $period, SITE.state(l), file!(), line!(), || format!($($arg)+));
    }};
}

/// As `log_throttle!`, throttled on the wall clock ([`Logger::log_throttle_wall`]).
#[macro_export]
macro_rules! log_throttle_wall {
    ($logger:expr, $lvl:expr, $period:expr, $($arg:tt)+) => {{
        static SITE: $crate::logging::ThrottleSite = $crate::logging::ThrottleSite::new();
        let l: &$crate::Logger = &$logger;
        l.log_throttle_wall($lvl, $period, SITE.state(l), file!(), line!(), || format!($($arg)+));
    }};
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::clock::SimTime;
    use crate::params::{ParamStore, ParamValue};

    fn logger() -> (Logger, Arc<ParamStore>, Arc<SimTime>) {
        let store = Arc::new(ParamStore::build("/n", &["n"], vec![], None, &[], &[]).unwrap());
        let sim = Arc::new(SimTime::default());
        let clock = Clock {
            use_sim: store.cell::<bool>("use_sim_time").unwrap(),
            sim: Arc::clone(&sim),
        };
        (
            Logger::new("n".into(), LogLevel::Info, None, false, clock),
            store,
            sim,
        )
    }

    #[test]
    fn levels_filter() {
        let (l, _, _) = logger();
        crate::log_debug!(l, "hidden {}", 1);
        crate::log_info!(l, "shown");
        crate::log_error!(l, "shown");
        assert_eq!(l.emitted(), 2);
        l.set_level(LogLevel::Error);
        crate::log_warn!(l, "hidden");
        assert_eq!(l.emitted(), 2);
        assert_eq!(l.level(), LogLevel::Error);
    }

    #[test]
    fn throttle_once_per_period_per_call_site_on_the_node_clock() {
        let (l, store, sim) = logger();
        store
            .set("use_sim_time", ParamValue::Boolean(true))
            .unwrap();
        sim.set(1_000_000_000);
        let site = |l: &Logger| {
            crate::log_throttle!(l, LogLevel::Info, Duration::from_millis(100), "tick");
        };
        for _ in 0..50 {
            site(&l);
        }
        assert_eq!(l.emitted(), 1);
        sim.set(1_050_000_000);
        site(&l);
        assert_eq!(l.emitted(), 1, "50 ms later: still throttled");
        sim.set(1_100_000_000);
        site(&l);
        site(&l);
        assert_eq!(l.emitted(), 2, "100 ms later: once more");
        // Another call site has its own state.
        crate::log_throttle!(l, LogLevel::Info, Duration::from_millis(100), "other");
        assert_eq!(l.emitted(), 3);
    }

    #[test]
    fn two_loggers_at_one_call_site_do_not_throttle_each_other() {
        // two nodes of one container (two arms) warning from the same line
        let ((a, _, _), (b, _, _)) = (logger(), logger());
        let site = |l: &Logger| {
            crate::log_throttle_wall!(l, LogLevel::Warn, Duration::from_secs(60), "silent");
        };
        site(&a);
        site(&b);
        site(&a);
        site(&b);
        assert_eq!(
            (a.emitted(), b.emitted()),
            (1, 1),
            "each logger once per period"
        );
    }
}
