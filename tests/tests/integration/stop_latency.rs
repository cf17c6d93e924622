//! The stop as a user sees it from outside, in realtime: an rclpy peer (tests/python/stop_watch.py, at the
//! team's SCHED_FIFO priority, as a base driver's realtime thread) watches every `/platformK/cmd_vel` of a
//! running team, sends the fault itself (SIGKILL of an arm, of the sim bridge (the hardware), of the
//! supervisor; SIGSTOP of an arm for 50, 200 or 500 ms: the two-arm team; SIGKILL of a base coordinator:
//! the paper's two-platform team) and times how long until every published cmd_vel is exactly zero:
//! within the 0.5 s ([`STOP_WITHIN_S`]). The sim bridge's summary gives the true internal force
//! at the stop and its peak after it, and its 0.1 s window peaks around a stall the team rides through
//! (the oracle). The team runs as realtime runs by default, in one container (`team.sh --shape team`),
//! the victim a process of its own (`--apart VICTIM --keep-going`): one process per node (ten realtime
//! processes for the paper team) overloads a 2-core CI machine, and the normal-priority peer then fell
//! seconds behind the cmd_vel it times (clean-clone CI, 2026-12-21: a 1.5 s "latency" and cmd_vel that
//! "never came to zero" for ramps the coordinators had logged). ROS domains 179-183 and 186-188, one team
//! at a time (common::SERIAL; nextest runs these tests alone). Needs the node binaries (`cargo build
//! --release --bins`) and the venv.

use crate::common;

use std::path::{Path, PathBuf};
use std::time::Duration;

use common::*;

/// A team the peer watches: its parameter file and platforms.
#[derive(Clone, Copy)]
struct Layout {
    params: &'static str,
    platforms: &'static [&'static str],
}

/// The two-arm team on one platform (every fault but a coordinator's).
const TWO_ARMS: Layout = Layout {
    params: "params/team_2arms.yaml",
    platforms: &["platform1"],
};

/// The paper's team, two platforms: a killed coordinator leaves two platforms to watch.
const PAPER: Layout = Layout {
    params: "params/paper_unbiased.yaml",
    platforms: &["platform1", "platform2"],
};

fn lock() -> std::sync::MutexGuard<'static, ()> {
    SERIAL.lock().unwrap_or_else(|e| e.into_inner())
}

/// The peer, started before the team: it discovers the nodes as they start, while the machine is quiet
/// (a peer started after a realtime team was seen to hear no cmd_vel for 20-30 s, beside the SCHED_FIFO
/// nodes on the 2 cores), and sends `signal` to the PID written to the returned file once the platform
/// moves (a SIGSTOP lasts `stop_for` s). A Proc: killed if the team fails to start and the test panics (it
/// would otherwise run on to its own 60 s timeout beside the next tests).
fn watch_peer(
    layout: Layout,
    domain: u16,
    logs: &Path,
    signal: &str,
    stop_for: f64,
) -> (Proc, PathBuf) {
    let platforms = layout.platforms.join(",");
    let pid_file = logs.join("victim.pid");
    let _ = std::fs::remove_file(&pid_file);
    let pid_arg = pid_file.display().to_string();
    // the peer hears cmd_vel as a base driver under ros2_control would, in a realtime thread: at the
    // team's own priority (at normal priority beside the team's SCHED_FIFO threads on a loaded 2-core
    // machine it timed its own scheduling delay: a stop in 495 ms that the coordinator made in 400)
    let fifo = coop_runtime::realtime::priority::DDS.to_string();
    let stop_for = stop_for.to_string();
    let peer = Proc::builder(python(
        "stop_watch.py",
        &[
            "--pid-file",
            &pid_arg,
            "--signal",
            signal,
            "--stop-for",
            &stop_for,
            "--platforms",
            &platforms,
            // at the figure eight's cruising speed (0.075 m/s after the 1 s ramp): the slowest stop
            "--after",
            "1.0",
            "--min-speed",
            "0.05",
            "--watch",
            "2.5",
            "--fifo",
            &fifo,
        ],
        domain,
    ))
    .what("stop_watch.py")
    .collect_stdout()
    .spawn();
    (peer, pid_file)
}

