//! Helpers of the system tests: the built node binaries, the team started by launch_scripts/team.sh in a
//! process group of its own (killed on timeout or drop), the run's summaries, the rclpy venv.

#![allow(dead_code)]

pub use coop_test_support::{logs_text, ros_env, venv_python, workspace_root, Proc};
use std::path::{Path, PathBuf};
use std::process::{Command, ExitStatus, Stdio};
use std::sync::Mutex;
use std::time::{Duration, Instant};

/// One team at a time under `cargo test` (threads of one process; each test still has its own ROS domain).
/// `launch_scripts/test.sh` runs the tests with cargo-nextest, each in its own process, where this lock holds
/// nothing: `.config/nextest.toml` schedules them instead.
pub static SERIAL: Mutex<()> = Mutex::new(());

pub const BINARIES: [&str; 6] = [
    "sim_bridge_node",
    "arm_node",
    "base_coordinator_node",
    "object_trajectory_node",
    "internal_wrench_node",
    "supervisor_node",
];

/// Directory holding all five node binaries: `$COOP_BIN_DIR`, else the profile directory of this test
/// binary (`<target>/<profile>/deps/..`), else `<target>/release`. Fails with what is missing.
pub fn bin_dir() -> PathBuf {
    let mut candidates = vec![];
    if let Some(d) = std::env::var_os("COOP_BIN_DIR") {
        candidates.push(PathBuf::from(d));
    }
    let exe = std::env::current_exe().expect("test exe");
    if let Some(profile) = exe.parent().and_then(Path::parent) {
        candidates.push(profile.to_path_buf());
        if let Some(target) = profile.parent() {
            candidates.push(target.join("release"));
        }
    }
    for c in &candidates {
        if BINARIES.iter().all(|b| c.join(b).is_file()) {
            return c.clone();
        }
    }
    panic!(
        "the node binaries {BINARIES:?} are not all built in any of {candidates:?}: run `cargo build --release --bins` (same CARGO_TARGET_DIR) first, or set COOP_BIN_DIR"
    );
}

/// A fresh log directory for one run.
pub fn log_dir(name: &str) -> PathBuf {
    coop_test_support::run_dir("coop_system", name)
}

/// How the suite stops a child still running at the end: SIGINT to its process group, SIGKILL after
/// this grace.
pub const GRACE: Duration = Duration::from_secs(3);

/// `cmd` started as `what`: its own process group, stderr into `log`, stopped with [`GRACE`].
pub fn logged(cmd: Command, what: &str, log: &Path) -> Proc {
    Proc::builder(cmd)
        .what(what)
        .log_file(log)
        .interrupt_first(GRACE)
        .spawn()
}

/// The sim bridge's parameters of the force-spike fault of the tests: +100 N along x on arm1's measured
/// force for 20 ms, 1 s after t_s (`fault_injection.wrench_spike`), and a 0.5 s hold before the run ends.
pub const WRENCH_SPIKE_ON_ARM1: [&str; 10] = [
    "-p",
    "fault_injection.wrench_spike.arm:=arm1",
    "-p",
    "fault_injection.wrench_spike.start:=1.0",
    "-p",
    "fault_injection.wrench_spike.duration:=0.02",
    "-p",
    "fault_injection.wrench_spike.force:=[100.0, 0.0, 0.0]",
    "-p",
    "fault_hold_time:=0.5",
];

/// launch_scripts/team.sh for `params` (relative to the workspace root).
pub fn team(params: &str, mode: &str, duration: f64, domain: u16, logs: &Path) -> Proc {
    team_with(params, mode, duration, domain, logs, &[], &[])
}

