//! A closed-loop team on a rigid object, for the issue-9 components: `N` arms with perfect position
//! tracking of their references (34) (arm base = world), the distributed impedance (28) with gravity
//! compensation by load shares, the desired velocity (5) from each arm's grasp estimate, the
//! internal-force feedback and the grasp estimator as options. The object is rigid and quasi-static: each
//! sample its pose is the equilibrium of stiff grasp springs (`K_c = 100 K`, proportional to the arm
//! stiffness, between the end effectors and the TRUE grasp frames), its weight and an external wrench
//! (two Newton steps per sample on the 6x6 contact stiffness, warm-started). This is the kinematic relation of the brief: what the
//! arms feel is exactly the constraint force of their commanded motion against the true grasp.

#![allow(dead_code, clippy::needless_range_loop)]

use coop_control::grasp::{
    desired_ee_velocity, integrate_body_twist, integrate_space_twist, GraspGeometry,
};
use coop_control::grasp_estimation::{
    grasp_estimation_step, GraspEstimationParams, GraspEstimationState,
};
use coop_control::impedance::{
    impedance_step, DiscreteImpedance, Discretisation, ImpedanceGains, ImpedanceState,
};
use coop_control::internal_force_feedback::{
    internal_force_feedback_step, rotate_wrench, InternalForceFeedbackParams,
    InternalForceFeedbackState,
};
use coop_control::load_distribution::{
    gravity_load_share, LoadDistribution, WeightedPseudoInverse,
};
use coop_control::object::GraspMatrix;
use coop_control::so3::skew;
use nalgebra::{Isometry3, Matrix6, Translation3, UnitQuaternion, Vector3, Vector6};

pub const TS: f64 = 0.001;

#[derive(Debug, Clone, Copy)]
pub struct Arm {
    pub x_d: Isometry3<f64>,
    pub imp: ImpedanceState,
    pub fb: InternalForceFeedbackState,
    pub est: GraspEstimationState,
    /// Grasp the arm uses (its estimate, or the nominal one without estimation).
    pub grasp: GraspGeometry,
    pub ee: Isometry3<f64>,
    /// Load on the gripper (world axes, at the end effector).
    pub load: Vector6<f64>,
}

/// The internal wrench error the grasp estimator gets while the feedback is on.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum EstimatorInput {
    /// `e` (what the arm feels, relieved by the feedback).
    Relieved,
    /// `e + K xi`.
    PlusStiffness,
    /// `e + K xi + D xi_dot` (the library's recommendation).
    PlusRelieved,
}

pub struct Options<const N: usize> {
    pub feedback: Option<InternalForceFeedbackParams>,
    /// Regulate the internal wrench to the load distribution's internal part (else to zero).
    pub feedback_to_distribution: bool,
    pub estimation: Option<[GraspEstimationParams; N]>,
    /// What the estimator is fed when the feedback is on.
    pub estimator_input: EstimatorInput,
    /// Use the net object wrench of the previous sample (a team data path one step late).
    pub object_wrench_one_step_late: bool,
    pub shares: [f64; N],
}

impl<const N: usize> Options<N> {
    pub fn none() -> Self {
        Options {
            feedback: None,
            feedback_to_distribution: true,
            estimation: None,
            estimator_input: EstimatorInput::PlusRelieved,
            object_wrench_one_step_late: false,
            shares: [1.0; N],
        }
    }
}

pub struct Team<const N: usize> {
    pub t: f64,
    pub true_grasps: [GraspGeometry; N],
    pub object: Isometry3<f64>,
    pub object_desired: Isometry3<f64>,
    pub mass: f64,
    pub gravity: Vector3<f64>,
    /// External wrench on the object (world axes, at the centre of mass).
    pub external: Vector6<f64>,
    pub k_arm: ImpedanceGains,
    pub k_contact: Matrix6<f64>,
    pub imp: DiscreteImpedance,
    pub opts: Options<N>,
    pub arms: [Arm; N],
    pub split: WeightedPseudoInverse<N>,
    pub load: LoadDistribution<N>,
    /// White sensor noise added to what the arms measure (N, N m per axis; 0: none), seeded.
    pub noise: (f64, f64),
    /// Constant offset added to what each arm measures (world axes; a grip squeeze or sensor offset
    /// the node suite shows: a constant internal force that is no grasp error).
    pub offset: [Vector6<f64>; N],
    rng: rand::rngs::StdRng,
    last_object_wrench: Vector6<f64>,
}

