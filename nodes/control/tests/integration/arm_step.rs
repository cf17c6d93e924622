//! Whole-cycle tests of `arm_step` on the LWR 4+ URDF (coop_model adapter), with perfect joint tracking
//! (`q = q_r`, what the computed-torque loop (12)-(13) aims at).

use coop_control::arm_step::{arm_step, ArmInputs, ArmOutput, ArmParams, ArmState};
use coop_control::base::ee_compensation;
use coop_control::grasp::{GraspDrift, GraspGeometry};
use coop_control::kinematics::{ArmKinematics, ModelKinematics};
use coop_control::trajectory::{FigureEight, Trajectory};
use nalgebra::{Isometry3, SVector, UnitQuaternion, Vector3, Vector6};

fn lwr() -> ModelKinematics<7> {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../urdf/lwr4plus.urdf");
    ModelKinematics::<7>::from_urdf_file(path, "lwr_ee").unwrap()
}

fn q0() -> SVector<f64, 7> {
    SVector::from([0.0, 0.5, 0.0, -1.4, 0.0, -0.7, 0.0])
}

/// Configuration for the figure eight: the object (= gripper 4 frame, eta* = I) has its x axis along base
/// y and its y axis (the eight's long axis) vertical, so the eight lies in the plane x = 0.5 m in front of
/// the shoulder, centred on the wrist: shoulder-wrist distance stays within 0.5..0.71 m, inside the
/// LWR's reach with the elbow limit respected.
fn q_front(kin: &mut ModelKinematics<7>) -> SVector<f64, 7> {
    use coop_control::clik::{clik_step, ClikParams, ClikState};
    let p = ClikParams::new(0.001, kin.limits());
    let mut s = ClikState::new(SVector::from([0.0, 0.8, 0.0, 1.6, 1.5, 1.0, 0.0]));
    let r = nalgebra::Rotation3::from_matrix_unchecked(nalgebra::Matrix3::new(
        0.0, 0.0, 1.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0,
    ));
    let target = Isometry3::from_parts(
        Vector3::new(0.5, 0.228, 0.3105).into(),
        UnitQuaternion::from_rotation_matrix(&r),
    );
    for _ in 0..6000 {
        clik_step(&p, &mut s, kin, &target, &Vector6::zeros());
    }
    let e = coop_control::clik::pose_error(&target, &kin.pose(&s.q_r));
    assert!(e.norm() < 1e-6, "IK for the start pose failed: {e}");
    s.q_r
}

fn inputs(q: SVector<f64, 7>) -> ArmInputs<7> {
    ArmInputs {
        q,
        wrench_sensor: Vector6::zeros(),
        sensor_in_ee: Isometry3::identity(),
        object_twist: Vector6::zeros(),
        platform_compensation: Vector6::zeros(),
    }
}

/// The paper's parameters (4 arms) for arm 4's grasp point on the LWR, with grasp orientation `eta` (w x y z).
fn arm4_params(kin: &ModelKinematics<7>, eta: [f64; 4]) -> ArmParams<7> {
    ArmParams::paper(
        0.001,
        GraspGeometry::from_paper([-0.39, 0.28, 0.0], eta),
        4,
        kin.limits(),
    )
    .unwrap()
}

#[test]
fn rest_is_a_fixed_point() {
    let mut kin = lwr();
    let p = arm4_params(&kin, [1.0, 0.0, 0.0, 0.0]);
    let mut s = ArmState::new(&mut kin, q0());
    let mut q = q0();
    let mut last: Option<ArmOutput<7>> = None;
    for _ in 0..1000 {
        let mut inp = inputs(q);
        // the measured load is exactly this arm's share of the object weight: nothing moves
        let ee = kin.pose(&q);
        let r_bo = ee.rotation; // eta = identity
        let load = coop_control::object::gravity_compensation_wrench(
            4,
            3.2,
            &(r_bo.inverse() * Vector3::new(0.0, 0.0, -9.81)),
            &p.grasp.rho,
        );
        let f = ee.rotation.inverse() * (r_bo * Vector3::new(load[0], load[1], load[2]));
        let t = ee.rotation.inverse() * (r_bo * Vector3::new(load[3], load[4], load[5]));
        inp.wrench_sensor = Vector6::new(f.x, f.y, f.z, t.x, t.y, t.z);
        let out = arm_step(&p, &mut s, &mut kin, &inp);
        assert!(out.delta_f.norm() < 1e-9, "{}", out.delta_f);
        q = out.q_r;
        last = Some(out);
    }
    assert!((q - q0()).norm() < 1e-9);
    assert!(last.unwrap().q_r_dot.norm() < 1e-9);
}

