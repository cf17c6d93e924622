//! End-to-end analysis of a synthetic bag written with `coop_msgs::bag` from a scripted scenario
//! whose internal and external wrenches are known: four arms with the paper's grasps, a squeeze
//! between arms 1 and 4 (with bumps at 15 s and 36 s), a loop-dependent x-stress of arm 4 shared
//! by arms 1-3, the object's weight and a lateral push as external load, a known tracking error.
//! Every expected number is computed here by independent, naive code from the scenario.

use std::path::{Path, PathBuf};

use coop_analysis::analysis::{analyze, AnalysisConfig};
use coop_analysis::params::TeamParams;
use coop_analysis::recording::Recording;
use coop_msgs::bag::BagWriter;
use coop_msgs::builtin_interfaces::Time;
use coop_msgs::geometry_msgs::*;
use coop_msgs::msg::{InternalWrench, InternalWrenchArray, TeamStatus};
use coop_msgs::nav_msgs::Odometry;
use coop_msgs::std_msgs::Header;
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3, Vector6};

const TS: f64 = 0.005;
const T_S: f64 = 1.0;
const STEPS: usize = 8600; // 43 s
const R: f64 = 0.25;
const RHO: [[f64; 3]; 4] = [
    [0.39, -0.24, 0.0],
    [0.39, 0.24, 0.0],
    [-0.39, -0.28, 0.0],
    [-0.39, 0.28, 0.0],
];
const ETA: [[f64; 4]; 4] = [
    [0.0, 0.0, 0.0, 1.0],
    [0.0, 0.0, 0.0, 1.0],
    [1.0, 0.0, 0.0, 0.0],
    [1.0, 0.0, 0.0, 0.0],
];
const ETA4_BIASED: [f64; 4] = [0.999, 0.0, 0.0, 0.0436];

fn q(w: [f64; 4]) -> UnitQuaternion<f64> {
    UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(w[0], w[1], w[2], w[3]))
}
fn v(a: [f64; 3]) -> Vector3<f64> {
    Vector3::from(a)
}
fn w6(f: Vector3<f64>, t: Vector3<f64>) -> Vector6<f64> {
    Vector6::new(f.x, f.y, f.z, t.x, t.y, t.z)
}

/// Desired figure eight (tau from t_s): position and velocity (world = object axes).
fn desired(tau: f64) -> (Vector3<f64>, Vector3<f64>) {
    let om = 2.0 * std::f64::consts::PI / 20.0;
    if !(0.0..40.0).contains(&tau) {
        return (Vector3::zeros(), Vector3::zeros());
    }
    let (sgn, tt) = if tau < 20.0 {
        (1.0, tau)
    } else {
        (-1.0, tau - 20.0)
    };
    let p = Vector3::new(R * (om * tt).sin(), sgn * (R - R * (om * tt).cos()), 0.0);
    let vv = Vector3::new(
        R * om * (om * tt).cos(),
        sgn * R * om * (om * tt).sin(),
        0.0,
    );
    (p, vv)
}

fn tracking_offset(t: f64) -> Vector3<f64> {
    Vector3::new(
        0.001,
        0.002 * (2.0 * std::f64::consts::PI * t / 5.0).sin(),
        0.0,
    )
}

fn bump(tau: f64, c: f64) -> f64 {
    let h = 0.05;
    (1.0 - (tau - c).abs() / h).max(0.0)
}

/// Designed internal wrenches (null space of G by construction) at tau.
fn internal_truth(tau: f64) -> [Vector6<f64>; 4] {
    let rho: Vec<Vector3<f64>> = RHO.iter().map(|r| v(*r)).collect();
    let u = (rho[3] - rho[0]).normalize();
    let s = 0.3
        + 0.2 * (2.0 * std::f64::consts::PI * tau / 4.0).sin()
        + 20.0 * (bump(tau, 15.0) + bump(tau, 36.0));
    let g = 6.0 * desired(tau).0.y;
    let mut f = [Vector6::zeros(); 4];
    f[0] = w6(u * s + Vector3::new(g / 3.0, 0.0, 0.0), Vector3::zeros());
    f[1] = w6(Vector3::new(g / 3.0, 0.0, 0.0), Vector3::zeros());
    f[2] = w6(Vector3::new(g / 3.0, 0.0, 0.0), Vector3::zeros());
    let f4 = -u * s + Vector3::new(-g, 0.0, 0.0);
    // torque of arm 4 balances the moments of all forces about the centre of mass
    let mut m = Vector3::zeros();
    for i in 0..3 {
        m += rho[i].cross(&f[i].fixed_rows::<3>(0).into_owned());
    }
    m += rho[3].cross(&f4);
    f[3] = w6(f4, -m);
    f
}

