//! No allocation on the sim bridge's 1 kHz path: the per-step work of `SimBridge` (world step, the step's
//! output messages filled in place, the summary's reference hash, latency histogram and internal-force
//! tracker) over 1000 steps of the paper's team after a warm-up, counted by a counting global allocator.
//! Not covered here (not reachable without DDS): `Publisher::publish` of the runtime, which takes each
//! message by value, so `publish_cached` clones every output message per step (JointState and TFMessage
//! hold Vecs/Strings: allocations per step, on the runtime side).

use std::path::PathBuf;

use coop_sim_bridge_node::outputs::Outputs;
use coop_sim_bridge_node::setup::{self, WorldOverrides};
use coop_world::World;
use nalgebra::Vector3;

#[global_allocator]
static GLOBAL: coop_test_support::alloc::Counting = coop_test_support::alloc::Counting;
use coop_test_support::alloc::allocations;

#[test]
fn the_counting_allocator_counts() {
    coop_test_support::alloc::assert_counts();
}

#[test]
fn a_thousand_sim_bridge_steps_allocate_nothing() {
    let root = PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../.."));
    let mut cfg = setup::load_world_file(&root.join("params/world_paper.yaml")).unwrap();
    let s = |v: &[&str]| v.iter().map(|x| x.to_string()).collect::<Vec<_>>();
    let arms = s(&["arm1", "arm2", "arm3", "arm4"]);
    let platforms = s(&["platform1", "platform2"]);
    let robots = s(&["robot1", "robot2"]);
    let o = WorldOverrides {
        seed: -1,
        settle_time: 0.1,
        ts: 0.001,
        ..Default::default()
    };
    setup::apply(&mut cfg, &arms, &platforms, &robots, &o).unwrap();
    let mut world = World::new(&cfg).unwrap();
    let mut out = Outputs::new(&mut world, &arms, &platforms, &robots);
    let refs: Vec<_> = (0..arms.len())
        .map(|i| world.hold_reference(i).clone())
        .collect();
    let cmds = vec![Vector3::new(0.01, 0.0, 0.0); platforms.len()];
    let ts_ns = 1_000_000;
    let mut k = 0u64;
    let mut step = |world: &mut World, out: &mut Outputs| {
        world.step(&refs, &cmds).unwrap();
        k += 1;
        out.summary.record_step(k, &refs);
        out.fill(world, k, ts_ns, k.is_multiple_of(10));
        out.summary.latency.published(k);
        out.summary.internal.track(world);
        for i in 0..refs.len() {
            out.summary.latency.arrived(i, k as i64);
        }
    };
    for _ in 0..100 {
        step(&mut world, &mut out);
    }
    let (n, ()) = allocations(|| {
        for _ in 0..1000 {
            step(&mut world, &mut out);
        }
    });
    assert_eq!(n, 0, "{n} allocations in 1000 sim bridge steps");
    // the steps did run: the world moved on and every arm's latency was recorded each step
    assert_eq!(out.summary.steps, 1100);
    assert_eq!(out.summary.latency.per_arm[0].count, 1100);
    assert_eq!(out.summary.internal.steps, 1100);
    assert!(world.platform_pose(0).x != cfg.platforms[0].pose[0]);
}