/// Section IV-B: the 5 degree bias on gripper 4 commands `(R_z(-5deg) - I) p_obj(t)` extra motion, about
/// 2 cm too far in +x on the upper loop, as much in -x on the lower loop; matches (9).
#[test]
fn grasp_bias_of_5_deg_drifts_as_eq_9_predicts() {
    let mut kin = lwr();
    let truth = GraspGeometry::from_paper([-0.39, 0.28, 0.0], [1.0, 0.0, 0.0, 0.0]);
    let biased = GraspGeometry::from_paper([-0.39, 0.28, 0.0], [0.999, 0.0, 0.0, 0.0436]);
    let mut p_true = ArmParams::paper(0.001, truth, 4, kin.limits()).unwrap();
    p_true.object_mass = 0.0;
    let mut p_bias = p_true.clone();
    p_bias.grasp = biased;
    let traj = FigureEight::paper();
    let qs = q_front(&mut kin);
    let mut s_true = ArmState::new(&mut kin, qs);
    let mut s_bias = ArmState::new(&mut kin, qs);
    let ee0 = kin.pose(&qs);
    // the object frame in the base frame: R_bo = R_be eta*^-1 = R_be (true grasp is the identity)
    let r_bo = ee0.rotation;
    let mut drift = GraspDrift::new(truth, biased, ee0);
    let (mut q_t, mut q_b) = (qs, qs);
    let delta = 2.0 * 0.0436f64.atan2(0.999);
    let rz = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), -delta);
    let (mut upper_sum, mut upper_n, mut lower_sum, mut lower_n) = (0.0, 0, 0.0, 0);
    let mut upper_max: f64 = 0.0;
    let mut track_err: f64 = 0.0;
    let n = (traj.duration() / 0.001).round() as usize;
    for k in 0..=n {
        let t = k as f64 * 0.001;
        let smp = traj.sample(t);
        let tw = smp.body_twist();
        let p_obj = smp.pose.translation.vector;
        // x_d of cycle k integrates the twists of cycles 0..k-1 (explicit Euler): it is the object
        // position half a sample back, up to O(Ts^2)
        let p_half = traj.sample((t - 0.0005).max(0.0)).pose.translation.vector;
        let mut it = inputs(q_t);
        it.object_twist = tw;
        let ot = arm_step(&p_true, &mut s_true, &mut kin, &it);
        let mut ib = inputs(q_b);
        ib.object_twist = tw;
        let ob = arm_step(&p_bias, &mut s_bias, &mut kin, &ib);
        q_t = ot.q_r;
        q_b = ob.q_r;
        // desired poses of this cycle correspond to the object at time t (integrated up to t)
        let d_true = r_bo.inverse() * (ot.desired_pose.translation.vector - ee0.translation.vector);
        assert!(
            (d_true - p_half).norm() < 1e-6,
            "t={t}: true grasp must follow the object: {d_true} vs {p_half}"
        );
        let d = r_bo.inverse()
            * (ob.desired_pose.translation.vector - ot.desired_pose.translation.vector);
        let expect = rz * p_half - p_half;
        assert!(
            (d - expect).norm() < 2e-6,
            "t={t}: drift {d} vs (R_z(-5deg)-I)p = {expect}"
        );
        // (9) integrated by GraspDrift in the base frame gives the same
        let dd = drift.drift();
        let dd_o = r_bo.inverse() * Vector3::new(dd[0], dd[1], dd[2]);
        assert!(
            (dd_o - d).norm() < 2e-6,
            "t={t}: GraspDrift {dd_o} vs arm_step {d}"
        );
        drift.step(&tw, 0.001);
        if p_obj.y > 0.0 && t > 1.0 && t < 20.0 {
            upper_sum += d.x;
            upper_n += 1;
            upper_max = upper_max.max(d.x);
        }
        if p_obj.y < 0.0 && t > 21.0 && t < 40.0 {
            lower_sum += d.x;
            lower_n += 1;
        }
        track_err = track_err
            .max((ob.reference_pose.translation.vector - ob.ee_pose.translation.vector).norm());
    }
    let upper_mean = upper_sum / upper_n as f64;
    let lower_mean = lower_sum / lower_n as f64;
    // "about 2 cm too far in x during the upper loop": mean delta * r = 2.2 cm, peak delta * 2r = 4.4 cm
    assert!(
        upper_mean > 0.018 && upper_mean < 0.025,
        "upper loop mean x drift {upper_mean}"
    );
    assert!((upper_max - 0.0436).abs() < 1e-3, "{upper_max}");
    assert!(
        lower_mean < -0.018 && lower_mean > -0.025,
        "lower loop mean x drift {lower_mean}"
    );
    // the arm tracks its (biased) reference
    assert!(track_err < 2e-3, "tracking error {track_err}");
    eprintln!("upper-loop mean x drift {upper_mean:.4} m, peak {upper_max:.4} m, lower-loop mean {lower_mean:.4} m, CLIK tracking error {track_err:.2e} m");
}

