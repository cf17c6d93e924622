//! The JSON written per run (`<run>.json`, schema `coop_analysis/run/v4`; v3, without
//! `source.world_seed` and `source.world_ideal`, and v2, also without `profile` and
//! `source.world_file`, still read) and by `report`
//! (`report.json`, schema `coop_analysis/report/v1`; `seeds` and `sensitivity` read as empty when
//! missing). Optional values are `null`, never left out,
//! so the key set is stable (checked by a test against `tests/run_schema_keys.txt`).
//! Units: SI (N, N m, m, s, rad unless a name ends in `_deg`); times in seconds from the
//! trajectory start t_s; forces are internal wrenches (24) in the object frame, with the wrist
//! sensor's sign (the wrench the object exerts on the end effector).

use serde::{Deserialize, Serialize};

use crate::completeness::Completeness;
use crate::recording::TopicSummary;
use crate::stats::Peak;

pub const RUN_SCHEMA: &str = "coop_analysis/run/v5";
/// Run schemas [`crate::report::read_runs`] reads (the older ones with the newer fields' defaults).
pub const RUN_SCHEMAS_READ: [&str; 4] = [
    "coop_analysis/run/v2",
    "coop_analysis/run/v3",
    "coop_analysis/run/v4",
    RUN_SCHEMA,
];

/// The simulated world's profile: the ideal world (`params/world_paper.yaml`) or the hardware one
/// (`params/world_paper_hardware.yaml`: steered wheels, the JR3 sensor chain, seated grasps, closing jaws).
pub const PROFILE_IDEAL: &str = "ideal";
pub const PROFILE_HARDWARE: &str = "hardware";
/// Profiles in the order the report lists them.
pub const PROFILES: [&str; 2] = [PROFILE_IDEAL, PROFILE_HARDWARE];

/// The profile of a world file: `hardware` when its file name contains `hardware`, else `ideal`
/// (also without a world file).
pub fn profile_of_world_file(world_file: Option<&std::path::Path>) -> &'static str {
    let hardware = world_file
        .and_then(|p| p.file_name())
        .is_some_and(|n| n.to_string_lossy().to_lowercase().contains("hardware"));
    if hardware {
        PROFILE_HARDWARE
    } else {
        PROFILE_IDEAL
    }
}

fn default_profile() -> String {
    PROFILE_IDEAL.into()
}
pub const REPORT_SCHEMA: &str = "coop_analysis/report/v1";

#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct RunReport {
    pub schema: String,
    pub run_name: String,
    pub source: Source,
    pub settings: Settings,
    pub timing: Timing,
    pub variant: Variant,
    /// The simulated world's profile (`ideal` or `hardware`, from the world file's name; see
    /// [`profile_of_world_file`]); `ideal` in JSON written before it existed.
    #[serde(default = "default_profile")]
    pub profile: String,
    pub arms: Vec<ArmReport>,
    /// Largest |sum_i f_int,i| (N) over the analysed steps: zero up to rounding by (24).
    pub internal_force_sum_max: f64,
    pub object_tracking: Option<Tracking>,
    pub trajectory: TrajectoryReport,
    pub platforms: Vec<PlatformReport>,
    /// Figures written (file names in the output folder).
    pub figures: Vec<String>,
    pub warnings: Vec<String>,
    /// How the team ran (`team`, `robot`, `process` shape), when the caller said.
    #[serde(default)]
    pub deployment: Option<String>,
    /// The bag against what was published, when the recorder's counts were given.
    #[serde(default)]
    pub completeness: Option<Completeness>,
}

#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct Source {
    pub bag: String,
    pub files: Vec<String>,
    #[serde(default)]
    pub topics: Vec<TopicCount>,
    pub params_files: Vec<String>,
    /// The world file the true grasps came from (the params file's `world_file` or
    /// `--world-file`), if any.
    #[serde(default)]
    pub world_file: Option<String>,
    /// The seed of the world the true grasps came from (`--world-seed`, the sim bridge's
    /// `world.seed`; else the world file's `seed`); null without a world file or in older JSON.
    #[serde(default)]
    pub world_seed: Option<u64>,
    /// The world file's imperfections the run had switched back to ideal (`--world-ideal`, the sim
    /// bridge's `world.ideal`: `wheels`, `jr3`, `seating`, `jaw`); empty: none (and in older JSON).
    #[serde(default)]
    pub world_ideal: Vec<String>,
}