/// Tells the peer the victim's PID and returns its JSON once it ends: its --timeout (60 s) bounds the
/// wait for motion, --watch (2.5 s) the rest.
fn peer_result(mut peer: Proc, pid_file: &Path, pids: &[u32], logs: &Path) -> serde_json::Value {
    let tmp = pid_file.with_extension("tmp");
    let text: Vec<String> = pids.iter().map(u32::to_string).collect();
    std::fs::write(&tmp, text.join(" ")).unwrap();
    std::fs::rename(&tmp, pid_file).unwrap();
    peer.wait(Duration::from_secs(90));
    let text = peer.stdout_text();
    serde_json::from_str(text.trim()).unwrap_or_else(|e| {
        panic!(
            "stop_watch.py: not JSON ({e}): {text}\n{}\n{}",
            peer.log(),
            logs_text(logs)
        )
    })
}

/// A fault the peer sends: `signal` to the nodes `victims` at once, a SIGSTOP for `stop_for` s.
#[derive(Clone, Copy)]
struct Fault<'a> {
    victims: &'a [&'a str],
    signal: &'a str,
    stop_for: f64,
}

/// Starts the peer, then the team, lets the peer send the fault once the platform moves, and returns the
/// peer's JSON.
fn provoke(
    team: &mut ComposedTeam,
    layout: Layout,
    domain: u16,
    fault: Fault,
) -> serde_json::Value {
    let logs = team.logs.clone();
    let (peer, pid_file) = watch_peer(layout, domain, &logs, fault.signal, fault.stop_for);
    team.wait_running();
    let pids: Vec<u32> = fault.victims.iter().map(|v| team.pid(v)).collect();
    peer_result(peer, &pid_file, &pids, &logs)
}

/// The time from the signal until `platform`'s cmd_vel was zero for good, s (panics if it never was).
fn zero_after(v: &serde_json::Value, platform: &str, logs: &Path) -> f64 {
    let p = &v["platforms"][platform];
    p["zero_after_s"]
        .as_f64()
        .unwrap_or_else(|| panic!("cmd_vel never came to zero: {p:#}\n{}", logs_text(logs)))
}

/// The sim bridge's oracle: (largest |f_int| at the stop, largest peak after it), N.
fn forces_at_and_after_stop(sum: &serde_json::Value) -> (f64, f64) {
    let f = sum["fault"]["internal_forces"]
        .as_array()
        .unwrap_or_else(|| panic!("no fault.internal_forces: {:#}", sum["fault"]));
    let at = f
        .iter()
        .map(|a| a["internal_force_at_stop"].as_f64().unwrap_or(0.0))
        .fold(0.0, f64::max);
    let after = f
        .iter()
        .map(|a| a["peak_internal_force_after_stop"].as_f64().unwrap_or(0.0))
        .fold(0.0, f64::max);
    (at, after)
}

/// One provoked fault: the team, its log directory and the peer's JSON.
struct Provoked {
    team: ComposedTeam,
    logs: PathBuf,
    peer: serde_json::Value,
}

/// Runs the team on `domain` and lets the peer send `fault` once it moves. A run in which the peer sent no
/// fault tested nothing: the team stopped by itself first (a stall of the whole 2-core machine longer
/// than the realtime silence bound, 0.3 s: every source "silent" at once), or never moved fast enough for
/// long enough. It is run again, at most ATTEMPTS times in all, and why is printed.
fn sent(name: &str, layout: Layout, domain: u16, fault: Fault) -> Provoked {
    let mut logs = log_dir(name);
    let mut team = ComposedTeam::start(layout.params, domain, &logs, fault.victims);
    let mut peer = provoke(&mut team, layout, domain, fault);
    const ATTEMPTS: usize = 3;
    for attempt in 2..=ATTEMPTS {
        if peer["ok"].as_bool().unwrap_or(false) {
            break;
        }
        let stop = team
            .log()
            .lines()
            .find(|l| l.contains("STOPPED at step"))
            .map_or_else(|| "no stop".to_string(), str::to_string);
        eprintln!(
            "realtime {} {}: no fault sent (attempt {}), run again: {stop}\npeer: {peer}",
            fault.signal,
            fault.victims.join("+"),
            attempt - 1
        );
        team.proc.stop();
        logs = log_dir(&format!("{name}_{attempt}"));
        team = ComposedTeam::start(layout.params, domain, &logs, fault.victims);
        peer = provoke(&mut team, layout, domain, fault);
    }
    assert!(
        peer["ok"].as_bool().unwrap_or(false),
        "{peer:#}\n{}",
        logs_text(&logs)
    );
    Provoked { team, logs, peer }
}

/// The bound on the stop after a node is lost, realtime: every published cmd_vel zero within 0.5 s
/// (ros2_control's mobile-base controllers' command timeout). On this 2-core VM, measured from the signal
/// by a peer at the team's priority: 341-412 ms, 355-403 ms with two CPU hogs beside the team: the
/// silence bound (0.3 s), then the controlled ramp (0.094 s from the figure eight's 0.075 m/s at
/// coop_control's 0.8 m/s^2), then the transport.
const STOP_WITHIN_S: f64 = 0.5;

