//! The benchmark's cases and how one is run: `launch_scripts/team.sh` in its own ROS domain, its processes
//! sampled from /proc while it runs, then the sim bridge's and internal wrench node's JSON summaries read.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use serde_json::{json, Value};

use crate::errors::BenchError;
use crate::procstat::{self, Tracker};

/// Which part of the benchmark a case belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Group {
    Lockstep,
    Realtime,
    Scaling,
    /// The paper team in lockstep with the recorder as a component of the team's container: what
    /// recording every message costs.
    Recording,
}

impl Group {
    pub fn key(self) -> &'static str {
        match self {
            Group::Lockstep => "lockstep",
            Group::Realtime => "realtime",
            Group::Scaling => "scaling",
            Group::Recording => "recording",
        }
    }
}

/// One run of the suite.
#[derive(Debug, Clone, PartialEq)]
pub struct Case {
    pub name: String,
    pub group: Group,
    /// process | robot | team
    pub shape: &'static str,
    /// lockstep | realtime
    pub mode: &'static str,
    /// Parameter file, relative to the workspace root.
    pub params: String,
    pub arms: usize,
    pub platforms: usize,
    /// Trajectory time after t_s (the sim bridge's `duration`), s.
    pub duration: f64,
    /// Record every topic (`team.sh --record`): in the team shape the recorder is a component of the
    /// container.
    pub record: bool,
}

/// Shapes of a deployment (launch_scripts/team.sh --shape).
pub const SHAPES: [&str; 3] = ["process", "robot", "team"];
/// Team sizes of the scaling runs.
pub const SCALING_ARMS: [usize; 4] = [2, 4, 8, 16];
/// Largest team the process shape runs in the scaling part (one process per node: 16 arms = 26 processes).
pub const PROCESS_SHAPE_MAX_ARMS: usize = 8;

/// Wall time within which a team must reach RUNNING (the sim bridge's log says so), s.
pub const STALL_LIMIT_S: f64 = 90.0;

/// Largest team the internal wrench node analyses (coop_internal_wrench_node::analysis::MAX_ARMS).
pub const INTERNAL_WRENCH_NODE_MAX_ARMS: usize = 8;

/// The shortest stepping window whose CPU time the /proc samples measure: 10 sample periods of 50 ms.
pub const MIN_SAMPLED_WINDOW_S: f64 = 0.5;

/// Durations of one benchmark mode.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Durations {
    pub lockstep: f64,
    pub realtime: f64,
    pub scaling: f64,
    /// Scaling in the process shape too (full mode only: 2 + 4 + 8 arms in one process per node take
    /// minutes at < 1x).
    pub scaling_process_shape: bool,
}

impl Durations {
    /// Short runs for CI. Lockstep runs last long enough for the CPU figure: /proc counts CPU in
    /// 10 ms ticks, and the team shape steps 0.5 s of trajectory in under 20 ms of wall time.
    pub fn quick() -> Durations {
        Durations {
            lockstep: 2.0,
            realtime: 1.0,
            scaling: 2.0,
            scaling_process_shape: false,
        }
    }
    pub fn full() -> Durations {
        Durations {
            lockstep: 10.0,
            realtime: 20.0,
            scaling: 10.0,
            scaling_process_shape: true,
        }
    }
}