#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct TopicCount {
    pub name: String,
    #[serde(rename = "type")]
    pub type_name: String,
    pub count: u64,
}

impl From<&TopicSummary> for TopicCount {
    fn from(t: &TopicSummary) -> Self {
        TopicCount {
            name: t.name.clone(),
            type_name: t.type_name.clone(),
            count: t.count,
        }
    }
}

#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct Settings {
    /// Sample period of the wrench series (s).
    pub ts: f64,
    /// Moving-average window (s) and in samples.
    pub moving_average_s: f64,
    pub moving_average_samples: usize,
    /// Peak threshold (N) if given; else per arm mean + 2 std of the smoothed norm.
    pub peak_threshold: Option<f64>,
    pub peak_min_separation_s: f64,
    /// |y_d - y_d(t_s)| below this belongs to neither loop (m).
    pub loop_deadband_m: f64,
    /// How the sensor wrench was taken into the object frame.
    pub wrench_transform: String,
}

#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct Timing {
    /// Trajectory start t_s, absolute stamp (s).
    pub t_start_abs: f64,
    /// `team_status` (first RUNNING), `desired_twist` (first non-zero) or `first_sample`.
    pub t_start_source: String,
    /// Statistics window [from, to] (s from t_s).
    pub window: [f64; 2],
    /// Steps with a wrench of every arm, in the window.
    pub steps: usize,
}

#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct Variant {
    /// Some arm's estimated grasp orientation differs from its true one by more than
    /// `analysis::BIAS_THRESHOLD_DEG` (2.5 deg; 1 deg before run/v4).
    pub biased: bool,
    pub max_grasp_orientation_error_deg: f64,
    /// Arm with the largest orientation error.
    pub biased_arm: Option<String>,
}

#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct Vec3Stats {
    pub mean: [f64; 3],
    pub std: [f64; 3],
    pub mean_norm: f64,
    pub std_norm: f64,
    /// sqrt(std_x^2 + std_y^2 + std_z^2): the spread of the force vector.
    pub std_vector: f64,
    pub rms_norm: f64,
    pub max_norm: f64,
    pub t_max_norm: f64,
}

#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct LoopMeans {
    /// Mean over the upper loop (y_d > y_d(t_s) + deadband) and its sample count.
    /// NaN (written as JSON null) when the loop has no samples, e.g. a run shorter than one loop.
    #[serde(with = "nan_as_null")]
    pub upper: [f64; 3],
    pub upper_samples: usize,
    #[serde(with = "nan_as_null")]
    pub lower: [f64; 3],
    pub lower_samples: usize,
}

#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct GraspReport {
    pub rho: [f64; 3],
    pub eta_wxyz: [f64; 4],
    pub true_rho: [f64; 3],
    pub true_eta_wxyz: [f64; 4],
    /// `params` (the sim bridge's world.grasp_*) or `recorded_at_start` (object and end-effector
    /// poses at t_s).
    pub true_source: String,
    pub orientation_error_deg: f64,
    pub position_error_m: f64,
    /// Sensor frame in the end-effector frame: translation (m) and rotation vector (rad).
    pub sensor_in_ee_xyz: [f64; 3],
    pub sensor_in_ee_rotvec: [f64; 3],
    pub sensor_offset_source: String,
}

/// Deviation of an end-effector path from the ideal path x*_i,d (world axes).
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct Deviation {
    pub samples: usize,
    pub mean: [f64; 3],
    pub rms_norm: f64,
    pub max_norm: f64,
    pub t_max: f64,
    pub loops: LoopMeans,
}

