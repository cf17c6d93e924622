//! Scheduled external wrenches on the object (coop_world::disturbance): a push on the held object deflects it
//! along the push and it comes back once the push is gone; nothing is applied while settling; an empty
//! schedule changes nothing.

use coop_world::{ExternalWrench, JointReference, World, WorldConfig};
use nalgebra::Vector3;

fn quiet(mut c: WorldConfig) -> WorldConfig {
    for a in &mut c.arms {
        a.sensor.noise_force = 0.0;
        a.sensor.noise_torque = 0.0;
    }
    c
}

fn holds(w: &World) -> Vec<JointReference> {
    (0..w.num_arms())
        .map(|i| w.hold_reference(i).clone())
        .collect()
}

#[test]
fn a_scheduled_push_deflects_the_held_object_and_is_not_applied_while_settling() {
    let mut c = quiet(WorldConfig::paper_team());
    c.settle_time = 0.3;
    let push = ExternalWrench {
        start: 0.1, // inside the settling window: must not act before the clock restarts
        duration: 0.6,
        ramp: 0.05,
        wrench: [20.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    };
    c.external_wrenches = vec![push];
    let mut plain_cfg = c.clone();
    plain_cfg.external_wrenches.clear();
    let mut w = World::new(&c).unwrap();
    let mut plain = World::new(&plain_cfg).unwrap();
    // after settling both worlds are identical (bit for bit)
    assert_eq!(w.object_pose(), plain.object_pose());
    let refs = holds(&w);
    let cmd = vec![Vector3::zeros(); w.num_platforms()];
    let x0 = plain.object_pose().translation.vector;
    let mut peak = 0.0_f64;
    for k in 0..1500 {
        if k == 400 {
            let e = w.object_external_wrench();
            assert!((e[0] - 20.0).abs() < 1e-12, "{e}");
        }
        w.step(&refs, &cmd).unwrap();
        plain.step(&refs, &cmd).unwrap();
        peak = peak.max(w.object_pose().translation.x - x0.x);
    }
    // held arms under computed torque + grasp springs: a few mm along +x, nothing in the plain world
    assert!(peak > 1e-4, "peak deflection {peak}");
    let back = (w.object_pose().translation.vector - plain.object_pose().translation.vector).norm();
    assert!(
        back < 0.1 * peak,
        "after the push: {back} m from the unpushed world (peak {peak})"
    );
    assert_eq!(w.object_external_wrench().norm(), 0.0);
}

#[test]
fn a_bad_schedule_entry_is_refused_naming_it() {
    let mut c = WorldConfig::paper_team();
    c.settle_time = 0.0;
    c.external_wrenches = vec![ExternalWrench {
        start: 0.0,
        duration: f64::NAN,
        ramp: 0.0,
        wrench: [0.0; 6],
    }];
    let e = World::new(&c).expect_err("refused").to_string();
    assert!(e.contains("external_wrenches[0]"), "{e}");
}

#[test]
fn the_schedule_reads_from_yaml() {
    let y = "start: 2.0\nduration: 3.0\nramp: 0.5\nwrench: [20.0, 0.0, 0.0, 0.0, 0.0, 0.0]\n";
    let e: ExternalWrench = serde_yaml::from_str(y).unwrap();
    assert_eq!(e.wrench[0], 20.0);
    let bad = "start: 2.0\nduration: 3.0\nforce: [1, 2, 3]\nwrench: [0, 0, 0, 0, 0, 0]\n";
    let err = serde_yaml::from_str::<ExternalWrench>(bad)
        .unwrap_err()
        .to_string();
    assert!(err.contains("force"), "{err}");
}