#[test]
fn constant_push_deflects_by_f_over_k() {
    let mut kin = lwr();
    let mut p = arm4_params(&kin, [1.0, 0.0, 0.0, 0.0]);
    p.object_mass = 0.0;
    let mut s = ArmState::new(&mut kin, q0());
    let x0 = kin.pose(&q0());
    // 10 N along base +y and 0.5 N m about base x, sensor 0.15 m behind the end effector along its -x
    let sensor_in_ee = Isometry3::translation(-0.15, 0.0, 0.0);
    let f_b = Vector3::new(0.0, 10.0, 0.0);
    let m_b = Vector3::new(0.5, 0.0, 0.0);
    let mut q = q0();
    for _ in 0..4000 {
        let ee = kin.pose(&q);
        let sensor = ee * sensor_in_ee;
        // wrench at the end effector -> at the sensor origin, sensor axes
        let tau_s = m_b + (ee.translation.vector - sensor.translation.vector).cross(&f_b);
        let fs = sensor.rotation.inverse() * f_b;
        let ts = sensor.rotation.inverse() * tau_s;
        let mut inp = inputs(q);
        inp.wrench_sensor = Vector6::new(fs.x, fs.y, fs.z, ts.x, ts.y, ts.z);
        inp.sensor_in_ee = sensor_in_ee;
        let out = arm_step(&p, &mut s, &mut kin, &inp);
        assert!((out.wrench_ee - Vector6::new(0.0, 10.0, 0.0, 0.5, 0.0, 0.0)).norm() < 1e-9);
        q = out.q_r;
    }
    let x = kin.pose(&q);
    let dp = x.translation.vector - x0.translation.vector;
    // steady state of (28): 10 N / 200 N/m = 5 cm, 0.5 N m / 10 N m/rad = 0.05 rad (4 s = 4 time constants)
    assert!((dp - Vector3::new(0.0, 0.05, 0.0)).norm() < 1.5e-3, "{dp}");
    let dr = (x.rotation * x0.rotation.inverse()).scaled_axis();
    assert!((dr - Vector3::new(0.05, 0.0, 0.0)).norm() < 2e-3, "{dr}");
}

#[test]
fn platform_compensation_keeps_ee_fixed_in_world() {
    let mut kin = lwr();
    let mut p = arm4_params(&kin, [1.0, 0.0, 0.0, 0.0]);
    p.object_mass = 0.0;
    // arm base on a torso: 5 cm forward, 26 cm left, 1 m up, z axis forward (DESIGN / model_api mount)
    p.base_in_platform = Isometry3::from_parts(
        Vector3::new(0.05, 0.26, 1.0).into(),
        UnitQuaternion::from_euler_angles(0.0, std::f64::consts::FRAC_PI_2, 0.0),
    );
    p.gravity_base = p.base_in_platform.rotation.inverse() * Vector3::new(0.0, 0.0, -9.81);
    let mut s = ArmState::new(&mut kin, q0());
    let mut platform = Isometry3::identity();
    let w0 = platform * p.base_in_platform * kin.pose(&q0());
    let u = Vector3::new(0.08, -0.03, 0.15); // platform twist (v_x, v_y, omega_z), platform frame
    let mut q = q0();
    let mut worst: f64 = 0.0;
    for _ in 0..2000 {
        let mut inp = inputs(q);
        inp.platform_compensation = ee_compensation(&u);
        let out = arm_step(&p, &mut s, &mut kin, &inp);
        q = out.q_r;
        // platform moves by its twist over the step
        let dv = Vector3::new(u.x, u.y, 0.0) * 0.001;
        platform *= Isometry3::from_parts(
            dv.into(),
            UnitQuaternion::from_axis_angle(&Vector3::z_axis(), u.z * 0.001),
        );
        let w = platform * p.base_in_platform * kin.pose(&q);
        worst = worst.max((w.translation.vector - w0.translation.vector).norm());
        worst = worst.max(w.rotation.angle_to(&w0.rotation) * 0.1);
    }
    // 2 s of 8.5 cm/s and 8.6 deg/s platform motion; the end effector stays within a millimetre in the world
    assert!(worst < 1e-3, "{worst}");
}