fn join(a: &Vector3<f64>, b: &Vector3<f64>) -> Vector6<f64> {
    Vector6::new(a.x, a.y, a.z, b.x, b.y, b.z)
}
fn lin(v: &Vector6<f64>) -> Vector3<f64> {
    Vector3::new(v[0], v[1], v[2])
}
fn ang(v: &Vector6<f64>) -> Vector3<f64> {
    Vector3::new(v[3], v[4], v[5])
}

impl<const N: usize> Team<N> {
    /// The arms are told `nominal`; the object is really grasped at `true_grasps`. Object at the world
    /// origin, end effectors on the true grasp frames, at rest.
    pub fn new(
        true_grasps: [GraspGeometry; N],
        nominal: [GraspGeometry; N],
        mass: f64,
        opts: Options<N>,
    ) -> Self {
        let k_arm = ImpedanceGains::paper();
        let imp = DiscreteImpedance::new(k_arm, TS, Discretisation::ExactZoh).unwrap();
        let object = Isometry3::identity();
        let arms = core::array::from_fn(|i| {
            let ee = object * true_grasps[i].ee_in_object();
            let est = match &opts.estimation {
                Some(p) => GraspEstimationState::new(&p[i]),
                None => GraspEstimationState::new(&GraspEstimationParams::new(TS, nominal[i])),
            };
            Arm {
                x_d: ee,
                imp: ImpedanceState::default(),
                fb: InternalForceFeedbackState::default(),
                est,
                grasp: nominal[i],
                ee,
                load: Vector6::zeros(),
            }
        });
        let gm = GraspMatrix::from_grasps(&nominal);
        let split = WeightedPseudoInverse::from_stiffness(gm, &[k_arm.k; N]).unwrap();
        let load = LoadDistribution::new(gm, &opts.shares).unwrap();
        let mut team = Team {
            t: 0.0,
            true_grasps,
            object,
            object_desired: object,
            mass,
            gravity: Vector3::new(0.0, 0.0, -9.81),
            external: Vector6::zeros(),
            k_arm,
            k_contact: k_arm.k * 100.0,
            imp,
            opts,
            arms,
            split,
            load,
            noise: (0.0, 0.0),
            offset: [Vector6::zeros(); N],
            rng: rand::SeedableRng::seed_from_u64(7),
            last_object_wrench: Vector6::zeros(),
        };
        team.settle_object();
        team
    }

    fn contact_loads(&self, object: &Isometry3<f64>) -> [Vector6<f64>; N] {
        core::array::from_fn(|i| {
            let g = object * self.true_grasps[i].ee_in_object();
            let e = &self.arms[i].ee;
            let dp = g.translation.vector - e.translation.vector;
            let dr = (g.rotation * e.rotation.inverse()).scaled_axis();
            self.k_contact * join(&dp, &dr)
        })
    }

    /// Object equilibrium `W_ext + m g = sum_i G_i^w h_i` (two Newton steps from the last pose).
    fn settle_object(&mut self) {
        let w = self.external + join(&(self.gravity * self.mass), &Vector3::zeros());
        for _ in 0..2 {
            let h = self.contact_loads(&self.object);
            let mut res = w;
            let mut hess = Matrix6::zeros();
            for i in 0..N {
                let r = (self.object * self.true_grasps[i].ee_in_object())
                    .translation
                    .vector
                    - self.object.translation.vector;
                let mut g = Matrix6::identity();
                g.fixed_view_mut::<3, 3>(3, 0).copy_from(&skew(&r));
                res -= g * h[i];
                hess += g * self.k_contact * g.transpose();
            }
            let d = hess.cholesky().unwrap().solve(&res);
            self.object = Isometry3::from_parts(
                Translation3::from(self.object.translation.vector + lin(&d)),
                UnitQuaternion::from_scaled_axis(ang(&d)) * self.object.rotation,
            );
        }
        let h = self.contact_loads(&self.object);
        for i in 0..N {
            self.arms[i].load = h[i];
        }
    }

