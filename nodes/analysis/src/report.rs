//! Markdown for one run and the combined `report.md` / `report.json` that put our numbers next
//! to the paper's (section IV-B). Every verdict is computed from the run JSON, none is written in.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use crate::errors::AnalysisError;
use crate::schema::*;

/// The paper's numbers (section IV-B).
pub mod paper {
    pub const SIGMA_F1: f64 = 2.16;
    pub const SIGMA_F4: f64 = 1.34;
    pub const PEAK_TIMES: [f64; 2] = [15.0, 36.0];
    pub const EE4_UPPER_X_DRIFT: f64 = 0.02;
}

fn f(v: f64, digits: usize) -> String {
    if v.is_finite() {
        format!("{v:.digits$}")
    } else {
        "n/a".into()
    }
}

fn v3(v: &[f64; 3], d: usize) -> String {
    format!("({}, {}, {})", f(v[0], d), f(v[1], d), f(v[2], d))
}

fn sign_word(v: f64) -> &'static str {
    if v > 0.0 {
        "+x"
    } else if v < 0.0 {
        "-x"
    } else {
        "0"
    }
}

/// Markdown section of one run.
pub fn run_markdown(r: &RunReport) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "## Run `{}`\n", r.run_name);
    let _ = writeln!(
        s,
        "Bag `{}`; t_s from {} ({} s); statistics over [{}, {}] s from t_s, {} steps at Ts = {} s; \
         moving average {} s ({} samples). {}.\n",
        r.source.bag,
        r.timing.t_start_source,
        f(r.timing.t_start_abs, 3),
        f(r.timing.window[0], 2),
        f(r.timing.window[1], 2),
        r.timing.steps,
        r.settings.ts,
        r.settings.moving_average_s,
        r.settings.moving_average_samples,
        if r.variant.biased {
            format!(
                "Biased grasp estimate: {} off by {} deg",
                r.variant.biased_arm.as_deref().unwrap_or("?"),
                f(r.variant.max_grasp_orientation_error_deg, 2)
            )
        } else {
            format!(
                "Grasp estimates match the true grasps (largest orientation error {} deg)",
                f(r.variant.max_grasp_orientation_error_deg, 2)
            )
        }
    );
    let _ = writeln!(s, "Internal force (24), object frame, smoothed:\n");
    let _ = writeln!(
        s,
        "| arm | mean f (N) | std f (N) | std of vector (N) | std of norm (N) | max norm (N) at t (s) | peaks t (s) [N] | mean f upper loop (N) | mean f lower loop (N) |"
    );
    let _ = writeln!(s, "| --- | --- | --- | --- | --- | --- | --- | --- | --- |");
    for a in &r.arms {
        let st = &a.internal_force;
        let pk: Vec<String> = a
            .peaks
            .iter()
            .map(|p| format!("{} [{}]", f(p.t, 2), f(p.value, 2)))
            .collect();
        let _ = writeln!(
            s,
            "| {} ({}) | {} | {} | {} | {} | {} at {} | {} | {} | {} |",
            a.arm_id,
            a.name,
            v3(&st.mean, 2),
            v3(&st.std, 2),
            f(st.std_vector, 3),
            f(st.std_norm, 3),
            f(st.max_norm, 2),
            f(st.t_max_norm, 2),
            if pk.is_empty() {
                "none".into()
            } else {
                pk.join(", ")
            },
            v3(&a.loops.upper, 2),
            v3(&a.loops.lower, 2),
        );
    }
    let _ = writeln!(
        s,
        "\nLargest |sum of internal forces| {} N (zero by (24)). Raw (unsmoothed) std of the vector: {}.\n",
        f(r.internal_force_sum_max, 9),
        r.arms
            .iter()
            .map(|a| format!("arm {} {} N", a.arm_id, f(a.internal_force_raw.std_vector, 3)))
            .collect::<Vec<_>>()
            .join(", ")
    );
    let _ = writeln!(
        s,
        "End-effector paths against the ideal path x*_i,d (world axes, m):\n"
    );
    let _ = writeln!(
        s,
        "| arm | grasp orientation error (deg) | drift (9) upper-loop mean | drift (9) lower-loop mean | drift (9) max | reference max | actual max | actual vs object max |"
    );
    let _ = writeln!(s, "| --- | --- | --- | --- | --- | --- | --- | --- |");
    let dv = |d: &Option<Deviation>| d.as_ref().map_or("n/a".to_string(), |d| f(d.max_norm, 4));
    for a in &r.arms {
        let e = &a.ee;
        let (u, l) = e
            .commanded_drift
            .as_ref()
            .map_or(("n/a".into(), "n/a".into()), |d| {
                (v3(&d.loops.upper, 4), v3(&d.loops.lower, 4))
            });
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} | {} | {} | {} |",
            a.arm_id,
            f(a.grasp.orientation_error_deg, 2),
            u,
            l,
            dv(&e.commanded_drift),
            dv(&e.reference),
            dv(&e.actual),
            dv(&e.actual_vs_object)
        );
    }
    if let Some(t) = &r.object_tracking {
        let _ = writeln!(
            s,
            "\nObject tracking (/object/pose vs /object/desired_pose): RMS {} m, max {} m at t = {} s, \
             largest orientation error {} deg ({} samples).",
            f(t.rms_m, 4),
            f(t.max_m, 4),
            f(t.t_max, 2),
            f(t.max_orientation_deg, 3),
            t.samples
        );
    }
    let _ = writeln!(
        s,
        "\nDesired path: extent x [{}, {}] m, y [{}, {}] m; x-velocity reversals at {} s; motion ends at {} s.\n",
        f(r.trajectory.extent[0], 3),
        f(r.trajectory.extent[1], 3),
        f(r.trajectory.extent[2], 3),
        f(r.trajectory.extent[3], 3),
        r.trajectory
            .x_reversals
            .iter()
            .map(|t| f(*t, 2))
            .collect::<Vec<_>>()
            .join(", "),
        f(r.trajectory.motion_end, 2)
    );
    if !r.platforms.is_empty() {
        let _ = writeln!(
            s,
            "| platform | path length (m) | displacement (m) | max speed (m/s) | max yaw rate (rad/s) | yaw range (deg) | x reversals (s) | EE centre in platform frame mean / std (m) |"
        );
        let _ = writeln!(s, "| --- | --- | --- | --- | --- | --- | --- | --- |");
        for p in &r.platforms {
            let c = match (p.ee_centre_mean, p.ee_centre_std) {
                (Some(m), Some(sd)) => format!(
                    "({}, {}) / ({}, {})",
                    f(m[0], 3),
                    f(m[1], 3),
                    f(sd[0], 4),
                    f(sd[1], 4)
                ),
                _ => "n/a".into(),
            };
            let _ = writeln!(
                s,
                "| {} | {} | {} | {} | {} | {} | {} | {} |",
                p.name,
                f(p.path_length_m, 3),
                f(p.displacement_m, 3),
                f(p.max_speed, 4),
                f(p.max_yaw_rate, 4),
                f(p.yaw_range_deg, 2),
                p.x_reversals
                    .iter()
                    .map(|t| f(*t, 2))
                    .collect::<Vec<_>>()
                    .join(", "),
                c
            );
        }
    }
    if let Some(c) = &r.completeness {
        s.push_str(&completeness_markdown(c, r.deployment.as_deref()));
    }
    if !r.figures.is_empty() {
        let _ = writeln!(s, "\nFigures:\n");
        for fig in r.figures.iter().filter(|x| x.ends_with(".png")) {
            let _ = writeln!(s, "![{fig}]({fig})");
        }
    }
    if !r.warnings.is_empty() {
        let _ = writeln!(s, "\nWarnings:\n");
        for w in &r.warnings {
            let _ = writeln!(s, "- {w}");
        }
    }
    s
}

