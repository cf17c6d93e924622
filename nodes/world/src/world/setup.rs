//! Setting the world up from its config: [`World::new`] (validation, the true and controller-side chain
//! models, the initial configuration by inverse kinematics onto the true grasp frames) and the settling
//! that follows it.

use coop_model::Model;
use nalgebra::{DVector, Isometry3, Translation3, Vector3, Vector6};

use super::{finite, World};
use crate::arm::{Arm, ArmParts, JointReference};
use crate::config::WorldConfig;
use crate::errors::WorldError;
use crate::grasp::{quaternion_wxyz, GraspGeometry};
use crate::ik::solve_pose;
use crate::object::RigidObject;
use crate::platform::OmniPlatform;
use crate::sensor::ForceTorqueSensor;
use crate::uncertainty::perturb_link_lengths;

fn load_chain(
    config: &WorldConfig,
    index: usize,
    path: &std::path::Path,
    scale: f64,
    joints: Option<&[String]>,
) -> Result<Model, WorldError> {
    let a = &config.arms[index];
    let model_err = |source| WorldError::Model {
        arm: a.name.clone(),
        path: path.to_path_buf(),
        root: a.root_link.clone(),
        tip: a.tip_link.clone(),
        source: Box::new(source),
    };
    match joints {
        Some(joints) if scale != 1.0 => {
            let file = path.display().to_string();
            let xml = std::fs::read_to_string(path).map_err(|e| {
                WorldError::Config(format!("arm '{}': cannot read {file}: {e}", a.name))
            })?;
            let xml = perturb_link_lengths(&xml, joints, scale, &file)?;
            Model::from_urdf_str_chain(&xml, &a.root_link, &a.tip_link).map_err(model_err)
        }
        _ => Model::from_urdf_chain(path, &a.root_link, &a.tip_link).map_err(model_err),
    }
}

