//! The world's step: [`World::step`] (the integration of one `Ts`, see the [`super`] module docs), the
//! coupling and sensor updates it ends with, and the accessors of the state it leaves.

use coop_model::Model;
use nalgebra::{Isometry3, Vector3, Vector6};

use super::{finite, World};
use crate::arm::JointReference;
use crate::config::WorldConfig;
use crate::disturbance::scheduled_wrench;
use crate::errors::WorldError;
use crate::grasp::{coupling_wrench, object_reaction, point_velocity, GraspGeometry};
use crate::object::RigidObject;
use crate::platform::OmniPlatform;
use crate::sensor::wrench_in_sensor_frame;

impl World {
    /// Advances the world by one step `Ts` (see the module docs). `references[i]` is arm i's joint
    /// reference (q_r; qd_r, qdd_r may be empty = zero), `cmd_vels[k]` platform k's body-frame command
    /// (vx, vy, wz). Allocation free.
    pub fn step(
        &mut self,
        references: &[JointReference],
        cmd_vels: &[Vector3<f64>],
    ) -> Result<(), WorldError> {
        if references.len() != self.arms.len() {
            return Err(WorldError::Input(format!(
                "{} joint references for {} arms",
                references.len(),
                self.arms.len()
            )));
        }
        if cmd_vels.len() != self.platforms.len() {
            return Err(WorldError::Input(format!(
                "{} cmd_vel for {} platforms",
                cmd_vels.len(),
                self.platforms.len()
            )));
        }
        for (a, r) in self.arms.iter().zip(references) {
            let n = a.nv();
            let ok = r.positions.len() == n
                && (r.velocities.is_empty() || r.velocities.len() == n)
                && (r.accelerations.is_empty() || r.accelerations.len() == n);
            if !ok {
                return Err(WorldError::Input(format!(
                    "arm '{}' has {n} joints, reference has {} positions, {} velocities, {} accelerations",
                    a.name,
                    r.positions.len(),
                    r.velocities.len(),
                    r.accelerations.len()
                )));
            }
            if !(finite(&r.positions) && finite(&r.velocities) && finite(&r.accelerations)) {
                return Err(WorldError::Input(format!(
                    "arm '{}': non-finite joint reference",
                    a.name
                )));
            }
        }
        for (p, cmd) in self.platforms.iter_mut().zip(cmd_vels) {
            p.command(cmd);
        }
        for (a, r) in self.arms.iter_mut().zip(references) {
            a.set_reference(r);
            a.update_controller();
        }
        let h = self.h;
        // the schedule is sampled once per step, at its start (an empty one changes nothing)
        let external = if self.schedule_on && !self.config.external_wrenches.is_empty() {
            self.disturbance + scheduled_wrench(&self.config.external_wrenches, self.time)
        } else {
            self.disturbance
        };
        for _ in 0..self.config.substeps {
            for a in self.arms.iter_mut() {
                a.integrate(&self.platforms[a.platform], &self.gravity, h);
            }
            let on_object = self.object_wrench + external;
            self.object.step(&on_object, &self.gravity, h);
            for p in self.platforms.iter_mut() {
                p.integrate(h);
            }
            self.update_coupling();
        }
        self.steps += 1;
        self.time = self.steps as f64 * self.ts;
        self.sample_sensors();
        if !(finite(self.object.position().as_slice()) && finite(self.object_wrench.as_slice())) {
            return Err(WorldError::Diverged {
                time: self.time,
                what: "object pose or coupling wrench".into(),
            });
        }
        Ok(())
    }

    /// Kinematics of every arm and the coupling wrenches of the current state.
    pub(super) fn update_coupling(&mut self) {
        let spring = self.config.grasp_spring;
        let obj_pose = self.object.pose();
        let obj_twist = self.object.twist();
        let com = self.object.position();
        let mut total = Vector6::zeros();
        for a in self.arms.iter_mut() {
            a.update_kinematics(&self.platforms[a.platform]);
            let g = a.grasp.grasp_frame(&obj_pose);
            let vg = point_velocity(&obj_twist, &com, &g.translation.vector);
            let g_twist = Vector6::new(vg.x, vg.y, vg.z, obj_twist[3], obj_twist[4], obj_twist[5]);
            a.wrench = coupling_wrench(&spring, &a.ee_world, &a.ee_twist, &g, &g_twist, &a.closing);
            total += object_reaction(&a.wrench, &a.ee_world.translation.vector, &com);
        }
        self.object_wrench = total;
    }