/// The recording's completeness: one line, and per topic published / in the bag / missing.
pub fn completeness_markdown(c: &crate::Completeness, shape: Option<&str>) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "\nRecording ({}{}): {} of {} published messages in the bag, {} missing.\n",
        match c.recorder.as_str() {
            "container" => "the recorder as a component of the team's container, in memory",
            "dds" => "a recorder process over DDS, publishers counted by sequence number",
            other => other,
        },
        shape.map(|sh| format!("; {sh} shape")).unwrap_or_default(),
        c.in_bag,
        c.published,
        c.missing
    );
    let _ = writeln!(s, "| topic | type | published | in the bag | missing |");
    let _ = writeln!(s, "| --- | --- | --- | --- | --- |");
    for t in &c.topics {
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} |",
            t.topic, t.type_name, t.published, t.in_bag, t.missing
        );
    }
    s
}

fn arm_by_id(r: &RunReport, id: u32, fallback_last: bool) -> Option<&ArmReport> {
    r.arms.iter().find(|a| a.arm_id == id).or_else(|| {
        if fallback_last {
            r.arms.last()
        } else {
            r.arms.first()
        }
    })
}

/// The paper's claims next to our numbers for one run.
pub fn comparisons(r: &RunReport) -> Vec<Comparison> {
    let mut out = Vec::new();
    let name = &r.run_name;
    let a1 = arm_by_id(r, 1, false);
    let a4 = r
        .variant
        .biased_arm
        .as_ref()
        .and_then(|b| r.arms.iter().find(|a| &a.name == b))
        .or_else(|| arm_by_id(r, 4, true));
    if !r.variant.biased {
        for (id, arm, paper_v) in [
            ("sigma_f1", a1, paper::SIGMA_F1),
            ("sigma_f4", a4, paper::SIGMA_F4),
        ] {
            let Some(a) = arm else { continue };
            let ours = a.internal_force.std_vector;
            out.push(Comparison {
                id: id.into(),
                run_name: name.clone(),
                quantity: format!("std of the smoothed internal force of arm {}", a.arm_id),
                paper: format!("{paper_v} N"),
                ours: format!(
                    "{} N (std of the norm {} N)",
                    f(ours, 3),
                    f(a.internal_force.std_norm, 3)
                ),
                ours_value: Some(ours),
                paper_value: Some(paper_v),
                agrees: None,
                sentence: format!(
                    "Our sigma(f{}) = {} N is {} times the paper's {} N{}.",
                    a.arm_id,
                    f(ours, 3),
                    f(ours / paper_v, 2),
                    paper_v,
                    if ours < paper_v {
                        ", smaller than on the real robots"
                    } else {
                        ", larger than on the real robots"
                    }
                ),
            });
        }
        // peaks near the reversal points
        let mut ours_peaks: Vec<(u32, f64, f64)> = Vec::new();
        for a in [a1, a4].into_iter().flatten() {
            for p in &a.peaks {
                ours_peaks.push((a.arm_id, p.t, p.value));
            }
        }
        let mut reversals: Vec<f64> = r.trajectory.x_reversals.clone();
        for p in &r.platforms {
            reversals.extend(p.x_reversals.iter().copied());
        }
        let mut parts = Vec::new();
        let mut all_near = !ours_peaks.is_empty();
        for tp in paper::PEAK_TIMES {
            let best = ours_peaks
                .iter()
                .min_by(|a, b| (a.1 - tp).abs().total_cmp(&(b.1 - tp).abs()));
            match best {
                Some((arm, t, v)) => {
                    let rev = reversals
                        .iter()
                        .min_by(|a, b| (*a - t).abs().total_cmp(&(*b - t).abs()));
                    let near = (t - tp).abs() <= 2.0;
                    all_near &= near;
                    parts.push(format!(
                        "the paper's {tp} s peak is {} s from our nearest (arm {arm}, t = {} s, {} N{})",
                        f((t - tp).abs(), 2),
                        f(*t, 2),
                        f(*v, 2),
                        rev.map_or(String::new(), |r| format!(
                            ", {} s from a velocity reversal at {} s",
                            f((r - t).abs(), 2),
                            f(*r, 2)
                        ))
                    ));
                }
                None => {
                    all_near = false;
                    parts.push(format!(
                        "no peak of ours above the threshold for the paper's {tp} s"
                    ));
                }
            }
        }
        out.push(Comparison {
            id: "peak_times".into(),
            run_name: name.clone(),
            quantity: "times of internal force peaks (arms 1, 4)".into(),
            paper: "15 s and 36 s (wheels turning at the reversal points)".into(),
            ours: if ours_peaks.is_empty() {
                "none".into()
            } else {
                ours_peaks
                    .iter()
                    .map(|(a, t, _)| format!("arm {a}: {} s", f(*t, 2)))
                    .collect::<Vec<_>>()
                    .join(", ")
            },
            ours_value: None,
            paper_value: None,
            agrees: Some(all_near),
            sentence: format!("{}.", parts.join("; ")),
        });
        if let Some(a) = a4 {
            let m = a.internal_force.mean;
            let mn = (m[0] * m[0] + m[1] * m[1] + m[2] * m[2]).sqrt();
            let sd = a.internal_force.std_vector;
            let others: Vec<f64> = r
                .arms
                .iter()
                .filter(|x| x.name != a.name)
                .map(|x| {
                    let m = x.internal_force.mean;
                    (m[0] * m[0] + m[1] * m[1] + m[2] * m[2]).sqrt()
                })
                .collect();
            let om = others.iter().copied().fold(0.0, f64::max);
            let has = mn > sd && mn > om;
            out.push(Comparison {
                id: "offset_f4".into(),
                run_name: name.clone(),
                quantity: format!("offset (mean) of the internal force of arm {}", a.arm_id),
                paper: "a distinct offset on f4 (gripper jaw tension)".into(),
                ours: format!("norm of the mean {} N, std {} N, largest other norm of the mean {} N", f(mn, 3), f(sd, 3), f(om, 3)),
                ours_value: Some(mn),
                paper_value: None,
                agrees: Some(has),
                sentence: if has {
                    format!(
                        "Arm {} shows an offset: its mean {} N exceeds both its spread {} N and every other arm's mean ({} N at most).",
                        a.arm_id, f(mn, 3), f(sd, 3), f(om, 3)
                    )
                } else {
                    format!(
                        "Arm {} shows no distinct offset: norm of the mean {} N against a spread of {} N and other arms' means up to {} N.",
                        a.arm_id, f(mn, 3), f(sd, 3), f(om, 3)
                    )
                },
            });
        }
    } else if let Some(a) = a4 {
        if let Some(d) = &a.ee.commanded_drift {
            let u = d.loops.upper[0];
            let ok = u > 0.5 * paper::EE4_UPPER_X_DRIFT && u < 2.0 * paper::EE4_UPPER_X_DRIFT;
            out.push(Comparison {
                id: "ee4_upper_x_drift".into(),
                run_name: name.clone(),
                quantity: format!("mean x drift (9) of the commanded path of arm {} on the upper loop", a.arm_id),
                paper: "about 2 cm too far in x".into(),
                ours: format!("{} m (lower loop {} m, largest drift {} m)", f(u, 4), f(d.loops.lower[0], 4), f(d.max_norm, 4)),
                ours_value: Some(u),
                paper_value: Some(paper::EE4_UPPER_X_DRIFT),
                agrees: Some(ok),
                sentence: format!(
                    "On the upper loop the commanded end effector {} runs on average {} cm {} in x, {} the paper's about 2 cm.",
                    a.arm_id,
                    f(u.abs() * 100.0, 2),
                    if u >= 0.0 { "too far" } else { "short" },
                    if ok { "matching" } else { "unlike" }
                ),
            });
        }
        let (u, l) = (a.loops.upper[0], a.loops.lower[0]);
        for (id, loop_name, v, want) in [
            ("f4_x_sign_upper", "upper", u, -1.0),
            ("f4_x_sign_lower", "lower", l, 1.0),
        ] {
            let ok = v * want > 0.0;
            out.push(Comparison {
                id: id.into(),
                run_name: name.clone(),
                quantity: format!("sign of the mean internal x-force of arm {} on the {loop_name} loop", a.arm_id),
                paper: if want < 0.0 { "-x".into() } else { "+x".into() },
                ours: format!("{} N ({})", f(v, 3), sign_word(v)),
                ours_value: Some(v),
                paper_value: None,
                agrees: Some(ok),
                sentence: format!(
                    "On the {loop_name} loop the internal force of arm {} pushes {} on average ({} N), {} the paper's {}.",
                    a.arm_id,
                    sign_word(v),
                    f(v, 3),
                    if ok { "as in" } else { "against" },
                    if want < 0.0 { "-x" } else { "+x" }
                ),
            });
        }
        let mut opp = Vec::new();
        let mut all = true;
        for o in r.arms.iter().filter(|x| x.name != a.name) {
            let ou = o.loops.upper[0];
            let ol = o.loops.lower[0];
            let ok = ou * u < 0.0 && ol * l < 0.0;
            all &= ok;
            opp.push(format!(
                "arm {} {} N upper / {} N lower{}",
                o.arm_id,
                f(ou, 3),
                f(ol, 3),
                if ok {
                    ""
                } else {
                    " (not opposite on both loops)"
                }
            ));
        }
        let others_sum_u: f64 = r
            .arms
            .iter()
            .filter(|x| x.name != a.name)
            .map(|x| x.loops.upper[0])
            .sum();
        out.push(Comparison {
            id: "others_opposite".into(),
            run_name: name.clone(),
            quantity: "mean internal x-force of the other arms per loop".into(),
            paper: "arms 1-3 share the stress with converse signs".into(),
            ours: opp.join(", "),
            ours_value: Some(others_sum_u),
            paper_value: None,
            agrees: Some(all),
            sentence: format!(
                "The other arms {} opposite to arm {} on both loops; their upper-loop x-forces add up to {} N against arm {}'s {} N.",
                if all { "all push" } else { "do not all push" },
                a.arm_id,
                f(others_sum_u, 3),
                a.arm_id,
                f(u, 3)
            ),
        });
    }
    out
}