    /// Rebuild the grasp-matrix based splits from the current estimates (grasp-point estimation).
    pub fn rebuild_from_estimates(&mut self) {
        let gm = GraspMatrix::from_grasps(&core::array::from_fn(|i| self.arms[i].grasp));
        self.split = WeightedPseudoInverse::from_stiffness(gm, &[self.k_arm.k; N]).unwrap();
        self.load = LoadDistribution::new(gm, &self.opts.shares).unwrap();
    }

    /// One sample with the desired object body twist.
    pub fn step(&mut self, body_twist: &Vector6<f64>) {
        // references (34) -> end-effector poses (perfect tracking)
        for a in self.arms.iter_mut() {
            let o = a.imp.output();
            let xi = a.fb.offset;
            a.ee = Isometry3::from_parts(
                Translation3::from(
                    a.x_d.translation.vector + o.offset.translation.vector + lin(&xi),
                ),
                UnitQuaternion::from_scaled_axis(ang(&xi)) * o.offset.rotation * a.x_d.rotation,
            );
        }
        self.settle_object();
        let measured: [Vector6<f64>; N] = core::array::from_fn(|i| {
            let mut h = self.arms[i].load + self.offset[i];
            if self.noise.0 > 0.0 || self.noise.1 > 0.0 {
                for k in 0..6 {
                    let sigma = if k < 3 { self.noise.0 } else { self.noise.1 };
                    h[k] += sigma * gaussian(&mut self.rng);
                }
            }
            h
        });
        // team data: every arm's load in object axes (its own R_wo = R_we eta_hat^-1), net object wrench
        let r_wo: [UnitQuaternion<f64>; N] =
            core::array::from_fn(|i| self.arms[i].ee.rotation * self.arms[i].grasp.eta.inverse());
        let h_o: [Vector6<f64>; N] =
            core::array::from_fn(|i| rotate_wrench(&r_wo[i].inverse(), &measured[i]));
        let f_now = self.split.grasp.object_wrench(&h_o);
        let f_obj = if self.opts.object_wrench_one_step_late {
            self.last_object_wrench
        } else {
            f_now
        };
        self.last_object_wrench = f_now;
        for i in 0..N {
            let g_o = r_wo[i].inverse() * self.gravity;
            let weight = join(&(g_o * self.mass), &Vector3::zeros());
            let f_int = self.split.internal_of(i, &h_o[i], &f_obj);
            let target = if self.opts.feedback_to_distribution {
                self.load.internal_target_of(i, &self.split, &weight)
            } else {
                Vector6::zeros()
            };
            let e_o = f_int - target;
            let a = &mut self.arms[i];
            if let Some(p) = &self.opts.estimation {
                // with the feedback on, the estimator sees the relieved wrench added back
                let e_est = match (&self.opts.feedback, self.opts.estimator_input) {
                    (Some(fb), EstimatorInput::PlusStiffness) => {
                        e_o + rotate_wrench(&r_wo[i].inverse(), &a.fb.wrench_equivalent(fb))
                    }
                    (Some(fb), EstimatorInput::PlusRelieved) => {
                        let w = a.fb.relieved_wrench(fb, &self.k_arm.d);
                        e_o + rotate_wrench(&r_wo[i].inverse(), &w)
                    }
                    _ => e_o,
                };
                let out = grasp_estimation_step(&p[i], &mut a.est, body_twist, &e_est);
                a.grasp = out.estimate;
            }
            if let Some(p) = &self.opts.feedback {
                internal_force_feedback_step(
                    p,
                    &mut a.fb,
                    &rotate_wrench(&r_wo[i], &e_o),
                    &Vector6::zeros(),
                );
            }
            // gravity compensation by shares, (28), suspension point from (5)
            let hg = gravity_load_share(self.load.shares[i], &a.grasp.rho, self.mass, &g_o);
            let delta_f = measured[i] - rotate_wrench(&r_wo[i], &hg);
            let xdot_b = desired_ee_velocity(&a.grasp, body_twist);
            let xdot_d = join(
                &(a.x_d.rotation * lin(&xdot_b)),
                &(a.x_d.rotation * ang(&xdot_b)),
            );
            impedance_step(&self.imp, &mut a.imp, &delta_f);
            integrate_space_twist(&mut a.x_d, &xdot_d, TS);
        }
        integrate_body_twist(&mut self.object_desired, body_twist, TS);
        self.t += TS;
    }

