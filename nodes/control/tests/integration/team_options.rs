//! Closed-loop checks of the issue-9 components on a simulated rigid object (tests/integration/common/team.rs):
//! grasp estimation (orientation bias, grasp-point offset, reference arm), internal-force feedback
//! (push deflection unchanged, bias stress removed), load shares (feedback keeps them).
//! Each test prints its measured figures (`cargo test -p coop_control --release --test integration team_options --
//! --nocapture`).

use crate::common;

// The closed-loop runs simulate 10-50 s at 1 kHz several times each: seconds in release (how CI runs
// them: launch_scripts/test.sh), many minutes unoptimised. Unoptimised builds skip them.

use common::team::*;
use coop_control::grasp::{desired_ee_velocity, GraspGeometry};
use coop_control::grasp_estimation::GraspEstimationParams;
use coop_control::impedance::ImpedanceGains;
use coop_control::internal_force_feedback::InternalForceFeedbackParams;
use coop_control::trajectory::{FigureEight, Trajectory};
use nalgebra::{UnitQuaternion, Vector3, Vector6};

fn feedback(gain: f64) -> InternalForceFeedbackParams {
    InternalForceFeedbackParams::new(TS, gain, ImpedanceGains::paper().k, 0.05, 0.1).unwrap()
}

fn estimators<const N: usize>(
    nominal: &[GraspGeometry; N],
    reference: usize,
) -> [GraspEstimationParams; N] {
    core::array::from_fn(|i| {
        let mut p = GraspEstimationParams::new(TS, nominal[i]);
        p.reference_arm = i == reference;
        p
    })
}

/// On straight motions (no rotation) the grasp point is not observable: estimate the orientation only
/// (the grasp-point update is zero there anyway; with it on, the converged flag, which needs the motion
/// to resolve every estimated parameter, would rightly never fire).
fn straight_estimators<const N: usize>(
    nominal: &[GraspGeometry; N],
    reference: usize,
) -> [GraspEstimationParams; N] {
    let mut p = estimators(nominal, reference);
    for q in p.iter_mut() {
        q.estimate_position = false;
    }
    p
}

struct Run {
    peak_internal: f64,
    internal_at_10s: f64,
    final_angle_deg: f64,
    converge_time: Option<f64>,
    peak_path_error: f64,
    /// First time arm 4's estimator reported converged (and stayed so to the end).
    converged_flag_at: Option<f64>,
}

/// Straight transport along x (`dist` at 0.1 m/s, 0.1 m/s^2 ramps), 5 deg bias on grasp 4.
fn straight_bias(opts: Options<4>, dist: f64) -> Run {
    straight_bias_noisy(opts, dist, (0.0, 0.0))
}

fn straight_bias_noisy(opts: Options<4>, dist: f64, noise: (f64, f64)) -> Run {
    let truth = paper_grasps();
    let mut nominal = truth;
    nominal[3] = yaw_biased(truth[3], 5.0);
    let mut team = Team::new(truth, nominal, 3.2, opts);
    team.noise = noise;
    let dur = trapezoid_duration(dist, 0.1, 0.1);
    let n = (dur / TS).round() as usize + 1000;
    let mut run = Run {
        peak_internal: 0.0,
        internal_at_10s: 0.0,
        final_angle_deg: 0.0,
        converge_time: None,
        peak_path_error: 0.0,
        converged_flag_at: None,
    };
    let mut last_bad = 0.0;
    for k in 0..n {
        let v = trapezoid(k as f64 * TS, dist, 0.1, 0.1);
        team.step(&Vector6::new(v, 0.0, 0.0, 0.0, 0.0, 0.0));
        let fi = team
            .internal_force_norms()
            .iter()
            .cloned()
            .fold(0.0, f64::max);
        run.peak_internal = run.peak_internal.max(fi);
        if k == 10_000 {
            run.internal_at_10s = fi;
        }
        if team.orientation_error(3) > 0.5f64.to_radians() {
            last_bad = team.t;
        }
        run.peak_path_error = run.peak_path_error.max(team.path_error());
        if !team.arms[3].est.converged {
            run.converged_flag_at = None;
        } else if run.converged_flag_at.is_none() {
            run.converged_flag_at = Some(team.t);
        }
    }
    run.final_angle_deg = team.orientation_error(3).to_degrees();
    if team.orientation_error(3) <= 0.5f64.to_radians() {
        run.converge_time = Some(last_bad);
    }
    run
}