/// Reads every run JSON (schema run/v2) in a folder, or a JSON file given directly.
pub fn read_runs(path: &Path) -> Result<Vec<(PathBuf, RunReport)>, AnalysisError> {
    let mut files = Vec::new();
    if path.is_file() {
        files.push(path.to_path_buf());
    } else {
        let rd = std::fs::read_dir(path).map_err(|e| AnalysisError::io(path, "read folder", e))?;
        for e in rd.flatten() {
            let p = e.path();
            if p.extension().and_then(|s| s.to_str()) == Some("json")
                && p.file_name().and_then(|s| s.to_str()) != Some("report.json")
            {
                files.push(p);
            }
        }
        files.sort();
    }
    let mut out = Vec::new();
    for p in files {
        let text = std::fs::read_to_string(&p).map_err(|e| AnalysisError::io(&p, "read", e))?;
        let v: serde_json::Value =
            serde_json::from_str(&text).map_err(|e| AnalysisError::Json {
                path: p.clone(),
                source: e,
            })?;
        if v.get("schema").and_then(|s| s.as_str()) != Some(RUN_SCHEMA) {
            continue;
        }
        let r: RunReport = serde_json::from_value(v).map_err(|e| AnalysisError::Json {
            path: p.clone(),
            source: e,
        })?;
        out.push((p, r));
    }
    if out.is_empty() {
        return Err(AnalysisError::NotABag {
            path: path.into(),
            reason: format!("no run JSON with schema {RUN_SCHEMA} (run coop-analyze --bag first)"),
        });
    }
    Ok(out)
}

