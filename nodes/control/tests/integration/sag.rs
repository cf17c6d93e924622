//! Why the simulated paper team sags the object: `coop_world` (true arms under the computed-torque tracker
//! (12)-(13), grasp springs, object) closed with `arm_step` of every arm in a test loop, the way the
//! sim bridge and the arm nodes run it in lockstep (reference k applied in world step k, the arm state
//! started from the first measured joint state, as arm_node does). Run with
//! `cargo test -p coop_control --release --test integration sag -- --nocapture` to see the numbers.

#![allow(clippy::needless_range_loop)]

use coop_control::arm_step::{arm_step, ArmInputs, ArmParams, ArmState};
use coop_control::grasp::GraspGeometry;
use coop_control::kinematics::{ArmKinematics, ModelKinematics};
use coop_world::{JointReference, World, WorldConfig};
use nalgebra::{DMatrix, SVector, Vector3, Vector6};

const N: usize = 7;

struct Variant {
    kp_scale: f64,
    encoder_offsets: bool,
    object_mass: f64,
    gravity_compensation: bool,
    /// Start arm_step from the world's hold reference (the IK configuration) instead of the first
    /// measured joint state.
    start_from_hold: bool,
    settle_time: f64,
    positions_only: bool,
    /// Give the arms rho = 0 for the gravity share: the force-only (minimum-norm) share, no grasp moment.
    force_only_share: bool,
}

impl Variant {
    fn paper() -> Self {
        Variant {
            kp_scale: 1.0,
            encoder_offsets: true,
            object_mass: 3.2,
            gravity_compensation: true,
            start_from_hold: false,
            settle_time: 0.5,
            positions_only: false,
            force_only_share: false,
        }
    }
}

struct Outcome {
    /// Object height error after the world's settle (arms holding the IK configuration).
    settle_sag: f64,
    /// Object height error at the end of the closed loop.
    sag: f64,
    /// Per arm: vertical load measured at the end effector (base axes) and delta_f_z.
    f_z: [f64; 4],
    delta_f_z: [f64; 4],
    /// Per arm: z of (measured ee - suspension point x_d) and impedance deflection dz.
    ee_minus_xd: [f64; 4],
    deflection_z: [f64; 4],
    /// Per arm: z of (FK(q_r) - FK(q_measured)): the tracking error of the computed-torque loop.
    ct_error_z: [f64; 4],
    /// Per arm: x_d(0) - FK(hold reference) (z): the suspension point's start offset.
    xd0_offset_z: [f64; 4],
    /// Per arm at the end: `J M^-1 J^T w / kp` (z) for the full coupling wrench and for its vertical force
    /// only, the coupling moment's norm, and the tracking error after 1 s on frozen references.
    compliance_full: [f64; 4],
    compliance_force_only: [f64; 4],
    grasp_moment: [f64; 4],
    frozen_ct_error_z: [f64; 4],
}

