//! Omnidirectional mobile platform, planar pose `x_k,b = (x, y, phi)` (30), Jacobian I3.
//!
//! The platform tracks the commanded body-frame velocity `cmd_vel = (vx, vy, wz)` through the wheel actuation:
//! a pure transport delay (the command applied now is the one received `delay` seconds ago, quantised to the
//! step `Ts`), then a first-order lag `v_dot = (v_cmd - v) / lag`, with limits on the commanded velocity
//! (linear norm and |wz|) and on the acceleration (linear norm and |wz_dot|). Delay and lag are the source of the
//! paper's force peaks at the trajectory reversal points (section IV-B). With `wheels` set, the delay and lag
//! are replaced by the four steered and driven wheels of [`crate::wheels`] (each wheel re-orients and
//! spins up on its own; the body moves with the least-squares fit of their contact velocities): the
//! "wheel-turning action" of the paper's hardware. The platform is kinematic: the arms' reaction forces do
//! not move it.

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector2, Vector3};
use serde::{Deserialize, Serialize};

use crate::delay::DelayLine;
use crate::errors::WorldError;
use crate::wheels::{SteeredWheelBase, SteeredWheelConfig};

/// Wheel actuation model of one platform.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PlatformDynamics {
    /// Pure delay of the wheel actuation, s.
    pub delay: f64,
    /// First-order lag time constant, s (0: none).
    pub lag: f64,
    /// Limit on the norm of the linear velocity, m/s.
    pub max_linear_velocity: f64,
    /// Limit on |wz|, rad/s.
    pub max_angular_velocity: f64,
    /// Limit on the norm of the linear acceleration, m/s^2.
    pub max_linear_acceleration: f64,
    /// Limit on |wz_dot|, rad/s^2.
    pub max_angular_acceleration: f64,
    /// The wheels, modelled one by one ([`crate::wheels`]); none: the delay and lag above. With wheels,
    /// `delay` and `lag` must be 0 (the wheels' `command_delay` and `drive_lag` are their home); the
    /// velocity limits still apply to the command and the acceleration limits to the body.
    pub wheels: Option<SteeredWheelConfig>,
}

impl Default for PlatformDynamics {
    fn default() -> Self {
        Self {
            delay: 0.030,
            lag: 0.150,
            max_linear_velocity: 0.5,
            max_angular_velocity: 1.0,
            max_linear_acceleration: 1.0,
            max_angular_acceleration: 2.0,
            wheels: None,
        }
    }
}

impl PlatformDynamics {
    fn validate(&self, what: &str) -> Result<(), WorldError> {
        let all = [
            ("delay", self.delay),
            ("lag", self.lag),
            ("max_linear_velocity", self.max_linear_velocity),
            ("max_angular_velocity", self.max_angular_velocity),
            ("max_linear_acceleration", self.max_linear_acceleration),
            ("max_angular_acceleration", self.max_angular_acceleration),
        ];
        for (name, v) in all {
            if !(v.is_finite() && v >= 0.0) {
                return Err(WorldError::Config(format!(
                    "{what}.{name} must be finite and >= 0, got {v}"
                )));
            }
        }
        if let Some(w) = &self.wheels {
            if self.delay != 0.0 || self.lag != 0.0 {
                return Err(WorldError::Config(format!(
                    "{what}: delay {} and lag {} with wheels: the wheel model's command_delay and drive_lag replace them (set delay: 0.0, lag: 0.0)",
                    self.delay, self.lag
                )));
            }
            w.validate(&format!("{what}.wheels"))?;
        }
        Ok(())
    }
}

/// The frame of a planar pose (x, y, phi): origin on the floor, z up.
fn planar_frame(pose: &Vector3<f64>) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::new(pose.x, pose.y, 0.0),
        UnitQuaternion::from_axis_angle(&Vector3::z_axis(), pose.z),
    )
}

/// Omnidirectional platform state and its actuation pipeline.
#[derive(Debug, Clone)]
pub struct OmniPlatform {
    dynamics: PlatformDynamics,
    /// (x, y, phi) in the world.
    pose: Vector3<f64>,
    /// Body-frame velocity (vx, vy, wz).
    velocity: Vector3<f64>,
    /// Body-frame time derivative of `velocity` in the last substep.
    acceleration: Vector3<f64>,
    /// The actuation delay of the command.
    delay_line: DelayLine,
    /// Command currently applied to the wheels (after delay and limits).
    applied: Vector3<f64>,
    /// The wheel model, when configured (it then owns the delay and the drive lag).
    wheels: Option<SteeredWheelBase>,
    /// Odometry (x, y, phi): the body twist the wheel encoders report with the nominal radius
    /// ([`SteeredWheelBase::odometry_twist`]), integrated from the start pose; the true pose without wheels.
    odometry: Vector3<f64>,
    /// The body twist the odometry integrates (vx, vy, wz).
    odometry_velocity: Vector3<f64>,
}

