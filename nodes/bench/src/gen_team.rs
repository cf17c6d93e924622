//! Team configurations of 2, 4, 8, 16 ... arms, generated rather than hand-written: `platforms` robots
//! (robot2.urdf: two LWR 4+ each, the 2-arm team's robot) placed evenly around a square object, each facing
//! its centre with the same relative geometry as params/team_2arms.yaml (grasps 0.80 m ahead of the platform,
//! 0.56 m apart; the arms start from the same joint configuration), so every grasp is reachable and the
//! controllers' grasp estimates equal the true grasps.
//!
//! Platform k (0-based) faces direction phi_k = 2 pi k / P; its two grasps lie on the object's edge at
//! distance R from the centre: rho = -R (cos phi, sin phi, 0) + R_z(phi) (0, -+0.28, 0), eta = R_z(phi)
//! (w, x, y, z) = (cos phi/2, 0, 0, sin phi/2); the platform stands at -(R + 0.80)(cos phi, sin phi) with
//! heading phi. R = 0 for one platform (the 2-arm team), 0.39 m for two (the paper's half-length), and for
//! more the radius at which the nearest grasps of neighbouring robots are 0.5 m apart. The object is a square plate of
//! 0.75 kg per arm. One generator, deterministic output: the files under params/scale/ are committed.

use std::f64::consts::PI;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use coop_param_schema::team::{expand, Arm, Robot, Side, Team};

use crate::errors::BenchError;

/// Half the distance between a robot's two grasps, m (robot2 of the paper: 0.56 m apart).
pub const GRASP_HALF_SPACING: f64 = 0.28;
/// Grasps ahead of the platform centre, m (the base coordinator's d_x).
pub const GRASP_AHEAD: f64 = 0.80;
/// Object mass per arm, kg.
pub const MASS_PER_ARM: f64 = 0.75;
/// Height of the object, m.
pub const OBJECT_HEIGHT: f64 = 0.9;

/// A generated team: its description (robots, arms, grasps, object mass: what the node parameters are
/// expanded from) and what only the world file holds.
#[derive(Debug, Clone, PartialEq)]
pub struct GenTeam {
    /// Robot k (0-based) stands on platform k+1; its arms are right then left; the controllers' grasp
    /// estimates equal the true grasps.
    pub description: Team,
    /// (x, y, phi) per platform.
    pub platforms: Vec<[f64; 3]>,
    /// Object edge radius R (grasps at this distance ahead of the centre, per platform), m.
    pub radius: f64,
    /// Principal inertia of the square plate, kg m^2.
    pub inertia: [f64; 3],
}

/// Radius R for `platforms` robots (see the module doc).
pub fn object_radius(platforms: usize) -> f64 {
    match platforms {
        0 | 1 => 0.0,
        2 => 0.39,
        p => {
            // the nearest grasps of two neighbouring robots 0.5 m apart: each 0.25 / cos(pi/P) from the corner
            let a = PI / p as f64;
            (0.39f64).max((GRASP_HALF_SPACING + 0.25 / a.cos()) / a.tan())
        }
    }
}

/// The team of `arms` arms (an even number >= 2: two per platform).
pub fn team(arms: usize) -> Result<GenTeam, BenchError> {
    if arms < 2 || !arms.is_multiple_of(2) {
        return Err(BenchError::Usage(format!(
            "gen-team: the number of arms must be even and at least 2 (two per robot), got {arms}"
        )));
    }
    let np = arms / 2;
    let r = object_radius(np);
    let mut out = vec![];
    let mut platforms = vec![];
    for k in 0..np {
        let phi = 2.0 * PI * k as f64 / np as f64;
        let (s, c) = phi.sin_cos();
        let centre = [-r * c, -r * s];
        platforms.push([
            clean(-(r + GRASP_AHEAD) * c),
            clean(-(r + GRASP_AHEAD) * s),
            clean(phi),
        ]);
        // right arm first (platform frame y = -0.28), as team_2arms.yaml's arm1
        for (left, y) in [(false, -GRASP_HALF_SPACING), (true, GRASP_HALF_SPACING)] {
            let rho = [clean(centre[0] - s * y), clean(centre[1] + c * y), 0.0];
            let eta = [clean((phi / 2.0).cos()), 0.0, 0.0, clean((phi / 2.0).sin())];
            let sd = if left { "left" } else { "right" };
            out.push(Arm {
                name: format!("arm{}", out.len() + 1),
                robot: k,
                side: if left { Side::Left } else { Side::Right },
                tip_link: format!("{sd}_lwr_ee"),
                sensor_link: format!("{sd}_lwr_ft_sensor"),
                rho,
                eta,
            });
        }
    }
    let (mass, inertia) = if np == 1 {
        (1.5, [0.08, 0.0113, 0.09]) // = params/world_2arms.yaml
    } else {
        let m = MASS_PER_ARM * arms as f64;
        let side = 2.0 * r.max(GRASP_HALF_SPACING) + 0.1;
        let ix = m * side * side / 12.0;
        (m, [ix, ix, 2.0 * ix])
    };
    let robots = (1..=np)
        .map(|k| Robot {
            name: format!("robot{k}"),
            platform: format!("platform{k}"),
            urdf: "urdf/robot2.urdf".into(),
            root_link: "base_link".into(),
        })
        .collect();
    Ok(GenTeam {
        description: Team {
            robots,
            arms: out,
            object_mass: mass,
        },
        platforms,
        radius: r,
        inertia,
    })
}