/// As [`team`], with extra environment variables for every node (e.g. `COOP_LINK_FAULTS`) and extra
/// team.sh options (e.g. `--record DIR`).
pub fn team_with(
    params: &str,
    mode: &str,
    duration: f64,
    domain: u16,
    logs: &Path,
    env: &[(&str, &str)],
    options: &[&str],
) -> Proc {
    let root = workspace_root();
    let mut cmd = Command::new("bash");
    cmd.current_dir(&root)
        .arg(root.join("launch_scripts/team.sh"))
        .args(["--params", params, "--mode", mode])
        .args(["--duration", &duration.to_string()])
        .arg("--log-dir")
        .arg(logs)
        .args(["--timeout", "240"])
        .args(options)
        .env("COOP_BIN_DIR", bin_dir())
        .envs(env.iter().copied());
    ros_env(&mut cmd, domain);
    logged(
        cmd,
        &format!("team.sh --params {params} (domain {domain})"),
        &logs.join("team.sh.log"),
    )
}

/// A realtime team as realtime runs by default, in one container, but for each of the `victims`, a
/// process of its own (`team.sh --shape team --apart VICTIM --keep-going`: its death stops the team
/// through the supervisor, not the launcher), so that a node can be killed alone; the supervisor's start gate
/// off and a 1 s hold after a fault stop (the tests are about the stop, not the gate, which has its own
/// test: a loaded CI machine may not reach 90 % on time).
pub struct ComposedTeam {
    pub proc: Proc,
    pub logs: PathBuf,
}

impl ComposedTeam {
    pub fn start(params: &str, domain: u16, logs: &Path, victims: &[&str]) -> ComposedTeam {
        let mut args = vec!["--shape", "team"];
        for v in victims {
            args.extend(["--apart", v]);
        }
        args.extend([
            "--keep-going",
            "--supervisor-param",
            "start_min_on_time_share:=0.0",
            "--",
            "-p",
            "fault_hold_time:=1.0",
        ]);
        let proc = team_with(params, "realtime", 30.0, domain, logs, &[], &args);
        ComposedTeam {
            proc,
            logs: logs.to_path_buf(),
        }
    }

    /// The container's log: every node but the victim, each line naming its node.
    pub fn log(&self) -> String {
        std::fs::read_to_string(self.logs.join("team.log")).unwrap_or_default()
    }

    /// Waits (at most 60 s) until the supervisor says RUNNING.
    pub fn wait_running(&mut self) {
        let t0 = Instant::now();
        while !self.log().contains("RUNNING: ") {
            assert!(
                t0.elapsed() < Duration::from_secs(60) && self.proc.alive(),
                "the team never ran\n{}",
                logs_text(&self.logs)
            );
            std::thread::sleep(Duration::from_millis(20));
        }
    }

    /// The PID of a process the launcher started (`LOG_DIR/NAME.pid`).
    pub fn pid(&self, name: &str) -> u32 {
        let f = self.logs.join(format!("{name}.pid"));
        std::fs::read_to_string(&f)
            .unwrap_or_else(|e| panic!("{}: {e}", f.display()))
            .trim()
            .parse()
            .unwrap()
    }
}

pub fn read_json(path: &Path) -> serde_json::Value {
    let t = std::fs::read_to_string(path)
        .unwrap_or_else(|e| panic!("cannot read {}: {e}", path.display()));
    serde_json::from_str(&t).unwrap_or_else(|e| panic!("{}: bad JSON: {e}", path.display()))
}

/// The object trace: (step, t, position, quaternion wxyz).
pub fn read_trace(path: &Path) -> Vec<(u64, f64, [f64; 3], [f64; 4])> {
    let t = std::fs::read_to_string(path)
        .unwrap_or_else(|e| panic!("cannot read {}: {e}", path.display()));
    t.lines()
        .skip(1)
        .map(|l| {
            let v: Vec<f64> = l.split(',').map(|x| x.parse().expect("number")).collect();
            (
                v[0] as u64,
                v[1],
                [v[2], v[3], v[4]],
                [v[5], v[6], v[7], v[8]],
            )
        })
        .collect()
}