    /// Internal forces (24) with the paper's G^dagger and the TRUE geometry: force magnitude per arm.
    pub fn internal_force_norms(&self) -> [f64; N] {
        let gm = GraspMatrix::from_grasps(&self.true_grasps);
        let r_ow = self.object.rotation.inverse();
        let h: [Vector6<f64>; N] =
            core::array::from_fn(|i| rotate_wrench(&r_ow, &self.arms[i].load));
        let int = gm.internal_wrench(&h);
        core::array::from_fn(|i| lin(&int[i]).norm())
    }

    /// Object position error against the desired object path (m).
    pub fn path_error(&self) -> f64 {
        (self.object.translation.vector - self.object_desired.translation.vector).norm()
    }

    /// Angle (rad) between arm `i`'s orientation estimate and its true grasp.
    pub fn orientation_error(&self, i: usize) -> f64 {
        (self.true_grasps[i].eta.inverse() * self.arms[i].grasp.eta).angle()
    }

    /// Grasp-point estimate error of arm `i` (m).
    pub fn position_error(&self, i: usize) -> Vector3<f64> {
        self.arms[i].grasp.rho - self.true_grasps[i].rho
    }
}

/// Standard normal sample (Box-Muller).
fn gaussian(rng: &mut rand::rngs::StdRng) -> f64 {
    use rand::Rng;
    let u1: f64 = rng.gen_range(f64::MIN_POSITIVE..1.0);
    let u2: f64 = rng.gen();
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}

/// Trapezoidal speed profile: `v_max` reached with `acc`, covering `dist`; returns the speed at `t`.
pub fn trapezoid(t: f64, dist: f64, v_max: f64, acc: f64) -> f64 {
    let t_ramp = v_max / acc;
    let t_cruise = (dist - v_max * t_ramp) / v_max;
    let t_end = 2.0 * t_ramp + t_cruise;
    if t < 0.0 || t > t_end {
        0.0
    } else if t < t_ramp {
        acc * t
    } else if t < t_ramp + t_cruise {
        v_max
    } else {
        acc * (t_end - t)
    }
}

pub fn trapezoid_duration(dist: f64, v_max: f64, acc: f64) -> f64 {
    let t_ramp = v_max / acc;
    2.0 * t_ramp + (dist - v_max * t_ramp) / v_max
}

pub fn paper_grasps() -> [GraspGeometry; 4] {
    [
        GraspGeometry::from_paper([0.39, -0.24, 0.0], [0.0, 0.0, 0.0, 1.0]),
        GraspGeometry::from_paper([0.39, 0.24, 0.0], [0.0, 0.0, 0.0, 1.0]),
        GraspGeometry::from_paper([-0.39, -0.28, 0.0], [1.0, 0.0, 0.0, 0.0]),
        GraspGeometry::from_paper([-0.39, 0.28, 0.0], [1.0, 0.0, 0.0, 0.0]),
    ]
}

/// `g` rotated by `deg` degrees about the object z axis (the paper's bias: `eta_hat = R_z eta`).
pub fn yaw_biased(g: GraspGeometry, deg: f64) -> GraspGeometry {
    GraspGeometry::new(
        g.rho,
        UnitQuaternion::from_axis_angle(&Vector3::z_axis(), deg.to_radians()) * g.eta,
    )
}