#[test]
#[cfg_attr(
    debug_assertions,
    ignore = "long closed-loop run: cargo test --release"
)]
fn straight_transport_with_5deg_bias_estimation_and_feedback() {
    let none = straight_bias(Options::none(), 5.0);
    let mut o = Options::none();
    let nominal = {
        let mut n = paper_grasps();
        n[3] = yaw_biased(n[3], 5.0);
        n
    };
    o.estimation = Some(straight_estimators(&nominal, 0));
    o.feedback = Some(feedback(0.5));
    let with = straight_bias(o, 5.0);
    eprintln!(
        "straight 5 m, 5 deg bias on grasp 4: without options peak internal {:.1} N (at 10 s {:.1} N), \
         path error {:.3} m; with estimation+feedback peak {:.2} N, bias estimate error {:.3} deg, \
         within 0.5 deg after {:?} s, peak path error {:.4} m",
        none.peak_internal,
        none.internal_at_10s,
        none.peak_path_error,
        with.peak_internal,
        with.final_angle_deg,
        with.converge_time,
        with.peak_path_error
    );
    assert!(none.internal_at_10s > 10.0, "the bias must build stress");
    assert!(with.peak_internal < 10.0);
    assert!(with.final_angle_deg < 0.5);
    assert!(with.converge_time.unwrap() < 10.0);
    assert!(with.peak_path_error < 0.03);
    eprintln!(
        "  converged flag of arm 4 from {:?} s",
        with.converged_flag_at
    );
    assert!(with.converged_flag_at.is_some());

    // with the JR3-like sensor noise of coop_world (0.1 N, 0.005 N m per axis, white at 1 kHz)
    let mut o = Options::none();
    o.estimation = Some(straight_estimators(&nominal, 0));
    o.feedback = Some(feedback(0.5));
    let noisy = straight_bias_noisy(o, 5.0, (0.1, 0.005));
    eprintln!(
        "  with sensor noise: peak internal {:.2} N, bias estimate error {:.3} deg, within 0.5 deg after \
         {:?} s, peak path error {:.4} m, converged flag from {:?} s",
        noisy.peak_internal,
        noisy.final_angle_deg,
        noisy.converge_time,
        noisy.peak_path_error,
        noisy.converged_flag_at
    );
    assert!(noisy.peak_internal < 10.0 && noisy.final_angle_deg < 0.5);
    assert!(noisy.converge_time.unwrap() < 10.0 && noisy.peak_path_error < 0.03);

    // the team data path one step late (the net object wrench of step k-1, as the arm node takes it)
    let mut o = Options::none();
    o.estimation = Some(straight_estimators(&nominal, 0));
    o.feedback = Some(feedback(0.5));
    o.object_wrench_one_step_late = true;
    let late = straight_bias(o, 5.0);
    eprintln!(
        "  object wrench one step late: peak internal {:.2} N, bias estimate error {:.3} deg after {:?} s, \
         peak path error {:.4} m",
        late.peak_internal, late.final_angle_deg, late.converge_time, late.peak_path_error
    );
    assert!(late.peak_internal < 10.0 && late.final_angle_deg < 0.5 && late.peak_path_error < 0.03);

    // the estimator must get back what the feedback relieves, K xi + D xi_dot: with the relieved error
    // only, the dead zone masks part of the bias and the feedback offset winds up against the remaining
    // drift; with K xi only, the damping is lost and a fast feedback makes the estimate oscillate slowly
    for gain in [0.5, 2.0] {
        let mut times = Vec::new();
        for input in [
            EstimatorInput::PlusRelieved,
            EstimatorInput::PlusStiffness,
            EstimatorInput::Relieved,
        ] {
            let mut o = Options::none();
            o.estimation = Some(straight_estimators(&nominal, 0));
            o.feedback = Some(feedback(gain));
            o.estimator_input = input;
            let r = straight_bias(o, 5.0);
            eprintln!(
                "  k_I {gain}, estimator fed {input:?}: peak internal {:.2} N, bias error {:.3} deg, within \
                 0.5 deg after {:?} s, peak path error {:.4} m",
                r.peak_internal, r.final_angle_deg, r.converge_time, r.peak_path_error
            );
            times.push((r.converge_time.unwrap_or(f64::INFINITY), r.peak_path_error));
        }
        assert!(times[0].0 < 5.0 && times[0].1 < 0.01, "{times:?}");
        assert!(
            times[0].0 <= times[1].0 && times[0].1 <= times[2].1,
            "{times:?}"
        );
    }

    // estimation alone (the impedance damping dissipates) and feedback alone
    let mut o = Options::none();
    o.estimation = Some(straight_estimators(&nominal, 0));
    let est_only = straight_bias(o, 5.0);
    let mut o = Options::none();
    o.feedback = Some(feedback(0.5));
    let fb_only = straight_bias(o, 5.0);
    eprintln!(
        "  estimation only: peak internal {:.2} N, bias error {:.3} deg after {:?} s, path {:.4} m; \
         feedback only: peak internal {:.2} N (at 10 s {:.2} N), path {:.4} m",
        est_only.peak_internal,
        est_only.final_angle_deg,
        est_only.converge_time,
        est_only.peak_path_error,
        fb_only.peak_internal,
        fb_only.internal_at_10s,
        fb_only.peak_path_error
    );
    assert!(est_only.final_angle_deg < 0.5 && est_only.peak_internal < 10.0);
    assert!(fb_only.internal_at_10s < 0.5 * none.internal_at_10s);
}

