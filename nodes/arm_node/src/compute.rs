//! One step's computation ([`Control::step`]): `coop_control::arm_step::arm_step` (impedance (28), (5),
//! (33), (34), CLIK (15)) on the step's inputs, the wrench less the sensor tare's offset
//! (`coop_control::tare`), then the issue-9 options' step
//! (`crate::options_runtime::OptionsRuntime::after_step`). A held step (realtime, stale inputs) or a
//! non-finite result keeps the last reference at zero velocity and is counted.

use std::time::Duration;

use coop_control::arm_step::{arm_step, expected_sensor_wrench, ArmInputs, ArmParams, ArmState};
use coop_control::kinematics::ArmKinematics;
use coop_control::tare::SensorTare;
use coop_runtime::{log_info, log_throttle, LogLevel, NodeHandle};
use nalgebra::{Isometry3, SVector};

use crate::kinematics::{ModelKinematics, ARM_DOF};
use crate::options_runtime::{OptionsRuntime, TeamInput};
use crate::protocol::{drop, StepInputs, Steps};
use crate::NodeError;

/// A joint reference: positions, velocities, accelerations.
pub type Reference = (
    SVector<f64, ARM_DOF>,
    SVector<f64, ARM_DOF>,
    SVector<f64, ARM_DOF>,
);

/// The arm's controller: its kinematics, parameters (live-tunable: `crate::tuning`) and state.
pub struct Control {
    pub kin: ModelKinematics,
    pub params: ArmParams<ARM_DOF>,
    /// None until the first step (q_r(0) from the first joint state).
    state: Option<ArmState<ARM_DOF>>,
    sensor_in_ee: Isometry3<f64>,
    /// The wrist sensor's offset, subtracted from every reading.
    pub tare: SensorTare,
}

impl Control {
    pub fn new(
        kin: ModelKinematics,
        params: ArmParams<ARM_DOF>,
        sensor_in_ee: Isometry3<f64>,
        tare: SensorTare,
    ) -> Control {
        Control {
            kin,
            params,
            state: None,
            sensor_in_ee,
            tare,
        }
    }

    /// The end-effector pose of `q` in the platform frame (x_i of `ee_pose`).
    pub fn ee_pose(&mut self, q: &[f64; ARM_DOF]) -> Isometry3<f64> {
        self.params.base_in_platform * self.kin.pose(&SVector::from(*q))
    }

    /// Computes step `s.k` with the team input `team` (not [`TeamInput::Wait`]): the joint reference.
    /// Held and non-finite steps are counted in `steps`.
    pub fn step(
        &mut self,
        s: &StepInputs,
        team: TeamInput,
        opts: &mut OptionsRuntime,
        steps: &mut Steps,
        node: &NodeHandle,
    ) -> Result<Reference, NodeError> {
        let k = s.k;
        let qv = SVector::<f64, ARM_DOF>::from(s.q);
        if self.state.is_none() {
            self.state = Some(ArmState::new(&mut self.kin, qv)); // q_r(0) from the first joint state
        }
        let state = self.state.as_mut().expect("set above");
        Ok(match &s.hold {
            Some(why) => {
                steps.count(drop::HELD_STEPS);
                log_throttle!(
                    node.logger(),
                    LogLevel::Warn,
                    Duration::from_secs(1),
                    "step {k}: holding the last reference: {why} (stale_timeout {} s)",
                    steps.stale_timeout
                );
                (state.clik.q_r, SVector::zeros(), SVector::zeros())
            }
            None => {
                // the first tare averaging: the arm holds on the expected reading (coop_control::tare)
                let wrench_sensor = if self.tare.holding() {
                    expected_sensor_wrench(&self.params, &mut self.kin, &qv, &self.sensor_in_ee)
                } else {
                    s.wrench - self.tare.offset()
                };
                let inputs = ArmInputs {
                    q: qv,
                    wrench_sensor,
                    sensor_in_ee: self.sensor_in_ee,
                    object_twist: s.twist,
                    platform_compensation: s.compensation,
                };
                let before = *state;
                let out = arm_step(&self.params, state, &mut self.kin, &inputs);
                let finite = out
                    .q_r
                    .iter()
                    .chain(out.q_r_dot.iter())
                    .chain(out.q_r_ddot.iter())
                    .all(|x| x.is_finite());
                if finite {
                    let tares = self.tare.count();
                    self.tare.observe(&s.wrench, &out.expected_sensor_wrench);
                    self.tare.advance();
                    if self.tare.count() != tares {
                        let o = self.tare.tare_target();
                        log_info!(
                            node.logger(),
                            "step {k}: sensor tare {} done: offset ({:.3}, {:.3}, {:.3}) N, ({:.4}, {:.4}, {:.4}) N m, blended in over {} steps",
                            self.tare.count(),
                            o[0],
                            o[1],
                            o[2],
                            o[3],
                            o[4],
                            o[5],
                            self.tare.blend_steps()
                        );
                    }
                    opts.after_step(
                        k,
                        team,
                        &mut self.params.grasp,
                        &mut state.x_d,
                        &out.wrench_ee,
                        &out.ee_pose.rotation,
                        &s.twist,
                        &self.params.gravity_base,
                    )?;
                    (out.q_r, out.q_r_dot, out.q_r_ddot)
                } else {
                    *state = before;
                    steps.count(drop::OUTPUT_NON_FINITE);
                    log_throttle!(
                        node.logger(),
                        LogLevel::Error,
                        Duration::from_secs(1),
                        "step {k}: arm_step gave a non-finite reference; holding"
                    );
                    (state.clik.q_r, SVector::zeros(), SVector::zeros())
                }
            }
        })
    }
}