#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct EeReport {
    /// Commanded desired path x_i,d of (9) (integrated from the desired object twist with the
    /// estimated grasp) minus the ideal x*_i,d: Delta x_i of (9).
    pub commanded_drift: Option<Deviation>,
    /// Reference path x_i,r (forward kinematics of /armI/joint_reference, through the platform
    /// odometry) minus the ideal path.
    pub reference: Option<Deviation>,
    /// Actual path (/armI/ee_pose through the platform odometry) minus the ideal path.
    pub actual: Option<Deviation>,
    /// Actual path minus the path compatible with the actual object pose (grasp deflection).
    pub actual_vs_object: Option<Deviation>,
    /// Largest |FK(joint_states) - ee_pose| (m): checks that root_link is the ee_pose frame.
    pub fk_check_max_m: Option<f64>,
}

#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct ArmReport {
    pub name: String,
    pub arm_id: u32,
    pub platform: Option<String>,
    pub grasp: GraspReport,
    /// Smoothed internal force (24), the paper's Fig. 7/8 signal.
    pub internal_force: Vec3Stats,
    /// The same, the wrenches rotated with the TRUE grasps (known in simulation) while `internal_force` has
    /// the estimates; null: true grasps unknown, or `internal_force` has them already.
    #[serde(default)]
    pub internal_force_true_grasp: Option<Vec3Stats>,
    /// Before smoothing.
    pub internal_force_raw: Vec3Stats,
    pub internal_torque: Vec3Stats,
    /// Motion-inducing part (26) per arm, smoothed (its z mean carries the weight share).
    pub external_force: Vec3Stats,
    /// Local maxima of the smoothed internal force norm above the threshold.
    pub peaks: Vec<Peak>,
    pub peak_threshold: f64,
    /// Mean smoothed internal force per loop of the figure eight.
    pub loops: LoopMeans,
    /// Largest |f_int (ours) - f_int (/object/internal_wrench)| (N), if that topic was recorded.
    pub recorded_internal_max_diff: Option<f64>,
    pub ee: EeReport,
}

#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct Tracking {
    pub samples: usize,
    pub rms_m: f64,
    pub max_m: f64,
    pub t_max: f64,
    pub rms_xyz: [f64; 3],
    pub max_orientation_deg: f64,
}

#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct TrajectoryReport {
    /// Last time the desired twist is non-zero (s from t_s).
    pub motion_end: f64,
    /// Extent of the desired object path (m): [min x, max x, min y, max y] relative to start.
    pub extent: [f64; 4],
    /// Sign changes of the desired object velocity in x and y (s).
    pub x_reversals: Vec<f64>,
    pub y_reversals: Vec<f64>,
    /// The paper's time axis: pairs `[t, t_task]` (s from t_s, every 0.1 s), `t_task = s(t) / v_max` with
    /// `s(t)` the desired path's length up to `t` and `v_max` its peak speed: when the desired object would
    /// have reached the same point at its peak speed throughout, as in the paper's unramped task (2 T =
    /// 40 s). A 1 s ramp from rest puts every later event 0.5 s after its paper time. Empty (runs of
    /// schema v4 and older, or no motion): the identity.
    #[serde(default)]
    pub task_time: Vec<[f64; 2]>,
}

impl TrajectoryReport {
    /// `t` (s from t_s) on the paper's time axis ([`TrajectoryReport::task_time`]), linear between the
    /// samples and held past either end; the identity without samples.
    pub fn to_task_time(&self, t: f64) -> f64 {
        let m = &self.task_time;
        match m.iter().position(|p| p[0] >= t) {
            None => m.last().map_or(t, |p| p[1]),
            Some(0) => m[0][1],
            Some(i) => {
                let ([t0, u0], [t1, u1]) = (m[i - 1], m[i]);
                u0 + (u1 - u0) * (t - t0) / (t1 - t0)
            }
        }
    }
}

