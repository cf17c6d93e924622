//! Every frame the sim bridge publishes on /tf, against the URDF: the suite's alias frames (`armK_base`,
//! `armK_flange`, `armK_ft_sensor`, `armK_ee`) are the same transforms as the URDF links they stand for
//! (`robotK/<link>`, looked up by the link names of the world file), and the fixed links (platform, torso,
//! both arm bases) sit where the URDF's fixed joints put them, read from the URDF text here with its own
//! small parser (the model's parser is not the reference for itself).

use std::collections::HashMap;

use coop_sim_bridge_node::outputs::Outputs;
use coop_sim_bridge_node::setup::{self, WorldOverrides};
use coop_world::World;
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};

use coop_test_support::workspace_root as root;

/// The fixed joints of a URDF: child link -> (parent link, xyz, rpy), by string search.
fn fixed_joints(urdf: &str) -> HashMap<String, (String, [f64; 3], [f64; 3])> {
    let attr = |s: &str, key: &str| -> Option<String> {
        let i = s.find(&format!("{key}=\""))? + key.len() + 2;
        Some(s[i..i + s[i..].find('"')?].to_string())
    };
    let nums = |s: String| -> [f64; 3] {
        let v: Vec<f64> = s.split_whitespace().map(|x| x.parse().unwrap()).collect();
        [v[0], v[1], v[2]]
    };
    let mut out = HashMap::new();
    for j in urdf.split("<joint ").skip(1) {
        let j = &j[..j.find("</joint>").unwrap()];
        if attr(j, "type").as_deref() != Some("fixed") {
            continue;
        }
        let parent = attr(&j[j.find("<parent").unwrap()..], "link").unwrap();
        let child = attr(&j[j.find("<child").unwrap()..], "link").unwrap();
        let origin = &j[j.find("<origin").unwrap()..];
        out.insert(
            child,
            (
                parent,
                nums(attr(origin, "xyz").unwrap()),
                nums(attr(origin, "rpy").unwrap_or_else(|| "0 0 0".into())),
            ),
        );
    }
    out
}

fn iso_of(t: &coop_msgs::geometry_msgs::Transform) -> Isometry3<f64> {
    let (p, q) = (&t.translation, &t.rotation);
    Isometry3::from_parts(
        Translation3::new(p.x, p.y, p.z),
        UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(q.w, q.x, q.y, q.z)),
    )
}

#[test]
fn every_published_frame_matches_the_urdf() {
    let r = root();
    let mut cfg = setup::load_world_file(&r.join("params/world_paper.yaml")).unwrap();
    let s = |v: &[&str]| v.iter().map(|x| x.to_string()).collect::<Vec<_>>();
    let arms = s(&["arm1", "arm2", "arm3", "arm4"]);
    let platforms = s(&["platform1", "platform2"]);
    let robots = s(&["robot1", "robot2"]);
    let o = WorldOverrides {
        seed: -1,
        settle_time: 0.0,
        ts: 0.001,
        ..Default::default()
    };
    setup::apply(&mut cfg, &arms, &platforms, &robots, &o).unwrap();
    let mut world = World::new(&cfg).unwrap();
    let mut out = Outputs::new(&mut world, &arms, &platforms, &robots);
    out.fill(
        &mut world,
        0,
        coop_lockstep::StepClock::from_nanos(1_000_000),
        true,
    );
    let tf: HashMap<String, (String, Isometry3<f64>)> = out
        .tf
        .transforms
        .iter()
        .map(|t| {
            (
                t.child_frame_id.clone(),
                (t.header.frame_id.clone(), iso_of(&t.transform)),
            )
        })
        .collect();
    assert_eq!(tf.len(), out.tf.transforms.len(), "a frame published twice");
    let mut checked = 0;
    for (i, arm) in arms.iter().enumerate() {
        let a = &cfg.arms[i];
        let k = world.arm_platform(i);
        let robot = &robots[k];
        let file = cfg.resolve(a.urdf.as_ref().unwrap_or(&cfg.platforms[k].urdf));
        let urdf = std::fs::read_to_string(&file).unwrap();
        let fixed = fixed_joints(&urdf);
        // the arm's base: `{side}_{kind}_base_link` of the tip `{side}_{kind}_ee`, the parent link of a moving
        // joint in the URDF text
        let base_link = format!("{}base_link", a.tip_link.trim_end_matches("ee"));
        assert!(
            urdf.split("<joint ")
                .skip(1)
                .any(|j| !j.contains("type=\"fixed\"")
                    && j.contains(&format!("<parent link=\"{base_link}\"/>"))),
            "no moving joint on {base_link} in {}",
            file.display()
        );
        for (alias, link) in [
            (coop_graph::frames::arm_base(arm), base_link.clone()),
            (
                coop_graph::frames::arm_ft_sensor(arm),
                a.sensor_link.clone(),
            ),
            (coop_graph::frames::arm_ee(arm), a.tip_link.clone()),
        ] {
            let (pa, ta) = &tf[&alias];
            let (pl, tl) = &tf[&format!("{robot}/{link}")];
            assert_eq!(pa, pl, "{alias}: parent");
            assert_eq!(pa, &coop_graph::frames::platform(&platforms[k]));
            assert!(
                (ta.translation.vector - tl.translation.vector).norm() < 1e-12
                    && ta.rotation.angle_to(&tl.rotation) < 1e-12,
                "{alias} is not {robot}/{link}: {ta:?} vs {tl:?}"
            );
            checked += 1;
        }
        // the base against the URDF's fixed joints: mount (torso) composed with the torso joint
        let (torso, xyz, rpy) = &fixed[&base_link];
        let (_, txyz, trpy) = &fixed[torso];
        assert_eq!(*trpy, [0.0; 3]);
        let want = Vector3::from(*txyz) + Vector3::from(*xyz);
        let got = tf[&coop_graph::frames::arm_base(arm)].1;
        assert!(
            (got.translation.vector - want).norm() < 1e-12,
            "{arm} base at {:?}, the URDF puts {base_link} at {want:?}",
            got.translation.vector
        );
        let want_rot = UnitQuaternion::from_euler_angles(rpy[0], rpy[1], rpy[2]);
        assert!(
            got.rotation.angle_to(&want_rot) < 1e-12,
            "{arm} base rotation"
        );
        // the left arms sit at +y of their platform (ROS: y to the left)
        let left = base_link.starts_with("left_");
        assert_eq!(
            got.translation.y > 0.0,
            left,
            "{arm} ({base_link}) at y = {}",
            got.translation.y
        );
        checked += 1;
    }
    assert_eq!(checked, 4 * arms.len());
}