/// Rounds away the 1e-16 noise of sin/cos so the files read well (and are stable across platforms).
fn clean(x: f64) -> f64 {
    let r = (x * 1e12).round() / 1e12;
    if r == 0.0 {
        0.0
    } else {
        r
    }
}

fn list(xs: &[f64]) -> String {
    let v: Vec<String> = xs.iter().map(|x| format!("{x:?}")).collect();
    format!("[{}]", v.join(", "))
}

/// File names of the generated team: (team parameters, world).
pub fn file_names(arms: usize) -> (String, String) {
    (
        format!("team_{arms}arms.yaml"),
        format!("world_{arms}arms.yaml"),
    )
}

/// The world file (coop_world::WorldConfig YAML).
pub fn world_yaml(t: &GenTeam) -> String {
    let n = t.description.arms.len();
    let mut s = String::new();
    let _ = writeln!(s, "# GENERATED by `coop-bench gen-team {n}` (nodes/bench/src/gen_team.rs): do not edit by hand.");
    let _ = writeln!(
        s,
        "# {n} LWR 4+ arms on {} omnidirectional platforms (robot2.urdf) around a square plate of",
        t.platforms.len()
    );
    let _ = writeln!(s, "# {:.2} kg; grasps at R = {:.3} m from the centre. Format: coop_world::WorldConfig; quaternions (w, x, y, z).", t.description.object_mass, t.radius);
    s.push_str("ts: 0.001\nsubsteps: 2\ngravity: [0.0, 0.0, -9.81]\nseed: 2\nsettle_time: 0.5\nurdf_dir: ../../urdf\n");
    let _ = writeln!(s, "object:\n  mass: {:?}\n  inertia: {}\n  position: [0.0, 0.0, {OBJECT_HEIGHT:?}]\n  orientation: [1.0, 0.0, 0.0, 0.0]", t.description.object_mass, list(&t.inertia));
    s.push_str("grasp_spring: {stiffness_linear: 20000.0, stiffness_angular: 200.0, damping_linear: 250.0, damping_angular: 2.5}\nplatforms:\n");
    for (k, p) in t.platforms.iter().enumerate() {
        let _ = writeln!(
            s,
            "  - name: platform{}\n    urdf: robot2.urdf\n    pose: {}",
            k + 1,
            list(p)
        );
        s.push_str("    dynamics: {delay: 0.01, lag: 0.05, max_linear_velocity: 0.5, max_angular_velocity: 1.0, max_linear_acceleration: 1.0, max_angular_acceleration: 2.0}\n");
    }
    s.push_str("arms:\n");
    for a in &t.description.arms {
        let guess = if a.side == Side::Left {
            "[-1.19, 0.61, 0.27, 1.34, 0.22, 0.76, 0.81]"
        } else {
            "[-1.18, 0.55, 0.23, 1.34, 0.16, 0.8, 0.87]"
        };
        let _ = writeln!(s, "  - name: {}\n    platform: {}\n    root_link: base_link\n    tip_link: {}\n    sensor_link: {}", a.name, a.robot, a.tip_link, a.sensor_link);
        let _ = writeln!(
            s,
            "    grasp: {{rho: {}, eta: {}}}",
            list(&a.rho),
            list(&a.eta)
        );
        let _ = writeln!(
            s,
            "    gains: {{kp: 2500.0, kd: 100.0}}\n    initial_guess: {guess}"
        );
        s.push_str("    sensor: {noise_force: 0.1, noise_torque: 0.005, bias: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]}\n");
    }
    s
}

