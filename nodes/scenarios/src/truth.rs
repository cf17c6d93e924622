//! The simulation's truth beside a run: the true grasps of the world file and the sim bridge's
//! complete object trace.

use std::collections::BTreeMap;
use std::path::Path;

use nalgebra::{Isometry3, Quaternion, Translation3, UnitQuaternion, Vector3};

use crate::error::{ferr, ScenarioError};

/// The true grasp of each arm (for the estimate errors): `(rho, eta)` by arm name.
pub type TrueGrasps = BTreeMap<String, (Vector3<f64>, UnitQuaternion<f64>)>;

/// The true grasps of a world file, as the world seats them ([`coop_world::WorldConfig::true_grasp`]: the
/// file's grasps, seated and pulled by the closing jaws when its profile models them), by arm name. The
/// file may extend others (`coop_world::world_file`).
pub fn true_grasps(world_file: &Path) -> Result<TrueGrasps, ScenarioError> {
    let cfg =
        coop_world::WorldConfig::from_yaml_file(world_file).map_err(|e| ferr(world_file, e))?;
    Ok(cfg
        .arms
        .iter()
        .enumerate()
        .map(|(i, a)| {
            let g = cfg.true_grasp(i);
            let [w, x, y, z] = g.eta;
            (
                a.name.clone(),
                (
                    Vector3::from(g.rho),
                    UnitQuaternion::from_quaternion(Quaternion::new(w, x, y, z)),
                ),
            )
        })
        .collect())
}

/// Reads the sim bridge's object trace CSV (header with `t,x,y,z,qw,qx,qy,qz` among its columns):
/// `(t, object pose)`, sim time from step 0. A bad line is an error naming the file and the line.
pub fn read_object_trace(path: &Path) -> Result<Vec<(f64, Isometry3<f64>)>, ScenarioError> {
    let text = std::fs::read_to_string(path).map_err(|e| ferr(path, e))?;
    let mut lines = text.lines();
    let header: Vec<&str> = lines
        .next()
        .ok_or_else(|| ferr(path, "empty trace"))?
        .split(',')
        .collect();
    let col = |n: &str| {
        header
            .iter()
            .position(|h| h.trim() == n)
            .ok_or_else(|| ferr(path, format!("no column '{n}' in the header")))
    };
    let idx = [
        col("t")?,
        col("x")?,
        col("y")?,
        col("z")?,
        col("qw")?,
        col("qx")?,
        col("qy")?,
        col("qz")?,
    ];
    let mut out = vec![];
    for (i, line) in lines.enumerate() {
        if line.trim().is_empty() {
            continue;
        }
        let f: Vec<&str> = line.split(',').collect();
        let mut v = [0.0; 8];
        for (k, &c) in idx.iter().enumerate() {
            v[k] = f
                .get(c)
                .and_then(|x| x.trim().parse::<f64>().ok())
                .filter(|x| x.is_finite())
                .ok_or_else(|| ferr(path, format!("line {}: column {c} is not a number", i + 2)))?;
        }
        let q = UnitQuaternion::from_quaternion(Quaternion::new(v[4], v[5], v[6], v[7]));
        out.push((
            v[0],
            Isometry3::from_parts(Translation3::new(v[1], v[2], v[3]), q),
        ));
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{summarize, Run};

    #[test]
    fn the_object_trace_is_read_by_its_header_and_bad_lines_are_named() {
        let dir = std::env::temp_dir().join(format!("coop_scenarios_trace_{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let f = dir.join("object_trace.csv");
        let h = std::f64::consts::FRAC_1_SQRT_2;
        std::fs::write(
            &f,
            format!("step,t,x,y,z,qw,qx,qy,qz,platform1_x\n0,0e0,1.0,2.0,3.0,1.0,0.0,0.0,0.0,9\n10,1e-2,1.5,2.0,3.0,{h},0.0,0.0,{h},9\n"),
        )
        .unwrap();
        let tr = read_object_trace(&f).unwrap();
        assert_eq!(tr.len(), 2);
        assert!((tr[1].0 - 0.01).abs() < 1e-15 && (tr[1].1.translation.x - 1.5).abs() < 1e-15);
        assert!((tr[1].1.rotation.euler_angles().2 - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
        // the push windows use the trace when there is one (here: the only pose source)
        let run = Run {
            object_trace: (0..100)
                .map(|k| {
                    let t = k as f64 * 0.1;
                    let x = if t >= 2.0 { 0.0125 } else { 0.0 };
                    (t, Isometry3::translation(x, 0.0, 0.0))
                })
                .collect(),
            ..Default::default()
        };
        let truth = TrueGrasps::default();
        let s = summarize(
            &run,
            "push",
            "on",
            &truth,
            Some([(0.8, 1.1), (2.0, 3.4), (5.0, 6.7)]),
        );
        assert!((s.push_deflection_x.unwrap() - 0.0125).abs() < 1e-12);
        std::fs::write(&f, "t,x,y,z,qw,qx,qy,qz\n0,1,2,3,1,0,0,nan\n").unwrap();
        let e = read_object_trace(&f).unwrap_err().to_string();
        assert!(
            e.contains("object_trace.csv") && e.contains("line 2"),
            "{e}"
        );
        let _ = std::fs::remove_dir_all(&dir);
    }
}