/// Combined report of several runs.
pub fn combine(runs: &[(PathBuf, RunReport)]) -> (Report, String) {
    let mut comps = Vec::new();
    for (_, r) in runs {
        comps.extend(comparisons(r));
    }
    let report = Report {
        schema: REPORT_SCHEMA.into(),
        runs: runs
            .iter()
            .map(|(p, r)| ReportRun {
                run_name: r.run_name.clone(),
                dir: p
                    .parent()
                    .map(|d| d.display().to_string())
                    .unwrap_or_default(),
                biased: r.variant.biased,
                json: p.display().to_string(),
            })
            .collect(),
        comparisons: comps.clone(),
    };
    let mut md = String::new();
    let _ = writeln!(
        md,
        "# Paper experiment (section IV): our runs against the paper\n"
    );
    let _ = writeln!(
        md,
        "Generated by `coop-analyze report` from {} run(s). Forces are the internal wrench (24) with the no-squeeze inverse (25) in the object frame, smoothed by a 300 ms moving average; sigma is the standard deviation of the smoothed force vector over the trajectory.\n",
        runs.len()
    );
    let _ = writeln!(md, "| run | claim | paper | ours | agrees | why |");
    let _ = writeln!(md, "| --- | --- | --- | --- | --- | --- |");
    let esc = |s: &str| s.replace('|', "\\|");
    for c in &comps {
        let _ = writeln!(
            md,
            "| {} | {} | {} | {} | {} | {} |",
            esc(&c.run_name),
            esc(&c.quantity),
            esc(&c.paper),
            esc(&c.ours),
            match c.agrees {
                Some(true) => "yes",
                Some(false) => "no",
                None => "-",
            },
            esc(&c.sentence)
        );
    }
    let _ = writeln!(md);
    for (p, r) in runs {
        let mut sec = run_markdown(r);
        // figure links relative to the report: prefix with the run's folder name
        if let Some(dir) = p
            .parent()
            .and_then(|d| d.file_name())
            .and_then(|s| s.to_str())
        {
            sec = sec.replace("](", &format!("]({dir}/"));
        }
        md.push_str(&sec);
        md.push('\n');
    }
    (report, md)
}
