//! The report's sweeps of the hardware profile (launch_scripts/paper_experiment.sh `--seeds`,
//! `--sensitivity`): its unbiased run over world seeds ("Hardware profile over seeds": sigma(f1),
//! sigma(f4) per seed, their median and range against the paper's and a factor-2 band, the force
//! peaks of the median run) and with one imperfection at a time switched back to ideal
//! ("Sensitivity": sigma per arm against the full run). A run's seed and imperfections come from
//! its JSON (`source.world_seed`, `source.world_ideal`, what `coop-analyze --world-seed` /
//! `--world-ideal` recorded).

use std::fmt::Write as _;
use std::path::PathBuf;

use crate::report::{arms_1_and_4, fmt_num as f, paper};
use crate::schema::*;

/// A peak counts as the paper's when it is at most this far from the paper's time (s).
pub const PEAK_TOLERANCE_S: f64 = 1.5;
/// The target band of sigma: within this factor of the paper's.
pub const BAND_FACTOR: f64 = 2.0;

/// The imperfections of the sensitivity table, in its column order (coop_world's names).
pub fn imperfections() -> Vec<&'static str> {
    coop_world::imperfection::Imperfection::ALL
        .iter()
        .map(|i| i.name())
        .collect()
}

/// The seed of a run: its recorded `source.world_seed`, else the `_seed<S>` at the end of its name
/// (JSON written before the seed was recorded).
pub fn seed_of(r: &RunReport) -> Option<u64> {
    r.source.world_seed.or_else(|| {
        r.run_name
            .rsplit_once("_seed")
            .and_then(|(_, s)| s.parse().ok())
    })
}

