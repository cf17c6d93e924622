//! `coop-scenario`: the issue 9 scenario numbers.
//!
//!   coop-scenario summarize --bag DIR --scenario NAME --variant off|on --world WORLD.yaml --out RUN.json
//!   coop-scenario report --runs A.json,B.json,... --out DIR      (report.md + report.json)
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use coop_scenarios::{
    markdown, read_object_trace, report_lines, summarize, true_grasps, Run, ScenarioError, Summary,
};

fn arg(args: &[String], name: &str) -> Result<String, ScenarioError> {
    args.iter()
        .position(|a| a == name)
        .and_then(|i| args.get(i + 1).cloned())
        .ok_or_else(|| ScenarioError::Usage(format!("missing {name} VALUE (see --help)")))
}

fn write(path: &Path, text: &str) -> Result<(), ScenarioError> {
    std::fs::write(path, text).map_err(|e| ScenarioError::File {
        path: path.into(),
        reason: e.to_string(),
    })
}

fn run(args: &[String]) -> Result<(), ScenarioError> {
    match args.first().map(String::as_str) {
        Some("summarize") => {
            let bag = PathBuf::from(arg(args, "--bag")?);
            let scenario = arg(args, "--scenario")?;
            let variant = arg(args, "--variant")?;
            let world = arg(args, "--world")?;
            let truth = true_grasps(Path::new(&world))?;
            let out = PathBuf::from(arg(args, "--out")?);
            let mut r = Run::read(&bag)?;
            // the sim's own complete trace for the push windows (the best-effort bag can have gaps)
            if let Some(i) = args.iter().position(|a| a == "--trace") {
                let p = PathBuf::from(args.get(i + 1).ok_or_else(|| ScenarioError::Usage("missing --trace FILE".into()))?);
                r.object_trace = read_object_trace(&p)?;
            }
            let windows = (scenario == "push" || scenario == "impedance").then_some([(0.8, 1.1), (2.0, 3.4), (5.0, 6.7)]);
            let mut s = summarize(&r, &scenario, &variant, &truth, windows);
            s.world = world;
            write(&out, &serde_json::to_string_pretty(&s).expect("serialisable"))?;
            eprintln!("coop-scenario: {scenario}/{variant}: peak |f_int| {:.3} N, path error max {:.4} m -> {}", s.peak_internal_force, s.path_error_max, out.display());
            Ok(())
        }
        Some("report") => {
            let runs = arg(args, "--runs")?;
            let out = PathBuf::from(arg(args, "--out")?);
            let mut all: Vec<Summary> = vec![];
            for f in runs.split(',').filter(|s| !s.is_empty()) {
                let p = Path::new(f);
                let t = std::fs::read_to_string(p).map_err(|e| ScenarioError::File { path: p.into(), reason: e.to_string() })?;
                all.push(serde_json::from_str(&t).map_err(|e| ScenarioError::File { path: p.into(), reason: e.to_string() })?);
            }
            let mut names: Vec<String> = all.iter().map(|s| s.scenario.clone()).collect();
            names.dedup();
            let mut lines = vec![];
            std::fs::create_dir_all(&out).map_err(|e| ScenarioError::File { path: out.clone(), reason: e.to_string() })?;
            let mut figs = String::from("\n## Figures\n\n");
            for n in &names {
                let off = all.iter().find(|s| &s.scenario == n && s.variant == "off");
                let on = all.iter().find(|s| &s.scenario == n && s.variant == "on");
                lines.extend(report_lines(off, on));
                coop_scenarios::figures::scenario_figure(&out.join(n), n, off, on)?;
                figs.push_str(&format!("- {n}: [{n}/figures.png]({n}/figures.png) ([SVG]({n}/figures.svg))\n"));
            }
            let mut worlds: Vec<&str> = all.iter().map(|s| s.world.as_str()).filter(|w| !w.is_empty()).collect();
            worlds.sort();
            worlds.dedup();
            let md = format!("# Issue 9 scenarios\n\nEach scenario through the real node suite, without (off) and with (on) the options; internal forces smoothed by 300 ms. Worlds: {}.\n\n{}{figs}", worlds.join(", "), markdown(&lines));
            write(&out.join("report.md"), &md)?;
            let j = serde_json::json!({ "lines": lines, "runs": all });
            write(&out.join("report.json"), &serde_json::to_string_pretty(&j).expect("serialisable"))?;
            print!("{md}");
            Ok(())
        }
        _ => Err(ScenarioError::Usage("usage: coop-scenario summarize --bag DIR --scenario NAME --variant off|on --world WORLD.yaml --out RUN.json | coop-scenario report --runs A.json,B.json --out DIR".into())),
    }
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if args.iter().any(|a| a == "-h" || a == "--help") {
        println!(
            "{}",
            include_str!("main.rs")
                .lines()
                .skip(1)
                .take(4)
                .map(|l| l.trim_start_matches("//!"))
                .collect::<Vec<_>>()
                .join("\n")
        );
        return ExitCode::SUCCESS;
    }
    match run(&args) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e @ ScenarioError::Usage(_)) => {
            eprintln!("coop-scenario: {e}");
            ExitCode::from(2)
        }
        Err(e) => {
            eprintln!("coop-scenario: {e}");
            ExitCode::from(1)
        }
    }
}