/// Two arms on a 1.2 m bar, 5 deg bias on arm 2, the object moving along the bar (the bias drives the
/// arms apart/together): with arm 1 as reference the estimate converges to the truth; without a
/// reference both estimates move (the common mode is free) and only their difference converges.
#[test]
#[cfg_attr(
    debug_assertions,
    ignore = "long closed-loop run: cargo test --release"
)]
fn two_arms_bias_converges_and_common_mode_needs_a_reference() {
    let truth = [
        GraspGeometry::new(
            Vector3::new(0.6, 0.0, 0.0),
            UnitQuaternion::from_axis_angle(&Vector3::z_axis(), std::f64::consts::PI),
        ),
        GraspGeometry::new(Vector3::new(-0.6, 0.0, 0.0), UnitQuaternion::identity()),
    ];
    let nominal = [truth[0], yaw_biased(truth[1], 5.0)];
    let run = |reference: Option<usize>| {
        let mut o = Options::<2>::none();
        let mut p = straight_estimators(&nominal, usize::MAX);
        if let Some(r) = reference {
            p[r].reference_arm = true;
        }
        o.estimation = Some(p);
        let mut team = Team::new(truth, nominal, 2.0, o);
        let dur = trapezoid_duration(2.0, 0.1, 0.1);
        let mut t_in = None;
        for k in 0..((dur / TS) as usize) {
            // diagonal motion in the plane: along and across the bar
            let v = trapezoid(k as f64 * TS, 2.0, 0.1, 0.1) * std::f64::consts::FRAC_1_SQRT_2;
            team.step(&Vector6::new(v, v, 0.0, 0.0, 0.0, 0.0));
            let rel = (team.arms[0].grasp.eta.inverse() * truth[0].eta)
                * (truth[1].eta.inverse() * team.arms[1].grasp.eta);
            if rel.angle() > 0.5f64.to_radians() {
                t_in = None;
            } else if t_in.is_none() {
                t_in = Some(team.t);
            }
        }
        let rel = (team.arms[0].grasp.eta.inverse() * truth[0].eta)
            * (truth[1].eta.inverse() * team.arms[1].grasp.eta);
        (
            team.orientation_error(0).to_degrees(),
            team.orientation_error(1).to_degrees(),
            rel.angle().to_degrees(),
            t_in,
            team.arms[1].est.converged,
        )
    };
    let (e1, e2, rel, t_in, conv) = run(Some(0));
    eprintln!(
        "2 arms, reference arm 1: estimate errors {e1:.3} / {e2:.3} deg, relative {rel:.3} deg, \
         within 0.5 deg from {t_in:?} s, converged flag {conv}"
    );
    assert_eq!(e1, 0.0);
    assert!(e2 < 0.5 && t_in.unwrap() < 10.0 && conv);
    let (f1, f2, frel, _, _) = run(None);
    eprintln!(
        "2 arms, no reference: estimate errors {f1:.3} / {f2:.3} deg, relative {frel:.3} deg"
    );
    assert!(frel < 0.5, "the observable difference converges");
    assert!(
        f1 > 1.0,
        "the common mode is shared by both arms ({f1} deg)"
    );
}

