//! Synthetic runs for the report's unit tests (and the sweeps'): four arms with given sigma(f1),
//! sigma(f4), in the ideal or the hardware profile.

use std::path::PathBuf;

use crate::schema::*;

fn stats(std_vector: f64) -> Vec3Stats {
    Vec3Stats {
        mean: [0.1, 0.0, 0.0],
        std: [std_vector, 0.0, 0.0],
        mean_norm: 0.1,
        std_norm: std_vector,
        std_vector,
        rms_norm: std_vector,
        max_norm: 3.0 * std_vector,
        t_max_norm: 15.0,
    }
}

fn loops() -> LoopMeans {
    LoopMeans {
        upper: [-0.5, 0.0, 0.0],
        upper_samples: 10,
        lower: [0.5, 0.0, 0.0],
        lower_samples: 10,
    }
}

fn arm(id: u32, sigma: f64) -> ArmReport {
    ArmReport {
        name: format!("arm{id}"),
        arm_id: id,
        platform: Some(format!("platform{}", if id < 3 { 1 } else { 2 })),
        grasp: GraspReport {
            rho: [0.0; 3],
            eta_wxyz: [1.0, 0.0, 0.0, 0.0],
            true_rho: [0.0; 3],
            true_eta_wxyz: [1.0, 0.0, 0.0, 0.0],
            true_source: "params".into(),
            orientation_error_deg: 0.0,
            position_error_m: 0.0,
            sensor_in_ee_xyz: [0.0; 3],
            sensor_in_ee_rotvec: [0.0; 3],
            sensor_offset_source: "urdf".into(),
        },
        internal_force: stats(sigma),
        internal_force_true_grasp: None,
        internal_force_raw: stats(sigma),
        internal_torque: stats(0.01),
        external_force: stats(0.5),
        peaks: vec![crate::stats::Peak {
            t: 15.1,
            value: 3.0 * sigma,
        }],
        peak_threshold: 2.0 * sigma,
        loops: loops(),
        recorded_internal_max_diff: None,
        ee: EeReport {
            commanded_drift: None,
            reference: None,
            actual: None,
            actual_vs_object: None,
            fk_check_max_m: None,
        },
    }
}

/// A synthetic run: four arms, sigma(f1) = s1, sigma(f4) = s4 (arms 2, 3: 0.3 N).
pub(crate) fn run(name: &str, biased: bool, world_file: &str, s1: f64, s4: f64) -> RunReport {
    let wf = std::path::Path::new(world_file);
    RunReport {
        schema: RUN_SCHEMA.into(),
        run_name: name.into(),
        source: Source {
            bag: format!("{name}/bag"),
            files: vec![],
            topics: vec![],
            params_files: vec![format!("params/paper_{name}.yaml")],
            world_file: Some(world_file.into()),
            world_seed: None,
            world_ideal: vec![],
        },
        settings: Settings {
            ts: 0.001,
            moving_average_s: 0.3,
            moving_average_samples: 300,
            peak_threshold: None,
            peak_min_separation_s: 2.0,
            loop_deadband_m: 0.02,
            wrench_transform: "estimated grasp".into(),
        },
        timing: Timing {
            t_start_abs: 1.0,
            t_start_source: "team_status".into(),
            window: [0.0, 40.0],
            steps: 40_000,
        },
        variant: Variant {
            biased,
            max_grasp_orientation_error_deg: if biased { 5.0 } else { 0.0 },
            biased_arm: biased.then(|| "arm4".to_string()),
        },
        profile: profile_of_world_file(Some(wf)).into(),
        arms: vec![arm(1, s1), arm(2, 0.3), arm(3, 0.3), arm(4, s4)],
        internal_force_sum_max: 1e-12,
        object_tracking: None,
        trajectory: TrajectoryReport {
            motion_end: 40.0,
            extent: [-0.25, 0.25, -0.5, 0.5],
            x_reversals: vec![5.0, 15.0, 25.0, 35.0],
            y_reversals: vec![],
            task_time: vec![],
        },
        platforms: vec![],
        figures: vec![],
        warnings: vec![],
        deployment: Some("team".into()),
        completeness: None,
    }
}

pub(crate) const IDEAL: &str = "params/world_paper.yaml";
pub(crate) const HARDWARE: &str = "params/world_paper_hardware.yaml";

pub(crate) fn four_runs() -> Vec<(PathBuf, RunReport)> {
    [
        ("unbiased", false, IDEAL, 1.08, 0.67),
        ("biased", true, IDEAL, 1.5, 1.0),
        ("unbiased_hardware", false, HARDWARE, 2.16, 2.68),
        ("biased_hardware", true, HARDWARE, 3.0, 3.0),
    ]
    .into_iter()
    .map(|(n, b, w, s1, s4)| {
        (
            PathBuf::from(format!("out/{n}/{n}.json")),
            run(n, b, w, s1, s4),
        )
    })
    .collect()
}
