//! Issue 9 scenarios in CI: each scenario's short variant through the real node suite
//! (launch_scripts/scenario.sh: recorder_node, team.sh in the team shape, coop-scenario), asserting the
//! direction of each effect with a margin: the options make it better than the paper's controller, the
//! internal-force feedback keeps the load shares, and a push deflects the object the same with and without
//! the feedback. One ROS domain per scenario (78-83); serialised (whole teams on 2 cores).

use crate::common;

use std::process::{Command, Stdio};
use std::time::Duration;

use common::*;

fn lock() -> std::sync::MutexGuard<'static, ()> {
    SERIAL.lock().unwrap_or_else(|e| e.into_inner())
}

/// Runs `scenario.sh NAME --duration S` and returns its report.json (off/on summaries and lines).
fn scenario(name: &str, duration: f64, domain: u16) -> serde_json::Value {
    let root = workspace_root();
    let out = log_dir(&format!("scenario_{name}"));
    let bins = bin_dir();
    assert!(
        bins.join("coop-scenario").is_file() && bins.join("recorder_node").is_file(),
        "coop-scenario and recorder_node must be built beside the node binaries in {}",
        bins.display()
    );
    let mut cmd = Command::new("bash");
    cmd.current_dir(&root)
        .arg(root.join("launch_scripts/scenario.sh"))
        .arg(name)
        .args(["--duration", &duration.to_string(), "--out"])
        .arg(&out)
        .env("COOP_BIN_DIR", &bins)
        .stdin(Stdio::null())
        .stdout(std::fs::File::create(out.join("scenario.sh.log")).expect("log"))
        .stderr(std::fs::File::create(out.join("scenario.sh.err")).expect("log"));
    ros_env(&mut cmd, domain);
    let mut g = Proc::builder(cmd)
        .what(format!("scenario.sh {name}"))
        .stdio_as_set()
        .interrupt_first(GRACE)
        .spawn();
    let st = g.wait(Duration::from_secs(240));
    let ctx = || {
        let mut s = std::fs::read_to_string(out.join("scenario.sh.err")).unwrap_or_default();
        for v in ["off", "on"] {
            s += &std::fs::read_to_string(out.join(name).join(v).join("team.log"))
                .unwrap_or_default();
        }
        s
    };
    assert!(st.success(), "scenario.sh {name} exited {st:?}:\n{}", ctx());
    for v in ["off", "on"] {
        let sim = read_json(&out.join(name).join(v).join("logs/sim_summary.json"));
        assert_eq!(
            sim["stop_reason"],
            "duration reached",
            "{name}/{v}:\n{}",
            ctx()
        );
    }
    read_json(&out.join("report.json"))
}

fn run<'a>(r: &'a serde_json::Value, variant: &str) -> &'a serde_json::Value {
    r["runs"]
        .as_array()
        .unwrap()
        .iter()
        .find(|s| s["variant"] == variant)
        .unwrap_or_else(|| panic!("no {variant} run in {r}"))
}

fn f(v: &serde_json::Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("not a number: {v}"))
}

#[test]
fn transport_with_bias_estimation_and_feedback_keep_the_internal_force_low() {
    let _g = lock();
    let r = scenario("transport", 6.0, 78);
    let (off, on) = (run(&r, "off"), run(&r, "on"));
    let (p_off, p_on) = (
        f(&off["peak_internal_force"]),
        f(&on["peak_internal_force"]),
    );
    // the bias builds up internal force without the options; with them it stays a fraction of it
    assert!(
        p_off > 4.0,
        "off: peak {p_off} N: the 5 deg bias should stress the object"
    );
    assert!(
        p_on < 0.5 * p_off && p_on < 10.0,
        "on {p_on} N vs off {p_off} N"
    );
    let e = &on["estimates"]["arm4"];
    let (a0, a1) = (f(&e["angle_error_start_deg"]), f(&e["angle_error_end_deg"]));
    // 6 s of the 52 s run: the full run ends at 0.38 deg (within 0.5 deg after 7.7 s); at 6 s it is
    // 0.7-1.0 deg; the former 2.5 N dead zone left 1.37 deg there. The bias is 5 deg by construction;
    // the first recorded estimate may come a few hundred ms late on a loaded machine (the
    // best-effort recorder's discovery: 4.42 deg seen in CI), so the end is held against the 5 deg
    assert!(
        a0 > 3.0 && a1 < 0.25 * 5.0,
        "arm 4 estimate error {a0} -> {a1} deg (bias 5 deg)"
    );
    assert_flag_after_settling(e, "angle_settle_time");
    assert!(f(&on["path_error_max"]) < 0.03, "{}", on["path_error_max"]);
}