/// Grasp point 4 off by (10, 5) cm, the object turning on an arc (0.1 rad/s about a vertical axis 1 m
/// to its left, ramped: a constant body twist direction).
/// On the arc only two of (yaw, rho_x, rho_y) are observable (module doc of grasp_estimation), so the
/// arc runs with the position estimate only; with both estimates the commanded velocity converges.
fn grasp_point_run(
    motion: &dyn Fn(f64) -> Vector6<f64>,
    duration: f64,
    estimate: Option<(bool, bool)>,
    with_feedback: bool,
    rebuild_split: bool,
) -> (Vector3<f64>, f64, Option<f64>, f64, f64, f64, GraspGeometry) {
    let truth = paper_grasps();
    let mut nominal = truth;
    nominal[3].rho += Vector3::new(0.10, 0.05, 0.0);
    let mut o = Options::<4>::none();
    if let Some((orientation, position)) = estimate {
        let mut p = estimators(&nominal, 0);
        for q in p.iter_mut() {
            q.estimate_orientation = orientation;
            q.estimate_position = position;
        }
        o.estimation = Some(p);
    }
    if with_feedback {
        o.feedback = Some(feedback(0.5));
    }
    let mut team = Team::new(truth, nominal, 3.2, o);
    let mut peak: f64 = 0.0;
    let mut t_in = None;
    // every 100 ms the grasp-matrix split may be rebuilt from the current estimates
    for k in 0..((duration / TS) as usize) {
        team.step(&motion(k as f64 * TS));
        peak = peak.max(
            team.internal_force_norms()
                .iter()
                .cloned()
                .fold(0.0, f64::max),
        );
        if team.position_error(3).norm() > 0.01 {
            t_in = None;
        } else if t_in.is_none() {
            t_in = Some(team.t);
        }
        if rebuild_split && estimate.is_some() && k % 100 == 0 {
            team.rebuild_from_estimates();
        }
    }
    (
        team.position_error(3),
        peak,
        t_in,
        team.orientation_error(3).to_degrees(),
        (0..3)
            .map(|i| team.position_error(i).norm())
            .fold(0.0, f64::max),
        team.path_error(),
        team.arms[3].grasp,
    )
}

