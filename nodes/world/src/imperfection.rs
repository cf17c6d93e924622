//! The hardware profile's imperfections, each switchable back to its ideal counterpart: what the
//! sensitivity table of a run needs (which imperfection costs how much internal force).
//!
//! | imperfection | model | ideal counterpart |
//! | --- | --- | --- |
//! | `wheels` | [`crate::wheels`]: steered and driven wheels | the platform's delay and lag, set to the wheels' `command_delay` and `drive_lag` (the drive stays, the steering goes) |
//! | `jr3` | [`crate::jr3`]: the JR3 receiver's chain | white noise of [`SensorConfig::default`], the same `bias` |
//! | `seating` | [`crate::seating`]: true grasps around the measured ones | the true grasps are the measured ones |
//! | `jaw` | [`crate::jaw`]: the closing jaws pull the true grasp along their axis | the jaws close on centre |

use crate::config::WorldConfig;
use crate::sensor::SensorConfig;

/// One imperfection of the hardware profile.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Imperfection {
    Wheels,
    Jr3,
    Seating,
    Jaw,
}

impl Imperfection {
    /// Every imperfection, in the order of the sensitivity table.
    pub const ALL: [Imperfection; 4] = [
        Imperfection::Wheels,
        Imperfection::Jr3,
        Imperfection::Seating,
        Imperfection::Jaw,
    ];

    /// The name in parameter files (`wheels`, `jr3`, `seating`, `jaw`).
    pub fn name(self) -> &'static str {
        match self {
            Imperfection::Wheels => "wheels",
            Imperfection::Jr3 => "jr3",
            Imperfection::Seating => "seating",
            Imperfection::Jaw => "jaw",
        }
    }

    /// Parses a name; the error lists the names.
    ///
    /// ```
    /// use coop_world::imperfection::Imperfection;
    /// assert_eq!(Imperfection::parse("jr3"), Ok(Imperfection::Jr3));
    /// assert!(Imperfection::parse("tyres").unwrap_err().contains("wheels, jr3, seating, jaw"));
    /// ```
    pub fn parse(s: &str) -> Result<Imperfection, String> {
        Imperfection::ALL
            .into_iter()
            .find(|i| i.name() == s)
            .ok_or_else(|| {
                let names: Vec<&str> = Imperfection::ALL.iter().map(|i| i.name()).collect();
                format!("'{s}' is not one of {}", names.join(", "))
            })
    }
}

impl WorldConfig {
    /// Replaces `part` by its ideal counterpart (see the module table); a world without it is unchanged.
    pub fn make_ideal(&mut self, part: Imperfection) {
        match part {
            Imperfection::Wheels => {
                for p in self.platforms.iter_mut() {
                    if let Some(w) = p.dynamics.wheels.take() {
                        p.dynamics.delay = w.command_delay;
                        p.dynamics.lag = w.drive_lag;
                    }
                }
            }
            Imperfection::Jr3 => {
                for a in self.arms.iter_mut() {
                    if a.sensor.jr3.take().is_some() {
                        let ideal = SensorConfig::default();
                        a.sensor.noise_force = ideal.noise_force;
                        a.sensor.noise_torque = ideal.noise_torque;
                    }
                }
            }
            Imperfection::Seating => self.grasp_tolerance = None,
            Imperfection::Jaw => {
                for a in self.arms.iter_mut() {
                    a.jaw = None;
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::wheels::SteeredWheelConfig;

    fn hardware() -> WorldConfig {
        let file = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../../params/world_paper_hardware.yaml");
        WorldConfig::from_yaml_file(&file).unwrap()
    }

    #[test]
    fn every_imperfection_switched_off_leaves_the_others() {
        let hw = hardware();
        assert!(hw.platforms.iter().all(|p| p.dynamics.wheels.is_some()));
        assert!(hw.arms.iter().all(|a| a.sensor.jr3.is_some()));
        assert!(hw.grasp_tolerance.is_some());

        let mut w = hw.clone();
        w.make_ideal(Imperfection::Wheels);
        let wheels: &SteeredWheelConfig = hw.platforms[0].dynamics.wheels.as_ref().unwrap();
        assert!(w.platforms.iter().all(|p| p.dynamics.wheels.is_none()));
        assert_eq!(w.platforms[0].dynamics.delay, wheels.command_delay);
        assert_eq!(w.platforms[0].dynamics.lag, wheels.drive_lag);
        assert_eq!(w.arms, hw.arms);

        let mut j = hw.clone();
        j.make_ideal(Imperfection::Jr3);
        assert!(j.arms.iter().all(|a| a.sensor.jr3.is_none()));
        assert_eq!(
            j.arms[0].sensor.noise_force,
            SensorConfig::default().noise_force
        );
        assert_eq!(j.arms[0].sensor.bias, hw.arms[0].sensor.bias);
        assert_eq!(j.platforms, hw.platforms);

        let mut s = hw.clone();
        s.make_ideal(Imperfection::Seating);
        assert_eq!(s.grasp_tolerance, None);
        assert_ne!(hw.true_grasp(3), hw.arms[3].grasp);
        // left: the jaws' pull, along the closing axis (ee y) alone; the orientation is the measured one
        let (t, m) = (s.true_grasp(3), hw.arms[3].grasp);
        assert_eq!(t.eta, m.eta);
        let eta = crate::grasp::quaternion_wxyz(m.eta);
        let d = eta.inverse() * (nalgebra::Vector3::from(t.rho) - nalgebra::Vector3::from(m.rho));
        let want = hw.arms[3].jaw.unwrap().misalignment(hw.seed, 3);
        assert!(want != 0.0 && (d - nalgebra::Vector3::new(0.0, want, 0.0)).norm() < 1e-15);

        let mut jw = hw.clone();
        jw.make_ideal(Imperfection::Jaw);
        assert!(jw.arms.iter().all(|a| a.jaw.is_none()));
        assert_eq!(jw.grasp_tolerance, hw.grasp_tolerance);
        assert_eq!(jw.platforms, hw.platforms);
        let both = {
            let mut b = s.clone();
            b.make_ideal(Imperfection::Jaw);
            b
        };
        assert_eq!(both.true_grasp(3), hw.arms[3].grasp);

        // all three off: a world that builds, as ideal as the ideal profile's models
        let mut all = hw;
        for i in Imperfection::ALL {
            all.make_ideal(i);
        }
        crate::World::new(&all).unwrap();
    }
}