/// Runs a team to completion and checks that team.sh (hence every node) exited 0.
pub fn run_team_ok(params: &str, mode: &str, duration: f64, domain: u16, logs: &Path) {
    let mut g = team(params, mode, duration, domain, logs);
    let status = g.wait(Duration::from_secs(300));
    assert!(
        status.success(),
        "team.sh {params} exited with {status}:\n{}",
        logs_text(logs)
    );
}

// ---------------------------------------------------------------------------------------------------------
// Fault tests: the team's nodes as separate children (not team.sh, which stops everyone when one node ends),
// so that one node can be SIGKILLed and restarted while the others run on.

/// One node of a [`Team`]: its command line and the running child.
pub struct TeamNode {
    pub name: String,
    pub args: Vec<String>,
    pub bin: PathBuf,
    pub child: Option<Proc>,
    pub starts: u32,
}

/// The nodes of a parameter file's team, each its own process group, logs `<logs>/<name>[.N].log`.
pub struct Team {
    pub nodes: Vec<TeamNode>,
    pub logs: PathBuf,
    pub domain: u16,
}

fn role_args(role: &str) -> Vec<String> {
    let f = workspace_root().join(format!("params/{role}.yaml"));
    if f.is_file() {
        vec!["--params-file".into(), format!("params/{role}.yaml")]
    } else {
        vec![]
    }
}