/// Runs the team on `domain`, lets the peer send `signal` to `victim` (a SIGSTOP: for 0.5 s), and times the
/// zero cmd_vel of every platform (a killed coordinator's through the supervisor's stand-in): within
/// [`STOP_WITHIN_S`]. With `sim_ends`, waits for the sim bridge's end (the run's) before the team is
/// stopped.
fn provoked(
    name: &str,
    layout: Layout,
    domain: u16,
    victim: &str,
    signal: &str,
    sim_ends: bool,
) -> Provoked {
    let fault = Fault {
        victims: &[victim],
        signal,
        stop_for: 0.5,
    };
    let mut p = sent(name, layout, domain, fault);
    // the slowest platform's time to zero cmd_vel, s
    let mut zero_s: f64 = 0.0;
    for pl in layout.platforms {
        let z = zero_after(&p.peer, pl, &p.logs);
        eprintln!(
            "realtime {signal} {victim}: {pl} cmd_vel zero {:.0} ms after the signal (before: {:.4} m/s)",
            z * 1e3,
            p.peer["platforms"][pl]["before"]["v"]
        );
        zero_s = zero_s.max(z);
    }
    if sim_ends {
        let _ = p.team.proc.wait_exit(Duration::from_secs(30));
    }
    assert!(
        zero_s < STOP_WITHIN_S,
        "cmd_vel zero {zero_s} s after the signal\n{}",
        logs_text(&p.logs)
    );
    p
}

impl Provoked {
    /// The sim bridge's summary after a stop that names `culprit`, with the oracle's |f_int| at the stop and
    /// the peak after it (printed).
    fn stopped_for(&mut self, culprit: &str) -> (f64, f64) {
        self.team.proc.stop();
        let sum = read_json(&self.logs.join("sim_summary.json"));
        let (at, after) = forces_at_and_after_stop(&sum);
        eprintln!(
            "  stop: {}; |f_int| {at:.2} N at the stop, peak {after:.2} N after it",
            sum["fault"]["reason"]
        );
        assert!(
            sum["fault"]["reason"]
                .as_str()
                .unwrap_or("")
                .contains(culprit),
            "{:#}",
            sum["fault"]
        );
        (at, after)
    }

    /// A stop the sim bridge heard nothing of (the supervisor dead: the coordinators and the trajectory
    /// stopped on their own after the silence bound): the oracle's |f_int| (its 0.1 s window peaks) in the
    /// window of the stop (the signal plus the bound) and the largest after it, N (printed, with the
    /// second before the signal).
    fn unannounced_stop_forces(&self) -> (f64, f64) {
        let sum = read_json(&self.logs.join("sim_summary.json"));
        let t = self.peer["signal_stamp_s"].as_f64().unwrap();
        let stop = t + coop_lockstep::liveness::REALTIME_SILENCE_TIMEOUT.as_secs_f64();
        let end = sum["sim_time"].as_f64().unwrap();
        let window =
            sum["internal_forces"]["window_steps"].as_f64().unwrap() * sum["ts"].as_f64().unwrap();
        let next = ((stop / window).floor() + 1.0) * window;
        let before = peak_between(&sum, t - 1.0, t);
        let at = peak_between(&sum, stop, next - 1e-6);
        let after = peak_between(&sum, next, end);
        eprintln!(
            "  |f_int| peak {before:.2} N over the second before the signal, {at:.2} N at the stop, {after:.2} N from it to the end ({:.1} s)",
            end - next
        );
        (at, after)
    }

    /// Whether a line of `node` in the container's log says `what`.
    fn logged(&self, node: &str, what: &str) -> bool {
        let tag = format!("[{node}]");
        self.team
            .log()
            .lines()
            .any(|l| l.contains(&tag) && l.contains(what))
    }
}

/// How far the true internal force after a stop may exceed its value at the stop ("plus the noise"), N:
/// three standard deviations of this team's wrist-sensor force noise (`noise_force` 0.1 N in
/// params/world_2arms.yaml), which the arms' impedance passes on to the true force.
const FORCE_NOISE: f64 = 0.3;

/// The rule for a stop: the true internal force after it (`after`, N) never exceeds its value at
/// the stop (`at`) plus the noise.
fn assert_no_rise_after_the_stop(at: f64, after: f64) {
    assert!(
        after <= at + FORCE_NOISE,
        "|f_int| {at} N at the stop, {after} N after it"
    );
}