#[test]
#[cfg_attr(
    debug_assertions,
    ignore = "long closed-loop run: cargo test --release"
)]
fn grasp_point_offset_converges_on_rotating_motions() {
    let arc_dur = trapezoid_duration(2.0, 0.1, 0.1);
    let arc = move |t: f64| {
        let w = trapezoid(t, 2.0, 0.1, 0.1);
        Vector6::new(w * 1.0, 0.0, 0.0, 0.0, 0.0, w)
    };
    let (_, peak_none, _, _, _, path_none, _) =
        grasp_point_run(&arc, arc_dur + 1.0, None, false, false);
    let (err, peak, t_in, _, others, path, _) =
        grasp_point_run(&arc, arc_dur + 1.0, Some((false, true)), false, true);
    let (err_fb, peak_fb, t_in_fb, _, _, path_fb, _) =
        grasp_point_run(&arc, arc_dur + 1.0, Some((false, true)), true, true);
    // the split built once from the nominal grasp points (as a node does that reads team.rho once)
    let (err_nom, _, t_in_nom, _, _, _, _) =
        grasp_point_run(&arc, arc_dur + 1.0, Some((false, true)), false, false);
    let (err_nom_fb, _, t_in_nom_fb, _, _, _, _) =
        grasp_point_run(&arc, arc_dur + 1.0, Some((false, true)), true, false);
    eprintln!(
        "grasp point 4 off (10, 5) cm, arc 2 rad: without estimation peak internal {peak_none:.2} N, \
         path {path_none:.4} m; position estimation: error ({:.4}, {:.4}) m = {:.4} m, under 1 cm from \
         {t_in:?} s, peak internal {peak:.2} N, other arms within {others:.4} m, path {path:.4} m; with \
         feedback too: error {:.4} m, under 1 cm from {t_in_fb:?} s, peak {peak_fb:.2} N, path {path_fb:.4} m",
        err.x,
        err.y,
        err.norm(),
        err_fb.norm()
    );
    eprintln!(
        "  split from the nominal grasp points (not rebuilt): error {:.4} m (under 1 cm from \
         {t_in_nom:?} s), with feedback {:.4} m (from {t_in_nom_fb:?} s)",
        err_nom.norm(),
        err_nom_fb.norm()
    );
    assert!(err.norm() < 0.01 && t_in.is_some());
    assert!(err_fb.norm() < 0.01);
    assert!(err_nom.norm() < 0.01 && err_nom_fb.norm() < 0.01);
    assert!(peak < 0.5 * peak_none);

    // both estimates on the arc: the internal force is removed, but the split between yaw and rho is
    // not observable with a constant body twist: the estimate ends on the line of grasps that command
    // the true grasp-point velocity (what internal forces can see), not at the true grasp; the other
    // arms' estimates share the correction, so the velocity error of arm 4 alone falls by ~80 %, not to 0
    let (err_both, peak_both, _, yaw_both, _, _, est) =
        grasp_point_run(&arc, arc_dur + 1.0, Some((true, true)), false, true);
    let cruise = arc(0.5 * arc_dur);
    let truth = paper_grasps()[3];
    let mut start = truth;
    start.rho += Vector3::new(0.10, 0.05, 0.0);
    let v_err0 =
        (desired_ee_velocity(&start, &cruise) - desired_ee_velocity(&truth, &cruise)).norm();
    let v_err = (desired_ee_velocity(&est, &cruise) - desired_ee_velocity(&truth, &cruise)).norm();
    eprintln!(
        "  arc, orientation and position estimated: rho error {:.4} m, yaw error {yaw_both:.3} deg, \
         commanded-velocity error {:.2} mm/s (from {:.2} mm/s), peak internal {peak_both:.2} N",
        err_both.norm(),
        v_err * 1e3,
        v_err0 * 1e3
    );
    assert!(peak_both < 0.5 * peak_none);
    assert!(v_err < 0.25 * v_err0);
}