impl Team {
    /// The team of `params` (arms/platforms as given: the file's /sim_bridge section must agree), `mode`,
    /// extra sim bridge ROS arguments (`-p name:=value` pairs). Nothing is started yet.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        params: &str,
        arms: &[&str],
        platforms: &[&str],
        mode: &str,
        duration: f64,
        domain: u16,
        logs: &Path,
        sim_extra: &[&str],
    ) -> Team {
        let bins = bin_dir();
        let common = |role: &str| -> Vec<String> {
            let mut v = vec!["--ros-args".to_string()];
            v.extend(role_args(role));
            v.extend(["--params-file".into(), params.to_string()]);
            v.extend(["-p".into(), format!("mode:={mode}")]);
            v
        };
        let mut nodes = vec![];
        for a in arms {
            let mut args = common("arm");
            args.splice(1..1, ["-r".to_string(), format!("__ns:=/{a}")]);
            nodes.push(TeamNode::new(a, bins.join("arm_node"), args));
        }
        for p in platforms {
            let mut args = common("base_coordinator");
            args.splice(1..1, ["-r".to_string(), format!("__ns:=/{p}")]);
            nodes.push(TeamNode::new(p, bins.join("base_coordinator_node"), args));
        }
        nodes.push(TeamNode::new(
            "object_trajectory",
            bins.join("object_trajectory_node"),
            common("object_trajectory"),
        ));
        let mut iw = common("internal_wrench");
        iw.extend([
            "-p".into(),
            format!(
                "summary_file:={}",
                logs.join("internal_wrench_summary.json").display()
            ),
        ]);
        nodes.push(TeamNode::new(
            "internal_wrench",
            bins.join("internal_wrench_node"),
            iw,
        ));
        let mut sup = common("supervisor");
        sup.extend([
            "-p".into(),
            format!("team.arms:=[{}]", arms.join(", ")),
            "-p".into(),
            format!("team.platforms:=[{}]", platforms.join(", ")),
            "-p".into(),
            format!(
                "summary_file:={}",
                logs.join("supervisor_summary.json").display()
            ),
            "-p".into(),
            format!("duration:={duration:?}"),
        ]);
        nodes.push(TeamNode::new(
            "supervisor",
            bins.join("supervisor_node"),
            sup,
        ));
        let mut sim = common("sim_bridge");
        sim.extend([
            "-p".into(),
            format!("summary_file:={}", logs.join("sim_summary.json").display()),
            "-p".into(),
            format!("trace_file:={}", logs.join("object_trace.csv").display()),
            "-p".into(),
            format!("duration:={duration:?}"),
        ]);
        sim.extend(sim_extra.iter().map(|s| s.to_string()));
        nodes.push(TeamNode::new(
            "sim_bridge",
            bins.join("sim_bridge_node"),
            sim,
        ));
        Team {
            nodes,
            logs: logs.to_path_buf(),
            domain,
        }
    }

    fn index(&self, name: &str) -> usize {
        self.nodes
            .iter()
            .position(|n| n.name == name)
            .unwrap_or_else(|| panic!("no node '{name}' in the team"))
    }

    /// Appends ROS arguments to one node's command line (before it starts), e.g. `-p ts:=0.002`.
    pub fn extra_args(&mut self, name: &str, args: &[&str]) {
        let i = self.index(name);
        self.nodes[i]
            .args
            .extend(args.iter().map(|s| s.to_string()));
    }

    /// Starts every node, the sim bridge last (after 1 s, as team.sh does).
    pub fn start_all(&mut self) {
        let names: Vec<String> = self.nodes.iter().map(|n| n.name.clone()).collect();
        for n in &names {
            if n == "sim_bridge" {
                std::thread::sleep(Duration::from_secs(1));
            }
            self.start(n);
        }
    }

    /// (Re)starts one node with its same arguments; its log is `<name>.log`, then `<name>.2.log`, ...
    pub fn start(&mut self, name: &str) {
        let i = self.index(name);
        let (logs, domain) = (self.logs.clone(), self.domain);
        let n = &mut self.nodes[i];
        n.starts += 1;
        let log = if n.starts == 1 {
            logs.join(format!("{}.log", n.name))
        } else {
            logs.join(format!("{}.{}.log", n.name, n.starts))
        };
        let mut cmd = Command::new(&n.bin);
        cmd.current_dir(workspace_root()).args(&n.args);
        ros_env(&mut cmd, domain);
        let p = Proc::builder(cmd)
            .what(format!("{} (domain {domain})", n.name))
            .log_file(log)
            .stdout_to_log()
            .interrupt_first(GRACE)
            .spawn();
        n.child = Some(p);
    }

    /// The process id of a running node (for a signal sent by an outside peer).
    pub fn pid(&self, name: &str) -> u32 {
        let n = &self.nodes[self.index(name)];
        n.child.as_ref().expect("running").child.id()
    }

    /// SIGKILL of one node (no chance to say goodbye).
    pub fn kill(&mut self, name: &str) -> ExitStatus {
        let i = self.index(name);
        let g = self.nodes[i].child.as_mut().expect("running");
        let _ = Command::new("kill")
            .args(["-KILL", &g.child.id().to_string()])
            .status();
        g.child.wait().expect("wait")
    }

    /// Exit status of a node if it has ended.
    pub fn try_exit(&mut self, name: &str) -> Option<ExitStatus> {
        let i = self.index(name);
        let g = self.nodes[i].child.as_mut()?;
        g.child.try_wait().expect("try_wait")
    }

    /// Waits for a node to end (panics with the logs on timeout).
    pub fn wait(&mut self, name: &str, timeout: Duration) -> ExitStatus {
        let t0 = Instant::now();
        loop {
            if let Some(s) = self.try_exit(name) {
                return s;
            }
            if t0.elapsed() >= timeout {
                let threads = threads_of(self.pid(name));
                panic!(
                    "{name} did not end within {timeout:?}; its threads:\n{threads}\n{}",
                    logs_text(&self.logs)
                );
            }
            std::thread::sleep(Duration::from_millis(20));
        }
    }

    /// The log of a node's latest start.
    pub fn log(&self, name: &str) -> String {
        let n = &self.nodes[self.index(name)];
        let f = if n.starts <= 1 {
            self.logs.join(format!("{name}.log"))
        } else {
            self.logs.join(format!("{name}.{}.log", n.starts))
        };
        std::fs::read_to_string(f).unwrap_or_default()
    }

    /// Polls a node's log until it contains `needle`; the wall time it took, None on timeout.
    pub fn wait_log(&self, name: &str, needle: &str, timeout: Duration) -> Option<Duration> {
        let t0 = Instant::now();
        while t0.elapsed() < timeout {
            if self.log(name).contains(needle) {
                return Some(t0.elapsed());
            }
            std::thread::sleep(Duration::from_millis(10));
        }
        None
    }

    /// Interrupts every node still running (SIGINT, then SIGKILL after 3 s).
    pub fn stop_all(&mut self) {
        for n in &mut self.nodes {
            if let Some(g) = n.child.as_mut() {
                if let Ok(None) = g.child.try_wait() {
                    let _ = Command::new("kill")
                        .args(["-INT", &g.child.id().to_string()])
                        .status();
                }
            }
        }
        let t0 = Instant::now();
        for n in &mut self.nodes {
            if let Some(g) = n.child.as_mut() {
                while t0.elapsed() < Duration::from_secs(3) {
                    if let Ok(Some(_)) = g.child.try_wait() {
                        break;
                    }
                    std::thread::sleep(Duration::from_millis(20));
                }
            }
        }
        // Proc's drop stops whatever is left
        for n in &mut self.nodes {
            n.child = None;
        }
    }
}