#[test]
fn sigkill_of_an_arm_brings_every_cmd_vel_to_zero() {
    let _g = lock();
    let mut p = provoked("stop_latency_arm", TWO_ARMS, 180, "arm2", "KILL", true);
    let (at, after) = p.stopped_for("arm2");
    // the killed arm is held by its hardware; its partner holds too (no compensation comes): the stop
    // does not squeeze the object between them
    assert_no_rise_after_the_stop(at, after);
}

#[test]
fn sigkill_of_the_sim_bridge_brings_every_cmd_vel_to_zero() {
    let _g = lock();
    let mut p = provoked(
        "stop_latency_sim",
        TWO_ARMS,
        181,
        "sim_bridge",
        "KILL",
        false,
    );
    p.team.proc.stop();
    let text = p.team.log();
    // the supervisor is not the simulator: it names the hardware's silence and stops the team
    assert!(
        p.logged("supervisor", "the hardware (/clock) silent"),
        "{text}"
    );
    // the coordinator stops on the STOPPED status or, as fast, on its own arms' silent poses
    assert!(
        p.logged("platform1.base_coordinator", "team STOPPED")
            || p.logged("platform1.base_coordinator", "fail-safe: no ee_pose"),
        "{text}"
    );
    // every arm holds its last reference: no joint state comes (the hardware is gone, and with it the
    // oracle: no force is measured after this stop)
    for arm in ["arm1", "arm2"] {
        assert!(
            p.logged(&format!("{arm}.arm"), "no joint_states/wrench for"),
            "{arm}\n{text}"
        );
    }
}

#[test]
fn sigkill_of_the_supervisor_brings_every_cmd_vel_to_zero() {
    let _g = lock();
    let mut p = provoked(
        "stop_latency_supervisor",
        TWO_ARMS,
        183,
        "supervisor",
        "KILL",
        false,
    );
    p.team.proc.stop();
    // a silent supervisor stops the team: every coordinator and the trajectory on their own
    for node in ["platform1.base_coordinator", "object_trajectory"] {
        assert!(
            p.logged(node, "fail-safe: no team status"),
            "{node}\n{}",
            p.team.log()
        );
    }
    // nobody told the sim bridge of a stop (the supervisor was its messenger)
    let (at, after) = p.unannounced_stop_forces();
    assert_no_rise_after_the_stop(at, after);
}

#[test]
fn sigstop_of_an_arm_for_half_a_second_stops_the_team_without_raising_the_force() {
    let _g = lock();
    let mut p = provoked("stop_latency_sigstop", TWO_ARMS, 182, "arm2", "STOP", true);
    let (at, after) = p.stopped_for("arm2");
    // the stalled arm comes back during the hold (0.5 s: after the 0.3 s bound and the 0.1 s ramp) with its
    // DDS threads alive (rustdds patch 0012) and its impedance running: the force after the stop stays
    // within the noise of its value at the stop
    assert_no_rise_after_the_stop(at, after);
}

/// The oracle's largest |f_int| (any arm) from the team's time `from` to `to` (s; the sim bridge's 0.1 s
/// window peaks, `internal_forces.window_peak_force_n`, of every window the span touches), N.
fn peak_between(sum: &serde_json::Value, from: f64, to: f64) -> f64 {
    let f = &sum["internal_forces"];
    let peaks: Vec<f64> = f["window_peak_force_n"]
        .as_array()
        .unwrap_or_else(|| panic!("no window peaks: {f:#}"))
        .iter()
        .map(|v| v.as_f64().unwrap_or(f64::NAN))
        .collect();
    let window = f["window_steps"].as_f64().unwrap() * sum["ts"].as_f64().unwrap();
    let (a, b) = ((from / window).floor(), (to / window).ceil());
    assert!(
        a >= 0.0 && b as usize <= peaks.len() && a < b,
        "{from}..{to} s: not inside the run's {} windows of {window} s",
        peaks.len()
    );
    peaks[a as usize..b as usize]
        .iter()
        .copied()
        .fold(0.0, f64::max)
}