mod random_inputs {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(32))]
        /// Random configurations, wrenches, object twists and platform terms: the joint reference stays
        /// finite and inside the position and velocity limits, the force is carried over unchanged in
        /// magnitude, and with zero object mass Delta f is the measured end-effector wrench.
        #[test]
        fn arm_step_outputs_are_finite_and_admissible(
            q in proptest::array::uniform7(-1.9..1.9f64),
            w in proptest::array::uniform6(-60.0..60.0f64),
            tw in proptest::array::uniform6(-0.3..0.3f64),
            c in proptest::array::uniform6(-0.2..0.2f64),
            mass in 0.0..10.0f64,
        ) {
            let mut kin = lwr();
            let lim = kin.limits();
            let mut p = ArmParams::paper(0.001, GraspGeometry::from_paper([0.39, -0.24, 0.0], [0.0, 0.0, 0.0, 1.0]), 4, lim).unwrap();
            p.object_mass = mass;
            let q0 = SVector::<f64, 7>::from(q);
            let mut s = ArmState::new(&mut kin, q0);
            let mut qm = q0;
            for _ in 0..40 {
                let inp = ArmInputs {
                    q: qm,
                    wrench_sensor: Vector6::from(w),
                    sensor_in_ee: Isometry3::translation(-0.15, 0.0, 0.0),
                    object_twist: Vector6::from(tw),
                    platform_compensation: Vector6::from(c),
                };
                let out = arm_step(&p, &mut s, &mut kin, &inp);
                prop_assert!(!out.input_rejected);
                let fs = Vector3::new(w[0], w[1], w[2]).norm();
                prop_assert!((out.wrench_ee.fixed_rows::<3>(0).norm() - fs).abs() < 1e-9);
                if mass == 0.0 {
                    prop_assert!((out.delta_f - out.wrench_ee).norm() < 1e-12);
                }
                for k in 0..7 {
                    prop_assert!(out.q_r[k].is_finite() && out.q_r_dot[k].is_finite() && out.q_r_ddot[k].is_finite());
                    prop_assert!(out.q_r[k] >= lim.lower[k] - 1e-9 && out.q_r[k] <= lim.upper[k] + 1e-9);
                    prop_assert!(out.q_r_dot[k].abs() <= lim.velocity[k] + 1e-9);
                }
                qm = out.q_r;
            }
        }
    }

    #[test]
    fn non_finite_inputs_are_rejected_not_propagated() {
        let mut kin = lwr();
        let p = ArmParams::paper(
            0.001,
            GraspGeometry::from_paper([0.39, -0.24, 0.0], [0.0, 0.0, 0.0, 1.0]),
            4,
            kin.limits(),
        )
        .unwrap();
        let mut s = ArmState::new(&mut kin, q0());
        let mut inp = inputs(q0());
        inp.wrench_sensor[2] = f64::NAN;
        inp.q[3] = f64::INFINITY;
        let out = arm_step(&p, &mut s, &mut kin, &inp);
        assert!(out.input_rejected);
        assert!(out.q_r.iter().all(|x| x.is_finite()));
    }

    #[test]
    fn bad_parameters_are_refused_with_a_reason() {
        let kin = lwr();
        let g = GraspGeometry::from_paper([0.39, -0.24, 0.0], [0.0, 0.0, 0.0, 1.0]);
        let mut p = ArmParams::paper(0.001, g, 4, kin.limits()).unwrap();
        p.n_arms = 0;
        assert!(p.validate().unwrap_err().to_string().contains("n_arms"));
        let mut p = ArmParams::paper(0.001, g, 4, kin.limits()).unwrap();
        p.clik.kp[0] = 5000.0;
        assert!(p.validate().unwrap_err().to_string().contains("kp"));
        assert!(ArmParams::paper(-0.001, g, 4, kin.limits()).is_err());
    }
}