/// The team's parameter file (every node's section), as params/team_2arms.yaml: the nodes' own parameters
/// here, the team facts expanded from its description by the one rule (`coop_param_schema::team::expand`);
/// `world_file` is the path the nodes open (relative to the workspace root, where team.sh runs).
pub fn team_yaml(t: &GenTeam, world_file: &str) -> Result<String, BenchError> {
    let n = t.description.arms.len();
    let np = t.platforms.len();
    let mut s = String::new();
    let _ = writeln!(s, "# GENERATED by `coop-bench gen-team {n}` (nodes/bench/src/gen_team.rs): do not edit by hand.");
    let _ = writeln!(s, "# {n} arms on {np} platforms; launch_scripts/team.sh --params params/scale/team_{n}arms.yaml");
    s.push_str(
        "/**:\n  ros__parameters:\n    mode: lockstep\n    ts: 0.001\n    use_sim_time: true\n",
    );
    let _ = writeln!(
        s,
        "/sim_bridge:\n  ros__parameters:\n    world_file: {world_file}"
    );
    for a in &t.description.arms {
        let _ = writeln!(
            s,
            "/{}/arm:\n  ros__parameters:\n    gravity_compensation: true",
            a.name
        );
        s.push_str("    impedance:\n      mass: [6.0, 6.0, 6.0, 0.5, 0.5, 0.5]\n      damping: [200.0, 200.0, 200.0, 10.0, 10.0, 10.0]\n      stiffness: [200.0, 200.0, 200.0, 10.0, 10.0, 10.0]\n");
        s.push_str("    tool:\n      mass: 0.0\n      com: [0.0, 0.0, 0.0]\n");
    }
    for k in 1..=np {
        let _ = writeln!(s, "/platform{k}/base_coordinator:\n  ros__parameters:");
        s.push_str("    c_x: 0.5\n    c_y: 0.5\n    c_phi: 0.5\n    d_x: 0.80\n    d_y: 0.0\n    d_phi: 0.0\n");
    }
    let _ = writeln!(s, "/object_trajectory:\n  ros__parameters:\n    kind: figure_eight\n    figure_eight:\n      diameter: 0.5\n      period: 20.0\n      ramp: 1.0\n    start:\n      position: [0.0, 0.0, {OBJECT_HEIGHT:?}]");
    s.push_str("/internal_wrench:\n  ros__parameters:\n    filter_window: 0.3\n");
    expand(Path::new("coop-bench gen-team"), &s, &t.description, None)
        .map_err(|e| BenchError::Usage(e.to_string()))
}

