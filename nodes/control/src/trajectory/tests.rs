//! Closed-form and finite-difference checks of every generator.

use super::*;
use nalgebra::UnitQuaternion;
use std::f64::consts::FRAC_PI_2;

fn check_derivatives<T: Trajectory>(tr: &T, skip: &[f64]) {
    let h = 1e-5;
    let n = 2000;
    for k in 1..n {
        let t = tr.duration() * k as f64 / n as f64;
        if skip.iter().any(|s| (t - s).abs() < 1e-3) {
            continue;
        }
        let a = tr.sample(t - h);
        let b = tr.sample(t + h);
        let c = tr.sample(t);
        let v = (b.pose.translation.vector - a.pose.translation.vector) / (2.0 * h);
        let w = (b.pose.rotation * a.pose.rotation.inverse()).scaled_axis() / (2.0 * h);
        assert!(
            (v - c.twist.fixed_rows::<3>(0)).norm() < 1e-7,
            "t={t}: v {v} vs {}",
            c.twist
        );
        assert!((w - c.twist.fixed_rows::<3>(3)).norm() < 1e-7, "t={t}");
        let acc = (b.twist - a.twist) / (2.0 * h);
        assert!(
            (acc - c.acceleration).norm() < 1e-5,
            "t={t}: {acc} vs {}",
            c.acceleration
        );
    }
}

#[test]
fn figure_eight_matches_paper() {
    let f = FigureEight::paper();
    assert!((f.duration() - 41.0).abs() < 1e-12);
    assert!((f.v_max() - 0.0785).abs() < 1e-4);
    let mut vmax: f64 = 0.0;
    let (mut ymin, mut ymax, mut xmin, mut xmax) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
    for k in 0..=41000 {
        let s = f.sample(k as f64 * 0.001);
        vmax = vmax.max(s.twist.norm());
        let p = s.pose.translation.vector;
        ymin = ymin.min(p.y);
        ymax = ymax.max(p.y);
        xmin = xmin.min(p.x);
        xmax = xmax.max(p.x);
        assert!(s.pose.rotation.angle() < 1e-15);
    }
    assert!((vmax - f.v_max()).abs() < 1e-9);
    assert!(
        (ymax - 0.5).abs() < 1e-6
            && (ymin + 0.5).abs() < 1e-6
            && (xmax - 0.25).abs() < 1e-6
            && (xmin + 0.25).abs() < 1e-6
    );
    // upper loop first: y > 0 during the first half
    assert!(f.sample(10.5).pose.translation.y > 0.49);
    assert!(f.sample(30.5).pose.translation.y < -0.49);
    // starts and ends at rest at the origin, zero acceleration at both ends
    for t in [0.0, 41.0] {
        let s = f.sample(t);
        assert!(
            s.pose.translation.vector.norm() < 1e-12
                && s.twist.norm() < 1e-15
                && s.acceleration.norm() < 1e-15,
            "{t}"
        );
    }
    check_derivatives(&f, &[20.5]);
    // velocity continuous at the crossing, acceleration flips
    let a = f.sample(20.5 - 1e-9);
    let b = f.sample(20.5 + 1e-9);
    assert!((a.twist - b.twist).norm() < 1e-9);
    assert!((a.acceleration[1] + b.acceleration[1]).abs() < 1e-9 && a.acceleration[1] > 0.0);
}

#[test]
fn figure_eight_without_ramp_is_40s() {
    let f = FigureEight::new(Isometry3::identity(), 0.5, 20.0, 0.0).unwrap();
    assert_eq!(f.duration(), 40.0);
    let s = f.sample(5.0);
    assert!((s.pose.translation.vector - Vector3::new(0.25, 0.25, 0.0)).norm() < 1e-12);
    assert!(FigureEight::new(Isometry3::identity(), -1.0, 20.0, 0.0).is_err());
    assert!(FigureEight::new(Isometry3::identity(), 0.5, 20.0, 30.0).is_err());
}

#[test]
fn straight_line_profile() {
    let a = Isometry3::identity();
    let b = Isometry3::from_parts(
        Vector3::new(1.0, 0.5, 0.0).into(),
        UnitQuaternion::from_euler_angles(0.0, 0.0, 0.8),
    );
    let l = StraightLine::new(a, b, 0.2, 0.1, 0.3, 0.2).unwrap();
    let end = l.sample(l.duration());
    assert!((end.pose.translation.vector - b.translation.vector).norm() < 1e-12);
    assert!(end.pose.rotation.angle_to(&b.rotation) < 1e-12);
    let mut vmax: f64 = 0.0;
    for k in 0..=1000 {
        let s = l.sample(l.duration() * k as f64 / 1000.0);
        vmax = vmax.max(s.twist.fixed_rows::<3>(0).norm());
        assert!(s.twist.fixed_rows::<3>(3).norm() <= 0.3 + 1e-12);
    }
    assert!((vmax - 0.2).abs() < 1e-9);
    let ta = l.profile.t_acc;
    check_derivatives(&l, &[ta, l.duration() - ta]);
    // triangular profile for a short move
    let c = Isometry3::translation(0.01, 0.0, 0.0);
    let s = StraightLine::new(a, c, 0.2, 0.1, 0.3, 0.2).unwrap();
    assert!((s.duration() - 2.0 * (0.01f64 / 0.1).sqrt()).abs() < 1e-12);
}