impl OmniPlatform {
    /// Platform at `pose = (x, y, phi)`, at rest, stepping at `ts`.
    pub fn new(
        dynamics: PlatformDynamics,
        pose: [f64; 3],
        ts: f64,
        what: &str,
    ) -> Result<Self, WorldError> {
        dynamics.validate(what)?;
        if pose.iter().any(|v| !v.is_finite()) {
            return Err(WorldError::Config(format!(
                "{what}.pose must be finite, got {pose:?}"
            )));
        }
        let delay_line = DelayLine::new(dynamics.delay, ts);
        let wheels = match &dynamics.wheels {
            Some(w) => Some(SteeredWheelBase::new(
                w.clone(),
                ts,
                &format!("{what}.wheels"),
            )?),
            None => None,
        };
        Ok(Self {
            dynamics,
            pose: Vector3::from(pose),
            velocity: Vector3::zeros(),
            acceleration: Vector3::zeros(),
            delay_line,
            applied: Vector3::zeros(),
            wheels,
            odometry: Vector3::from(pose),
            odometry_velocity: Vector3::zeros(),
        })
    }

    /// Feeds the command of this step (`cmd_vel`, body frame) into the delay line; called once per step `Ts`.
    pub fn command(&mut self, cmd_vel: &Vector3<f64>) {
        let cmd = if cmd_vel.iter().all(|v| v.is_finite()) {
            *cmd_vel
        } else {
            Vector3::zeros()
        };
        let out = self.delay_line.push(cmd);
        // Velocity limits on the command.
        let mut lin = Vector2::new(out.x, out.y);
        let n = lin.norm();
        if n > self.dynamics.max_linear_velocity {
            lin *= self.dynamics.max_linear_velocity / n;
        }
        let w = out.z.clamp(
            -self.dynamics.max_angular_velocity,
            self.dynamics.max_angular_velocity,
        );
        self.applied = Vector3::new(lin.x, lin.y, w);
        if let Some(wh) = &mut self.wheels {
            wh.command(&self.applied);
        }
    }

    /// Advances the platform by `h` (a substep). Allocation free.
    pub fn integrate(&mut self, h: f64) {
        let mut acc = match &mut self.wheels {
            // the body twist the wheels make, reached within the acceleration limits
            Some(wh) => (wh.integrate(h) - self.velocity) / h,
            None => (self.applied - self.velocity) / self.dynamics.lag.max(h),
        };
        let mut lin = Vector2::new(acc.x, acc.y);
        let n = lin.norm();
        if n > self.dynamics.max_linear_acceleration {
            lin *= self.dynamics.max_linear_acceleration / n;
        }
        acc.x = lin.x;
        acc.y = lin.y;
        acc.z = acc.z.clamp(
            -self.dynamics.max_angular_acceleration,
            self.dynamics.max_angular_acceleration,
        );
        self.acceleration = acc;
        self.velocity += acc * h;
        // Body velocity to world at the mid-step heading.
        let phi_mid = self.pose.z + 0.5 * self.velocity.z * h;
        let (s, c) = phi_mid.sin_cos();
        self.pose.x += (c * self.velocity.x - s * self.velocity.y) * h;
        self.pose.y += (s * self.velocity.x + c * self.velocity.y) * h;
        self.pose.z += self.velocity.z * h;
        // dead reckoning as the robot does it: the encoders' twist at the odometry's own heading
        self.odometry_velocity = match &self.wheels {
            Some(wh) => wh.odometry_twist(),
            None => self.velocity,
        };
        let v = self.odometry_velocity;
        let phi_mid = self.odometry.z + 0.5 * v.z * h;
        let (s, c) = phi_mid.sin_cos();
        self.odometry.x += (c * v.x - s * v.y) * h;
        self.odometry.y += (s * v.x + c * v.y) * h;
        self.odometry.z += v.z * h;
    }

    /// The odometry's planar pose (x, y, phi): the true pose without wheels, else dead reckoning from the
    /// wheel encoders, which drifts with the wheels' radius errors and slip.
    pub fn odometry_pose(&self) -> Vector3<f64> {
        self.odometry
    }
    /// The odometry's pose as a platform frame in the world.
    pub fn odometry_isometry(&self) -> Isometry3<f64> {
        planar_frame(&self.odometry)
    }
    /// The body twist (vx, vy, wz) the odometry reports.
    pub fn odometry_velocity(&self) -> Vector3<f64> {
        self.odometry_velocity
    }