/// The converged flag needs excitation and a resolved estimate: it may not fire before the estimate has
/// entered the target band (`settle`: the time after which it stays within 0.5 deg / 1 cm); in a short
/// run it may not fire at all.
fn assert_flag_after_settling(e: &serde_json::Value, settle: &str) {
    if let Some(c) = e["converged_time"].as_f64() {
        let s = e[settle].as_f64();
        assert!(
            s.is_some_and(|s| s <= c),
            "converged flag at {c} s before the estimate settled ({settle} {s:?})"
        );
    }
}

#[test]
fn figure_eight_with_bias_the_options_cut_the_internal_force_spread_of_arm_4() {
    let _g = lock();
    let r = scenario("eight", 6.0, 79);
    let s = |v| f(&run(&r, v)["arms"][3]["std"]);
    assert!(
        s("on") < 0.5 * s("off"),
        "sigma(f4) on {} vs off {} N",
        s("on"),
        s("off")
    );
}

#[test]
fn grasp_point_error_on_the_rotating_arc_shrinks_and_the_internal_force_is_lower() {
    let _g = lock();
    let r = scenario("arc", 6.0, 80);
    let (off, on) = (run(&r, "off"), run(&r, "on"));
    let e = &on["estimates"]["arm4"];
    let (r0, r1) = (f(&e["rho_error_start"]), f(&e["rho_error_end"]));
    // 6 s of the 34 s arc: the full run ends at 0.36 cm (under 1 cm after 6.2 s); the former 2.5 N
    // dead zone stalled at 1.48 cm and fired the converged flag at 2.44 s with 11.2 cm left. The
    // offset is (10, 5) cm = 11.2 cm by construction (the first recorded estimate may come late)
    assert!(
        r0 > 0.07 && r1 < 0.3 * 0.1118,
        "grasp point error {r0} -> {r1} m (offset 0.1118 m)"
    );
    assert_flag_after_settling(e, "rho_settle_time");
    assert!(
        f(&on["peak_internal_force"]) < f(&off["peak_internal_force"]),
        "on {} vs off {}",
        on["peak_internal_force"],
        off["peak_internal_force"]
    );
}

#[test]
fn a_push_deflects_the_object_the_same_with_and_without_the_feedback() {
    let _g = lock();
    let r = scenario("push", 7.5, 81);
    for (k, min) in [("push_deflection_x", 0.01), ("push_deflection_yaw", 0.05)] {
        let (a, b) = (f(&run(&r, "off")[k]), f(&run(&r, "on")[k]));
        assert!(
            a.abs() > min,
            "{k}: off {a}: the push must deflect the object"
        );
        // measured: x within 1 %, yaw within 4 % (a 6.7 deg rotation: the grasp geometry turns with it)
        assert!((a - b).abs() < 0.08 * a.abs(), "{k}: off {a} vs on {b}");
    }
}

#[test]
fn load_shares_hold_with_and_without_the_feedback() {
    let _g = lock();
    let r = scenario("load", 7.5, 82);
    // the shares come from the gravity compensation (off: within 2.5 N after 7.5 s); regression: the
    // feedback regulates to the distribution's internal part, not to zero, so it keeps them (within 1 N)
    for (v, tol) in [("off", 2.5), ("on", 1.0)] {
        for (i, want) in [30.0, 20.0, 20.0, 30.0].iter().enumerate() {
            let fz = -f(&run(&r, v)["arms"][i]["measured_end"][2]);
            assert!(
                (fz - want).abs() < tol,
                "{v}: arm {} carries {fz} N, share {want} N",
                i + 1
            );
        }
    }
}

#[test]
fn a_push_deflects_the_object_by_the_requested_object_stiffness() {
    let _g = lock();
    // 4 s: the 20 N push (1.2-3.5 s) only; the 30 N m push is in the full run (scenario.sh impedance)
    let r = scenario("impedance", 4.0, 83);
    let dx = |v| f(&run(&r, v)["push_deflection_x"]);
    // on: every arm's impedance from K_o,tt = 1600 N/m (params/scenario_impedance_on.yaml): 20 N / 1600
    // N/m = 12.5 mm (plus the grasp springs' and computed-torque compliance); off: the paper's arms
    // (K_o,tt = 800 N/m, slower: 25 mm static, not settled in the window) deflect clearly more
    let (off, on) = (dx("off"), dx("on"));
    assert!(
        (on - 0.0125).abs() < 0.15 * 0.0125,
        "on: deflection {on} m, requested 20 N / 1600 N/m = 0.0125 m"
    );
    assert!(off > 1.25 * on, "off {off} m vs on {on} m");
}
