//! A child process of a test (a node binary, a launch script, a Python peer): started in a process
//! group of its own, stopped group-wide when dropped, its log kept for the failure messages.

use std::ffi::OsStr;
use std::fs::File;
use std::io::{BufRead, BufReader, Read};
use std::os::unix::process::CommandExt;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, ExitStatus, Stdio};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use crate::{ros_env, workspace_root};

/// Where a child's stdout goes.
enum Stdout {
    Null,
    /// Read whole in the background, for [`Proc::stdout_text`].
    Collect,
    /// Into the log, beside stderr.
    Log,
}

/// Where a child's stderr goes.
enum Log {
    /// Collected line by line in the background, for [`Proc::log`].
    Collect,
    /// Into this file (created afresh), for [`Proc::log`].
    File(PathBuf),
    /// The command's stdio as its caller set it: no log kept here.
    AsSet,
}

/// A [`Proc`] to start: [`Proc::builder`] or [`Proc::node`], then options, then [`Spawn::spawn`].
pub struct Spawn {
    cmd: Command,
    what: String,
    stdout: Stdout,
    log: Log,
    grace: Option<Duration>,
}

impl Spawn {
    /// The name the failure messages give the child (default: the program's path).
    pub fn what(mut self, what: impl Into<String>) -> Spawn {
        self.what = what.into();
        self
    }

    /// Keep stdout apart from the log, whole, for [`Proc::stdout_text`] (default: to /dev/null).
    pub fn collect_stdout(mut self) -> Spawn {
        self.stdout = Stdout::Collect;
        self
    }

    /// Stdout into the log too (default: to /dev/null).
    pub fn stdout_to_log(mut self) -> Spawn {
        self.stdout = Stdout::Log;
        self
    }

    /// The log (stderr) into `path`, created afresh, instead of memory.
    pub fn log_file(mut self, path: impl AsRef<Path>) -> Spawn {
        self.log = Log::File(path.as_ref().to_path_buf());
        self
    }

    /// Stdin, stdout and stderr as the command already has them (no log kept).
    pub fn stdio_as_set(mut self) -> Spawn {
        self.log = Log::AsSet;
        self
    }

    /// Stop the child with SIGINT to its group first, SIGKILL to the group after `grace` (default:
    /// SIGKILL at once).
    pub fn interrupt_first(mut self, grace: Duration) -> Spawn {
        self.grace = Some(grace);
        self
    }

    /// Starts the child (stdin from /dev/null unless [`Spawn::stdio_as_set`]); fails naming it.
    pub fn spawn(mut self) -> Proc {
        self.cmd.process_group(0);
        let text = Arc::new(Collected::default());
        let mut log_file = None;
        match &self.log {
            Log::AsSet => {}
            Log::Collect => {
                self.cmd.stdin(Stdio::null()).stderr(Stdio::piped());
            }
            Log::File(p) => {
                let f = File::create(p)
                    .unwrap_or_else(|e| panic!("cannot create the log {}: {e}", p.display()));
                if let Stdout::Log = self.stdout {
                    self.cmd.stdout(f.try_clone().expect("log file handle"));
                }
                self.cmd.stdin(Stdio::null()).stderr(f);
                log_file = Some(p.clone());
            }
        }
        match (&self.stdout, &self.log) {
            (_, Log::AsSet) => {}
            (Stdout::Null, _) => {
                self.cmd.stdout(Stdio::null());
            }
            (Stdout::Collect, _) | (Stdout::Log, Log::Collect) => {
                self.cmd.stdout(Stdio::piped());
            }
            (Stdout::Log, Log::File(_)) => {}
        }
        let mut child = self
            .cmd
            .spawn()
            .unwrap_or_else(|e| panic!("cannot start {}: {e}", self.what));
        let err = child.stderr.take();
        let out = child.stdout.take();
        let out_to_log = matches!(self.stdout, Stdout::Log);
        let pipes = usize::from(err.is_some()) + usize::from(out.is_some() && out_to_log);
        text.open.store(pipes, Ordering::SeqCst);
        if let Some(err) = err {
            collect_lines(err, Arc::clone(&text));
        }
        let mut stdout = None;
        if let Some(mut out) = out {
            if out_to_log {
                collect_lines(out, Arc::clone(&text));
            } else {
                stdout = Some(std::thread::spawn(move || {
                    let mut s = Vec::new();
                    let _ = out.read_to_end(&mut s);
                    String::from_utf8_lossy(&s).into_owned()
                }));
            }
        }
        Proc {
            child,
            what: self.what,
            text,
            log_file,
            stdout,
            grace: self.grace,
        }
    }
}