/// External part: G^dagger of the weight (load on the grippers) plus a lateral push.
fn external_truth(tau: f64) -> [Vector6<f64>; 4] {
    let fo = Vector3::new(
        2.0 * (2.0 * std::f64::consts::PI * tau / 10.0).sin(),
        0.0,
        -3.2 * 9.81,
    );
    let to = Vector3::new(0.0, 0.0, 0.1);
    core::array::from_fn(|i| w6(fo / 4.0, (to - v(RHO[i]).cross(&fo)) / 4.0))
}

fn sensor_in_ee() -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::new(-0.135, 0.0, 0.0),
        UnitQuaternion::from_euler_angles(0.0, -std::f64::consts::FRAC_PI_2, 0.0),
    )
}

fn stamp(t: f64) -> Time {
    Time::from_nanos((t * 1e9).round() as i64)
}

fn hdr(t: f64, frame: &str) -> Header {
    Header::new(stamp(t), frame)
}

fn pose_msg(p: &Isometry3<f64>) -> Pose {
    let r = p.rotation;
    Pose {
        position: Point::new(p.translation.x, p.translation.y, p.translation.z),
        orientation: Quaternion {
            x: r.i,
            y: r.j,
            z: r.k,
            w: r.w,
        },
    }
}

fn vec3m(x: Vector3<f64>) -> Vector3Msg {
    Vector3Msg::new(x.x, x.y, x.z)
}
type Vector3Msg = coop_msgs::geometry_msgs::Vector3;

fn platform_offset(p: usize) -> Vector3<f64> {
    if p == 0 {
        Vector3::new(1.2, 0.0, 0.0)
    } else {
        Vector3::new(-1.2, 0.0, 0.0)
    }
}