fn run(v: &Variant, seconds: f64) -> Outcome {
    let mut cfg = WorldConfig::paper_team();
    for a in cfg.arms.iter_mut() {
        a.gains.kp *= v.kp_scale;
        a.gains.kd *= v.kp_scale.sqrt();
        if !v.encoder_offsets {
            a.uncertainty.encoder_offset.clear();
        }
        a.sensor.noise_force = 0.0;
        a.sensor.noise_torque = 0.0;
    }
    cfg.object.mass = v.object_mass.max(0.5); // the world needs a positive mass (stable springs)
    cfg.settle_time = v.settle_time;
    let z0 = cfg.object.position[2];
    let mut world = World::new(&cfg).unwrap();
    let settle_sag = world.object_pose().translation.vector.z - z0;
    let n_arms = world.num_arms();
    let mut kins = Vec::new();
    let mut params = Vec::new();
    let mut states = Vec::new();
    let mut sensor_in_ee = Vec::new();
    let mut xd0_offset_z = [0.0; 4];
    for i in 0..n_arms {
        let model = world.arm_controller_model(i).clone();
        let a = &cfg.arms[i];
        let tip = model.frame_id(&a.tip_link).unwrap();
        let sens = model.frame_id(&a.sensor_link).unwrap();
        let mut kin = ModelKinematics::<N>::new(model, &a.tip_link).unwrap();
        let q0 = SVector::<f64, N>::zeros();
        let t = kin.frame_pose(&q0, tip);
        let s = kin.frame_pose(&q0, sens);
        sensor_in_ee.push(t.inverse() * s);
        let mut p = ArmParams::<N>::paper(
            0.001,
            GraspGeometry::from_paper(a.grasp.rho, a.grasp.eta),
            n_arms,
            kin.limits(),
        )
        .unwrap();
        p.object_mass = v.object_mass;
        if v.force_only_share {
            // rho enters arm_step only through (5) (zero twist here) and the share's moment -rho x f / N
            p.grasp.rho = nalgebra::Vector3::zeros();
        }
        p.gravity_compensation = v.gravity_compensation;
        let hold = SVector::<f64, N>::from_column_slice(&world.hold_reference(i).positions);
        let q_start = if v.start_from_hold {
            hold
        } else {
            SVector::<f64, N>::from_column_slice(&world.measured_positions_vec(i))
        };
        let st = ArmState::new(&mut kin, q_start);
        xd0_offset_z[i] = st.x_d.translation.vector.z - kin.pose(&hold).translation.vector.z;
        kins.push(kin);
        params.push(p);
        states.push(st);
    }
    let mut refs: Vec<JointReference> = (0..n_arms)
        .map(|i| world.hold_reference(i).clone())
        .collect();
    let cmd = vec![Vector3::zeros(); world.num_platforms()];
    let mut q = vec![0.0; N];
    let steps = (seconds / 0.001).round() as usize;

    let mut out = Outcome {
        settle_sag,
        sag: 0.0,
        f_z: [0.0; 4],
        delta_f_z: [0.0; 4],
        ee_minus_xd: [0.0; 4],
        deflection_z: [0.0; 4],
        ct_error_z: [0.0; 4],
        xd0_offset_z,
        compliance_full: [0.0; 4],
        compliance_force_only: [0.0; 4],
        grasp_moment: [0.0; 4],
        frozen_ct_error_z: [0.0; 4],
    };
    for k in 0..steps {
        for i in 0..n_arms {
            world.measured_positions(i, &mut q);
            let inp = ArmInputs {
                q: SVector::from_column_slice(&q),
                wrench_sensor: world.sensor_wrench(i),
                sensor_in_ee: sensor_in_ee[i],
                object_twist: Vector6::zeros(),
                platform_compensation: Vector6::zeros(),
            };
            let o = arm_step(&params[i], &mut states[i], &mut kins[i], &inp);
            refs[i].positions.copy_from_slice(o.q_r.as_slice());
            if !v.positions_only {
                refs[i].velocities.copy_from_slice(o.q_r_dot.as_slice());
                refs[i].accelerations.copy_from_slice(o.q_r_ddot.as_slice());
            }

            if k + 1 == steps {
                out.f_z[i] = o.wrench_ee[2];

                out.delta_f_z[i] = o.delta_f[2];
                out.ee_minus_xd[i] =
                    o.ee_pose.translation.vector.z - o.desired_pose.translation.vector.z;
                out.deflection_z[i] = o.deflection[2];
                let x_r = kins[i].pose(&o.q_r).translation.vector.z;
                out.ct_error_z[i] = x_r - o.ee_pose.translation.vector.z;
            }
        }
        world.step(&refs, &cmd).unwrap();
    }
    out.sag = world.object_pose().translation.vector.z - z0;
    let kp = cfg.arms[0].gains.kp;
    for i in 0..n_arms {
        // the world's compliance points down for a downward load: report it as a positive drop
        out.compliance_full[i] = -ct_compliance_z(&world, i, kp, true);
        out.compliance_force_only[i] = -ct_compliance_z(&world, i, kp, false);
        out.grasp_moment[i] = world.coupling_wrench_world(i).fixed_rows::<3>(3).norm();
    }
    // freeze the references: the tracking error that stays is the computed-torque loop's static compliance
    for r in refs.iter_mut() {
        r.velocities.fill(0.0);
        r.accelerations.fill(0.0);
    }
    for _ in 0..1000 {
        world.step(&refs, &cmd).unwrap();
    }
    for i in 0..n_arms {
        world.measured_positions(i, &mut q);
        let a = kins[i]
            .pose(&SVector::from_column_slice(&q))
            .translation
            .vector
            .z;
        let b = kins[i]
            .pose(&SVector::from_column_slice(&refs[i].positions))
            .translation
            .vector
            .z;
        out.frozen_ct_error_z[i] = b - a;
    }
    out
}