/// The log collected from the child's pipes.
#[derive(Default)]
struct Collected {
    text: Mutex<String>,
    /// Pipes not yet at their end.
    open: AtomicUsize,
}

fn collect_lines(pipe: impl Read + Send + 'static, log: Arc<Collected>) {
    std::thread::spawn(move || {
        let mut r = BufReader::new(pipe);
        let mut line = Vec::new();
        while r.read_until(b'\n', &mut line).is_ok_and(|n| n > 0) {
            let mut s = log.text.lock().unwrap();
            s.push_str(String::from_utf8_lossy(&line).trim_end_matches('\n'));
            s.push('\n');
            line.clear();
        }
        log.open.fetch_sub(1, Ordering::SeqCst);
    });
}

/// A running child: in a process group of its own, stopped group-wide (SIGKILL, or SIGINT first with
/// [`Spawn::interrupt_first`]) when dropped while it runs; its stderr kept as its log.
///
/// ```
/// use std::process::Command;
/// use std::time::Duration;
/// use coop_test_support::Proc;
///
/// let mut cmd = Command::new("sh");
/// cmd.args(["-c", "echo 42; echo started >&2; sleep 30"]);
/// let mut p = Proc::builder(cmd).what("a sleeper").collect_stdout().spawn();
/// assert!(p.wait_for_log("started", Duration::from_secs(10)));
/// assert!(p.alive());
/// p.stop();
/// assert!(!p.alive());
/// assert_eq!(p.stdout_text(), "42\n");
///
/// let mut cmd = Command::new("sh");
/// cmd.args(["-c", "echo done >&2; exit 3"]);
/// let mut p = Proc::spawn(cmd);
/// assert_eq!(p.wait(Duration::from_secs(10)).code(), Some(3));
/// assert_eq!(p.log(), "done\n");
/// ```
pub struct Proc {
    /// The child (its pid is the process group's id).
    pub child: Child,
    what: String,
    text: Arc<Collected>,
    log_file: Option<PathBuf>,
    stdout: Option<JoinHandle<String>>,
    grace: Option<Duration>,
}

impl Proc {
    /// `cmd` to start with options: stdout to /dev/null, stderr collected as the log, SIGKILL to
    /// stop.
    pub fn builder(cmd: Command) -> Spawn {
        let what = cmd.get_program().to_string_lossy().into_owned();
        Spawn {
            cmd,
            what,
            stdout: Stdout::Null,
            log: Log::Collect,
            grace: None,
        }
    }

    /// Starts `cmd` with the defaults of [`Proc::builder`].
    pub fn spawn(cmd: Command) -> Proc {
        Proc::builder(cmd).spawn()
    }

    /// A node binary `bin` with `args` on ROS domain `domain` ([`ros_env`](crate::ros_env)), run in
    /// the workspace root (so that `params/...` resolves), to start with options.
    pub fn node(bin: impl AsRef<OsStr>, domain: u16, args: &[&str]) -> Spawn {
        let mut cmd = Command::new(bin.as_ref());
        ros_env(&mut cmd, domain);
        cmd.current_dir(workspace_root()).args(args);
        let name = Path::new(bin.as_ref())
            .file_name()
            .unwrap_or(bin.as_ref())
            .to_string_lossy()
            .into_owned();
        Proc::builder(cmd).what(format!("{name} (domain {domain})"))
    }