/// The hardware profile's unbiased runs with every imperfection on, in seed order (a run without
/// a seed last).
fn full_hardware_runs(runs: &[(PathBuf, RunReport)]) -> Vec<&RunReport> {
    let mut v: Vec<&RunReport> = runs
        .iter()
        .map(|(_, r)| r)
        .filter(|r| {
            r.profile == PROFILE_HARDWARE && !r.variant.biased && r.source.world_ideal.is_empty()
        })
        .collect();
    v.sort_by_key(|r| (seed_of(r).is_none(), seed_of(r)));
    v
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(|a, b| a.total_cmp(b));
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

/// The section "Hardware profile over seeds", or why it is skipped.
pub fn seeds_summary(runs: &[(PathBuf, RunReport)]) -> Result<SeedsSummary, String> {
    let full = full_hardware_runs(runs);
    if full.is_empty() {
        return Err("the report has no unbiased run of the hardware profile".into());
    }
    if full.len() < 2 {
        return Err(format!(
            "the report has one seed of the hardware profile's unbiased run only (`{}`); the seed \
             runs (`unbiased_hardware_seedS`, paper_experiment.sh --seeds N) are missing",
            full[0].run_name
        ));
    }
    let rows: Vec<SeedRow> = full
        .iter()
        .map(|r| {
            let (a1, a4) = arms_1_and_4(r);
            SeedRow {
                run_name: r.run_name.clone(),
                seed: seed_of(r),
                sigma_f1: a1.map(|a| a.internal_force.std_vector),
                sigma_f4: a4.map(|a| a.internal_force.std_vector),
            }
        })
        .collect();
    let mut spread = Vec::new();
    for (arm_id, paper_v, pick) in [(1u32, paper::SIGMA_F1, 0usize), (4, paper::SIGMA_F4, 1)] {
        let vals: Vec<f64> = rows
            .iter()
            .filter_map(|r| if pick == 0 { r.sigma_f1 } else { r.sigma_f4 })
            .collect();
        if vals.is_empty() {
            continue;
        }
        let m = median(vals.clone());
        let band = [paper_v / BAND_FACTOR, paper_v * BAND_FACTOR];
        spread.push(SeedSpread {
            arm_id,
            median: m,
            min: vals.iter().copied().fold(f64::INFINITY, f64::min),
            max: vals.iter().copied().fold(f64::NEG_INFINITY, f64::max),
            paper: paper_v,
            band,
            met: m >= band[0] && m <= band[1],
        });
    }
    // the median run: the median of sigma(f1) + sigma(f4) (lower middle for an even count)
    let mut sums: Vec<(f64, usize)> = rows
        .iter()
        .enumerate()
        .filter_map(|(i, r)| Some((r.sigma_f1? + r.sigma_f4?, i)))
        .collect();
    sums.sort_by(|a, b| a.0.total_cmp(&b.0));
    let median_idx = (!sums.is_empty()).then(|| sums[(sums.len() - 1) / 2].1);
    let mut peaks = Vec::new();
    if let Some(i) = median_idx {
        let (a1, a4) = arms_1_and_4(full[i]);
        // on the paper's time axis (TrajectoryReport::task_time)
        let task = |t: f64| full[i].trajectory.to_task_time(t);
        for a in [a1, a4].into_iter().flatten() {
            for tp in paper::PEAK_TIMES {
                let best = a
                    .peaks
                    .iter()
                    .map(|p| (task(p.t), p.value))
                    .min_by(|x, y| (x.0 - tp).abs().total_cmp(&(y.0 - tp).abs()));
                peaks.push(PeakNear {
                    arm_id: a.arm_id,
                    paper_t: tp,
                    nearest_t: best.map(|p| p.0),
                    nearest_value: best.map(|p| p.1),
                    within: best.is_some_and(|p| (p.0 - tp).abs() <= PEAK_TOLERANCE_S),
                    tolerance_s: PEAK_TOLERANCE_S,
                });
            }
        }
    }
    Ok(SeedsSummary {
        median_run: median_idx.map(|i| rows[i].run_name.clone()),
        rows,
        spread,
        peaks,
    })
}

fn opt(v: Option<f64>, d: usize) -> String {
    v.map_or("-".to_string(), |x| f(x, d))
}

fn seed_str(s: Option<u64>) -> String {
    s.map_or("?".to_string(), |s| s.to_string())
}

/// The report's section "Hardware profile over seeds".
pub fn seeds_markdown(s: &Result<SeedsSummary, String>) -> String {
    let mut md = String::from("## Hardware profile over seeds\n\n");
    let s = match s {
        Ok(s) => s,
        Err(why) => {
            let _ = writeln!(md, "Skipped: {why}.\n");
            return md;
        }
    };
    let _ = writeln!(
        md,
        "The hardware profile's unbiased run once per world seed (the sim bridge's world.seed: \
         sensor noise and the seated true grasps; seed 1 is the world file's); sigma (std of the \
         smoothed internal force vector) of arms 1 and 4, as in the Profiles section.\n"
    );
    let _ = writeln!(md, "| seed | run | sigma(f1) (N) | sigma(f4) (N) |");
    let _ = writeln!(md, "| --- | --- | --- | --- |");
    for r in &s.rows {
        let _ = writeln!(
            md,
            "| {} | `{}` | {} | {} |",
            seed_str(r.seed),
            r.run_name,
            opt(r.sigma_f1, 3),
            opt(r.sigma_f4, 3)
        );
    }
    let _ = writeln!(md);
    let _ = writeln!(
        md,
        "| over {} seeds | median (N) | min-max (N) | paper (N) | target band, factor {} (N) | median |",
        s.rows.len(),
        BAND_FACTOR
    );
    let _ = writeln!(md, "| --- | --- | --- | --- | --- | --- |");
    for sp in &s.spread {
        let _ = writeln!(
            md,
            "| sigma(f{}) | {} | {}-{} | {} | {}-{} | {} |",
            sp.arm_id,
            f(sp.median, 3),
            f(sp.min, 3),
            f(sp.max, 3),
            sp.paper,
            f(sp.band[0], 2),
            f(sp.band[1], 2),
            if sp.met { "met" } else { "missed" }
        );
    }
    let _ = writeln!(md);
    if let Some(m) = &s.median_run {
        let parts: Vec<String> = s
            .peaks
            .iter()
            .map(|p| match (p.nearest_t, p.nearest_value) {
                (Some(t), Some(v)) => format!(
                    "arm {} {} the paper's {} s (nearest peak at {} s, {} N)",
                    p.arm_id,
                    if p.within {
                        "has a peak within 1.5 s of"
                    } else {
                        "has no peak within 1.5 s of"
                    },
                    p.paper_t,
                    f(t, 2),
                    f(v, 2)
                ),
                _ => format!(
                    "arm {} has no peak above its threshold near the paper's {} s",
                    p.arm_id, p.paper_t
                ),
            })
            .collect();
        let n_within = s.peaks.iter().filter(|p| p.within).count();
        let _ = writeln!(
            md,
            "Force peaks in the median run `{m}` (the median of sigma(f1) + sigma(f4)), {} of {} \
             within {} s of the paper's 15 s and 36 s: {}. Peak times are on the paper's time axis \
             (the desired path's length so far over its peak speed: our ramp from rest taken out), as \
             in the claims table above.\n",
            n_within,
            s.peaks.len(),
            PEAK_TOLERANCE_S,
            parts.join("; ")
        );
    }
    md
}

/// The section "Sensitivity", or why it is skipped.
pub fn sensitivity_summary(runs: &[(PathBuf, RunReport)]) -> Result<SensitivitySummary, String> {
    let parts = imperfections();
    let hw_unbiased = || {
        runs.iter()
            .map(|(_, r)| r)
            .filter(|r| r.profile == PROFILE_HARDWARE && !r.variant.biased)
    };
    let part_runs: Vec<Option<&RunReport>> = parts
        .iter()
        .map(|p| hw_unbiased().find(|r| r.source.world_ideal == [p.to_string()]))
        .collect();
    let Some(first) = part_runs.iter().flatten().next() else {
        return Err(
            "the report has no hardware run with an imperfection switched off \
             (`unbiased_hardware_ideal_<part>`, paper_experiment.sh --sensitivity)"
                .into(),
        );
    };
    let seed = seed_of(first);
    let Some(full) = hw_unbiased().find(|r| r.source.world_ideal.is_empty() && seed_of(r) == seed)
    else {
        return Err(format!(
            "the report has no full unbiased hardware run (every imperfection on) of seed {}",
            seed_str(seed)
        ));
    };
    let mut arms: Vec<&ArmReport> = full.arms.iter().collect();
    arms.sort_by_key(|a| a.arm_id);
    let rows = arms
        .iter()
        .map(|a| {
            let full_s = a.internal_force.std_vector;
            let ideal: Vec<Option<f64>> = part_runs
                .iter()
                .map(|r| {
                    r.and_then(|r| r.arms.iter().find(|x| x.name == a.name))
                        .map(|x| x.internal_force.std_vector)
                })
                .collect();
            SensitivityRow {
                arm_id: a.arm_id,
                arm: a.name.clone(),
                sigma_full: full_s,
                difference: ideal.iter().map(|v| v.map(|v| v - full_s)).collect(),
                sigma_ideal: ideal,
            }
        })
        .collect();
    Ok(SensitivitySummary {
        full_run: full.run_name.clone(),
        seed,
        parts: parts.iter().map(|p| p.to_string()).collect(),
        runs: part_runs
            .iter()
            .map(|r| r.map(|r| r.run_name.clone()))
            .collect(),
        rows,
    })
}

/// The report's section "Sensitivity".
pub fn sensitivity_markdown(s: &Result<SensitivitySummary, String>) -> String {
    let mut md = String::from("## Sensitivity\n\n");
    let s = match s {
        Ok(s) => s,
        Err(why) => {
            let _ = writeln!(md, "Skipped: {why}.\n");
            return md;
        }
    };
    let _ = writeln!(
        md,
        "sigma (std of the smoothed internal force vector, N) per arm of the full hardware run \
         `{}` (seed {}) and of the runs with one imperfection switched back to its ideal \
         counterpart (the sim bridge's world.ideal, same seed), in parentheses minus the full \
         run's: a negative difference is internal force that imperfection adds.\n",
        s.full_run,
        seed_str(s.seed)
    );
    let mut head = format!("| arm | full `{}` |", s.full_run);
    for (p, r) in s.parts.iter().zip(&s.runs) {
        match r {
            Some(r) => head += &format!(" {p} off `{r}` |"),
            None => head += &format!(" {p} off (missing) |"),
        }
    }
    let _ = writeln!(md, "{head}");
    let _ = writeln!(md, "|{}", " --- |".repeat(2 + s.parts.len()));
    for row in &s.rows {
        let mut line = format!(
            "| {} ({}) | {} |",
            row.arm_id,
            row.arm,
            f(row.sigma_full, 3)
        );
        for (v, d) in row.sigma_ideal.iter().zip(&row.difference) {
            match (v, d) {
                (Some(v), Some(d)) => line += &format!(" {} ({:+.3}) |", f(*v, 3), d),
                _ => line += " - |",
            }
        }
        let _ = writeln!(md, "{line}");
    }
    let _ = writeln!(md);
    for (k, (p, r)) in s.parts.iter().zip(&s.runs).enumerate() {
        if r.is_none() {
            let _ = writeln!(
                md,
                "The run with {p} switched off (`unbiased_hardware_ideal_{p}`) is missing.\n"
            );
            continue;
        }
        let changes: Vec<String> = s
            .rows
            .iter()
            .filter_map(|row| row.difference[k].map(|d| format!("arm {} by {d:+.3} N", row.arm_id)))
            .collect();
        let _ = writeln!(
            md,
            "Switching {p} off changes the internal force (sigma) of {}.\n",
            changes.join(", ")
        );
    }
    md
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::report::tests::{four_runs, run, HARDWARE};

    /// `name`: an unbiased hardware run with sigma(f1) = s1, sigma(f4) = s4, its seed and ideal
    /// parts recorded, peaks of arms 1 and 4 at `peaks` (s).
    fn hw(name: &str, seed: u64, ideal: &[&str], s1: f64, s4: f64) -> (PathBuf, RunReport) {
        let mut r = run(name, false, HARDWARE, s1, s4);
        r.source.world_seed = Some(seed);
        r.source.world_ideal = ideal.iter().map(|s| s.to_string()).collect();
        (PathBuf::from(format!("out/{name}/{name}.json")), r)
    }

    fn with_seeds() -> Vec<(PathBuf, RunReport)> {
        let mut runs = four_runs();
        // unbiased_hardware of four_runs(): sigma 2.16 / 2.68, seed recorded 1
        runs[2].1.source.world_seed = Some(1);
        runs.push(hw("unbiased_hardware_seed3", 3, &[], 1.0, 0.5));
        runs.push(hw("unbiased_hardware_seed2", 2, &[], 3.0, 1.0));
        // arm 4's peaks of the median run: near 15 s, 2 s off 36 s
        runs.last_mut().unwrap().1.arms[3].peaks = vec![
            crate::stats::Peak {
                t: 14.0,
                value: 5.0,
            },
            crate::stats::Peak {
                t: 38.0,
                value: 4.0,
            },
        ];
        runs
    }

    #[test]
    fn seeds_section_median_range_band_and_peaks() {
        let runs = with_seeds();
        let s = seeds_summary(&runs).unwrap();
        let names: Vec<(Option<u64>, &str)> = s
            .rows
            .iter()
            .map(|r| (r.seed, r.run_name.as_str()))
            .collect();
        assert_eq!(
            names,
            [
                (Some(1), "unbiased_hardware"),
                (Some(2), "unbiased_hardware_seed2"),
                (Some(3), "unbiased_hardware_seed3")
            ]
        );
        let (f1, f4) = (&s.spread[0], &s.spread[1]);
        assert_eq!((f1.arm_id, f1.median, f1.min, f1.max), (1, 2.16, 1.0, 3.0));
        assert_eq!(f1.band, [1.08, 4.32]);
        assert!(f1.met);
        assert_eq!((f4.arm_id, f4.median, f4.min, f4.max), (4, 1.0, 0.5, 2.68));
        assert_eq!(f4.band, [0.67, 2.68]);
        assert!(f4.met);
        // sums 4.84, 4.0, 1.5: the median run is seed 2
        assert_eq!(s.median_run.as_deref(), Some("unbiased_hardware_seed2"));
        let p: Vec<(u32, f64, Option<f64>, bool)> = s
            .peaks
            .iter()
            .map(|p| (p.arm_id, p.paper_t, p.nearest_t, p.within))
            .collect();
        assert_eq!(
            p,
            [
                (1, 15.0, Some(15.1), true),
                (1, 36.0, Some(15.1), false),
                (4, 15.0, Some(14.0), true),
                (4, 36.0, Some(38.0), false)
            ]
        );
        let md = seeds_markdown(&Ok(s.clone()));
        assert!(md.starts_with("## Hardware profile over seeds\n"), "{md}");
        assert!(
            md.contains("| 2 | `unbiased_hardware_seed2` | 3.000 | 1.000 |"),
            "{md}"
        );
        assert!(
            md.contains("| sigma(f1) | 2.160 | 1.000-3.000 | 2.16 | 1.08-4.32 | met |"),
            "{md}"
        );
        assert!(
            md.contains("| sigma(f4) | 1.000 | 0.500-2.680 | 1.34 | 0.67-2.68 | met |"),
            "{md}"
        );
        assert!(md.contains("median run `unbiased_hardware_seed2`"), "{md}");
        assert!(md.contains("2 of 4 within 1.5 s"), "{md}");
        assert!(
            md.contains(
                "arm 4 has no peak within 1.5 s of the paper's 36 s (nearest peak at 38.00 s"
            ),
            "{md}"
        );
        // a median out of the band is missed
        let mut low = runs.clone();
        for (_, r) in low.iter_mut() {
            r.arms[0].internal_force.std_vector = 0.5;
        }
        let s = seeds_summary(&low).unwrap();
        assert!(!s.spread[0].met);
        assert!(seeds_markdown(&Ok(s)).contains("| missed |"));
        // the JSON has it, and the Profiles section keeps seed 1 only
        let (rep, full) =
            crate::report::combine(&runs, &crate::report::ProfilesFigure::Skipped("x".into()));
        assert_eq!(rep.seeds.as_ref().unwrap().rows.len(), 3);
        let hw_profiles: Vec<_> = rep
            .profiles
            .iter()
            .filter(|p| p.profile == "hardware")
            .map(|p| p.run_name.as_deref())
            .collect();
        assert_eq!(hw_profiles, [Some("unbiased_hardware")]);
        let (pr, se, sn) = (
            full.find("## Profiles").unwrap(),
            full.find("## Hardware profile over seeds").unwrap(),
            full.find("## Sensitivity").unwrap(),
        );
        assert!(pr < se && se < sn, "{full}");
        // report.json without the new fields still reads
        let mut j = serde_json::to_value(&rep).unwrap();
        j.as_object_mut().unwrap().remove("seeds");
        j.as_object_mut().unwrap().remove("sensitivity");
        let back: Report = serde_json::from_value(j).unwrap();
        assert_eq!((back.seeds, back.sensitivity), (None, None));
    }

    #[test]
    fn seeds_section_says_when_its_runs_are_missing() {
        let e = seeds_summary(&four_runs()).unwrap_err();
        assert!(e.contains("one seed") && e.contains("--seeds"), "{e}");
        let md = seeds_markdown(&Err(e));
        assert!(
            md.starts_with("## Hardware profile over seeds\n\nSkipped: "),
            "{md}"
        );
        let ideal_only: Vec<_> = four_runs().into_iter().take(2).collect();
        let e = seeds_summary(&ideal_only).unwrap_err();
        assert!(e.contains("no unbiased run of the hardware profile"), "{e}");
        let (rep, md) = crate::report::combine(
            &ideal_only,
            &crate::report::ProfilesFigure::Skipped("x".into()),
        );
        assert_eq!((rep.seeds, rep.sensitivity), (None, None));
        assert!(md.contains("## Sensitivity\n\nSkipped: the report has no hardware run with an imperfection switched off"), "{md}");
    }

    #[test]
    fn sensitivity_table_per_arm_with_differences() {
        let mut runs = with_seeds();
        runs.push(hw(
            "unbiased_hardware_ideal_wheels",
            1,
            &["wheels"],
            1.16,
            2.0,
        ));
        runs.push(hw(
            "unbiased_hardware_ideal_seating",
            1,
            &["seating"],
            2.0,
            0.68,
        ));
        let s = sensitivity_summary(&runs).unwrap();
        assert_eq!(s.full_run, "unbiased_hardware");
        assert_eq!(s.seed, Some(1));
        assert_eq!(s.parts, ["wheels", "jr3", "seating", "jaw"]);
        assert_eq!(
            s.runs,
            [
                Some("unbiased_hardware_ideal_wheels".to_string()),
                None,
                Some("unbiased_hardware_ideal_seating".to_string()),
                None
            ]
        );
        assert_eq!(s.rows.len(), 4);
        let r1 = &s.rows[0];
        assert_eq!((r1.arm_id, r1.sigma_full), (1, 2.16));
        assert_eq!(r1.sigma_ideal, [Some(1.16), None, Some(2.0), None]);
        assert!((r1.difference[0].unwrap() + 1.0).abs() < 1e-12);
        assert_eq!(r1.difference[1], None);
        let r4 = &s.rows[3];
        assert!((r4.difference[2].unwrap() + 2.0).abs() < 1e-12);
        let md = sensitivity_markdown(&Ok(s.clone()));
        assert!(md.starts_with("## Sensitivity\n"), "{md}");
        assert!(
            md.contains("| arm | full `unbiased_hardware` | wheels off `unbiased_hardware_ideal_wheels` | jr3 off (missing) | seating off `unbiased_hardware_ideal_seating` | jaw off (missing) |"),
            "{md}"
        );
        assert!(
            md.contains("| 1 (arm1) | 2.160 | 1.160 (-1.000) | - | 2.000 (-0.160) | - |"),
            "{md}"
        );
        assert!(
            md.contains("| 2 (arm2) | 0.300 | 0.300 (+0.000) | - | 0.300 (+0.000) | - |"),
            "{md}"
        );
        assert!(md.contains("Switching wheels off changes the internal force (sigma) of arm 1 by -1.000 N, arm 2 by +0.000 N, arm 3 by +0.000 N, arm 4 by -0.680 N."), "{md}");
        assert!(
            md.contains("`unbiased_hardware_ideal_jr3`) is missing"),
            "{md}"
        );
        // in report.json; the Profiles section leaves the sensitivity runs out
        let (rep, _) =
            crate::report::combine(&runs, &crate::report::ProfilesFigure::Skipped("x".into()));
        assert_eq!(rep.sensitivity, Some(s));
        assert!(rep.profiles.iter().all(|p| !p
            .run_name
            .as_deref()
            .unwrap_or("")
            .contains("ideal_")));
        // the full run of the sensitivity runs' seed missing: skipped, saying so
        let no_full: Vec<_> = runs
            .into_iter()
            .filter(|(_, r)| r.run_name != "unbiased_hardware")
            .collect();
        let e = sensitivity_summary(&no_full).unwrap_err();
        assert!(
            e.contains("no full unbiased hardware run") && e.contains("seed 1"),
            "{e}"
        );
        assert!(sensitivity_markdown(&Err(e)).contains("Skipped: "));
    }

    #[test]
    fn seed_from_the_json_or_the_name() {
        let (_, mut r) = hw("unbiased_hardware_seed4", 9, &[], 1.0, 1.0);
        assert_eq!(seed_of(&r), Some(9));
        r.source.world_seed = None;
        assert_eq!(seed_of(&r), Some(4));
        r.run_name = "unbiased_hardware".into();
        assert_eq!(seed_of(&r), None);
    }
}