/// Writes `team_{n}arms.yaml` and `world_{n}arms.yaml` into `dir`; `dir_in_root` is how the nodes (started
/// in the workspace root) reach `dir` (e.g. `params/scale`). Returns the two paths.
pub fn write(arms: usize, dir: &Path, dir_in_root: &str) -> Result<(PathBuf, PathBuf), BenchError> {
    let t = team(arms)?;
    let (tf, wf) = file_names(arms);
    std::fs::create_dir_all(dir).map_err(|e| BenchError::io(dir, e))?;
    let world_path = dir.join(&wf);
    let team_path = dir.join(&tf);
    let world_in_root = format!("{}/{wf}", dir_in_root.trim_end_matches('/'));
    std::fs::write(&world_path, world_yaml(&t)).map_err(|e| BenchError::io(&world_path, e))?;
    std::fs::write(&team_path, team_yaml(&t, &world_in_root)?)
        .map_err(|e| BenchError::io(&team_path, e))?;
    Ok((team_path, world_path))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rz(phi: f64, v: [f64; 2]) -> [f64; 2] {
        let (s, c) = phi.sin_cos();
        [c * v[0] - s * v[1], s * v[0] + c * v[1]]
    }

    #[test]
    fn two_arms_is_the_hand_written_two_arm_team() {
        let t = team(2).unwrap();
        assert_eq!(t.platforms, vec![[-0.8, 0.0, 0.0]]);
        assert_eq!(t.description.arms[0].rho, [0.0, -0.28, 0.0]);
        assert_eq!(t.description.arms[1].rho, [0.0, 0.28, 0.0]);
        assert_eq!(t.description.arms[0].eta, [1.0, 0.0, 0.0, 0.0]);
        assert_eq!(t.description.arms[0].side, Side::Right);
        assert_eq!(t.description.arms[1].side, Side::Left);
        assert_eq!(t.description.object_mass, 1.5);
    }

    #[test]
    fn four_arms_has_the_paper_geometry_of_robot_two_on_both_sides() {
        let t = team(4).unwrap();
        assert_eq!(t.platforms[0], [-1.19, 0.0, 0.0]);
        assert!((t.platforms[1][0] - 1.19).abs() < 1e-12 && t.platforms[1][1].abs() < 1e-12);
        assert!((t.platforms[1][2] - PI).abs() < 1e-11);
        // robot 2 of world_paper.yaml: right (-0.39, -0.28), left (-0.39, 0.28), identity orientation
        assert_eq!(t.description.arms[0].rho, [-0.39, -0.28, 0.0]);
        assert_eq!(t.description.arms[1].rho, [-0.39, 0.28, 0.0]);
        // the opposite robot: rotated by pi, as robot 1 of the paper (eta = (0, 0, 0, 1))
        assert!(
            (t.description.arms[2].rho[0] - 0.39).abs() < 1e-12
                && (t.description.arms[2].rho[1] - 0.28).abs() < 1e-12
        );
        assert!(
            t.description.arms[2].eta[0].abs() < 1e-12
                && (t.description.arms[2].eta[3] - 1.0).abs() < 1e-12
        );
    }

    #[test]
    fn every_grasp_sits_at_the_same_place_relative_to_its_platform() {
        for n in [2, 4, 8, 16] {
            let t = team(n).unwrap();
            assert_eq!(t.description.arms.len(), n);
            assert_eq!(t.platforms.len(), n / 2);
            for a in &t.description.arms {
                let [px, py, phi] = t.platforms[a.robot];
                // grasp in the platform frame: (0.80, -+0.28)
                let d = rz(-phi, [a.rho[0] - px, a.rho[1] - py]);
                let y = if a.side == Side::Left { 0.28 } else { -0.28 };
                assert!(
                    (d[0] - 0.80).abs() < 1e-9 && (d[1] - y).abs() < 1e-9,
                    "{n} arms, {}: {d:?}",
                    a.name
                );
                // eta = R_z(phi): the gripper frame turns with its platform
                let ang = 2.0 * a.eta[3].atan2(a.eta[0]);
                let diff = (ang - phi).rem_euclid(2.0 * PI);
                assert!(diff.min(2.0 * PI - diff) < 1e-9);
                let norm: f64 = a.eta.iter().map(|x| x * x).sum();
                assert!((norm - 1.0).abs() < 1e-10);
            }
            // grasps of neighbouring robots at least 0.49 m apart (no two grippers on one spot)
            for (i, a) in t.description.arms.iter().enumerate() {
                for b in &t.description.arms[i + 1..] {
                    let d = ((a.rho[0] - b.rho[0]).powi(2) + (a.rho[1] - b.rho[1]).powi(2)).sqrt();
                    assert!(
                        d > 0.49,
                        "{n} arms: {} and {} are {d} m apart",
                        a.name,
                        b.name
                    );
                }
            }
            // the grasp centroid is the object centre (the figure eight moves the object, not a corner)
            let cx: f64 = t.description.arms.iter().map(|a| a.rho[0]).sum::<f64>() / n as f64;
            let cy: f64 = t.description.arms.iter().map(|a| a.rho[1]).sum::<f64>() / n as f64;
            assert!(cx.abs() < 1e-9 && cy.abs() < 1e-9);
        }
    }

    #[test]
    fn the_committed_scale_files_are_what_the_generator_writes() {
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../params/scale");
        for n in [2, 4, 8, 16] {
            let t = team(n).unwrap();
            let (tf, wf) = file_names(n);
            let read = |f: &str| std::fs::read_to_string(dir.join(f)).unwrap();
            let stale = format!("params/scale/{{}} is stale: run `coop-bench gen-team {n}`");
            assert_eq!(
                read(&tf),
                team_yaml(&t, &format!("params/scale/{wf}")).unwrap(),
                "{}",
                stale.replace("{}", &tf)
            );
            assert_eq!(read(&wf), world_yaml(&t), "{}", stale.replace("{}", &wf));
        }
    }

    #[test]
    fn odd_or_too_few_arms_are_refused() {
        assert!(team(3).is_err());
        assert!(team(0).is_err());
    }

    #[test]
    fn generated_files_parse_and_name_every_node() {
        let t = team(8).unwrap();
        let w: serde_yaml::Value = serde_yaml::from_str(&world_yaml(&t)).unwrap();
        assert_eq!(w["arms"].as_sequence().unwrap().len(), 8);
        assert_eq!(w["platforms"].as_sequence().unwrap().len(), 4);
        let p: serde_yaml::Value =
            serde_yaml::from_str(&team_yaml(&t, "params/scale/world_8arms.yaml").unwrap()).unwrap();
        let sb = &p["/sim_bridge"]["ros__parameters"];
        assert_eq!(
            sb["world_file"].as_str(),
            Some("params/scale/world_8arms.yaml")
        );
        assert_eq!(sb["team.arms"].as_sequence().unwrap().len(), 8);
        for i in 1..=8 {
            let a = &p[format!("/arm{i}/arm").as_str()]["ros__parameters"];
            assert_eq!(a["n_arms"].as_i64(), Some(8));
            assert_eq!(a["arm_id"].as_i64(), Some(i));
        }
        for k in 1..=4 {
            assert!(
                p[format!("/platform{k}/base_coordinator").as_str()]["ros__parameters"]["arms"]
                    .is_sequence()
            );
        }
        let iw = &p["/internal_wrench"]["ros__parameters"];
        assert_eq!(iw["grasp.rho"].as_sequence().unwrap().len(), 24);
        assert_eq!(iw["grasp.eta"].as_sequence().unwrap().len(), 32);
    }
}