impl TeamNode {
    fn new(name: &str, bin: PathBuf, args: Vec<String>) -> TeamNode {
        TeamNode {
            name: name.to_string(),
            args,
            bin,
            child: None,
            starts: 0,
        }
    }
}

impl Drop for Team {
    fn drop(&mut self) {
        self.stop_all();
    }
}

/// recorder_node (next to the node binaries) recording `topics` to `bag` on `domain`.
pub fn recorder(bag: &Path, topics: &[&str], domain: u16, log: &Path) -> Proc {
    let bin = bin_dir().join("recorder_node");
    assert!(
        bin.is_file(),
        "{} is missing: build it with the node binaries (cargo build --release --bins)",
        bin.display()
    );
    let _ = std::fs::remove_dir_all(bag);
    let list = format!("[{}]", topics.join(", "));
    let mut cmd = Command::new(bin);
    cmd.args(["--ros-args", "-p"])
        .arg(format!("output:={}", bag.display()))
        .args(["-p", &format!("topics:={list}")]);
    ros_env(&mut cmd, domain);
    logged(cmd, "recorder_node", log)
}

/// The JSON a peer printed on stdout (a panic with its stdout and stderr if it is not JSON).
pub fn json_out(out: &std::process::Output, what: &str) -> serde_json::Value {
    let text = String::from_utf8_lossy(&out.stdout);
    serde_json::from_str(text.trim()).unwrap_or_else(|e| {
        panic!(
            "{what}: output is not JSON ({e}): {text}\nstderr: {}",
            String::from_utf8_lossy(&out.stderr)
        )
    })
}

/// Runs a python script of tests/python with the venv; (exit status, stdout, stderr).
pub fn python(script: &str, args: &[&str], domain: u16) -> Command {
    let mut cmd = Command::new(venv_python());
    cmd.arg(workspace_root().join("tests/python").join(script))
        .args(args)
        .stdin(Stdio::null());
    ros_env(&mut cmd, domain);
    cmd
}

/// What every thread of process `pid` waits in (name, state, kernel wait channel, syscall number): the
/// evidence a stuck node leaves when a test gives up on it.
pub fn threads_of(pid: u32) -> String {
    let mut out = String::new();
    let Ok(rd) = std::fs::read_dir(format!("/proc/{pid}/task")) else {
        return format!("(process {pid} gone)");
    };
    for t in rd.flatten() {
        let p = t.path();
        let read = |f: &str| std::fs::read_to_string(p.join(f)).unwrap_or_default();
        let stat = read("stat");
        let state = stat
            .rsplit(") ")
            .next()
            .unwrap_or("")
            .split(' ')
            .next()
            .unwrap_or("");
        out += &format!(
            "{} [{}]: state {state}, wchan {}, syscall {}\n",
            read("comm").trim(),
            t.file_name().to_string_lossy(),
            read("wchan").trim(),
            read("syscall").split(' ').next().unwrap_or("").trim()
        );
    }
    out
}