/// Writes the scenario's bag.
pub(super) fn write_bag(dir: &Path) {
    let mut w = BagWriter::create(dir).unwrap();
    let wr: Vec<_> = (1..=4)
        .map(|i| {
            w.add_typed_topic::<WrenchStamped>(&format!("/arm{i}/wrench"), &[])
                .unwrap()
        })
        .collect();
    let ee: Vec<_> = (1..=4)
        .map(|i| {
            w.add_typed_topic::<PoseStamped>(&format!("/arm{i}/ee_pose"), &[])
                .unwrap()
        })
        .collect();
    let od: Vec<_> = (1..=2)
        .map(|i| {
            w.add_typed_topic::<Odometry>(&format!("/platform{i}/odom"), &[])
                .unwrap()
        })
        .collect();
    let op = w
        .add_typed_topic::<PoseStamped>("/object/pose", &[])
        .unwrap();
    let dp = w
        .add_typed_topic::<PoseStamped>("/object/desired_pose", &[])
        .unwrap();
    let dt = w
        .add_typed_topic::<TwistStamped>("/object/desired_twist", &[])
        .unwrap();
    let st = w
        .add_typed_topic::<TeamStatus>("/team/status", &[])
        .unwrap();
    let iw = w
        .add_typed_topic::<InternalWrenchArray>("/object/internal_wrench", &[])
        .unwrap();
    w.write_msg(
        st,
        0,
        0,
        &TeamStatus {
            header: hdr(T_S, ""),
            state: TeamStatus::RUNNING,
            reason: "scripted".into(),
            arm_names: (1..=4).map(|i| format!("arm{i}")).collect(),
            arm_ready: vec![true; 4],
            arm_fault: vec![false; 4],
        },
    )
    .unwrap();
    let t_es = sensor_in_ee();
    for k in 0..STEPS {
        let t = k as f64 * TS;
        let tau = t - T_S;
        let ns = (t * 1e9).round() as u64;
        let (pd, vd) = desired(tau);
        let pd_iso = Isometry3::from_parts(Translation3::from(pd), UnitQuaternion::identity());
        let po = Isometry3::from_parts(
            Translation3::from(pd + tracking_offset(t)),
            UnitQuaternion::identity(),
        );
        w.write_msg(
            dp,
            ns,
            ns,
            &PoseStamped {
                header: hdr(t, "world"),
                pose: pose_msg(&pd_iso),
            },
        )
        .unwrap();
        w.write_msg(
            op,
            ns,
            ns,
            &PoseStamped {
                header: hdr(t, "world"),
                pose: pose_msg(&po),
            },
        )
        .unwrap();
        w.write_msg(
            dt,
            ns,
            ns,
            &TwistStamped {
                header: hdr(t, "object"),
                twist: Twist {
                    linear: vec3m(vd),
                    angular: Vector3Msg::default(),
                },
            },
        )
        .unwrap();
        let plats: Vec<Isometry3<f64>> = (0..2)
            .map(|p| {
                Isometry3::from_parts(
                    Translation3::from(pd + platform_offset(p)),
                    UnitQuaternion::identity(),
                )
            })
            .collect();
        for (p, id) in od.iter().enumerate() {
            let mut m = Odometry {
                header: hdr(t, "world"),
                child_frame_id: format!("platform{}", p + 1),
                ..Default::default()
            };
            m.pose.pose = pose_msg(&plats[p]);
            m.twist.twist.linear = vec3m(vd);
            w.write_msg(*id, ns, ns, &m).unwrap();
        }
        let fi = internal_truth(tau);
        let fe = external_truth(tau);
        let mut iwm = InternalWrenchArray {
            header: hdr(t, "object"),
            arms: Vec::new(),
        };
        for i in 0..4 {
            // true grasp pose of the end effector in the object frame
            let t_oe = Isometry3::from_parts(Translation3::from(v(RHO[i])), q(ETA[i]));
            let t_we = po * t_oe;
            let p = if i < 2 { 0 } else { 1 };
            let t_pe = plats[p].inverse() * t_we;
            w.write_msg(
                ee[i],
                ns,
                ns,
                &PoseStamped {
                    header: hdr(t, &format!("platform{}", p + 1)),
                    pose: pose_msg(&t_pe),
                },
            )
            .unwrap();
            // sensor reading: the wrench at the grasp point (object axes) re-expressed in the
            // sensor frame at the sensor origin
            let f_o = fi[i] + fe[i];
            let (ff, tt) = (
                f_o.fixed_rows::<3>(0).into_owned(),
                f_o.fixed_rows::<3>(3).into_owned(),
            );
            let t_os = t_oe * t_es;
            let s_from_e = t_os.translation.vector - t_oe.translation.vector;
            let f_s = t_os.rotation.inverse() * ff;
            let tau_s = t_os.rotation.inverse() * (tt + (-s_from_e).cross(&ff));
            w.write_msg(
                wr[i],
                ns,
                ns,
                &WrenchStamped {
                    header: hdr(t, &format!("arm{}_ft_sensor", i + 1)),
                    wrench: Wrench {
                        force: vec3m(f_s),
                        torque: vec3m(tau_s),
                    },
                },
            )
            .unwrap();
            let fint = fi[i].fixed_rows::<3>(0).into_owned();
            iwm.arms.push(InternalWrench {
                header: hdr(t, "object"),
                arm_id: i as u32 + 1,
                arm_name: format!("arm{}", i + 1),
                grasp_point: Point {
                    x: RHO[i][0],
                    y: RHO[i][1],
                    z: RHO[i][2],
                },
                internal: Wrench {
                    force: vec3m(fint),
                    torque: vec3m(fi[i].fixed_rows::<3>(3).into_owned()),
                },
                ..Default::default()
            });
        }
        if k % 10 == 0 {
            w.write_msg(iw, ns, ns, &iwm).unwrap();
        }
    }
    w.finish().unwrap();
}

pub(super) fn params_file(dir: &Path, biased: bool) -> PathBuf {
    let mut s = String::from("ts: 0.005\narms:\n");
    for i in 0..4 {
        let eta = if biased && i == 3 {
            ETA4_BIASED
        } else {
            ETA[i]
        };
        s += &format!(
            "  - name: arm{n}\n    arm_id: {n}\n    platform: platform{p}\n    rho: {:?}\n    eta: {:?}\n    sensor_to_ee: {{xyz: [-0.135, 0.0, 0.0], rpy: [0.0, {}, 0.0]}}\n",
            RHO[i],
            eta,
            -std::f64::consts::FRAC_PI_2,
            n = i + 1,
            p = if i < 2 { 1 } else { 2 }
        );
    }
    let p = dir.join(if biased {
        "biased.yaml"
    } else {
        "unbiased.yaml"
    });
    std::fs::write(&p, s).unwrap();
    p
}