/// Every case of a benchmark run, in order: lockstep per shape (paper team), realtime per shape, scaling.
/// `scale_dir`: where the generated team files are, relative to the root (params/scale).
pub fn plan(d: Durations, scale_dir: &str) -> Vec<Case> {
    let mut v = vec![];
    for shape in SHAPES {
        v.push(Case {
            name: format!("lockstep_paper_{shape}"),
            group: Group::Lockstep,
            shape,
            mode: "lockstep",
            params: "params/paper_unbiased.yaml".into(),
            arms: 4,
            platforms: 2,
            duration: d.lockstep,
            record: false,
        });
    }
    v.push(Case {
        name: "recording_paper_team".into(),
        group: Group::Recording,
        shape: "team",
        mode: "lockstep",
        params: "params/paper_unbiased.yaml".into(),
        arms: 4,
        platforms: 2,
        duration: d.lockstep,
        record: true,
    });
    for shape in SHAPES {
        v.push(Case {
            name: format!("realtime_paper_{shape}"),
            group: Group::Realtime,
            shape,
            mode: "realtime",
            params: "params/paper_unbiased.yaml".into(),
            arms: 4,
            platforms: 2,
            duration: d.realtime,
            record: false,
        });
    }
    for shape in ["team", "process"] {
        for n in SCALING_ARMS {
            if shape == "process" && (n > PROCESS_SHAPE_MAX_ARMS || !d.scaling_process_shape) {
                continue;
            }
            v.push(Case {
                name: format!("scaling_{n}arms_{shape}"),
                group: Group::Scaling,
                shape,
                mode: "lockstep",
                params: format!("{}/team_{n}arms.yaml", scale_dir.trim_end_matches('/')),
                arms: n,
                platforms: n / 2,
                duration: d.scaling,
                record: false,
            });
        }
    }
    v
}

/// Where and how to run.
#[derive(Debug, Clone)]
pub struct RunConfig {
    /// Workspace root (team.sh runs there).
    pub root: PathBuf,
    /// Release binaries of the nodes (COOP_BIN_DIR of team.sh).
    pub bin_dir: PathBuf,
    /// Log directory root: one sub-directory per case.
    pub log_dir: PathBuf,
    /// First ROS domain; case i runs on domain_base + i % domain_count.
    pub domain_base: u16,
    pub domain_count: u16,
}

/// The supervisor's stall stop for the benchmark, s: a run that stops making progress for this long is
/// stopped by the supervisor (the default bound stops start-up runs whose first steps are resent while DDS
/// discovery completes; the benchmark measures those runs instead of aborting them).
pub const BENCH_STALE_STOP_TIMEOUT_S: f64 = 30.0;

/// The case's parameter file with the benchmark's additions (written into the case's log dir): the
/// /supervisor section's `stale_stop_timeout` (see [`BENCH_STALE_STOP_TIMEOUT_S`]), in the file's /supervisor
/// section (the team's expansion writes one) or in one of its own.
pub fn bench_params(root: &Path, params: &str, logs: &Path) -> Result<PathBuf, BenchError> {
    let src = root.join(params);
    let text = std::fs::read_to_string(&src).map_err(|e| BenchError::io(&src, e))?;
    let line = format!("    stale_stop_timeout: {BENCH_STALE_STOP_TIMEOUT_S:?}  # coop-bench\n");
    let section = "\n/supervisor:\n  ros__parameters:\n";
    let out = match text.find(section) {
        Some(i) => {
            let at = i + section.len();
            format!("{}{line}{}", &text[..at], &text[at..])
        }
        None => format!("{}{section}{line}", text.trim_end()),
    };
    let dst = logs.join("params.yaml");
    std::fs::write(&dst, out).map_err(|e| BenchError::io(&dst, e))?;
    Ok(dst)
}

/// Whether a `*.log` file of `dir` contains `text`.
fn any_log_contains(dir: &Path, text: &str) -> bool {
    std::fs::read_dir(dir)
        .into_iter()
        .flatten()
        .flatten()
        .any(|e| {
            e.path().extension().is_some_and(|x| x == "log")
                && std::fs::read_to_string(e.path()).is_ok_and(|l| l.contains(text))
        })
}

fn read_json(path: &Path) -> Option<Value> {
    serde_json::from_str(&std::fs::read_to_string(path).ok()?).ok()
}

fn f(v: &Value, k: &str) -> f64 {
    v.get(k).and_then(Value::as_f64).unwrap_or(f64::NAN)
}

/// Where a case's run keeps its logs: `<log_dir>/<case>/`, or `<log_dir>/<case>/run<K>/` for run K (1-based) of
/// a repeated case, so that every run's logs stay and results.json's `log_dir` names the median run's.
pub fn case_log_dir(cfg: &RunConfig, case: &Case, run: Option<usize>) -> PathBuf {
    let dir = cfg.log_dir.join(&case.name);
    match run {
        Some(k) => dir.join(format!("run{k}")),
        None => dir,
    }
}