#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct PlatformReport {
    pub name: String,
    pub samples: usize,
    pub path_length_m: f64,
    pub displacement_m: f64,
    pub max_speed: f64,
    pub max_yaw_rate: f64,
    pub yaw_range_deg: f64,
    /// Sign changes of the platform's world x velocity (s), with a 2 mm/s hysteresis.
    pub x_reversals: Vec<f64>,
    /// Centre of its arms' end effectors in the platform frame (x, y): mean and std (m); the
    /// base potential (31) keeps it at (d_x, d_y) when decoupling works.
    pub ee_centre_mean: Option<[f64; 2]>,
    pub ee_centre_std: Option<[f64; 2]>,
    /// How far the robot's own odometry (`/platformK/odom`, the wheel encoders' dead reckoning) is from the
    /// truth (`/platformK/ground_truth`) at the end of the window, m and deg; null: no ground truth recorded.
    #[serde(default)]
    pub odometry_drift_m: Option<f64>,
    #[serde(default)]
    pub odometry_drift_deg: Option<f64>,
}

// ---- report.json ----

#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct Report {
    pub schema: String,
    pub runs: Vec<ReportRun>,
    pub comparisons: Vec<Comparison>,
    /// Per profile, sigma(f1) and sigma(f4) of its unbiased run against the paper's (one entry with
    /// `run_name` null for a profile without an unbiased run in the report).
    #[serde(default)]
    pub profiles: Vec<ProfileSummary>,
    /// Figures written beside report.md (file names), e.g. `profiles_internal_force.png`/`.svg`.
    #[serde(default)]
    pub figures: Vec<String>,
    /// The hardware profile's unbiased run over seeds ([`crate::sweeps`]); null when the report
    /// has fewer than two seeds of it.
    #[serde(default)]
    pub seeds: Option<SeedsSummary>,
    /// sigma per arm of the full hardware run and with each imperfection switched off
    /// ([`crate::sweeps`]); null when the full run or every `_ideal_<part>` run is missing.
    #[serde(default)]
    pub sensitivity: Option<SensitivitySummary>,
}

/// One seed of the hardware profile's unbiased run.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct SeedRow {
    pub run_name: String,
    /// `source.world_seed` of the run (null: not recorded).
    pub seed: Option<u64>,
    /// std of the smoothed internal force vector of arm 1 and arm 4 (N), as in `profiles`.
    pub sigma_f1: Option<f64>,
    pub sigma_f4: Option<f64>,
}

/// The median and range over seeds of one sigma against the paper's and its band.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct SeedSpread {
    /// 1 or 4.
    pub arm_id: u32,
    pub median: f64,
    pub min: f64,
    pub max: f64,
    pub paper: f64,
    /// The target band: within a factor 2 of the paper's, [paper / 2, 2 paper] (N).
    pub band: [f64; 2],
    /// The median lies in the band.
    pub met: bool,
}

/// Whether a force peak of one arm lies near one of the paper's peak times, in the median run.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct PeakNear {
    pub arm_id: u32,
    /// The paper's peak time (s).
    pub paper_t: f64,
    /// Our nearest detected peak of this arm (s on the paper's axis, [`TrajectoryReport::task_time`]) and its
    /// value (N); null: none.
    pub nearest_t: Option<f64>,
    pub nearest_value: Option<f64>,
    /// |nearest_t - paper_t| <= tolerance_s.
    pub within: bool,
    pub tolerance_s: f64,
}

/// The hardware profile's unbiased run over seeds.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct SeedsSummary {
    /// In seed order (a run without a recorded seed last).
    pub rows: Vec<SeedRow>,
    /// sigma(f1) and sigma(f4) over the rows.
    pub spread: Vec<SeedSpread>,
    /// The median run: the one whose sigma(f1) + sigma(f4) is the median of the rows' (the lower
    /// of the two middle ones for an even count).
    pub median_run: Option<String>,
    pub peaks: Vec<PeakNear>,
}

/// One arm's sigma in the full hardware run and with each imperfection switched off.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct SensitivityRow {
    pub arm_id: u32,
    pub arm: String,
    /// std of the smoothed internal force vector (N) in the full run.
    pub sigma_full: f64,
    /// Per imperfection (in `SensitivitySummary::parts` order): sigma with it switched off, and
    /// that minus `sigma_full`; null where its run is missing.
    pub sigma_ideal: Vec<Option<f64>>,
    pub difference: Vec<Option<f64>>,
}

