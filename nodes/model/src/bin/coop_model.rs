//! `coop-model`: evaluate kinematics and dynamics of a URDF at one state and print one JSON object.
//!
//! ```text
//! coop-model --urdf FILE --frame LINK --q q1,...,qn [--v ...] [--a ...] [--tau ...]
//! ```
//! Exit codes: 0 ok, 1 bad URDF (message names file and reason), 2 bad arguments (usage on stderr).

use coop_model::{
    aba, crba, frame_jacobian, frame_placement, gravity_torque, nonlinear_effects, rnea, Data,
    Model,
};
use nalgebra::DMatrix;
use serde_json::json;
use std::process::ExitCode;

const USAGE: &str = "usage: coop-model --urdf FILE --frame LINK --q q1,...,qn [--v v1,...] [--a a1,...] [--tau t1,...]
  Prints one JSON object: fk {translation, rotation (rows)}, jacobian (6 x n, rows linear then angular,
  base-aligned at the frame origin), rnea_tau, aba_ddq, mass_matrix, gravity_tau, nonlinear_effects,
  joint_names. Gravity (0, 0, -9.81); v, a, tau default to zeros.";

struct Args {
    urdf: String,
    frame: String,
    q: Vec<f64>,
    v: Option<Vec<f64>>,
    a: Option<Vec<f64>>,
    tau: Option<Vec<f64>>,
}

fn parse_list(flag: &str, s: &str) -> Result<Vec<f64>, String> {
    s.split(',')
        .map(|x| {
            let t = x.trim();
            t.parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| format!("{flag}: `{t}` is not a finite number"))
        })
        .collect()
}

fn parse_args(argv: &[String]) -> Result<Args, String> {
    let (mut urdf, mut frame, mut q, mut v, mut a, mut tau) = (None, None, None, None, None, None);
    let mut it = argv.iter();
    while let Some(flag) = it.next() {
        if flag == "-h" || flag == "--help" {
            return Err(String::new());
        }
        let val = it.next().ok_or_else(|| format!("{flag} needs a value"))?;
        match flag.as_str() {
            "--urdf" => urdf = Some(val.clone()),
            "--frame" => frame = Some(val.clone()),
            "--q" => q = Some(parse_list(flag, val)?),
            "--v" => v = Some(parse_list(flag, val)?),
            "--a" => a = Some(parse_list(flag, val)?),
            "--tau" => tau = Some(parse_list(flag, val)?),
            _ => return Err(format!("unknown argument `{flag}`")),
        }
    }
    Ok(Args {
        urdf: urdf.ok_or("missing --urdf")?,
        frame: frame.ok_or("missing --frame")?,
        q: q.ok_or("missing --q")?,
        v,
        a,
        tau,
    })
}

fn usage_error(msg: &str) -> ExitCode {
    if !msg.is_empty() {
        eprintln!("coop-model: {msg}");
    }
    eprintln!("{USAGE}");
    ExitCode::from(2)
}

fn main() -> ExitCode {
    let argv: Vec<String> = std::env::args().skip(1).collect();
    let args = match parse_args(&argv) {
        Ok(a) => a,
        Err(m) => return usage_error(&m),
    };
    let model = match Model::from_urdf_file(&args.urdf) {
        Ok(m) => m,
        Err(e) => {
            eprintln!("coop-model: {e}");
            return ExitCode::from(1);
        }
    };
    let n = model.nv();
    let Some(frame) = model.frame_id(&args.frame) else {
        return usage_error(&format!(
            "--frame: no link `{}` in {}",
            args.frame, args.urdf
        ));
    };
    let mut vecs = Vec::new();
    for (name, x) in [
        ("--q", Some(args.q)),
        ("--v", args.v),
        ("--a", args.a),
        ("--tau", args.tau),
    ] {
        let x = x.unwrap_or_else(|| vec![0.0; n]);
        if x.len() != n {
            return usage_error(&format!(
                "{name} has {} values, the model has {n} joints",
                x.len()
            ));
        }
        vecs.push(x);
    }
    let (q, v, a, tau) = (&vecs[0], &vecs[1], &vecs[2], &vecs[3]);
    let mut data = Data::new(&model);
    let mut jac = DMatrix::zeros(6, n);
    frame_jacobian(&model, &mut data, q, frame, &mut jac);
    let pose = frame_placement(&model, &data, frame);
    let r = pose.rotation.to_rotation_matrix();
    let rows = |m: &DMatrix<f64>| -> Vec<Vec<f64>> {
        (0..m.nrows())
            .map(|i| m.row(i).iter().copied().collect())
            .collect()
    };
    let rnea_tau: Vec<f64> = rnea(&model, &mut data, q, v, a).iter().copied().collect();
    let aba_ddq: Vec<f64> = aba(&model, &mut data, q, v, tau).iter().copied().collect();
    let mass = rows(crba(&model, &mut data, q));
    let gravity: Vec<f64> = gravity_torque(&model, &mut data, q)
        .iter()
        .copied()
        .collect();
    let nle: Vec<f64> = nonlinear_effects(&model, &mut data, q, v)
        .iter()
        .copied()
        .collect();
    let out = json!({
        "fk": {
            "translation": [pose.translation.x, pose.translation.y, pose.translation.z],
            "rotation": (0..3).map(|i| (0..3).map(|j| r[(i, j)]).collect::<Vec<f64>>()).collect::<Vec<_>>(),
        },
        "jacobian": rows(&jac),
        "rnea_tau": rnea_tau,
        "aba_ddq": aba_ddq,
        "mass_matrix": mass,
        "gravity_tau": gravity,
        "nonlinear_effects": nle,
        "joint_names": model.joint_names(),
    });
    println!("{out}");
    ExitCode::SUCCESS
}