fn scratch() -> PathBuf {
    let d = std::env::temp_dir().join(format!("coop_analysis_synth_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn naive_ma(x: &[f64], w: usize) -> Vec<f64> {
    (0..x.len())
        .map(|k| {
            let lo = (k + 1).saturating_sub(w);
            x[lo..=k].iter().sum::<f64>() / (k + 1 - lo) as f64
        })
        .collect()
}

fn mean(x: &[f64]) -> f64 {
    x.iter().sum::<f64>() / x.len() as f64
}
fn std(x: &[f64]) -> f64 {
    let m = mean(x);
    (x.iter().map(|v| (v - m).powi(2)).sum::<f64>() / x.len() as f64).sqrt()
}

fn collect_keys(v: &serde_json::Value, prefix: &str, out: &mut Vec<String>) {
    match v {
        serde_json::Value::Object(m) => {
            for (k, x) in m {
                let p = format!("{prefix}.{k}");
                out.push(p.clone());
                collect_keys(x, &p, out);
            }
        }
        serde_json::Value::Array(a) => {
            if let Some(x) = a.iter().find(|x| x.is_object()) {
                collect_keys(x, &format!("{prefix}[]"), out);
            }
        }
        _ => {}
    }
}

#[test]
fn synthetic_run_end_to_end() {
    let dir = scratch();
    let bag = dir.join("bag");
    write_bag(&bag);
    let rec = Recording::read(&bag).unwrap();
    assert_eq!(rec.arms.len(), 4);
    assert_eq!(rec.platforms.len(), 2);
    assert_eq!(
        rec.trajectory_start().unwrap(),
        ((T_S * 1e9) as i64, "team_status")
    );
    // a bare .mcap reads the same
    let mcap = std::fs::read_dir(&bag)
        .unwrap()
        .flatten()
        .map(|e| e.path())
        .find(|p| p.extension().is_some_and(|e| e == "mcap"))
        .unwrap();
    assert_eq!(
        Recording::read(&mcap).unwrap().arms["arm2"].wrench.len(),
        STEPS
    );

    let mut tp = TeamParams::from_files(&[params_file(&dir, false)]).unwrap();
    tp.resolve_offsets_from_urdf().unwrap();
    let cfg = AnalysisConfig {
        run_name: "synthetic".into(),
        ..Default::default()
    };
    let (rep, ser) = analyze(&rec, &tp, &cfg).unwrap();

    // (24)/(26) split recovered exactly before smoothing
    assert_eq!(ser.arms[0].t.len(), STEPS);
    let mut worst = 0.0f64;
    for k in 0..STEPS {
        let tau = ser.arms[0].t[k];
        assert!((tau - (k as f64 * TS - T_S)).abs() < 1e-9);
        let fi = internal_truth(tau);
        let fe = external_truth(tau);
        for i in 0..4 {
            worst = worst.max((ser.arms[i].internal_raw[k] - fi[i]).norm());
            worst = worst.max((ser.arms[i].external_raw[k] - fe[i]).norm());
        }
    }
    assert!(worst < 1e-9, "split error {worst}");
    assert!(rep.internal_force_sum_max < 1e-9);

    // window [0, 40 - Ts]: the motion
    assert!(
        (rep.timing.window[1] - (40.0 - TS)).abs() < 1e-9,
        "{:?}",
        rep.timing.window
    );
    assert_eq!(rep.timing.steps, 8000);
    let win: Vec<usize> = (0..STEPS)
        .filter(|&k| ser.arms[0].t[k] >= -1e-9 && ser.arms[0].t[k] <= 40.0 - TS + 1e-9)
        .collect();
    let wma = (0.3 / TS).round() as usize;
    assert_eq!(rep.settings.moving_average_samples, 60);
    for i in 0..4 {
        let a = &rep.arms[i];
        for c in 0..3 {
            let raw: Vec<f64> = (0..STEPS)
                .map(|k| internal_truth(ser.arms[0].t[k])[i][c])
                .collect();
            let sm = naive_ma(&raw, wma);
            // smoothed series = naive trailing moving average of the truth
            for (got, want) in ser.arms[i].internal.iter().zip(&sm) {
                assert!((got[c] - want).abs() < 1e-9);
            }
            let rw: Vec<f64> = win.iter().map(|&k| raw[k]).collect();
            let sw: Vec<f64> = win.iter().map(|&k| sm[k]).collect();
            assert!((a.internal_force_raw.mean[c] - mean(&rw)).abs() < 1e-9);
            assert!((a.internal_force_raw.std[c] - std(&rw)).abs() < 1e-9);
            assert!((a.internal_force.mean[c] - mean(&sw)).abs() < 1e-9);
            assert!((a.internal_force.std[c] - std(&sw)).abs() < 1e-9);
        }
        // the moving average removes spread: smoothed std below raw std, peak lowered
        assert!(a.internal_force.std_vector < a.internal_force_raw.std_vector);
        assert!(a.internal_force.max_norm < a.internal_force_raw.max_norm);
        // no offset left from the sensor offset transform: recorded internal wrench agrees
        assert!(a.recorded_internal_max_diff.unwrap() < 1e-9);
        assert!(a.ee.commanded_drift.as_ref().unwrap().max_norm < 1e-9);
        assert!(a.ee.actual_vs_object.as_ref().unwrap().max_norm < 1e-9);
        assert!(a.grasp.orientation_error_deg < 1e-6);
        assert_eq!(a.grasp.true_source, "recorded_at_start");
    }
    assert!(!rep.variant.biased);

    // peaks at the bumps: the trailing 0.3 s average turns a 0.1 s wide bump at c into a
    // plateau over [c + 0.05, c + 0.25] (the slow baseline picks a point on it)
    // (arm 4's bump at 15 s partly cancels its loop stress there, so only arm 1 has both)
    let on_plateau = |t: f64| {
        [15.0, 36.0]
            .iter()
            .any(|c| t >= c + 0.04 && t <= c + 0.25 + 1e-6)
    };
    let t1: Vec<f64> = rep.arms[0].peaks.iter().map(|p| p.t).collect();
    assert_eq!(t1.len(), 2, "arm 1 peaks {t1:?}");
    assert!(t1[0] < 16.0 && t1.iter().all(|t| on_plateau(*t)), "{t1:?}");
    let t4: Vec<f64> = rep.arms[3].peaks.iter().map(|p| p.t).collect();
    assert!(
        !t4.is_empty() && t4.iter().all(|t| on_plateau(*t)),
        "arm 4 peaks {t4:?}"
    );
    // raw bump height 20 N in s; smoothed it is spread over 0.3 s: about 20 * 0.05 / 0.3
    let a1 = &ser.arms[0];
    let k15 = (16.15 / TS).round() as usize; // t = 15.15 from t_s
    let k14 = (15.0 / TS).round() as usize; // t = 14 from t_s
    let u = (v(RHO[3]) - v(RHO[0])).normalize();
    let rise = u.dot(
        &(a1.internal[k15] - a1.internal[k14])
            .fixed_rows::<3>(0)
            .into_owned(),
    );
    assert!((rise - 20.0 * 0.05 / 0.3).abs() < 0.5, "rise {rise}");

    // loops: arm 4 pushes -x on the upper loop, +x on the lower loop; naive loop means
    let y0 = 0.0;
    for i in 0..4 {
        let raw: Vec<f64> = (0..STEPS)
            .map(|k| internal_truth(ser.arms[0].t[k])[i][0])
            .collect();
        let sm = naive_ma(&raw, wma);
        let (mut su, mut nu, mut sl, mut nl) = (0.0, 0, 0.0, 0);
        for &k in &win {
            let y = desired(ser.arms[0].t[k]).0.y - y0;
            if y > 0.02 {
                su += sm[k];
                nu += 1;
            } else if y < -0.02 {
                sl += sm[k];
                nl += 1;
            }
        }
        let l = &rep.arms[i].loops;
        assert_eq!((l.upper_samples, l.lower_samples), (nu, nl));
        assert!((l.upper[0] - su / nu as f64).abs() < 1e-9);
        assert!((l.lower[0] - sl / nl as f64).abs() < 1e-9);
    }
    assert!(rep.arms[3].loops.upper[0] < 0.0 && rep.arms[3].loops.lower[0] > 0.0);

    // tracking: rms of (1 mm, 2 mm sin) over whole periods, max at the sine's crest
    let t = rep.object_tracking.as_ref().unwrap();
    assert!(
        (t.rms_m - (1e-6f64 + 4e-6 / 2.0).sqrt()).abs() < 1e-9,
        "{}",
        t.rms_m
    );
    assert!((t.max_m - (1e-6f64 + 4e-6).sqrt()).abs() < 1e-9);
    // actual EE minus ideal = tracking error
    assert!((rep.arms[0].ee.actual.as_ref().unwrap().max_norm - t.max_m).abs() < 1e-9);

    // trajectory: x reversals at 5, 15, 25, 35 s
    let xr = &rep.trajectory.x_reversals;
    assert_eq!(xr.len(), 4, "{xr:?}");
    for (a, b) in xr.iter().zip([5.0, 15.0, 25.0, 35.0]) {
        assert!((a - b).abs() < 2.0 * TS, "{xr:?}");
    }
    assert!(
        (rep.trajectory.extent[3] - 0.5).abs() < 1e-6
            && (rep.trajectory.extent[2] + 0.5).abs() < 1e-6
    );
    // platforms follow the object: path length of two circles of 0.5 m
    for p in &rep.platforms {
        assert!(
            (p.path_length_m - 2.0 * std::f64::consts::PI * 0.5).abs() < 1e-3,
            "{}",
            p.path_length_m
        );
        let c = p.ee_centre_mean.unwrap();
        assert!(c[0].abs() > 0.7, "{c:?}");
    }

    // files: JSON with a stable key set, markdown, PNG + SVG figures
    let out = dir.join("out_unbiased");
    let o = coop_analysis::analyze_to_dir(&bag, &tp, &cfg, &out, true).unwrap();
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&o.json).unwrap()).unwrap();
    let mut keys = Vec::new();
    collect_keys(&json, "", &mut keys);
    keys.sort();
    keys.dedup();
    let golden_path = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/run_schema_keys.txt");
    let golden = std::fs::read_to_string(&golden_path).unwrap_or_default();
    let golden: Vec<String> = golden
        .lines()
        .map(String::from)
        .filter(|l| !l.is_empty())
        .collect();
    if std::env::var_os("COOP_ANALYSIS_BLESS").is_some() {
        std::fs::write(&golden_path, keys.join("\n") + "\n").unwrap();
    } else {
        assert_eq!(
            keys, golden,
            "JSON key set changed: bump the schema version and re-bless (COOP_ANALYSIS_BLESS=1)"
        );
    }
    assert_eq!(json["schema"], "coop_analysis/run/v5");
    // no world file in the plain analysis file: the ideal profile
    assert_eq!(json["profile"], "ideal");
    let csv = coop_analysis::force_series::ForceSeries::read(
        &out.join(coop_analysis::force_series::file_name("synthetic")),
    )
    .unwrap();
    assert_eq!(csv.t.len(), ser.arms[0].t.len());
    assert_eq!(csv.arms.len(), 4);
    assert!(std::fs::read_to_string(&o.markdown)
        .unwrap()
        .contains("| 4 (arm4) |"));
    assert_eq!(o.figures.len(), 10);
    for f in &o.figures {
        let len = std::fs::metadata(f).unwrap().len();
        assert!(len > 10_000, "{} has {len} bytes", f.display());
        if f.extension().unwrap() == "png" {
            let dec = png::Decoder::new(std::fs::File::open(f).unwrap());
            let r = dec.read_info().unwrap();
            let (w, h) = (r.info().width, r.info().height);
            assert!(w >= 1000 && h >= 900, "{} is {w}x{h}", f.display());
        } else {
            let s = std::fs::read_to_string(f).unwrap();
            assert!(s.starts_with("<svg") && s.contains("<text") && s.contains("<polyline"));
        }
    }

    // biased estimate of arm 4 (5 deg about z): commanded drift (9) and the report
    let tpb = TeamParams::from_files(&[params_file(&dir, true)]).unwrap();
    let cfgb = AnalysisConfig {
        run_name: "synthetic_biased".into(),
        ..Default::default()
    };
    let outb = dir.join("out_biased");
    let ob = coop_analysis::analyze_to_dir(&bag, &tpb, &cfgb, &outb, false).unwrap();
    let rb = &ob.report;
    assert!(rb.variant.biased);
    assert_eq!(rb.variant.biased_arm.as_deref(), Some("arm4"));
    // expected drift: (R_z(-theta) - I) times the rectangle-rule integral of the desired velocity
    let th = q(ETA4_BIASED).angle();
    let rot = nalgebra::Rotation3::from_axis_angle(&Vector3::z_axis(), -th);
    let (mut integral, mut su, mut nu) = (Vector3::zeros(), Vector3::zeros(), 0usize);
    for k in (T_S / TS).round() as usize..STEPS {
        let tau = k as f64 * TS - T_S;
        if tau > 40.0 - TS + 1e-9 {
            break;
        }
        let d = rot * integral - integral;
        if desired(tau).0.y > 0.02 {
            su += d;
            nu += 1;
        }
        integral += desired(tau).1 * TS;
    }
    let drift = rb.arms[3].ee.commanded_drift.as_ref().unwrap();
    assert_eq!(drift.loops.upper_samples, nu);
    assert!(
        (drift.loops.upper[0] - su.x / nu as f64).abs() < 1e-9,
        "{} vs {}",
        drift.loops.upper[0],
        su.x / nu as f64
    );
    assert!(
        drift.loops.upper[0] > 0.015 && drift.loops.upper[0] < 0.03,
        "about 2 cm: {}",
        drift.loops.upper[0]
    );
    assert!(rb.arms[0].ee.commanded_drift.as_ref().unwrap().max_norm < 1e-9);

    let (md, js, report) =
        coop_analysis::report_to_dir(&[out.clone(), outb.clone()], &dir.join("report")).unwrap();
    let ids: Vec<&str> = report.comparisons.iter().map(|c| c.id.as_str()).collect();
    assert_eq!(
        ids,
        [
            "sigma_f1",
            "sigma_f4",
            "peak_times",
            "offset_f4",
            "ee4_upper_x_drift",
            "f4_x_sign_upper",
            "f4_x_sign_lower",
            "others_opposite"
        ]
    );
    let get = |id: &str| report.comparisons.iter().find(|c| c.id == id).unwrap();
    // the bumps at 15.15 and 36.15 s are within 2 s of the paper's 15 s and 36 s
    assert_eq!(get("peak_times").agrees, Some(true));
    assert_eq!(get("f4_x_sign_upper").agrees, Some(true));
    assert_eq!(get("f4_x_sign_lower").agrees, Some(true));
    assert_eq!(get("others_opposite").agrees, Some(true));
    assert_eq!(get("ee4_upper_x_drift").agrees, Some(true));
    // the verdicts follow the data: flip arm 4's upper-loop force, move the peaks away
    let mut flipped = rb.clone();
    flipped.arms[3].loops.upper[0] = 1.0;
    let c = coop_analysis::report::comparisons(&flipped);
    let by = |id: &str| c.iter().find(|x| x.id == id).unwrap().agrees;
    assert_eq!(by("f4_x_sign_upper"), Some(false));
    assert_eq!(by("f4_x_sign_lower"), Some(true));
    assert_eq!(by("others_opposite"), Some(false));
    let mut moved = rep.clone();
    for a in &mut moved.arms {
        for p in &mut a.peaks {
            p.t += 5.0;
        }
    }
    let c = coop_analysis::report::comparisons(&moved);
    assert_eq!(
        c.iter().find(|x| x.id == "peak_times").unwrap().agrees,
        Some(false)
    );
    let s1 = get("sigma_f1");
    assert_eq!(s1.ours_value, Some(rep.arms[0].internal_force.std_vector));
    let md_text = std::fs::read_to_string(md).unwrap();
    assert!(md_text.contains("sigma(f1)"));
    // both runs are of the ideal profile: the Profiles section says the hardware one is missing
    assert!(md_text.contains("## Profiles"));
    assert!(md_text.contains("no unbiased run of the hardware profile"));
    assert_eq!(report.profiles[0].run_name.as_deref(), Some("synthetic"));
    assert!(report.figures.is_empty());
    let rj: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(js).unwrap()).unwrap();
    assert_eq!(rj["schema"], "coop_analysis/report/v1");
    if std::env::var_os("COOP_ANALYSIS_KEEP").is_some() {
        eprintln!("kept {}", dir.display());
    } else {
        let _ = std::fs::remove_dir_all(&dir);
    }
}