    pub(super) fn sample_sensors(&mut self) {
        for a in self.arms.iter_mut() {
            let truth =
                wrench_in_sensor_frame(&a.wrench, &a.ee_world.translation.vector, &a.sensor_world);
            a.sensor.sample(&truth);
        }
    }

    // ---------------------------------------------------------------- accessors

    /// The configuration the world was built from.
    pub fn config(&self) -> &WorldConfig {
        &self.config
    }
    /// Simulated time, s (0 after construction/settling).
    pub fn time(&self) -> f64 {
        self.time
    }
    /// Steps since construction/settling.
    pub fn step_count(&self) -> u64 {
        self.steps
    }
    /// Step `Ts`, s.
    pub fn ts(&self) -> f64 {
        self.ts
    }
    /// Number of arms.
    pub fn num_arms(&self) -> usize {
        self.arms.len()
    }
    /// Number of platforms.
    pub fn num_platforms(&self) -> usize {
        self.platforms.len()
    }
    /// Name of arm `i`.
    pub fn arm_name(&self, i: usize) -> &str {
        &self.arms[i].name
    }
    /// Platform carrying arm `i`.
    pub fn arm_platform(&self, i: usize) -> usize {
        self.arms[i].platform
    }
    /// Joint names of arm `i` (URDF names, order of q).
    pub fn joint_names(&self, i: usize) -> &[String] {
        self.arms[i].model.joint_names()
    }
    /// TRUE chain model of arm `i` (root = platform base_link).
    pub fn arm_model(&self, i: usize) -> &Model {
        &self.arms[i].model
    }
    /// Controller-side (estimated) chain model of arm `i`.
    pub fn arm_controller_model(&self, i: usize) -> &Model {
        &self.arms[i].ctrl_model
    }
    /// Measured joint positions of arm `i` (true q + encoder offset), written into `out`.
    pub fn measured_positions(&self, i: usize, out: &mut [f64]) {
        let a = &self.arms[i];
        for (k, o) in out.iter_mut().enumerate().take(a.q.len()) {
            *o = a.q[k] + a.encoder_offset[k];
        }
    }
    /// Measured joint positions of arm `i` as a new vector (allocates).
    pub fn measured_positions_vec(&self, i: usize) -> Vec<f64> {
        let mut v = vec![0.0; self.arms[i].nv()];
        self.measured_positions(i, &mut v);
        v
    }
    /// Measured (= true) joint velocities of arm `i`.
    pub fn joint_velocities(&self, i: usize) -> &[f64] {
        self.arms[i].v.as_slice()
    }
    /// TRUE joint positions of arm `i`.
    pub fn true_joint_positions(&self, i: usize) -> &[f64] {
        self.arms[i].q.as_slice()
    }
    /// Encoder offsets of arm `i`.
    pub fn encoder_offset(&self, i: usize) -> &[f64] {
        self.arms[i].encoder_offset.as_slice()
    }
    /// Commanded joint torques of arm `i` in the current step (computed torque, saturated).
    pub fn joint_torques(&self, i: usize) -> &[f64] {
        self.arms[i].tau_ct.as_slice()
    }
    /// Reference that holds arm `i` in its initial configuration (encoder coordinates).
    pub fn hold_reference(&self, i: usize) -> &JointReference {
        &self.hold[i]
    }
    /// Wrist F/T reading of arm `i`: wrench ON the end effector BY the object, ft_sensor frame, at its origin,
    /// (force; torque), with bias and noise (the project's sensor convention).
    pub fn sensor_wrench(&self, i: usize) -> Vector6<f64> {
        self.arms[i].sensor.reading()
    }
    /// The same without bias and noise.
    pub fn sensor_wrench_true(&self, i: usize) -> Vector6<f64> {
        self.arms[i].sensor.truth()
    }
    /// Coupling wrench on arm `i`'s end effector, world axes, at the end-effector origin.
    pub fn coupling_wrench_world(&self, i: usize) -> Vector6<f64> {
        self.arms[i].wrench
    }
    /// The same in the object frame's axes (still at the end-effector origin): what the team wrench
    /// equations (23)/(24) take, from the TRUE object orientation.
    pub fn coupling_wrench_object(&self, i: usize) -> Vector6<f64> {
        let r_o = self.object_pose().rotation;
        let w = self.arms[i].wrench;
        let f = r_o.inverse_transform_vector(&Vector3::new(w[0], w[1], w[2]));
        let mu = r_o.inverse_transform_vector(&Vector3::new(w[3], w[4], w[5]));
        Vector6::new(f.x, f.y, f.z, mu.x, mu.y, mu.z)
    }
    /// TRUE end-effector pose of arm `i` in the world.
    pub fn ee_pose(&self, i: usize) -> Isometry3<f64> {
        self.arms[i].ee_world
    }
    /// TRUE end-effector pose of arm `i` in its platform frame.
    pub fn ee_pose_in_platform(&self, i: usize) -> Isometry3<f64> {
        self.platforms[self.arms[i].platform].isometry().inverse() * self.arms[i].ee_world
    }
    /// End-effector world twist of arm `i` (linear; angular) at its origin.
    pub fn ee_twist(&self, i: usize) -> Vector6<f64> {
        self.arms[i].ee_twist
    }
    /// Sensor frame pose of arm `i` in the world.
    pub fn sensor_pose(&self, i: usize) -> Isometry3<f64> {
        self.arms[i].sensor_world
    }
    /// TRUE grasp frame of arm `i` on the object, world.
    pub fn grasp_frame(&self, i: usize) -> Isometry3<f64> {
        self.arms[i].grasp.grasp_frame(&self.object.pose())
    }
    /// TRUE grasp geometry (rho*, eta*) of arm `i`.
    pub fn true_grasp(&self, i: usize) -> GraspGeometry {
        self.arms[i].grasp
    }
    /// The object.
    pub fn object(&self) -> &RigidObject {
        &self.object
    }
    /// Object pose in the world.
    pub fn object_pose(&self) -> Isometry3<f64> {
        self.object.pose()
    }
    /// Object world twist (p_dot; omega).
    pub fn object_twist(&self) -> Vector6<f64> {
        self.object.twist()
    }
    /// Net coupling wrench on the object (world axes, about its centre of mass), gravity excluded.
    pub fn object_wrench(&self) -> Vector6<f64> {
        self.object_wrench
    }
    /// Sets an external disturbance wrench on the object (world axes: force at the centre of mass; torque),
    /// applied from the next step on until changed (e.g. a push, a payload).
    pub fn set_object_disturbance(&mut self, wrench: Vector6<f64>) {
        self.disturbance = wrench;
    }
    /// The current external disturbance on the object (the one set by `set_object_disturbance`).
    pub fn object_disturbance(&self) -> Vector6<f64> {
        self.disturbance
    }
    /// The external wrench on the object during the next step: the set disturbance plus the config's
    /// scheduled wrenches at the current time (world axes, force at the centre of mass; torque).
    pub fn object_external_wrench(&self) -> Vector6<f64> {
        if self.schedule_on {
            self.disturbance + scheduled_wrench(&self.config.external_wrenches, self.time)
        } else {
            self.disturbance
        }
    }
    /// Platform `k`.
    pub fn platform(&self, k: usize) -> &OmniPlatform {
        &self.platforms[k]
    }
    /// Platform `k` name.
    pub fn platform_name(&self, k: usize) -> &str {
        &self.config.platforms[k].name
    }
    /// Planar pose (x, y, phi) of platform `k`.
    pub fn platform_pose(&self, k: usize) -> Vector3<f64> {
        self.platforms[k].pose()
    }
    /// Body-frame velocity (vx, vy, wz) of platform `k`.
    pub fn platform_velocity(&self, k: usize) -> Vector3<f64> {
        self.platforms[k].velocity()
    }
    /// Names of the frames of arm `i`'s chain (URDF links; index = position in `arm_link_poses`).
    pub fn arm_frame_names(&self, i: usize) -> impl Iterator<Item = &str> {
        self.arms[i].model.frames().iter().map(|f| f.name.as_str())
    }
    /// World poses of every frame of arm `i`'s chain (platform base_link, torso, arm links, flange, sensor,
    /// ee), in the order of `arm_frame_names`. Allocation free.
    pub fn arm_link_poses(&mut self, i: usize) -> &[Isometry3<f64>] {
        let p = self.arms[i].platform;
        let (arms, platforms) = (&mut self.arms, &self.platforms);
        arms[i].update_frame_poses(&platforms[p]);
        &arms[i].frame_buffer
    }
    /// Total mechanical energy of the object (kinetic + potential) and the grasp springs' elastic energy.
    pub fn object_and_spring_energy(&self) -> f64 {
        let spring = self.config.grasp_spring;
        let obj = self.object.pose();
        self.object.kinetic_energy()
            + self.object.potential_energy(&self.gravity)
            + self
                .arms
                .iter()
                .map(|a| {
                    crate::grasp::spring_energy(&spring, &a.ee_world, &a.grasp.grasp_frame(&obj))
                })
                .sum::<f64>()
    }
}