    /// The name the failure messages use.
    pub fn what(&self) -> &str {
        &self.what
    }

    /// Whether the child still runs.
    pub fn alive(&mut self) -> bool {
        matches!(self.child.try_wait(), Ok(None))
    }

    /// Sends `sig` (as `kill` takes it: "-TERM", "-INT", ...) to the child alone; fails unless `kill`
    /// succeeds.
    pub fn signal(&self, sig: &str) {
        let st = Command::new("kill")
            .args([sig, &self.child.id().to_string()])
            .status()
            .expect("kill");
        assert!(st.success(), "kill {sig} {} failed", self.what);
    }

    /// Sends `sig` to the child's whole process group (quietly: it may be gone).
    pub fn signal_group(&self, sig: &str) {
        let _ = Command::new("kill")
            .args([sig, "--", &format!("-{}", self.child.id())])
            .stderr(Stdio::null())
            .status();
    }

    /// The log so far: the collected stderr (once the child has ended, after its pipes are drained:
    /// waiting up to 100 ms), or the log file's text; empty with [`Spawn::stdio_as_set`].
    pub fn log(&mut self) -> String {
        if let Some(f) = &self.log_file {
            return std::fs::read_to_string(f).unwrap_or_default();
        }
        if !self.alive() {
            let t0 = Instant::now();
            while self.text.open.load(Ordering::SeqCst) != 0
                && t0.elapsed() < Duration::from_millis(100)
            {
                std::thread::sleep(Duration::from_millis(2));
            }
        }
        self.text.text.lock().unwrap().clone()
    }

    /// Waits (bounded) until the log contains `needle`; false on timeout or when the child ends
    /// without it.
    pub fn wait_for_log(&mut self, needle: &str, timeout: Duration) -> bool {
        self.wait_for_logs(&[needle], timeout)
    }

    /// Waits (bounded) until the log contains every one of `needles`.
    pub fn wait_for_logs(&mut self, needles: &[&str], timeout: Duration) -> bool {
        let has_all = |s: &str| needles.iter().all(|n| s.contains(n));
        let t0 = Instant::now();
        loop {
            let ended = !self.alive();
            if has_all(&self.log()) {
                return true;
            }
            if ended || t0.elapsed() > timeout {
                return false;
            }
            std::thread::sleep(Duration::from_millis(20));
        }
    }

    /// Waits (bounded) for the child to end; on timeout stops it and returns None.
    pub fn wait_exit(&mut self, timeout: Duration) -> Option<ExitStatus> {
        let t0 = Instant::now();
        while t0.elapsed() < timeout {
            if let Ok(Some(st)) = self.child.try_wait() {
                return Some(st);
            }
            std::thread::sleep(Duration::from_millis(20));
        }
        self.stop();
        None
    }

    /// Waits (bounded) for the child to end; on timeout stops it and fails naming it.
    pub fn wait(&mut self, timeout: Duration) -> ExitStatus {
        self.wait_exit(timeout)
            .unwrap_or_else(|| panic!("{} did not finish within {timeout:?}", self.what))
    }

    /// Stops the child if it still runs (SIGKILL to its group, or SIGINT first and SIGKILL after the
    /// grace of [`Spawn::interrupt_first`]) and reaps it.
    pub fn stop(&mut self) {
        if !self.alive() {
            return;
        }
        if let Some(grace) = self.grace {
            self.signal_group("-INT");
            let t0 = Instant::now();
            while t0.elapsed() < grace && self.alive() {
                std::thread::sleep(Duration::from_millis(20));
            }
        }
        self.signal_group("-KILL");
        let _ = self.child.kill();
        let _ = self.child.wait();
    }

    /// All of stdout ([`Spawn::collect_stdout`]); waits for the child to close it.
    pub fn stdout_text(&mut self) -> String {
        self.stdout
            .take()
            .map(|h| h.join().unwrap())
            .unwrap_or_default()
    }
}

impl Drop for Proc {
    fn drop(&mut self) {
        self.stop();
    }
}