/// sigma per arm of the full hardware run and of the runs with one imperfection switched off.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct SensitivitySummary {
    /// The full run (every imperfection on).
    pub full_run: String,
    pub seed: Option<u64>,
    /// The imperfections (`wheels`, `jr3`, `seating`, `jaw`) and the run of each (null: missing).
    pub parts: Vec<String>,
    pub runs: Vec<Option<String>>,
    pub rows: Vec<SensitivityRow>,
}

/// The unbiased run of one profile against the paper's sigma(f1) = 2.16 N, sigma(f4) = 1.34 N.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct ProfileSummary {
    pub profile: String,
    /// The profile's unbiased run; null when the report has none.
    pub run_name: Option<String>,
    pub world_file: Option<String>,
    /// std of the smoothed internal force vector of arm 1 and arm 4 (N).
    pub sigma_f1: Option<f64>,
    pub sigma_f4: Option<f64>,
    pub paper_sigma_f1: f64,
    pub paper_sigma_f4: f64,
    /// ours / paper.
    pub ratio_f1: Option<f64>,
    pub ratio_f4: Option<f64>,
}

#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct ReportRun {
    pub run_name: String,
    pub dir: String,
    pub biased: bool,
    #[serde(default = "default_profile")]
    pub profile: String,
    pub json: String,
}

/// One of the paper's claims next to our number and a sentence computed from the data.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct Comparison {
    pub id: String,
    pub run_name: String,
    pub quantity: String,
    pub paper: String,
    pub ours: String,
    /// Our value where there is one number.
    pub ours_value: Option<f64>,
    pub paper_value: Option<f64>,
    /// Whether our data show the paper's qualitative claim (null where there is nothing to agree
    /// on, e.g. a magnitude).
    pub agrees: Option<bool>,
    pub sentence: String,
}

/// `[f64; 3]` whose NaN components are JSON `null` (serde_json writes NaN as null; this reads it back).
mod nan_as_null {
    use serde::{Deserialize, Deserializer, Serialize, Serializer};

    pub fn serialize<S: Serializer>(v: &[f64; 3], s: S) -> Result<S::Ok, S::Error> {
        let o: [Option<f64>; 3] = v.map(|x| if x.is_finite() { Some(x) } else { None });
        o.serialize(s)
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<[f64; 3], D::Error> {
        let o = <[Option<f64>; 3]>::deserialize(d)?;
        Ok(o.map(|x| x.unwrap_or(f64::NAN)))
    }
}

#[cfg(test)]
mod nan_tests {
    #[test]
    fn empty_loop_means_round_trip_through_json() {
        let l = super::LoopMeans {
            upper: [1.0, 2.0, 3.0],
            upper_samples: 3,
            lower: [f64::NAN; 3],
            lower_samples: 0,
        };
        let j = serde_json::to_string(&l).unwrap();
        assert!(j.contains("[null,null,null]"), "{j}");
        let back: super::LoopMeans = serde_json::from_str(&j).unwrap();
        assert_eq!(back.upper, [1.0, 2.0, 3.0]);
        assert!(back.lower.iter().all(|x| x.is_nan()));
    }
}

#[cfg(test)]
mod profile_tests {
    use super::profile_of_world_file;
    use std::path::Path;

    #[test]
    fn profile_from_the_world_files_name() {
        let p = |s: &str| profile_of_world_file(Some(Path::new(s)));
        assert_eq!(p("params/world_paper_hardware.yaml"), "hardware");
        assert_eq!(p("/abs/World_Hardware_v2.yaml"), "hardware");
        assert_eq!(p("params/world_paper.yaml"), "ideal");
        // only the file's name counts, not its folder
        assert_eq!(p("hardware/world_paper.yaml"), "ideal");
        assert_eq!(profile_of_world_file(None), "ideal");
    }
}