/// `expected_sensor_wrench` inverts the cycle's own sensor chain: fed back as the reading (with a tool
/// mass, an offset sensor frame and the gravity compensation on), it leaves `Delta f = 0`; with the
/// compensation off it is the gripper weight alone, in the sensor frame.
#[test]
fn the_expected_sensor_reading_is_what_leaves_no_force_error() {
    let mut kin = lwr();
    let mut p = arm4_params(&kin, [0.999, 0.0, 0.0, 0.0436]);
    p.tool_mass = 1.2;
    p.tool_com = Vector3::new(0.01, -0.02, 0.06);
    let sensor_in_ee = Isometry3::from_parts(
        Vector3::new(0.0, 0.0, -0.08).into(),
        UnitQuaternion::from_euler_angles(0.1, -0.2, 0.3),
    );
    let q = q0();
    let mut inp = inputs(q);
    inp.sensor_in_ee = sensor_in_ee;
    let mut s = ArmState::new(&mut kin, q);
    let first = arm_step(&p, &mut s, &mut kin, &inp);
    inp.wrench_sensor = first.expected_sensor_wrench;
    let mut s = ArmState::new(&mut kin, q);
    let out = arm_step(&p, &mut s, &mut kin, &inp);
    assert!(out.delta_f.norm() < 1e-12, "{:?}", out.delta_f);
    assert_eq!(out.expected_sensor_wrench, first.expected_sensor_wrench);

    p.gravity_compensation = false;
    let mut s = ArmState::new(&mut kin, q);
    let out = arm_step(&p, &mut s, &mut kin, &inp);
    let r_bs = (kin.pose(&q) * sensor_in_ee).rotation;
    let fw = r_bs.inverse() * (Vector3::new(0.0, 0.0, -9.81) * 1.2);
    let tw = r_bs.inverse() * (r_bs * p.tool_com).cross(&(Vector3::new(0.0, 0.0, -9.81) * 1.2));
    let want = Vector6::new(fw.x, fw.y, fw.z, tw.x, tw.y, tw.z);
    assert!(
        (out.expected_sensor_wrench - want).norm() < 1e-12,
        "{:?} vs {want:?}",
        out.expected_sensor_wrench
    );
}

/// A tare on a biased sensor (coop_control::tare) at rest: the offset it finds is the bias, and blending
/// it in keeps the joint reference smooth. Taken at once (no blend), the corrected wrench steps by the bias
/// and so does the impedance's acceleration (28): the reference acceleration jumps; blended over 0.5 s, its
/// largest change per step is a small fraction of that jump.
#[test]
fn a_tare_finds_the_bias_and_its_blend_keeps_the_reference_smooth() {
    use coop_control::tare::SensorTare;
    let bias = Vector6::new(4.0, -2.0, 1.0, 0.05, 0.0, -0.03);
    let run = |blend_steps: usize| {
        let mut kin = lwr();
        let p = arm4_params(&kin, [1.0, 0.0, 0.0, 0.0]);
        let mut s = ArmState::new(&mut kin, q0());
        let mut q = q0();
        let mut tare = SensorTare::new(100, blend_steps);
        assert!(tare.request());
        // the reading of an unbiased sensor at rest here, plus the bias
        let mut expected = arm_step(&p, &mut ArmState::new(&mut kin, q), &mut kin, &inputs(q))
            .expected_sensor_wrench;
        let mut qdd = vec![];
        for _ in 0..1500 {
            let reading = expected + bias;
            let mut inp = inputs(q);
            inp.wrench_sensor = reading - tare.offset();
            let out = arm_step(&p, &mut s, &mut kin, &inp);
            tare.observe(&reading, &out.expected_sensor_wrench);
            tare.advance();
            expected = out.expected_sensor_wrench;
            q = out.q_r;
            qdd.push(out.q_r_ddot);
        }
        // largest step of the reference acceleration from the tare's end (step 100) on
        let jump = qdd[99..]
            .windows(2)
            .map(|w| (w[1] - w[0]).amax())
            .fold(0.0, f64::max);
        (jump, tare.offset())
    };
    let (at_once, off_at_once) = run(0);
    let (blended, off_blended) = run(500);
    for off in [off_at_once, off_blended] {
        assert!(
            (off - bias).amax() < 0.02,
            "offset {off:?} vs bias {bias:?}"
        );
    }
    eprintln!("reference acceleration: largest step {at_once:.4} rad/s^2 taken at once, {blended:.6} blended");
    assert!(
        at_once > 0.1,
        "the unblended tare should step the reference acceleration: {at_once}"
    );
    assert!(blended < 0.02 * at_once, "{blended} vs {at_once}");
}