/// `coop-analyze compare`: the same synthetic bag analysed with the true grasps ("nominal") and
/// with the biased estimate ("faulty"), plus a link-fault report and a sim summary in the faulty
/// run's logs/: the comparison carries each run's figures and the summed counts.
#[test]
fn compare_puts_two_analysed_runs_side_by_side() {
    let dir = std::env::temp_dir().join(format!("coop_analysis_compare_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let bag = dir.join("bag");
    write_bag(&bag);
    let mut reports = vec![];
    for (name, biased) in [("nominal", false), ("faulty", true)] {
        let mut tp = TeamParams::from_files(&[params_file(&dir, biased)]).unwrap();
        tp.resolve_offsets_from_urdf().unwrap();
        let cfg = AnalysisConfig {
            run_name: name.into(),
            ..Default::default()
        };
        let o = coop_analysis::analyze_to_dir(&bag, &tp, &cfg, &dir.join(name), false).unwrap();
        reports.push(o.report);
    }
    let logs = dir.join("faulty/logs");
    std::fs::create_dir_all(&logs).unwrap();
    std::fs::write(
        logs.join("link_faults_1.json"),
        r#"{"pid": 1, "seed": 1, "rules": [{"pattern": "/object/desired_*", "loss": 0.05, "delay_s": 0.005, "jitter_s": 0.0, "reorder": 0.0, "hold_s": 0.015, "retransmit_s": null}],
            "lines": [{"topic": "/object/desired_twist", "node": "/arm1/arm", "pattern": "/object/desired_*", "received": 1000, "dropped": 52, "retransmitted": 0, "delayed": 948, "reordered": 0, "reorder_timeouts": 0, "delivered": 948, "pending": 0}]}"#,
    )
    .unwrap();
    std::fs::write(
        logs.join("sim_summary.json"),
        r#"{"stop_reason": "duration reached", "steps": 4000, "wall_time": 4.2, "resends": 0,
            "realtime": {"steps": 4000, "on_time_steps": 3900, "late_refs": 120, "max_lateness_us": 800.0}}"#,
    )
    .unwrap();
    let (md, json, c) = coop_analysis::compare::compare_to_dir(
        &dir.join("nominal"),
        &dir.join("faulty"),
        &dir.join("cmp"),
    )
    .unwrap();
    assert!(md.is_file() && json.is_file());
    assert_eq!(c.arms.len(), 4);
    // the figures come back from the run JSON: serde_json's default float parsing may be an ulp off
    let same = |a: f64, b: f64| (a - b).abs() <= 1e-12 * b.abs().max(1.0);
    for (i, a) in c.arms.iter().enumerate() {
        let (n, f) = (&reports[0].arms[i], &reports[1].arms[i]);
        assert!(same(a.nominal.sigma, n.internal_force.std_vector));
        assert!(same(a.faulty.sigma, f.internal_force.std_vector));
        assert!(same(a.faulty.peak, f.internal_force.max_norm));
        assert!(same(a.nominal.peak_raw, n.internal_force_raw.max_norm));
    }
    assert!(c.nominal.link_faults.is_empty());
    let lt = &c.faulty.link_faults;
    assert_eq!((lt.len(), lt[0].received, lt[0].dropped), (1, 1000, 52));
    let sim = c.faulty.sim.as_ref().unwrap();
    assert!((sim.on_time_share.unwrap() - 0.975).abs() < 1e-12);
    let text = std::fs::read_to_string(&md).unwrap();
    assert!(text.contains("| `/object/desired_twist` | 5.0 %, 5.0 ms, 0.0 ms | 1 | 1000 | 52 | 5.20 % | 948 | 0 |"), "{text}");
    assert!(
        text.contains("| faulty | duration reached | 4000 | 4.2 | 0 | 97.50 % | 120 | 800 |"),
        "{text}"
    );
    // a folder without a run JSON is refused with the reason
    let e = coop_analysis::compare::compare_to_dir(&logs, &dir.join("faulty"), &dir.join("cmp"))
        .unwrap_err();
    assert!(e.to_string().contains("no run JSON"), "{e}");
    let _ = std::fs::remove_dir_all(&dir);
}