#[test]
fn waypoint_path_is_smooth_and_rests_at_waypoints() {
    let w = [
        (Isometry3::translation(1.0, 0.0, 0.0), 5.0),
        (
            Isometry3::from_parts(
                Vector3::new(1.0, 1.0, 0.2).into(),
                UnitQuaternion::from_euler_angles(0.0, 0.0, 1.0),
            ),
            4.0,
        ),
        (Isometry3::translation(3.0, 1.0, 0.0), 6.0),
    ];
    let p = WaypointPath::new(Isometry3::identity(), &w).unwrap();
    assert_eq!(p.duration(), 15.0);
    for t in [5.0, 9.0, 15.0] {
        assert!(p.sample(t).twist.norm() < 1e-12);
    }
    assert!((p.sample(9.0).pose.translation.vector - Vector3::new(1.0, 1.0, 0.2)).norm() < 1e-12);
    check_derivatives(&p, &[]);
    assert!(WaypointPath::new(Isometry3::identity(), &[(Isometry3::identity(), 0.0)]).is_err());
}

#[test]
fn issue9_straight_transport_5m() {
    // 5 m at 0.1 m/s with 0.1 m/s^2 ramps: 1 s up (0.05 m), 49 s cruise (4.9 m), 1 s down: 51 s
    let a = Isometry3::translation(0.0, 0.0, 0.9);
    let b = Isometry3::translation(5.0, 0.0, 0.9);
    let l = StraightLine::new(a, b, 0.1, 0.1, 1.0, 1.0).unwrap();
    assert!((l.duration() - 51.0).abs() < 1e-9, "{}", l.duration());
    assert!((l.sample(25.0).twist[0] - 0.1).abs() < 1e-12);
    assert!((l.sample(0.5).acceleration[0] - 0.1).abs() < 1e-12);
    assert!((l.sample(51.0).pose.translation.x - 5.0).abs() < 1e-12);
}

#[test]
fn rotating_arc_turns_about_its_centre() {
    let start = Isometry3::translation(0.0, 0.0, 0.9);
    let arc = RotatingArc::new(start, 0.5, FRAC_PI_2, 0.05, 0.05, 0.1, 0.1).unwrap();
    // centre on the left (+y) for a positive turn; radius-limited rates: w = 0.1, alpha = 0.1
    assert!((arc.centre - Vector3::new(0.0, 0.5, 0.9)).norm() < 1e-12);
    let end = arc.sample(arc.duration());
    assert!((end.pose.translation.vector - Vector3::new(0.5, 0.5, 0.9)).norm() < 1e-12);
    assert!((end.pose.rotation.angle() - FRAC_PI_2).abs() < 1e-12);
    // trapezoid in theta: 1 s ramps at 0.1 rad/s^2, cruise 0.1 rad/s
    assert!((arc.duration() - (FRAC_PI_2 / 0.1 + 1.0)).abs() < 1e-9);
    let mid = arc.sample(0.5 * arc.duration());
    assert!((mid.twist[5] - 0.1).abs() < 1e-12);
    assert!((mid.twist.fixed_rows::<3>(0).norm() - 0.05).abs() < 1e-12);
    // every sample keeps its distance to the centre and its pose relative to the radius
    for k in 0..=100 {
        let s = arc.sample(arc.duration() * k as f64 / 100.0);
        let r = s.pose.translation.vector - arc.centre;
        assert!((r.norm() - 0.5).abs() < 1e-12);
        let radial_in_body = s.pose.rotation.inverse() * r;
        assert!((radial_in_body - Vector3::new(0.0, -0.5, 0.0)).norm() < 1e-12);
    }
    check_derivatives(&arc, &[1.0, arc.duration() - 1.0]);
    // a right turn has its centre on the right; in place: no translation
    let right = RotatingArc::new(start, 0.5, -1.0, 0.05, 0.05, 0.1, 0.1).unwrap();
    assert!((right.centre - Vector3::new(0.0, -0.5, 0.9)).norm() < 1e-12);
    let spin = RotatingArc::new(start, 0.0, 1.0, 0.05, 0.05, 0.2, 0.1).unwrap();
    let s = spin.sample(3.0);
    assert!((s.pose.translation.vector - start.translation.vector).norm() < 1e-15);
    assert!(s.twist[5] > 0.0);
    check_derivatives(&spin, &[2.0, spin.duration() - 2.0]);
    assert!(RotatingArc::new(start, -1.0, 1.0, 0.1, 0.1, 0.1, 0.1).is_err());
    assert!(RotatingArc::new(start, 1.0, 0.0, 0.1, 0.1, 0.1, 0.1).is_err());
    assert!(RotatingArc::new(start, 1.0, 1.0, 0.1, 0.0, 0.1, 0.1).is_err());
}

#[test]
fn hold_stays_at_rest() {
    let p = Isometry3::translation(0.0, 0.0, 0.9);
    let h = Hold::new(p, 8.0).unwrap();
    assert_eq!(h.duration(), 8.0);
    let s = h.sample(3.0);
    assert_eq!(s.pose, p);
    assert_eq!(s.twist, Vector6::zeros());
    assert!(Hold::new(p, -1.0).is_err());
}

#[test]
fn body_twist_rotates_into_object_frame() {
    let s = TrajectorySample {
        pose: Isometry3::from_parts(
            Vector3::zeros().into(),
            UnitQuaternion::from_euler_angles(0.0, 0.0, std::f64::consts::FRAC_PI_2),
        ),
        twist: Vector6::new(1.0, 0.0, 0.0, 0.0, 0.0, 1.0),
        acceleration: Vector6::zeros(),
    };
    let b = s.body_twist();
    assert!((b - Vector6::new(0.0, -1.0, 0.0, 0.0, 0.0, 1.0)).norm() < 1e-12);
}