/// Runs one case (`run`: its number when the case is repeated); the result object of results.json. A failed run (team.sh exit code, timeout, a stop other
/// than "duration reached", no summary) is reported in the object (`ok: false`, `error`), not as Err.
pub fn run_case(
    cfg: &RunConfig,
    case: &Case,
    domain: u16,
    run: Option<usize>,
) -> Result<Value, BenchError> {
    let logs = case_log_dir(cfg, case, run);
    let _ = std::fs::remove_dir_all(&logs);
    std::fs::create_dir_all(&logs).map_err(|e| BenchError::io(&logs, e))?;
    // a generous bound: the slowest shape (process, 8 arms) runs at ~0.1x
    let timeout = 45.0 + case.duration * 15.0;
    let team_log = logs.join("bench_team_sh.log");
    let out = std::fs::File::create(&team_log).map_err(|e| BenchError::io(&team_log, e))?;
    let err = out.try_clone().map_err(|e| BenchError::io(&team_log, e))?;
    let script = cfg.root.join("launch_scripts/team.sh");
    let params = bench_params(&cfg.root, &case.params, &logs)?;
    let mut child = Command::new("bash")
        .arg(&script)
        .args(["--shape", case.shape, "--mode", case.mode])
        .arg("--params")
        .arg(&params)
        .args(["--duration", &format!("{:?}", case.duration)])
        .arg("--log-dir")
        .arg(&logs)
        .args(["--timeout", &format!("{}", timeout.ceil() as u64)])
        // the internal wrench node handles up to 8 arms; the sim bridge's own internal-force figures
        // (true grasp wrenches, any team size) are what the benchmark checks
        .args(if case.arms > INTERNAL_WRENCH_NODE_MAX_ARMS {
            &["--no-internal-wrench"][..]
        } else {
            &[][..]
        })
        .args(if case.record {
            vec!["--record".into(), logs.join("bag").display().to_string()]
        } else {
            vec![]
        })
        .current_dir(&cfg.root)
        .env("ROS_DOMAIN_ID", domain.to_string())
        .env("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
        .env("COOP_BIN_DIR", &cfg.bin_dir)
        .stdin(Stdio::null())
        .stdout(out)
        .stderr(err)
        .spawn()
        .map_err(|e| BenchError::io(&script, e))?;
    let mut tr = Tracker::new(child.id());
    let summary_path = logs.join("sim_summary.json");
    let started = Instant::now();
    let mut t_summary: Option<f64> = None;
    let mut last_discover = -1.0;
    let mut errors: Vec<String> = vec![];
    let mut stall_reported = false;
    // this host's UDP datagram counter over the run (DDS traffic between the suite's processes)
    let mut udp: Vec<(f64, u64)> = Vec::with_capacity(4096);
    let status = loop {
        let t = tr.now();
        if t - last_discover >= 0.5 || t < 5.0 {
            tr.discover();
            last_discover = t;
        }
        tr.sample();
        if let Some(n) = procstat::udp_in_datagrams() {
            udp.push((tr.now(), n));
        }
        if t_summary.is_none() && summary_path.exists() {
            t_summary = Some(tr.now());
        }
        if let Some(s) = child.try_wait().map_err(|e| BenchError::io(&script, e))? {
            break Some(s);
        }
        // a team that never starts (discovery failed: every arm waits for step 0's inputs) is stopped after
        // STALL_LIMIT rather than at the timeout
        let stalled = started.elapsed().as_secs_f64() > STALL_LIMIT_S
            && !any_log_contains(&logs, "RUNNING: ");
        if stalled && !stall_reported {
            stall_reported = true;
            errors.push(format!(
                "the team did not reach RUNNING within {STALL_LIMIT_S} s (stopped)"
            ));
            let _ = Command::new("kill")
                .arg("-TERM")
                .arg(child.id().to_string())
                .status();
        }
        if started.elapsed().as_secs_f64() > timeout + 20.0 {
            // team.sh's own --timeout did not end it: stop it (it stops its nodes on TERM)
            let _ = Command::new("kill")
                .arg("-TERM")
                .arg(child.id().to_string())
                .status();
            let _ = child.wait();
            break None;
        }
        std::thread::sleep(Duration::from_millis(50));
    };
    let team_ok = status.is_some_and(|s| s.success());
    let sum = read_json(&summary_path);
    let iw = read_json(&logs.join("internal_wrench_summary.json"));
    if !team_ok {
        errors.push(format!(
            "team.sh ended with {status:?} (log {})",
            team_log.display()
        ));
    }
    let Some(sum) = sum else {
        errors.push(format!("no sim bridge summary {}", summary_path.display()));
        return Ok(json!({
            "name": case.name, "shape": case.shape, "mode": case.mode, "arms": case.arms,
            "ok": false, "error": errors.join("; "), "log_dir": logs,
        }));
    };
    let stop = sum
        .get("stop_reason")
        .and_then(Value::as_str)
        .unwrap_or("")
        .to_string();
    if stop != "duration reached" {
        errors.push(format!("stop reason '{stop}'"));
    }
    let ts = f(&sum, "ts");
    let steps = sum.get("steps").and_then(Value::as_u64).unwrap_or(0);
    let wall = f(&sum, "wall_time");
    let speed = f(&sum, "speed");
    // the stepping window [t_summary - wall, t_summary] in the tracker's clock
    let t_end = t_summary.unwrap_or_else(|| tr.now());
    let (wa, wb) = (t_end - wall, t_end);
    let sim_timed = steps.saturating_sub(1) as f64 * ts;
    let mut procs = vec![];
    let mut total_cpu = 0.0;
    let mut total_cpu_life = 0.0;
    for p in tr.procs.values() {
        let c = p.cpu_between(wa, wb);
        total_cpu += c;
        total_cpu_life += p.total_cpu();
        procs.push(json!({
            "name": p.label,
            "pid": p.pid,
            "cpu_s": c,
            "cpu_total_s": p.total_cpu(),
            "cpu_share": if wall > 0.0 { c / wall } else { f64::NAN },
            "peak_rss_mib": p.hwm_kib as f64 / 1024.0,
            "samples": p.samples.len(),
        }));
    }
    if procs.is_empty() {
        errors.push("no node process was seen".into());
    }
    // where the team is one process (the team shape), that process's own CPU clock over the stepping
    // window (ns resolution, the exact window); else the /proc samples (10 ms ticks, 50 ms period, the
    // window placed from when the summary appeared), which need a window of many sample periods
    let own_clock = f(&sum, "process_cpu_time");
    let cpu_source = if tr.procs.len() == 1 && own_clock > 0.0 {
        total_cpu = own_clock;
        "process clock"
    } else {
        if wall < MIN_SAMPLED_WINDOW_S {
            errors.push(format!(
                "stepping window {wall:.3} s: too short for CPU from /proc samples (>= {MIN_SAMPLED_WINDOW_S} s)"
            ));
        }
        "proc samples"
    };
    let latency = sum.get("latency").cloned().unwrap_or(json!({}));
    let worst = |k: &str| -> f64 {
        latency
            .as_object()
            .map(|m| m.values().map(|a| f(a, k)).fold(f64::NAN, f64::max))
            .unwrap_or(f64::NAN)
    };
    let rt = sum.get("realtime").cloned().unwrap_or(json!({}));
    let (fmax, fmax_smooth) = iw
        .as_ref()
        .and_then(|v| v.get("arms")?.as_array().cloned())
        .map(|a| {
            (
                a.iter()
                    .map(|x| f(x, "max_internal_force"))
                    .fold(f64::NAN, f64::max),
                a.iter()
                    .map(|x| f(x, "max_internal_force_smoothed"))
                    .fold(f64::NAN, f64::max),
            )
        })
        .unwrap_or((f64::NAN, f64::NAN));
    let cpu_per_sim = total_cpu / sim_timed;
    let mut v = json!({
        "name": case.name,
        "group": case.group.key(),
        "shape": case.shape,
        "mode": case.mode,
        "params": case.params,
        "arms": case.arms,
        "platforms": case.platforms,
        "domain_id": domain,
        "ok": errors.is_empty(),
        "stop_reason": stop,
        "steps": steps,
        "sim_time_s": sim_timed,
        "wall_time_s": wall,
        "speed": speed,
        "arm_throughput": speed * case.arms as f64,
        "resends": sum.get("resends").cloned().unwrap_or(Value::Null),
        // UDP datagrams the host delivered in the stepping window, per step (the whole host's count: DDS
        // between the suite's processes, none for what stays in a container)
        "udp_datagrams_per_step": if steps > 0 && !udp.is_empty() {
            (procstat::interpolate(&udp, wb) - procstat::interpolate(&udp, wa)) / steps as f64
        } else {
            f64::NAN
        },
        "total_cpu_s": total_cpu,
        "cpu_source": cpu_source,
        "total_cpu_life_s": total_cpu_life,
        "cpu_s_per_sim_s": cpu_per_sim,
        "cpu_per_arm": cpu_per_sim / case.arms as f64,
        "processes": procs,
        "peak_rss_mib_max": tr.procs.values().map(|p| p.hwm_kib as f64 / 1024.0).fold(0.0, f64::max),
        "latency_us": latency,
        "latency_worst_arm_us": {
            "median": worst("median_us"), "p99": worst("p99_us"), "p999": worst("p999_us"), "max": worst("max_us"),
        },
        // true grasp wrenches (the sim bridge), peak over the run and at the end
        "internal_force_max_n": f(&sum["internal_forces"], "max_peak_force_n"),
        "internal_force_last_n": f(&sum["internal_forces"], "max_last_force_n"),
        // as the internal wrench node measured it (sensor noise included, <= 8 arms)
        "internal_force_node_max_n": fmax,
        "internal_force_node_max_smoothed_n": fmax_smooth,
        "log_dir": logs,
    });
    if case.record {
        // the recorder's per-topic counts: published, in the bag
        match read_json(&logs.join("record_summary.json")) {
            Some(rs) => {
                v["recording"] = json!({
                    "messages": rs["messages"],
                    "missing": rs["missing"],
                    "source": rs["source"],
                    "topics": rs["topics"].as_array().map_or(0, |t| t.len()),
                });
                if rs["missing"].as_u64() != Some(0) {
                    v["ok"] = json!(false);
                    v["error"] = json!(format!("{} messages missing from the bag", rs["missing"]));
                }
            }
            None => {
                v["ok"] = json!(false);
                v["error"] = json!("no record_summary.json");
            }
        }
    }
    if case.mode == "realtime" {
        v["realtime"] = json!({
            "steps": rt.get("steps"),
            "on_time_share": rt.get("on_time_share"),
            "late_cycles": rt.get("late_cycles"),
            "missed_cycles": rt.get("missed_cycles"),
            "late_refs": rt.get("late_refs"),
            "max_lateness_us": rt.get("max_lateness_us"),
        });
    }
    if !errors.is_empty() {
        v["error"] = json!(errors.join("; "));
    }
    Ok(v)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_bench_timeout_goes_into_the_files_supervisor_section_or_one_of_its_own() {
        let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
        let logs = std::env::temp_dir().join(format!("coop_bench_params_{}", std::process::id()));
        std::fs::create_dir_all(&logs).unwrap();
        // the paper's file has a /supervisor section (its team facts); a hand-written one may not
        std::fs::write(
            logs.join("plain.yaml"),
            "/sim_bridge:\n  ros__parameters:\n    duration: 1.0\n",
        )
        .unwrap();
        let plain = logs.join("plain.yaml").display().to_string();
        for params in ["params/paper_unbiased.yaml", plain.as_str()] {
            let out = bench_params(&root, params, &logs).unwrap();
            let v: Value = serde_yaml::from_str(&std::fs::read_to_string(out).unwrap()).unwrap();
            let sup = &v["/supervisor"]["ros__parameters"];
            assert_eq!(
                sup["stale_stop_timeout"].as_f64(),
                Some(BENCH_STALE_STOP_TIMEOUT_S),
                "{params}"
            );
        }
        std::fs::remove_dir_all(&logs).unwrap();
    }
}