    /// Planar pose (x, y, phi).
    pub fn pose(&self) -> Vector3<f64> {
        self.pose
    }
    /// Platform frame in the world (origin on the floor, z up).
    pub fn isometry(&self) -> Isometry3<f64> {
        planar_frame(&self.pose)
    }
    /// Body-frame velocity (vx, vy, wz), what nav_msgs/Odometry carries as twist.
    pub fn velocity(&self) -> Vector3<f64> {
        self.velocity
    }
    /// Command currently applied to the wheels (delayed and limited).
    pub fn applied_command(&self) -> Vector3<f64> {
        self.applied
    }
    /// World linear velocity of the platform origin.
    pub fn linear_velocity_world(&self) -> Vector3<f64> {
        let (s, c) = self.pose.z.sin_cos();
        Vector3::new(
            c * self.velocity.x - s * self.velocity.y,
            s * self.velocity.x + c * self.velocity.y,
            0.0,
        )
    }
    /// World angular velocity (0, 0, wz).
    pub fn angular_velocity_world(&self) -> Vector3<f64> {
        Vector3::new(0.0, 0.0, self.velocity.z)
    }
    /// World linear acceleration of the platform origin: R (a_b + w x v_b).
    pub fn linear_acceleration_world(&self) -> Vector3<f64> {
        let (s, c) = self.pose.z.sin_cos();
        let ax = self.acceleration.x - self.velocity.z * self.velocity.y;
        let ay = self.acceleration.y + self.velocity.z * self.velocity.x;
        Vector3::new(c * ax - s * ay, s * ax + c * ay, 0.0)
    }
    /// The actuation model.
    pub fn dynamics(&self) -> &PlatformDynamics {
        &self.dynamics
    }
    /// The wheel model's state (steering angles, wheel speeds), when configured.
    pub fn wheels(&self) -> Option<&SteeredWheelBase> {
        self.wheels.as_ref()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const TS: f64 = 1e-3;

    fn run(p: &mut OmniPlatform, cmd: Vector3<f64>, steps: usize, sub: usize) -> Vec<Vector3<f64>> {
        (0..steps)
            .map(|_| {
                p.command(&cmd);
                for _ in 0..sub {
                    p.integrate(TS / sub as f64);
                }
                p.velocity()
            })
            .collect()
    }

    #[test]
    fn step_response_shows_delay_then_first_order_lag() {
        let dyn_ = PlatformDynamics {
            max_linear_acceleration: 100.0,
            ..Default::default()
        };
        let mut p = OmniPlatform::new(dyn_, [0.0, 0.0, 0.0], TS, "p").unwrap();
        let v = run(&mut p, Vector3::new(0.1, 0.0, 0.0), 1000, 4);
        // Nothing moves during the 30 ms delay.
        for (k, vk) in v.iter().enumerate().take(30) {
            assert_eq!(vk.x, 0.0, "moved at step {k}");
        }
        assert!(v[30].x > 0.0);
        // One lag time constant after the delay: 1 - 1/e of the step (discretisation ~0.5 %).
        let at_tau = v[30 + 150 - 1].x / 0.1;
        assert!((at_tau - (1.0 - (-1.0f64).exp())).abs() < 0.005, "{at_tau}");
        // Settled after delay + 6 tau.
        assert!((v[999].x - 0.1).abs() < 0.1 * 0.01);
    }

    #[test]
    fn acceleration_and_velocity_limits() {
        let mut p =
            OmniPlatform::new(PlatformDynamics::default(), [0.0, 0.0, 0.0], TS, "p").unwrap();
        let v = run(&mut p, Vector3::new(3.0, 4.0, 5.0), 2000, 1);
        // Limited to 0.5 m/s and 1 rad/s.
        let last = v[1999];
        assert!((Vector2::new(last.x, last.y).norm() - 0.5).abs() < 1e-3);
        assert!((last.z - 1.0).abs() < 1e-3);
        for w in v.windows(2) {
            let dv = Vector2::new(w[1].x - w[0].x, w[1].y - w[0].y).norm() / TS;
            assert!(dv <= 1.0 + 1e-9, "linear acceleration {dv}");
            assert!((w[1].z - w[0].z).abs() / TS <= 2.0 + 1e-9);
        }
    }

    #[test]
    fn pose_integrates_body_velocity_in_world() {
        // Facing -x (phi = pi), driving forward at 0.1 m/s moves the platform along world -x.
        let dyn_ = PlatformDynamics {
            delay: 0.0,
            lag: 0.0,
            max_linear_acceleration: 1e9,
            ..Default::default()
        };
        let mut p = OmniPlatform::new(dyn_, [1.19, 0.0, std::f64::consts::PI], TS, "p").unwrap();
        run(&mut p, Vector3::new(0.1, 0.0, 0.0), 1000, 2);
        assert!((p.pose().x - (1.19 - 0.1)).abs() < 1e-6, "{}", p.pose());
        assert!(p.pose().y.abs() < 1e-9);
        assert!((p.linear_velocity_world() - Vector3::new(-0.1, 0.0, 0.0)).norm() < 1e-9);
    }

    #[test]
    fn odometry_is_the_truth_without_wheels_and_drifts_with_the_wheels_radius_errors() {
        let cmd = Vector3::new(0.078, 0.03, 0.05);
        let mut ideal =
            OmniPlatform::new(PlatformDynamics::default(), [1.0, 2.0, 0.3], TS, "p").unwrap();
        run(&mut ideal, cmd, 5000, 2);
        assert_eq!(ideal.odometry_pose(), ideal.pose());
        assert_eq!(ideal.odometry_velocity(), ideal.velocity());
        let wheeled = |radius_error: [f64; 4]| {
            let dyn_ = PlatformDynamics {
                delay: 0.0,
                lag: 0.0,
                wheels: Some(SteeredWheelConfig {
                    radius_error,
                    ..Default::default()
                }),
                ..Default::default()
            };
            let mut p = OmniPlatform::new(dyn_, [1.0, 2.0, 0.3], TS, "p").unwrap();
            // 20 s straight ahead at the paper's speed
            run(&mut p, Vector3::new(0.078, 0.0, 0.0), 20_000, 2);
            let d = p.odometry_pose() - p.pose();
            (
                Vector2::new(d.x, d.y).norm(),
                d.z,
                (p.pose() - Vector3::new(1.0, 2.0, 0.3)).xy().norm(),
            )
        };
        // exact wheels: the encoders see the true motion
        let (e0, yaw0, _) = wheeled([0.0; 4]);
        assert!(e0 < 1e-6 && yaw0.abs() < 1e-6, "{e0} {yaw0}");
        // every wheel 0.5 % larger: the platform goes 0.5 % further than the odometry says
        let (e, yaw, dist) = wheeled([0.005; 4]);
        assert!(
            (e / dist - 0.005 / 1.005).abs() < 2e-4,
            "drift {e} m over {dist} m"
        );
        assert!(yaw.abs() < 1e-6);
        // larger wheels on one side: the platform turns while the odometry goes straight
        let (_, yaw, _) = wheeled([0.005, -0.005, 0.005, -0.005]);
        assert!(yaw.abs() > 1e-3, "{yaw}");
    }

    #[test]
    fn wheels_replace_delay_and_lag() {
        // With wheels, a reversal along x flips the drive direction (no steering): the platform follows
        // the wheels' drive lag, as the wheel model alone does.
        let w = SteeredWheelConfig::default();
        let dyn_ = PlatformDynamics {
            delay: 0.0,
            lag: 0.0,
            max_linear_acceleration: 1e9,
            wheels: Some(w.clone()),
            ..Default::default()
        };
        let mut p = OmniPlatform::new(dyn_, [0.0, 0.0, 0.0], TS, "p").unwrap();
        let mut alone = SteeredWheelBase::new(w, TS, "w").unwrap();
        let cmd = Vector3::new(0.078, 0.0, 0.0);
        for _ in 0..500 {
            p.command(&cmd);
            alone.command(&cmd);
            let mut v = Vector3::zeros();
            for _ in 0..2 {
                p.integrate(TS / 2.0);
                v = alone.integrate(TS / 2.0);
            }
            assert!((p.velocity() - v).norm() < 1e-12, "{} vs {v}", p.velocity());
        }
        assert!(p.wheels().is_some());
        // delay and lag beside wheels: refused, naming both
        let bad = PlatformDynamics {
            wheels: Some(SteeredWheelConfig::default()),
            ..Default::default()
        };
        let e = OmniPlatform::new(bad, [0.0; 3], TS, "platforms[0]").unwrap_err();
        assert!(e.to_string().contains("command_delay"), "{e}");
    }

    #[test]
    fn turning_on_the_spot_integrates_heading() {
        let dyn_ = PlatformDynamics {
            delay: 0.0,
            lag: 0.0,
            max_angular_acceleration: 1e9,
            ..Default::default()
        };
        let mut p = OmniPlatform::new(dyn_, [0.0, 0.0, 0.0], TS, "p").unwrap();
        run(&mut p, Vector3::new(0.0, 0.0, 0.5), 2000, 1);
        assert!((p.pose().z - 1.0).abs() < 1e-9);
        assert!(p.pose().xy().norm() < 1e-12);
    }
}
