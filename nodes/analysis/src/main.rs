//! `coop-analyze`: analysis of recorded runs (see `--help`).

use std::path::PathBuf;
use std::process::ExitCode;

use coop_analysis::params::WorldOptions;
use coop_analysis::{analyze_to_dir, report_to_dir, AnalysisConfig, AnalysisError, TeamParams};
use nalgebra::{Quaternion, UnitQuaternion, Vector3};

const HELP: &str = "\
coop-analyze: internal wrenches (24), tracking and end-effector drift (9) of a recorded run

USAGE:
  coop-analyze --bag BAG --params FILE [--params FILE ...] --out DIR [options]
  coop-analyze report --runs DIR1,DIR2[,...] --out DIR
  coop-analyze compare --nominal DIR --faulty DIR --out DIR

  BAG      a rosbag2 bag folder (metadata.yaml + .mcap) or a bare .mcap file
  FILE     ROS 2 parameter file(s) of the run (e.g. params/paper_biased.yaml; the arms' grasp.rho,
           grasp.eta, urdf/root_link/tip_link/sensor_link, the sim bridge's world.grasp_*) or a
           plain analysis file (arms: [{name, rho, eta, ...}])

OPTIONS (run):
  --run-name NAME          name of the run (files NAME.json, NAME.md, NAME_*.png/svg); default: bag folder name
  --rho ARM=X,Y,Z          grasp point estimate of ARM (object frame, m), overrides the files
  --eta ARM=W,X,Y,Z        grasp orientation estimate of ARM (w x y z)
  --ma-window S            moving-average window in seconds (default 0.3)
  --peak-threshold N       peak threshold in N (default: mean + 2 std of each arm's smoothed norm)
  --peak-separation S      minimum time between two peaks (default 2.0)
  --loop-deadband M        |y_d - y_d(t_s)| below this is neither loop (default 0.02)
  --window A,B             statistics window in seconds from the trajectory start (default: the motion)
  --true-grasp             use the true grasps (sim bridge world file) in (24)-(25) and for the
                           sensor -> object rotation instead of the controllers' estimates (the paper's)
  --world-file FILE        the sim bridge's world file the run used (true grasps), instead of the
                           params file's world_file (e.g. params/world_paper_hardware.yaml, what the
                           run got with -p world_file:=...); its name gives the run's profile:
                           `hardware` when it contains `hardware`, else `ideal`
  --world-seed S           the seed the run's sim bridge had (its world.seed; -1: the world
                           file's): the true grasps are seated with it; recorded in the JSON
  --world-ideal A,B        the world file's imperfections the run had switched back to ideal (the
                           sim bridge's world.ideal: wheels, jr3, seating, jaw); recorded in the JSON
  --no-plots               no figures (JSON, markdown and NAME_internal_force.csv only)
  --shape NAME             the deployment shape the run used (process, robot, team), for the report
  --record-summary FILE    the recorder's per-topic counts (its summary_file): the report says, per
                           topic, how many messages were published and how many are in the bag

REPORT: the analysed run folders (or run JSON files); writes report.md and report.json: the paper's
  claims against each run, a Profiles section (sigma(f1), sigma(f4) of each profile's unbiased run
  against the paper's) and, when the unbiased runs of both profiles are there,
  profiles_internal_force.png/.svg (|f_int| of arms 1 and 4, ideal vs hardware); a section
  \"Hardware profile over seeds\" (the hardware profile's unbiased runs per --world-seed: median
  and range of sigma(f1), sigma(f4) against the paper's) and a section \"Sensitivity\" (sigma per
  arm of the full hardware run and with each imperfection switched off, --world-ideal).