/// A stall shorter than the silence bound (0.3 s) is a run of missed deadlines, not a lost node: the team
/// rides through it (no stop: neither the silence bound nor the force limit trips). While the stalled
/// arm's hardware holds its last reference the rest of the team moves on, and the true internal force
/// rises (printed: the transient, 1.4-2.6 N here); once the arm is back its impedance takes that up, and
/// from 0.5 s after the stall the force is within the noise of the second before it (measured: 0.1 N above
/// it at most, against the 0.3 N allowed). (Stalls of the bound and longer stop
/// the team: `sigstop_of_an_arm_for_half_a_second_stops_the_team_without_raising_the_force`.)
#[test]
fn sigstop_of_an_arm_shorter_than_the_silence_bound_is_ridden_through() {
    let _g = lock();
    for (stall_ms, domain) in [(50, 186), (200, 187)] {
        let fault = Fault {
            victims: &["arm2"],
            signal: "STOP",
            stop_for: f64::from(stall_ms) * 1e-3,
        };
        let mut p = sent(
            &format!("stop_latency_stall_{stall_ms}"),
            TWO_ARMS,
            domain,
            fault,
        );
        p.team.proc.stop();
        let stalled = p.peer["stopped_for_s"].as_f64().unwrap();
        let sum = read_json(&p.logs.join("sim_summary.json"));
        assert!(
            !sum["fault"]["stopped"].as_bool().unwrap_or(true),
            "a {stall_ms} ms stall ({:.1} ms measured) stopped the team: {:#}\n{}",
            stalled * 1e3,
            sum["fault"],
            logs_text(&p.logs)
        );
        let t = p.peer["signal_stamp_s"].as_f64().unwrap();
        let end = t + stalled;
        let before = peak_between(&sum, t - 1.0, t);
        let during = peak_between(&sum, t, end + 0.5);
        let settled = peak_between(&sum, end + 0.5, end + 1.5);
        eprintln!(
            "realtime SIGSTOP arm2 for {:.1} ms at t = {t:.3} s: ridden through; |f_int| peak {before:.2} N over the second before, {during:.2} N during it and the 0.5 s after, {settled:.2} N over the second after that",
            stalled * 1e3
        );
        assert!(
            settled <= before + FORCE_NOISE,
            "{stall_ms} ms stall: |f_int| peak {before} N before, {settled} N once settled"
        );
    }
}

/// A double fault: an arm and the supervisor killed at once. Nobody is left to declare the stop: the
/// coordinator and the trajectory stop on their own after the silence bound (the missing status, or the
/// arm's silent pose), the killed arm's hardware holds it, its partner holds on its stale compensation;
/// every cmd_vel zero within the bound, and the true internal force after the stop within the noise of
/// its value at the stop, as for the arm alone. (The force rises before the stop, during the bound: the
/// held arm against the moving team, 0.2 -> 2.5 N here, as when the arm is killed alone.) The sim bridge
/// hears of no stop (the supervisor was its messenger): the force comes from its window peaks.
#[test]
fn sigkill_of_an_arm_and_the_supervisor_together_brings_every_cmd_vel_to_zero() {
    let _g = lock();
    let fault = Fault {
        victims: &["arm2", "supervisor"],
        signal: "KILL",
        stop_for: 0.0,
    };
    let mut p = sent("stop_latency_double", TWO_ARMS, 188, fault);
    let z = zero_after(&p.peer, "platform1", &p.logs);
    eprintln!(
        "realtime KILL arm2+supervisor: platform1 cmd_vel zero {:.0} ms after the signal",
        z * 1e3
    );
    p.team.proc.stop();
    assert!(
        z < STOP_WITHIN_S,
        "cmd_vel zero {z} s after the signal\n{}",
        logs_text(&p.logs)
    );
    let text = p.team.log();
    assert!(
        p.logged("platform1.base_coordinator", "fail-safe: no ee_pose")
            || p.logged("platform1.base_coordinator", "fail-safe: no team status"),
        "{text}"
    );
    let (at, after) = p.unannounced_stop_forces();
    assert_no_rise_after_the_stop(at, after);
}

/// The paper's team (two platforms): the peer kills platform1's base coordinator; the supervisor stops
/// the team on its silence and stands in for it (`coop_supervisor_node::stand_in`), so both platforms'
/// cmd_vel reach zero, the orphan's too. (The force after this stop:
/// `controlled_stop::in_realtime_a_killed_coordinators_platform_is_ramped_down_by_the_supervisor`.)
#[test]
fn sigkill_of_a_base_coordinator_brings_every_cmd_vel_to_zero() {
    let _g = lock();
    let mut p = provoked(
        "stop_latency_coordinator",
        PAPER,
        179,
        "platform1",
        "KILL",
        true,
    );
    p.stopped_for("platform1 base coordinator");
    assert!(
        p.logged(
            "supervisor",
            "the supervisor stands in on /platform1/cmd_vel"
        ),
        "{}",
        p.team.log()
    );
}