/// `J M^-1 J^T f / kp` (linear z) of arm `i` at its current state for the coupling force it carries
/// (platform axes = world axes up to the platform yaw, which leaves z alone).
fn ct_compliance_z(world: &World, i: usize, kp: f64, full: bool) -> f64 {
    let model = world.arm_model(i);
    let mut data = coop_model::Data::new(model);
    let q = world.true_joint_positions(i);
    let tip = model.frame_id(&world.config().arms[i].tip_link).unwrap();
    let mut jac = DMatrix::zeros(6, model.nv());
    coop_model::frame_jacobian(model, &mut data, q, tip, &mut jac);
    let minv = coop_model::crba(model, &mut data, q)
        .clone()
        .try_inverse()
        .unwrap();
    let w = world.coupling_wrench_world(i);
    // platform axes: rotate by the platform yaw (z unchanged)
    let r = world.ee_pose(i).rotation * world.ee_pose_in_platform(i).rotation.inverse();
    let fl = r.inverse() * Vector3::new(w[0], w[1], w[2]);
    let tl = r.inverse() * Vector3::new(w[3], w[4], w[5]);
    let f = if full {
        DMatrix::from_column_slice(6, 1, &[fl.x, fl.y, fl.z, tl.x, tl.y, tl.z])
    } else {
        DMatrix::from_column_slice(6, 1, &[0.0, 0.0, w[2], 0.0, 0.0, 0.0])
    };
    let dx = &jac * &minv * jac.transpose() * f / kp;
    dx[(2, 0)]
}

fn mm(x: [f64; 4]) -> [f64; 4] {
    x.map(|v| (v * 1e5).round() / 100.0)
}

fn report(name: &str, o: &Outcome) {
    println!(
        "{name:<20} settle {:+.2} mm, sag {:+.2} mm | f_z {:?} N | delta_f_z {:?} N | grasp moment {:?} N m | \
         ee - x_d {:?} mm | deflection {:?} mm | CT error {:?} mm (frozen {:?}) | \
         J M^-1 J^T w / kp {:?} mm (force only {:?}) | x_d(0) offset {:?} mm",
        o.settle_sag * 1e3,
        o.sag * 1e3,
        o.f_z.map(|x| (x * 100.0).round() / 100.0),
        o.delta_f_z.map(|x| (x * 100.0).round() / 100.0),
        o.grasp_moment.map(|x| (x * 100.0).round() / 100.0),
        mm(o.ee_minus_xd),
        mm(o.deflection_z),
        mm(o.ct_error_z),
        mm(o.frozen_ct_error_z),
        mm(o.compliance_full),
        mm(o.compliance_force_only),
        mm(o.xd0_offset_z),
    );
}

fn mean(x: &[f64; 4]) -> f64 {
    x.iter().sum::<f64>() / 4.0
}