/// Object at rest, a 20 N push along x then a 30 N m push about z: the object deflection under the push
/// is the same with and without the internal-force feedback (stiffness metric), even with an internal
/// preload (arm 4 placed 1 cm off) that the feedback removes before the push. Identical to 0.5 % (the
/// 30 N m push turns the object by 8 deg: the split is exact to first order in the rotation).
#[test]
#[cfg_attr(
    debug_assertions,
    ignore = "long closed-loop run: cargo test --release"
)]
fn push_deflection_is_the_same_with_and_without_feedback() {
    let truth = paper_grasps();
    let run = |with_feedback: bool, push: Vector6<f64>| {
        let mut o = Options::<4>::none();
        if with_feedback {
            o.feedback = Some(feedback(1.0));
        }
        let mut team = Team::new(truth, truth, 3.2, o);
        team.arms[3].x_d.translation.vector.y += 0.01;
        let zero = Vector6::zeros();
        for _ in 0..8000 {
            team.step(&zero);
        }
        let pre = team.object;
        let pre_internal = team.internal_force_norms()[3];
        team.external = push;
        let mut traj = Vec::new();
        for k in 0..6000 {
            team.step(&zero);
            if k % 10 == 0 {
                let d = team.object.translation.vector - pre.translation.vector;
                let r = (team.object.rotation * pre.rotation.inverse()).scaled_axis();
                traj.push(Vector6::new(d.x, d.y, d.z, r.x, r.y, r.z));
            }
        }
        (traj, pre_internal)
    };
    for (name, push) in [
        ("20 N along x", Vector6::new(20.0, 0.0, 0.0, 0.0, 0.0, 0.0)),
        (
            "30 N m about z",
            Vector6::new(0.0, 0.0, 0.0, 0.0, 0.0, 30.0),
        ),
    ] {
        let (a, pre_a) = run(false, push);
        let (b, pre_b) = run(true, push);
        let last = a.last().unwrap();
        let max_diff = a
            .iter()
            .zip(&b)
            .map(|(x, y)| (x - y).norm())
            .fold(0.0, f64::max);
        eprintln!(
            "push {name}: steady deflection ({:.5} m, {:.5} rad), max difference with/without feedback \
             {max_diff:.2e} (relative {:.2e}); preload internal force on arm 4 {pre_a:.2} N without, \
             {pre_b:.3} N with the feedback",
            last.fixed_rows::<3>(0).norm(),
            last.fixed_rows::<3>(3).norm(),
            max_diff / last.norm()
        );
        assert!(last.norm() > 1e-3);
        assert!(max_diff < 5e-3 * last.norm(), "{name}: {max_diff}");
        assert!(pre_b < 0.05 * pre_a, "the feedback removed the preload");
    }
}

/// 100 N load (10.19 kg), shares (0.3, 0.2, 0.2, 0.3): the arms carry 30/20/20/30 N, and the
/// internal-force feedback (regulating to the distribution's internal part) keeps the shares; a feedback
/// regulating to zero internal force would erase them.
#[test]
#[cfg_attr(
    debug_assertions,
    ignore = "long closed-loop run: cargo test --release"
)]
fn load_shares_are_kept_by_the_feedback() {
    let truth = paper_grasps();
    let run = |with_feedback: bool, to_distribution: bool| {
        let mut o = Options::<4>::none();
        o.shares = [0.3, 0.2, 0.2, 0.3];
        if with_feedback {
            o.feedback = Some(feedback(1.0));
        }
        o.feedback_to_distribution = to_distribution;
        let mut team = Team::new(truth, truth, 100.0 / 9.81, o);
        // a 5 deg bias-free slow motion, then rest
        for k in 0..15_000 {
            let v = if k < 5000 { 0.05 } else { 0.0 };
            team.step(&Vector6::new(v, 0.0, 0.0, 0.0, 0.0, 0.0));
        }
        let fz: [f64; 4] = core::array::from_fn(|i| -team.arms[i].load[2]);
        fz
    };
    let none = run(false, true);
    let fb = run(true, true);
    let zero = run(true, false);
    eprintln!(
        "100 N, shares 0.3/0.2/0.2/0.3: arm loads without feedback {none:.2?} N, with feedback {fb:.2?} N, \
         feedback to zero internal force {zero:.2?} N"
    );
    let want = [30.0, 20.0, 20.0, 30.0];
    for i in 0..4 {
        assert!((fb[i] - want[i]).abs() < 0.3, "arm {i}: {}", fb[i]);
        assert!((none[i] - want[i]).abs() < 1.0);
    }
    assert!(
        (zero[0] - 30.0).abs() > 3.0,
        "regulating to zero erases the shares"
    );
}

