//! `coop-analyze --world-file --world-seed --world-ideal` on the synthetic bag: the true grasps are
//! coop_world's (`WorldConfig::true_grasp` of the reseeded, partly ideal world), the seed and the
//! ideal parts are recorded in the run JSON, and the report reads the older JSON without them.

use std::path::{Path, PathBuf};
use std::process::Command;

use coop_world::imperfection::Imperfection;
use coop_world::WorldConfig;

use crate::synthetic::{params_file, write_bag};

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!(
        "coop_analysis_world_opts_{name}_{}",
        std::process::id()
    ));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn hardware_world() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../params/world_paper_hardware.yaml")
}

fn analyse(dir: &Path, name: &str, extra: &[&str]) -> std::process::Output {
    let out = dir.join(name);
    Command::new(env!("CARGO_BIN_EXE_coop-analyze"))
        .args(["--bag", dir.join("bag").to_str().unwrap()])
        .args(["--params", params_file(dir, false).to_str().unwrap()])
        .args([
            "--run-name",
            name,
            "--out",
            out.to_str().unwrap(),
            "--no-plots",
        ])
        .args(extra)
        .output()
        .unwrap()
}

#[test]
fn world_seed_and_ideal_give_coop_worlds_true_grasps_and_are_recorded() {
    let dir = scratch("seed");
    write_bag(&dir.join("bag"));
    let world = hardware_world();
    let w = world.to_str().unwrap();
    let res = analyse(
        &dir,
        "seed7",
        &[
            "--world-file",
            w,
            "--world-seed",
            "7",
            "--world-ideal",
            "jr3,wheels",
        ],
    );
    assert!(
        res.status.success(),
        "{}",
        String::from_utf8_lossy(&res.stderr)
    );
    let text = std::fs::read_to_string(dir.join("seed7/seed7.json")).unwrap();
    let json: serde_json::Value = serde_json::from_str(&text).unwrap();
    assert_eq!(json["schema"], "coop_analysis/run/v5");
    assert_eq!(json["profile"], "hardware");
    assert_eq!(json["source"]["world_seed"], 7);
    assert_eq!(
        json["source"]["world_ideal"],
        serde_json::json!(["jr3", "wheels"])
    );
    // the true grasps: coop_world's, seated with seed 7 (jr3 and wheels do not move a grasp)
    let file = WorldConfig::from_yaml_file(&world).unwrap();
    let mut cfg = file.clone();
    cfg.seed = 7;
    cfg.make_ideal(Imperfection::Jr3);
    cfg.make_ideal(Imperfection::Wheels);
    for a in json["arms"].as_array().unwrap() {
        let name = a["name"].as_str().unwrap();
        let i = cfg.arms.iter().position(|x| x.name == name).unwrap();
        let want = cfg.true_grasp(i);
        let got: Vec<f64> = a["grasp"]["true_rho"]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect();
        assert_eq!(got, want.rho, "{name}");
        let eta: Vec<f64> = a["grasp"]["true_eta_wxyz"]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect();
        let dot: f64 = eta.iter().zip(want.eta).map(|(a, b)| a * b).sum();
        assert!(
            (dot.abs() - 1.0).abs() < 1e-9,
            "{name}: {eta:?} vs {:?}",
            want.eta
        );
        // a seated grasp differs from the file's (the measured one) and from seed 1's
        assert_ne!(want.rho, file.arms[i].grasp.rho, "{name}");
        assert_ne!(want.rho, file.true_grasp(i).rho, "{name}");
        // the seating alone does not make the run biased
        assert!(
            a["grasp"]["orientation_error_deg"].as_f64().unwrap() < 2.5,
            "{name}"
        );
    }
    assert_eq!(json["variant"]["biased"], false);

    // without --world-seed (or with -1): the file's seed, recorded
    let res = analyse(
        &dir,
        "seed_file",
        &["--world-file", w, "--world-seed", "-1"],
    );
    assert!(
        res.status.success(),
        "{}",
        String::from_utf8_lossy(&res.stderr)
    );
    let j: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(dir.join("seed_file/seed_file.json")).unwrap(),
    )
    .unwrap();
    assert_eq!(j["source"]["world_seed"], file.seed);
    assert_eq!(j["source"]["world_ideal"], serde_json::json!([]));
    let rho1 = &j["arms"][0]["grasp"]["true_rho"];
    let want1 = file.true_grasp(0).rho;
    assert_eq!(rho1, &serde_json::json!(want1));

    // the report reads run/v3 JSON without the new fields (seed and ideal parts unknown)
    let mut old = j.clone();
    old["schema"] = "coop_analysis/run/v3".into();
    let src = old["source"].as_object_mut().unwrap();
    src.remove("world_seed");
    src.remove("world_ideal");
    let old_dir = dir.join("old");
    std::fs::create_dir_all(&old_dir).unwrap();
    std::fs::write(old_dir.join("old.json"), old.to_string()).unwrap();
    let (_, _, rep) =
        coop_analysis::report_to_dir(&[old_dir.clone(), dir.join("seed7")], &dir.join("rep"))
            .unwrap();
    assert_eq!(rep.runs.len(), 2);
    let md = std::fs::read_to_string(dir.join("rep/report.md")).unwrap();
    assert!(md.contains("## Hardware profile over seeds"), "{md}");
    assert!(md.contains("## Sensitivity\n\nSkipped: "), "{md}");
}

#[test]
fn bad_world_options_and_world_files_are_clear_errors() {
    let dir = scratch("bad");
    let run = |args: &[&str]| {
        Command::new(env!("CARGO_BIN_EXE_coop-analyze"))
            .args(["--bag", "/nonexistent/bag", "--out", "/nonexistent/out"])
            .args(args)
            .output()
            .unwrap()
    };
    let res = run(&["--world-ideal", "wheels,tyres"]);
    assert_eq!(res.status.code(), Some(2));
    let err = String::from_utf8_lossy(&res.stderr);
    assert!(
        err.contains("--world-ideal") && err.contains("wheels, jr3, seating"),
        "{err}"
    );
    let res = run(&["--world-seed", "-2"]);
    assert_eq!(res.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&res.stderr).contains("--world-seed"));
    // a world file coop_world does not parse: non-zero, naming the file and the reason
    let bad = dir.join("world_broken_hardware.yaml");
    std::fs::write(&bad, "ts: 0.001\nobject: {mass: 3.2}\n").unwrap();
    let params = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../params/paper_unbiased.yaml");
    let res = run(&[
        "--params",
        params.to_str().unwrap(),
        "--world-file",
        bad.to_str().unwrap(),
    ]);
    assert_eq!(res.status.code(), Some(2));
    let err = String::from_utf8_lossy(&res.stderr);
    assert!(
        err.contains(bad.to_str().unwrap()) && err.contains("missing field `inertia`"),
        "{err}"
    );
}
