//! CPU time per step of the paper world (from /proc/thread-self/stat, so that a loaded machine does not
//! inflate it as it inflates wall-clock benches) for 1, 2 and 4 substeps. The bench of record is
//! `cargo bench -p coop_world --bench step` (sim/step_paper_setup); this is a diagnostic.
//! Run: `cargo run --release -p coop_world --example step_cpu_time`.
use coop_world::{JointReference, World, WorldConfig};
use nalgebra::Vector3;
fn cpu() -> f64 {
    let s = std::fs::read_to_string("/proc/thread-self/stat").unwrap();
    let f: Vec<&str> = s.rsplit(')').next().unwrap().split_whitespace().collect();
    (f[11].parse::<f64>().unwrap() + f[12].parse::<f64>().unwrap()) / 100.0
}
fn main() {
    for sub in [1usize, 2, 4] {
        let mut c = WorldConfig::paper_team();
        c.substeps = sub;
        let mut w = World::new(&c).unwrap();
        let refs: Vec<JointReference> = (0..4).map(|i| w.hold_reference(i).clone()).collect();
        let cmd = vec![Vector3::new(0.01, 0.0, 0.0), Vector3::new(-0.01, 0.0, 0.0)];
        let n = 40_000;
        let (c0, t0) = (cpu(), std::time::Instant::now());
        for _ in 0..n {
            w.step(&refs, &cmd).unwrap();
        }
        let (c1, t1) = (cpu(), t0.elapsed());
        println!(
            "substeps {sub}: cpu {:.1} us/step, wall {:.1} us/step",
            (c1 - c0) / n as f64 * 1e6,
            t1.as_secs_f64() / n as f64 * 1e6
        );
    }
}