/// The paper's figure eight with the 5 deg bias on grasp 4: standard deviation of arm 4's internal force
/// with estimation + feedback against without.
#[test]
#[cfg_attr(
    debug_assertions,
    ignore = "long closed-loop run: cargo test --release"
)]
fn figure_eight_bias_internal_force_spread_drops() {
    let truth = paper_grasps();
    let mut nominal = truth;
    nominal[3] = yaw_biased(truth[3], 5.0);
    let traj = FigureEight::paper();
    let run = |options: bool| {
        let mut o = Options::<4>::none();
        if options {
            o.estimation = Some(estimators(&nominal, 0));
            o.feedback = Some(feedback(0.5));
        }
        let mut team = Team::new(truth, nominal, 3.2, o);
        let n = (traj.duration() / TS) as usize;
        let (mut s, mut s2) = (0.0, 0.0);
        for k in 0..n {
            team.step(&traj.sample(k as f64 * TS).body_twist());
            let f = team.internal_force_norms()[3];
            s += f;
            s2 += f * f;
        }
        let m = s / n as f64;
        (
            (s2 / n as f64 - m * m).max(0.0).sqrt(),
            team.orientation_error(3).to_degrees(),
        )
    };
    let (sd_none, _) = run(false);
    let (sd_with, err) = run(true);
    eprintln!(
        "figure eight, 5 deg bias: sigma(|f_int,4|) {sd_none:.3} N without, {sd_with:.3} N with \
         estimation + feedback ({:.1} % lower), final bias estimate error {err:.3} deg",
        100.0 * (1.0 - sd_with / sd_none)
    );
    assert!(sd_with < 0.2 * sd_none);
}

/// Short version of the closed loop that also runs unoptimised: two arms, 5 deg bias on arm 2, 6 s
/// of motion along and across the bar; estimation + feedback must cut the internal force and most of
/// the bias.
#[test]
fn short_two_arm_closed_loop() {
    let truth = [
        GraspGeometry::new(
            Vector3::new(0.6, 0.0, 0.0),
            UnitQuaternion::from_axis_angle(&Vector3::z_axis(), std::f64::consts::PI),
        ),
        GraspGeometry::new(Vector3::new(-0.6, 0.0, 0.0), UnitQuaternion::identity()),
    ];
    let nominal = [truth[0], yaw_biased(truth[1], 5.0)];
    let run = |options: bool| {
        let mut o = Options::<2>::none();
        if options {
            o.estimation = Some(estimators(&nominal, 0));
            o.feedback = Some(feedback(0.5));
        }
        let mut team = Team::new(truth, nominal, 2.0, o);
        let mut peak: f64 = 0.0;
        for k in 0..6000 {
            let v = 0.1 * (k as f64 / 1000.0).min(1.0) * std::f64::consts::FRAC_1_SQRT_2;
            team.step(&Vector6::new(v, v, 0.0, 0.0, 0.0, 0.0));
            peak = peak.max(team.internal_force_norms()[1]);
        }
        (peak, team.orientation_error(1).to_degrees())
    };
    let (peak_none, err_none) = run(false);
    let (peak, err) = run(true);
    eprintln!(
        "short 2-arm run: peak internal {peak_none:.2} N -> {peak:.2} N, bias {err_none:.2} -> {err:.3} deg"
    );
    assert!((err_none - 5.0).abs() < 1e-9);
    assert!(err < 1.0 && peak < 0.5 * peak_none);
}

