//! Wrist force/torque sensor (JR3 at the flange).
//!
//! CONVENTION (fixed for the whole project): the reported wrench is the wrench exerted ON the end effector BY
//! the object (through the gripper), expressed in the ft_sensor frame, at the sensor origin, ordered
//! (force; torque) as geometry_msgs/WrenchStamped carries it. The sensor sees the grasp coupling only (the
//! gripper's own weight and inertia, which a real sensor also feels, are not part of the reading: a real JR3 is
//! tared with the gripper mounted).
//!
//! Reading = true coupling wrench + constant bias + Gaussian white noise (per component, seeded).
//! The gripper-closing offset (the paper's "initial tension" of arm 4) is not a sensor artefact here but a
//! physical squeeze between gripper and object (`ArmConfig::grip_closing_wrench`, see `grasp`): the sensor
//! reads it, and the other arms feel its reaction through the object, as in the paper's Fig. 7.

use nalgebra::{Isometry3, Vector3, Vector6};
use serde::{Deserialize, Serialize};

use crate::rng::NoiseRng;

/// Sensor imperfections.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SensorConfig {
    /// Standard deviation of the white force noise per axis, N.
    pub noise_force: f64,
    /// Standard deviation of the white torque noise per axis, N m.
    pub noise_torque: f64,
    /// Constant offset added to the reading (force; torque), sensor frame.
    pub bias: [f64; 6],
}

impl Default for SensorConfig {
    /// A JR3-like sensor: 0.1 N and 0.005 N m noise, no bias.
    fn default() -> Self {
        Self {
            noise_force: 0.1,
            noise_torque: 0.005,
            bias: [0.0; 6],
        }
    }
}

/// Express a wrench given in world axes at the world point `point` in the sensor frame at its origin.
pub fn wrench_in_sensor_frame(
    wrench_world: &Vector6<f64>,
    point: &Vector3<f64>,
    sensor: &Isometry3<f64>,
) -> Vector6<f64> {
    let f = wrench_world.fixed_rows::<3>(0).into_owned();
    let mu = wrench_world.fixed_rows::<3>(3).into_owned();
    // Moving the reference point from `point` to the sensor origin s: mu_s = mu + (point - s) x f.
    let mu_s = mu + (point - sensor.translation.vector).cross(&f);
    let f_l = sensor.rotation.inverse_transform_vector(&f);
    let mu_l = sensor.rotation.inverse_transform_vector(&mu_s);
    Vector6::new(f_l.x, f_l.y, f_l.z, mu_l.x, mu_l.y, mu_l.z)
}

/// One wrist F/T sensor with its noise stream.
#[derive(Debug, Clone)]
pub struct ForceTorqueSensor {
    config: SensorConfig,
    rng: NoiseRng,
    truth: Vector6<f64>,
    reading: Vector6<f64>,
}

impl ForceTorqueSensor {
    /// Sensor with its own noise stream (`seed`, `stream`).
    pub fn new(config: SensorConfig, seed: u64, stream: u64) -> Self {
        Self {
            config,
            rng: NoiseRng::new(seed, stream),
            truth: Vector6::zeros(),
            reading: Vector6::zeros(),
        }
    }
    /// Samples the sensor for the true wrench `truth` (sensor frame, see convention). Allocation free.
    pub fn sample(&mut self, truth: &Vector6<f64>) -> Vector6<f64> {
        self.truth = *truth;
        for k in 0..6 {
            let sigma = if k < 3 {
                self.config.noise_force
            } else {
                self.config.noise_torque
            };
            let noise = if sigma > 0.0 {
                sigma * self.rng.standard_normal()
            } else {
                0.0
            };
            self.reading[k] = truth[k] + self.config.bias[k] + noise;
        }
        self.reading
    }
    /// Last reading (with bias and noise).
    pub fn reading(&self) -> Vector6<f64> {
        self.reading
    }
    /// Last true wrench (sensor frame, without bias and noise).
    pub fn truth(&self) -> Vector6<f64> {
        self.truth
    }
    /// The sensor's imperfections.
    pub fn config(&self) -> &SensorConfig {
        &self.config
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Translation3, UnitQuaternion};

    #[test]
    fn wrench_transform_moves_point_and_rotates() {
        // Sensor 0.1 m behind the application point along world x, rotated 90 deg about z.
        let s = Isometry3::from_parts(
            Translation3::new(-0.1, 0.0, 0.0),
            UnitQuaternion::from_axis_angle(&Vector3::z_axis(), std::f64::consts::FRAC_PI_2),
        );
        // Downward 10 N at the origin: about the sensor it makes a torque (0.1,0,0) x (0,0,-10) = (0, 1, 0).
        let w = Vector6::new(0.0, 0.0, -10.0, 0.0, 0.0, 0.0);
        let r = wrench_in_sensor_frame(&w, &Vector3::zeros(), &s);
        assert!((r.fixed_rows::<3>(0) - Vector3::new(0.0, 0.0, -10.0)).norm() < 1e-12);
        // World (0,1,0) in the sensor frame (rotated +90 about z): (1, 0, 0).
        assert!(
            (r.fixed_rows::<3>(3) - Vector3::new(1.0, 0.0, 0.0)).norm() < 1e-12,
            "{r}"
        );
    }

    #[test]
    fn bias_and_noise_statistics() {
        let cfg = SensorConfig {
            noise_force: 0.5,
            noise_torque: 0.0,
            bias: [1.0, 0.0, 0.0, 0.0, 0.0, -0.2],
        };
        let mut s = ForceTorqueSensor::new(cfg, 3, 1);
        let truth = Vector6::new(2.0, 0.0, 0.0, 0.0, 0.0, 0.0);
        let n = 20_000;
        let (mut m, mut v) = (0.0, 0.0);
        for _ in 0..n {
            let r = s.sample(&truth);
            assert_eq!(r[5], -0.2, "no torque noise configured");
            m += r[0];
            v += (r[0] - 3.0) * (r[0] - 3.0);
        }
        m /= n as f64;
        let sd = (v / n as f64).sqrt();
        assert!((m - 3.0).abs() < 0.02, "mean {m}");
        assert!((sd - 0.5).abs() < 0.02, "std {sd}");
    }
}