impl World {
    /// Builds the world: loads the chains, solves each arm's initial configuration by inverse kinematics so
    /// that its end effector coincides with its TRUE grasp frame (gripper closed, springs unloaded), then
    /// settles for `settle_time` holding that configuration and resets the clock to 0.
    pub fn new(config: &WorldConfig) -> Result<World, WorldError> {
        let c = config;
        if !(c.ts.is_finite() && c.ts > 0.0) {
            return Err(WorldError::Config(format!(
                "ts must be positive, got {}",
                c.ts
            )));
        }
        if c.substeps == 0 {
            return Err(WorldError::Config("substeps must be >= 1".into()));
        }
        if !finite(&c.gravity) {
            return Err(WorldError::Config(format!(
                "gravity must be finite, got {:?}",
                c.gravity
            )));
        }
        if !(c.settle_time.is_finite() && c.settle_time >= 0.0) {
            return Err(WorldError::Config(format!(
                "settle_time must be >= 0, got {}",
                c.settle_time
            )));
        }
        let s = &c.grasp_spring;
        for (name, v) in [
            ("stiffness_linear", s.stiffness_linear),
            ("stiffness_angular", s.stiffness_angular),
            ("damping_linear", s.damping_linear),
            ("damping_angular", s.damping_angular),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(WorldError::Config(format!(
                    "grasp_spring.{name} must be >= 0, got {v}"
                )));
            }
        }
        if let Some(t) = &c.grasp_tolerance {
            t.validate("grasp_tolerance")?;
        }
        for (i, e) in c.external_wrenches.iter().enumerate() {
            e.validate(&format!("external_wrenches[{i}]"))?;
        }
        let o = &c.object;
        if !(finite(&o.position)
            && finite(&o.orientation)
            && finite(&o.linear_velocity)
            && finite(&o.angular_velocity))
            || o.orientation.iter().map(|x| x * x).sum::<f64>() < 1e-12
        {
            return Err(WorldError::Config(
                "object pose/velocity must be finite with a non-zero quaternion".into(),
            ));
        }
        let object = RigidObject::new(
            o.mass,
            Vector3::from(o.inertia),
            Isometry3::from_parts(
                Translation3::from(Vector3::from(o.position)),
                quaternion_wxyz(o.orientation),
            ),
            Vector3::from(o.linear_velocity),
            Vector3::from(o.angular_velocity),
        )?;
        let platforms = c
            .platforms
            .iter()
            .enumerate()
            .map(|(k, p)| {
                OmniPlatform::new(
                    p.dynamics.clone(),
                    p.pose,
                    c.ts,
                    &format!("platforms[{k}] ({})", p.name),
                )
            })
            .collect::<Result<Vec<_>, _>>()?;
        let mut arms = Vec::with_capacity(c.arms.len());
        for (i, a) in c.arms.iter().enumerate() {
            let what = format!("arms[{i}] ({})", a.name);
            if a.platform >= platforms.len() {
                return Err(WorldError::Config(format!(
                    "{what}.platform = {} but there are {} platforms",
                    a.platform,
                    platforms.len()
                )));
            }
            if !(finite(&a.grasp.rho) && finite(&a.grasp.eta) && finite(&a.grip_closing_wrench))
                || a.grasp.eta.iter().map(|x| x * x).sum::<f64>() < 1e-12
            {
                return Err(WorldError::Config(format!(
                    "{what}.grasp / grip_closing_wrench must be finite"
                )));
            }
            if let Some(jaw) = &a.jaw {
                jaw.validate(&what)?;
            }
            if !(a.gains.kp.is_finite()
                && a.gains.kp > 0.0
                && a.gains.kd.is_finite()
                && a.gains.kd >= 0.0)
            {
                return Err(WorldError::Config(format!(
                    "{what}.gains must be kp > 0, kd >= 0, got {:?}",
                    a.gains
                )));
            }
            let path = c.arm_urdf(a).expect("platform index checked");
            let mut model = load_chain(c, i, &path, 1.0, None)?;
            let g0 = model.gravity();
            if (g0 - Vector3::new(0.0, 0.0, -9.81)).norm() > 1e-6 * 9.81 {
                return Err(WorldError::Config(format!(
                    "{what}.root_link '{}' is not an upright platform frame (gravity in it is {:?}); the chain must start at the platform's base_link",
                    a.root_link,
                    g0.as_slice()
                )));
            }
            model.set_gravity(Vector3::from(c.gravity));
            let n = model.nv();
            let frame = |link: &str, what_link: &'static str| {
                model.frame_id(link).ok_or_else(|| WorldError::UnknownLink {
                    arm: a.name.clone(),
                    path: path.clone(),
                    link: link.to_string(),
                    what: what_link,
                })
            };
            let tip = frame(&a.tip_link, "tip_link")?;
            let sensor_frame = frame(&a.sensor_link, "sensor_link")?;
            // Controller-side model.
            let u = &a.uncertainty;
            let ctrl_path = u
                .controller_urdf
                .as_ref()
                .map(|p| c.resolve(p))
                .unwrap_or_else(|| path.clone());
            let scale = u.scale();
            if !(scale.is_finite() && scale > 0.0) {
                return Err(WorldError::Config(format!(
                    "{what}.uncertainty.link_length_scale must be > 0"
                )));
            }
            let mut ctrl_model = load_chain(c, i, &ctrl_path, scale, Some(model.joint_names()))?;
            ctrl_model.set_gravity(Vector3::from(c.gravity));
            if ctrl_model.nv() != n {
                return Err(WorldError::Config(format!(
                    "{what}: controller model from {} has {} joints, the arm {n}",
                    ctrl_path.display(),
                    ctrl_model.nv()
                )));
            }
            let offset = match u.encoder_offset.len() {
                0 => DVector::zeros(n),
                len if len == n && finite(&u.encoder_offset) => {
                    DVector::from_column_slice(&u.encoder_offset)
                }
                len => {
                    return Err(WorldError::Config(format!(
                    "{what}.uncertainty.encoder_offset has {len} entries, the arm has {n} joints"
                )))
                }
            };
            // Initial configuration: ee on the true grasp frame.
            let true_grasp = c.true_grasp(i);
            let grasp = GraspGeometry::new(true_grasp.rho, true_grasp.eta);
            let target_world = grasp.grasp_frame(&object.pose());
            let target = platforms[a.platform].isometry().inverse() * target_world;
            let mut q = match a.initial_guess.len() {
                0 => DVector::zeros(n),
                len if len == n && finite(&a.initial_guess) => {
                    DVector::from_column_slice(&a.initial_guess)
                }
                len => {
                    return Err(WorldError::Config(format!(
                        "{what}.initial_guess has {len} entries, the arm has {n} joints"
                    )))
                }
            };
            let mut data = coop_model::Data::new(&model);
            let report = solve_pose(&model, &mut data, tip, &target, &mut q, 1e-10, 2000);
            if !report.converged {
                return Err(WorldError::InverseKinematics {
                    arm: a.name.clone(),
                    position_error: report.position_error,
                    orientation_error: report.orientation_error,
                    iterations: report.iterations,
                });
            }
            arms.push(Arm::new(ArmParts {
                name: a.name.clone(),
                platform: a.platform,
                model,
                ctrl_model,
                tip,
                sensor_frame,
                gains: a.gains,
                grasp,
                closing: Vector6::from_column_slice(&a.grip_closing_wrench),
                sensor: ForceTorqueSensor::new(
                    a.sensor.clone(),
                    c.seed,
                    i as u64 + 1,
                    c.ts,
                    &format!("{what}.sensor"),
                )?,
                encoder_offset: offset,
                q,
            }));
        }
        let hold = arms
            .iter()
            .map(|a| JointReference::hold((&a.q + &a.encoder_offset).as_slice()))
            .collect();
        let mut world = World {
            config: c.clone(),
            ts: c.ts,
            h: c.ts / c.substeps as f64,
            gravity: Vector3::from(c.gravity),
            time: 0.0,
            steps: 0,
            object,
            zero_cmd: vec![Vector3::zeros(); platforms.len()],
            platforms,
            arms,
            object_wrench: Vector6::zeros(),
            disturbance: Vector6::zeros(),
            schedule_on: true,
            hold,
        };
        world.update_coupling();
        world.sample_sensors();
        if c.settle_time > 0.0 {
            world.settle(c.settle_time)?;
        }
        Ok(world)
    }

    /// Runs `duration` with every arm holding its initial configuration and the platforms commanded to rest,
    /// then resets the clock (time and step count) to 0. The state (loaded springs, sagged arms) is kept.
    pub fn settle(&mut self, duration: f64) -> Result<(), WorldError> {
        let n = (duration / self.ts).round() as usize;
        let hold = std::mem::take(&mut self.hold);
        let cmd = std::mem::take(&mut self.zero_cmd);
        self.schedule_on = false;
        let mut result = Ok(());
        for _ in 0..n {
            result = self.step(&hold, &cmd);
            if result.is_err() {
                break;
            }
        }
        self.hold = hold;
        self.zero_cmd = cmd;
        self.schedule_on = true;
        self.time = 0.0;
        self.steps = 0;
        result
    }
}