/// The node suite's case: arm 4 feels a constant internal force that is no grasp error (the ~2 N grip
/// squeeze / preload the sim shows at rest), the feedback is translational only (k_I = 2 1/s), and the
/// motions are the scenarios' (arc 1 m, 0.05 rad/s, 90 deg; 5 m straight at 0.1 m/s). A dead zone wide
/// enough to hide the squeeze (2.5 N) stalls the estimate (what the node suite showed: arc 1.48 cm,
/// transport 1.16 deg); the washout removes the squeeze instead, so the dead zone can stay at the noise
/// level (0.3 N). Returns (error at 20 s, error at the end, time after which it stays within the target,
/// error when the converged flag first fired).
fn node_like_run(arc: bool, dead_zone: f64, washout: f64) -> (f64, f64, Option<f64>, Option<f64>) {
    let truth = paper_grasps();
    let mut nominal = truth;
    if arc {
        nominal[3].rho += Vector3::new(0.10, 0.05, 0.0);
    } else {
        nominal[3] = yaw_biased(truth[3], 5.0);
    }
    let mut o = Options::<4>::none();
    o.estimation = Some(core::array::from_fn(|i| {
        let mut p = GraspEstimationParams::new(TS, nominal[i]);
        p.reference_arm = i != 3;
        p.estimate_orientation = !arc;
        p.estimate_position = arc;
        p.dead_zone_force = dead_zone;
        p.dead_zone_torque = 0.1;
        p.washout_time_constant = washout;
        p
    }));
    o.feedback = Some(
        InternalForceFeedbackParams::new(TS, 2.0, ImpedanceGains::paper().k, 0.1, 0.0).unwrap(),
    );
    let mut team = Team::new(truth, nominal, 3.2, o);
    team.offset[3] = Vector6::new(0.0, 2.0, 0.0, 0.0, 0.0, 0.0);
    let (dur, dist, vmax) = if arc {
        (34.0, std::f64::consts::FRAC_PI_2, 0.05)
    } else {
        (52.0, 5.0, 0.1)
    };
    let target = if arc { 0.01 } else { 0.5f64.to_radians() };
    let err = |t: &Team<4>| {
        if arc {
            t.position_error(3).norm()
        } else {
            t.orientation_error(3)
        }
    };
    let (mut at20, mut last_bad, mut flag) = (0.0, 0.0, None);
    for k in 0..((dur / TS) as usize) {
        let w = trapezoid(k as f64 * TS, dist, vmax, vmax);
        let tw = if arc {
            Vector6::new(w, 0.0, 0.0, 0.0, 0.0, w)
        } else {
            Vector6::new(w, 0.0, 0.0, 0.0, 0.0, 0.0)
        };
        team.step(&tw);
        let e = err(&team);
        if k == 20_000 {
            at20 = e;
        }
        if e > target {
            last_bad = team.t;
        }
        if flag.is_none() && team.arms[3].est.converged {
            flag = Some(e);
        }
    }
    let end = err(&team);
    (at20, end, (end <= target).then_some(last_bad), flag)
}

#[test]
#[cfg_attr(
    debug_assertions,
    ignore = "long closed-loop run: cargo test --release"
)]
fn a_constant_internal_force_is_washed_out_not_hidden_in_the_dead_zone() {
    for arc in [true, false] {
        let unit = |x: f64| if arc { x * 100.0 } else { x.to_degrees() };
        let wide = node_like_run(arc, 2.5, 0.0);
        let washed = node_like_run(arc, 0.3, 10.0);
        let narrow = node_like_run(arc, 0.3, 0.0);
        eprintln!(
            "{}: 2 N squeeze on arm 4; dead zone 2.5 N: {:.3} at 20 s, {:.3} at the end (within from \
             {:?} s, flag at {:?}); 0.3 N + 10 s washout: {:.3} / {:.3} (within from {:?} s, flag at \
             error {:?}); 0.3 N without washout: {:.3} / {:.3} ({})",
            if arc { "arc, grasp point (cm)" } else { "transport, bias (deg)" },
            unit(wide.0),
            unit(wide.1),
            wide.2,
            wide.3.map(unit),
            unit(washed.0),
            unit(washed.1),
            washed.2,
            washed.3.map(unit),
            unit(narrow.0),
            unit(narrow.1),
            if arc { "cm" } else { "deg" }
        );
        let target = if arc { 0.01 } else { 0.5f64.to_radians() };
        // the wide dead zone holds the estimate off the truth well into the run
        if arc {
            assert!(wide.0 > 2.0 * target, "arc stall at 20 s: {}", wide.0);
        }
        // the washout: within the target in < 10 s (transport) / by 20 s (arc), and stays
        assert!(washed.0 < target && washed.1 < target, "{washed:?}");
        if !arc {
            assert!(washed.2.unwrap() < 10.0, "{washed:?}");
        }
        // the converged flag only fires once the estimate is within the tolerance it certifies
        for r in [wide, washed] {
            if let Some(e) = r.3 {
                assert!(e < target, "flag fired at error {e}");
            }
        }
        assert!(washed.3.is_some(), "the washed-out estimate converges");
    }
}