/// The sag of the paper team is explained: the computed-torque loop (12)-(13) is compliant against the
/// coupling wrench the arm carries, `Delta x = J M^-1 J^T w / kp` (within 10 %), and `w` includes the
/// grasp moment `-rho_i x m_o g / N` that the gravity compensation's share `G^dagger (m_o g; 0)` (25) asks
/// each gripper to hold; the suspension point starts at the first (settled, sagged) joint state; the grasp
/// springs add m_o g / (N k) = 0.4 mm. The force-only share halves the sag; kp x 10 removes most of it.
#[test]
#[cfg_attr(
    debug_assertions,
    ignore = "long closed-loop run of the world: cargo test --release"
)]
fn sag_is_the_computed_torque_compliance_under_the_shares_grasp_moment() {
    let t = 2.0;
    let paper = run(&Variant::paper(), t);
    report("paper", &paper);
    for i in 0..4 {
        let (c, e) = (paper.compliance_full[i], paper.frozen_ct_error_z[i]);
        assert!(
            (e - c).abs() < 0.1 * c,
            "arm {i}: CT tracking error {e} vs J M^-1 J^T w / kp = {c}"
        );
        // the loop's tracking error is that static compliance
        assert!((paper.ct_error_z[i] - e).abs() < 0.05 * e, "arm {i}");
        // the moment is what makes it large: force alone gives less than half
        assert!(paper.compliance_force_only[i] < 0.5 * c, "arm {i}");
        assert!(
            paper.grasp_moment[i] > 2.0,
            "arm {i}: {}",
            paper.grasp_moment[i]
        );
    }
    // budget: start offset + CT error - impedance deflection + grasp spring (m g / N / k_spring)
    let spring = 3.2 * 9.81 / 4.0 / 20000.0;
    let budget =
        mean(&paper.xd0_offset_z) - mean(&paper.ct_error_z) + mean(&paper.deflection_z) - spring;
    assert!(
        (paper.sag - budget).abs() < 0.1 * paper.sag.abs(),
        "sag {} vs budget {}",
        paper.sag,
        budget
    );
    assert!(
        paper.sag < -0.008 && paper.sag > -0.0105,
        "the README's ~9 mm: {}",
        paper.sag
    );
    // the per-arm vertical residual is small (the 1.4 N of the old analysis is not there)
    assert!(
        paper.delta_f_z.iter().all(|d| d.abs() < 0.4),
        "{:?}",
        paper.delta_f_z
    );

    let force_only = run(
        &Variant {
            force_only_share: true,
            ..Variant::paper()
        },
        t,
    );
    report("force-only share", &force_only);
    for i in 0..4 {
        assert!(force_only.grasp_moment[i] < 0.3, "arm {i}");
        let (c, e) = (
            force_only.compliance_full[i],
            force_only.frozen_ct_error_z[i],
        );
        assert!((e - c).abs() < 0.1 * c, "arm {i}: {e} vs {c}");
    }
    assert!(force_only.sag.abs() < 0.6 * paper.sag.abs());

    let stiff = run(
        &Variant {
            kp_scale: 10.0,
            ..Variant::paper()
        },
        t,
    );
    report("kp x10", &stiff);
    assert!(stiff.sag.abs() < 0.2 * paper.sag.abs(), "{}", stiff.sag);

    let from_hold = run(
        &Variant {
            start_from_hold: true,
            ..Variant::paper()
        },
        t,
    );
    report("start from hold", &from_hold);
    assert!(
        (from_hold.sag - (paper.sag - mean(&paper.xd0_offset_z))).abs() < 0.0005,
        "{} vs {}",
        from_hold.sag,
        paper.sag
    );
}

/// Variants of the brief (printed for the report; the checks above are the regression).
#[test]
#[cfg_attr(
    debug_assertions,
    ignore = "long closed-loop run of the world: cargo test --release"
)]
fn sag_variants_without_offsets_mass_or_compensation() {
    let t = 2.0;
    let paper = run(&Variant::paper(), t);
    let no_offsets = run(
        &Variant {
            encoder_offsets: false,
            ..Variant::paper()
        },
        t,
    );
    report("no encoder offsets", &no_offsets);
    assert!(
        (no_offsets.sag - paper.sag).abs() < 1e-4,
        "encoder offsets play no part"
    );
    let light = run(
        &Variant {
            object_mass: 0.5,
            ..Variant::paper()
        },
        t,
    );
    report("object 0.5 kg", &light);
    assert!(light.sag.abs() < 0.25 * paper.sag.abs());
    let off = run(
        &Variant {
            gravity_compensation: false,
            ..Variant::paper()
        },
        t,
    );
    report("gravity comp off", &off);
    // without compensation the impedance carries the weight: m g / N / K = 38 mm more
    assert!(off.sag < paper.sag - 0.025, "{}", off.sag);
}