COMPARE: the analysed run folders (each with the run JSON this tool wrote, optionally the runtime's
  link_faults_<pid>.json and the sim bridge's sim_summary.json, also in a subfolder such as logs/);
  writes compare.md and compare.json: sigma and peaks of f_int per arm side by side, tracking,
  link-fault counts per topic, realtime on-time figures.

Exit codes: 0 ok, 2 bad arguments or input, 1 failure while writing.
";

fn parse_floats(arg: &str, s: &str, n: usize) -> Result<Vec<f64>, AnalysisError> {
    let v: Result<Vec<f64>, _> = s.split(',').map(|x| x.trim().parse::<f64>()).collect();
    let v = v.map_err(|e| AnalysisError::Args {
        arg: arg.into(),
        reason: format!("`{s}`: {e}"),
    })?;
    if v.len() != n {
        return Err(AnalysisError::Args {
            arg: arg.into(),
            reason: format!("`{s}`: expected {n} comma-separated numbers"),
        });
    }
    Ok(v)
}

fn run(args: Vec<String>) -> Result<(), (u8, AnalysisError)> {
    let bad = |e| (2u8, e);
    if args.iter().any(|a| a == "-h" || a == "--help") || args.is_empty() {
        print!("{HELP}");
        return Ok(());
    }
    if args.first().map(|s| s.as_str()) == Some("compare") {
        return compare_cmd(&args[1..]).map_err(bad);
    }
    let mut it = args.iter().peekable();
    let report_mode = args.first().map(|s| s.as_str()) == Some("report");
    if report_mode {
        it.next();
    }
    let mut bag = None;
    let mut params = Vec::new();
    let mut out = None;
    let mut runs = Vec::new();
    let mut cfg = AnalysisConfig::default();
    let mut name = None;
    let mut plots = true;
    let mut world_file = None;
    let mut world = WorldOptions::default();
    let mut rho_over = Vec::new();
    let mut eta_over = Vec::new();
    while let Some(a) = it.next() {
        let mut val = |what: &str| -> Result<String, (u8, AnalysisError)> {
            it.next().cloned().ok_or_else(|| {
                bad(AnalysisError::Args {
                    arg: a.clone(),
                    reason: format!("needs {what}"),
                })
            })
        };
        match a.as_str() {
            "--bag" => bag = Some(PathBuf::from(val("a bag folder or .mcap file")?)),
            "--params" => params.push(PathBuf::from(val("a YAML file")?)),
            "--out" => out = Some(PathBuf::from(val("an output folder")?)),
            "--runs" => runs.extend(
                val("comma-separated folders")?
                    .split(',')
                    .filter(|s| !s.is_empty())
                    .map(PathBuf::from),
            ),
            "--run-name" => name = Some(val("a name")?),
            "--rho" | "--eta" => {
                let v = val("ARM=values")?;
                let (arm, nums) = v.split_once('=').ok_or_else(|| {
                    bad(AnalysisError::Args {
                        arg: a.clone(),
                        reason: format!("`{v}`: expected ARM=values"),
                    })
                })?;
                if a == "--rho" {
                    let f = parse_floats(a, nums, 3).map_err(bad)?;
                    rho_over.push((arm.to_string(), Vector3::new(f[0], f[1], f[2])));
                } else {
                    let f = parse_floats(a, nums, 4).map_err(bad)?;
                    let q = Quaternion::new(f[0], f[1], f[2], f[3]);
                    if q.norm() < 1e-9 {
                        return Err(bad(AnalysisError::Args {
                            arg: a.clone(),
                            reason: "zero quaternion".into(),
                        }));
                    }
                    eta_over.push((arm.to_string(), UnitQuaternion::from_quaternion(q)));
                }
            }
            "--ma-window" => {
                cfg.moving_average_s = parse_floats(a, &val("seconds")?, 1).map_err(bad)?[0]
            }
            "--peak-threshold" => {
                cfg.peak_threshold = Some(parse_floats(a, &val("newtons")?, 1).map_err(bad)?[0])
            }
            "--peak-separation" => {
                cfg.peak_min_separation_s = parse_floats(a, &val("seconds")?, 1).map_err(bad)?[0]
            }
            "--loop-deadband" => {
                cfg.loop_deadband_m = parse_floats(a, &val("metres")?, 1).map_err(bad)?[0]
            }
            "--window" => {
                let w = parse_floats(a, &val("A,B")?, 2).map_err(bad)?;
                cfg.window = Some((w[0], w[1]));
            }
            "--no-plots" => plots = false,
            "--world-file" => world_file = Some(PathBuf::from(val("a world file")?)),
            "--world-seed" => {
                let v = val("a seed (-1: the world file's)")?;
                let s: i64 = v.trim().parse().map_err(|e| {
                    bad(AnalysisError::Args {
                        arg: a.clone(),
                        reason: format!("`{v}`: {e}"),
                    })
                })?;
                world.seed = match s {
                    -1 => None,
                    s if s >= 0 => Some(s as u64),
                    _ => {
                        return Err(bad(AnalysisError::Args {
                            arg: a.clone(),
                            reason: format!("`{v}`: a seed is >= 0 (or -1: the world file's)"),
                        }))
                    }
                };
            }
            "--world-ideal" => {
                let v = val("imperfections (wheels, jr3, seating, jaw)")?;
                world.ideal.clear();
                for n in v.split(',').map(str::trim).filter(|n| !n.is_empty()) {
                    let part = coop_world::imperfection::Imperfection::parse(n).map_err(|r| {
                        bad(AnalysisError::Args {
                            arg: a.clone(),
                            reason: r,
                        })
                    })?;
                    if !world.ideal.contains(&part) {
                        world.ideal.push(part);
                    }
                }
            }
            "--true-grasp" => cfg.use_true_grasp = true,
            "--shape" => cfg.deployment = Some(val("process, robot or team")?),
            "--record-summary" => {
                cfg.record_summary = Some(PathBuf::from(val("the recorder's summary_file")?))
            }
            other => {
                return Err(bad(AnalysisError::Args {
                    arg: other.into(),
                    reason: "unknown option (see --help)".into(),
                }))
            }
        }
    }
    let out = out.ok_or_else(|| {
        bad(AnalysisError::Args {
            arg: "--out".into(),
            reason: "missing".into(),
        })
    })?;
    if report_mode {
        if runs.is_empty() {
            return Err(bad(AnalysisError::Args {
                arg: "--runs".into(),
                reason: "missing".into(),
            }));
        }
        let (md, json, rep) = report_to_dir(&runs, &out).map_err(bad)?;
        println!(
            "coop-analyze: {} comparison(s) of {} run(s): {}, {}",
            rep.comparisons.len(),
            rep.runs.len(),
            md.display(),
            json.display()
        );
        return Ok(());
    }
    let bag = bag.ok_or_else(|| {
        bad(AnalysisError::Args {
            arg: "--bag".into(),
            reason: "missing".into(),
        })
    })?;
    if cfg.moving_average_s <= 0.0 || cfg.peak_min_separation_s < 0.0 || cfg.loop_deadband_m < 0.0 {
        return Err(bad(AnalysisError::Args {
            arg: "--ma-window/--peak-separation/--loop-deadband".into(),
            reason: "must be positive".into(),
        }));
    }
    let mut tp = TeamParams::from_files_with_world_options(&params, world_file.as_deref(), &world)
        .map_err(bad)?;
    let mut names: Vec<String> = rho_over.iter().map(|x| x.0.clone()).collect();
    names.extend(eta_over.iter().map(|x| x.0.clone()));
    names.dedup();
    for n in names {
        let r = rho_over.iter().rev().find(|x| x.0 == n).map(|x| x.1);
        let e = eta_over.iter().rev().find(|x| x.0 == n).map(|x| x.1);
        tp.set_estimate(&n, r, e).map_err(bad)?;
    }
    tp.resolve_offsets_from_urdf().map_err(bad)?;
    cfg.run_name = name.unwrap_or_else(|| {
        bag.file_stem()
            .and_then(|s| s.to_str())
            .unwrap_or("run")
            .to_string()
    });
    let o = analyze_to_dir(&bag, &tp, &cfg, &out, plots).map_err(|e| match e {
        AnalysisError::Io { .. } | AnalysisError::Plot { .. } => (1, e),
        other => (2, other),
    })?;
    for w in &o.report.warnings {
        eprintln!("coop-analyze: warning: {w}");
    }
    println!(
        "coop-analyze: run `{}` ({} profile): {} steps, {} arms -> {}, {}, {} figure files",
        o.report.run_name,
        o.report.profile,
        o.report.timing.steps,
        o.report.arms.len(),
        o.json.display(),
        o.markdown.display(),
        o.figures.len()
    );
    for a in &o.report.arms {
        println!(
            "  arm {} ({}): sigma(f_int) = {:.3} N, mean = ({:.3}, {:.3}, {:.3}) N, peaks at {:?} s",
            a.arm_id,
            a.name,
            a.internal_force.std_vector,
            a.internal_force.mean[0],
            a.internal_force.mean[1],
            a.internal_force.mean[2],
            a.peaks.iter().map(|p| (p.t * 100.0).round() / 100.0).collect::<Vec<_>>()
        );
    }
    Ok(())
}

fn compare_cmd(args: &[String]) -> Result<(), AnalysisError> {
    let (mut nominal, mut faulty, mut out) = (None, None, None);
    let mut it = args.iter();
    while let Some(a) = it.next() {
        let slot = match a.as_str() {
            "--nominal" => &mut nominal,
            "--faulty" => &mut faulty,
            "--out" => &mut out,
            other => {
                return Err(AnalysisError::Args {
                    arg: other.into(),
                    reason: "unknown option of compare (--nominal, --faulty, --out)".into(),
                })
            }
        };
        *slot = Some(PathBuf::from(it.next().ok_or_else(|| {
            AnalysisError::Args {
                arg: a.clone(),
                reason: "needs a folder".into(),
            }
        })?));
    }
    let need = |v: Option<PathBuf>, name: &str| {
        v.ok_or_else(|| AnalysisError::Args {
            arg: name.into(),
            reason: "missing".into(),
        })
    };
    let (nominal, faulty, out) = (
        need(nominal, "--nominal")?,
        need(faulty, "--faulty")?,
        need(out, "--out")?,
    );
    let (md, json, c) = coop_analysis::compare::compare_to_dir(&nominal, &faulty, &out)?;
    println!(
        "coop-analyze: `{}` vs `{}`: {}, {}",
        c.faulty.run_name,
        c.nominal.run_name,
        md.display(),
        json.display()
    );
    for a in &c.arms {
        println!(
            "  {}: sigma(f_int) {:.3} -> {:.3} N, peak {:.3} -> {:.3} N",
            a.name, a.nominal.sigma, a.faulty.sigma, a.nominal.peak, a.faulty.peak
        );
    }
    Ok(())
}

fn main() -> ExitCode {
    match run(std::env::args().skip(1).collect()) {
        Ok(()) => ExitCode::SUCCESS,
        Err((code, e)) => {
            eprintln!("coop-analyze: {e}");
            ExitCode::from(code)
        }
    }
}
