//! The hardware profile as an overlay (`params/hardware_paper_team.yaml`, applied with `extends`): each world
//! under it is its ideal world with the profile's models and nothing else changed.

use coop_world::WorldConfig;
use std::path::{Path, PathBuf};

fn params(file: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../params")
        .join(file)
}

/// `hw` is `ideal` with every platform on the profile's wheels, every arm's sensor the JR3 chain and its
/// jaws modelled, the grasps seated, arm 4's squeeze gone; all else equal.
fn is_ideal_under_the_profile(ideal: &WorldConfig, hw: &WorldConfig) {
    assert!(hw.grasp_tolerance.is_some() && ideal.grasp_tolerance.is_none());
    assert_eq!(hw.platforms.len(), ideal.platforms.len());
    let mut back = hw.clone();
    for (k, (p, i)) in back.platforms.iter_mut().zip(&ideal.platforms).enumerate() {
        let w = p
            .dynamics
            .wheels
            .take()
            .unwrap_or_else(|| panic!("platform {k}: no wheels"));
        // the wheels own the drive's delay and lag: the ideal world's
        assert_eq!((p.dynamics.delay, p.dynamics.lag), (0.0, 0.0));
        assert_eq!(
            (w.command_delay, w.drive_lag),
            (i.dynamics.delay, i.dynamics.lag)
        );
        p.dynamics.delay = w.command_delay;
        p.dynamics.lag = w.drive_lag;
    }
    for (a, i) in back.arms.iter_mut().zip(&ideal.arms) {
        assert!(a.sensor.jr3.take().is_some(), "{}: no JR3 chain", a.name);
        assert!(a.jaw.take().is_some(), "{}: no jaw model", a.name);
        assert_eq!((a.sensor.noise_force, a.sensor.noise_torque), (0.0, 0.0));
        a.sensor.noise_force = i.sensor.noise_force;
        a.sensor.noise_torque = i.sensor.noise_torque;
        assert_eq!(a.grip_closing_wrench, [0.0; 6], "{}", a.name);
        a.grip_closing_wrench = i.grip_closing_wrench;
    }
    back.grasp_tolerance = None;
    assert_eq!(&back, ideal);
}

#[test]
fn every_hardware_world_is_its_ideal_world_under_the_one_profile() {
    for (ideal, hw) in [
        ("world_paper.yaml", "world_paper_hardware.yaml"),
        ("world_push.yaml", "world_push_hardware.yaml"),
        ("world_load.yaml", "world_load_hardware.yaml"),
    ] {
        let i = WorldConfig::from_yaml_file(&params(ideal)).unwrap();
        let h = WorldConfig::from_yaml_file(&params(hw)).unwrap_or_else(|e| panic!("{hw}: {e}"));
        is_ideal_under_the_profile(&i, &h);
    }
    // the two platforms differ (radius errors), as two real ones do
    let h = WorldConfig::from_yaml_file(&params("world_paper_hardware.yaml")).unwrap();
    let r = |k: usize| {
        h.platforms[k]
            .dynamics
            .wheels
            .as_ref()
            .unwrap()
            .radius_error
    };
    assert_ne!(r(0), r(1));
}
