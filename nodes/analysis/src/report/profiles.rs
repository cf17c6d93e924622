//! The report's "Profiles" section: per profile (ideal, hardware), sigma(f1) and sigma(f4) of
//! its unbiased run against the paper's real robots.

use std::fmt::Write as _;
use std::path::PathBuf;

use super::comparisons::arms_1_and_4;
use super::format::f;
use super::paper;
use super::profiles_figure::{ProfilesFigure, PROFILES_FIGURE};
use crate::schema::*;

/// The profiles the report lists: ideal and hardware, then any other profile of the runs.
fn profiles_of(runs: &[(PathBuf, RunReport)]) -> Vec<String> {
    let mut out: Vec<String> = PROFILES.iter().map(|p| p.to_string()).collect();
    for (_, r) in runs {
        if !out.contains(&r.profile) {
            out.push(r.profile.clone());
        }
    }
    out
}

/// The unbiased runs of a profile, in the order given: those with every imperfection of its world
/// on (no `source.world_ideal`) at its lowest seed (or without a recorded seed); the other seeds
/// and the runs with an imperfection switched off are the sweeps' ([`crate::sweeps`]).
pub(super) fn unbiased_of<'a>(
    runs: &'a [(PathBuf, RunReport)],
    profile: &'a str,
) -> impl Iterator<Item = &'a (PathBuf, RunReport)> + 'a {
    let full = move |r: &RunReport| {
        r.profile == profile && !r.variant.biased && r.source.world_ideal.is_empty()
    };
    let lowest = runs
        .iter()
        .filter(move |(_, r)| full(r))
        .filter_map(|(_, r)| r.source.world_seed)
        .min();
    runs.iter().filter(move |(_, r)| {
        full(r) && (r.source.world_seed.is_none() || r.source.world_seed == lowest)
    })
}

/// Per profile (ideal, hardware, ...), sigma(f1) and sigma(f4) of each unbiased run against the
/// paper's; a profile without an unbiased run gets one entry with `run_name` null.
pub fn profile_summaries(runs: &[(PathBuf, RunReport)]) -> Vec<ProfileSummary> {
    let mut out = Vec::new();
    for p in profiles_of(runs) {
        let mut any = false;
        for (_, r) in unbiased_of(runs, &p) {
            any = true;
            let (a1, a4) = arms_1_and_4(r);
            let s1 = a1.map(|a| a.internal_force.std_vector);
            let s4 = a4.map(|a| a.internal_force.std_vector);
            out.push(ProfileSummary {
                profile: p.clone(),
                run_name: Some(r.run_name.clone()),
                world_file: r.source.world_file.clone(),
                sigma_f1: s1,
                sigma_f4: s4,
                paper_sigma_f1: paper::SIGMA_F1,
                paper_sigma_f4: paper::SIGMA_F4,
                ratio_f1: s1.map(|s| s / paper::SIGMA_F1),
                ratio_f4: s4.map(|s| s / paper::SIGMA_F4),
            });
        }
        if !any {
            out.push(ProfileSummary {
                profile: p.clone(),
                run_name: None,
                world_file: None,
                sigma_f1: None,
                sigma_f4: None,
                paper_sigma_f1: paper::SIGMA_F1,
                paper_sigma_f4: paper::SIGMA_F4,
                ratio_f1: None,
                ratio_f4: None,
            });
        }
    }
    out
}

/// The report's "Profiles" section.
pub fn profiles_markdown(ps: &[ProfileSummary], figure: &ProfilesFigure) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "## Profiles
"
    );
    let _ = writeln!(
        s,
        "The simulated world of a run, from the name of the world file it used: `hardware` when \
         the name contains `hardware` (params/world_paper_hardware.yaml: the paper's world under \
         params/hardware_paper_team.yaml's steered wheels, JR3 sensor chain, seated grasps and closing \
         jaws), else `ideal` (params/world_paper.yaml). Per profile, sigma (std of the \
         smoothed internal force vector) of arms 1 and 4 in the unbiased run against the paper's \
         real robots.\n"
    );
    let _ = writeln!(
        s,
        "| profile | unbiased run | world file | sigma(f1) (N) | paper (N) | ours/paper | sigma(f4) (N) | paper (N) | ours/paper |"
    );
    let _ = writeln!(s, "| --- | --- | --- | --- | --- | --- | --- | --- | --- |");
    let o = |v: Option<f64>, d: usize| v.map_or("-".to_string(), |x| f(x, d));
    let mut missing = Vec::new();
    for p in ps {
        if p.run_name.is_none() {
            missing.push(p.profile.as_str());
        }
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} | {} | {} | {} | {} |",
            p.profile,
            p.run_name
                .as_deref()
                .map_or("none".to_string(), |n| format!("`{n}`")),
            p.world_file.as_deref().unwrap_or("-"),
            o(p.sigma_f1, 3),
            p.paper_sigma_f1,
            o(p.ratio_f1, 2),
            o(p.sigma_f4, 3),
            p.paper_sigma_f4,
            o(p.ratio_f4, 2),
        );
    }
    let _ = writeln!(s);
    for m in &missing {
        let _ = writeln!(s, "The report has no unbiased run of the {m} profile.");
    }
    match figure {
        _ if !missing.is_empty() => {
            let _ = writeln!(
                s,
                "Figure {PROFILES_FIGURE} skipped: it needs the unbiased runs of both profiles.\n"
            );
        }
        ProfilesFigure::Written(files) => {
            for fig in files.iter().filter(|x| x.ends_with(".png")) {
                let _ = writeln!(
                    s,
                    "|f_int| of arms 1 and 4 (300 ms moving average), ideal against hardware, unbiased runs:\n\n![{fig}]({fig})\n"
                );
            }
        }
        ProfilesFigure::Skipped(why) => {
            let _ = writeln!(s, "Figure {PROFILES_FIGURE} skipped: {why}.\n");
        }
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::report::tests::four_runs;
    use crate::report::{combine, draw_profiles_figure};

    #[test]
    fn profiles_section_lists_each_profiles_unbiased_run_against_the_paper() {
        let runs = four_runs();
        let ps = profile_summaries(&runs);
        assert_eq!(ps.len(), 2, "{ps:?}");
        assert_eq!(
            (ps[0].profile.as_str(), ps[0].run_name.as_deref()),
            ("ideal", Some("unbiased"))
        );
        assert_eq!(
            (ps[1].profile.as_str(), ps[1].run_name.as_deref()),
            ("hardware", Some("unbiased_hardware"))
        );
        assert!((ps[0].ratio_f1.unwrap() - 0.5).abs() < 1e-12);
        assert!((ps[0].ratio_f4.unwrap() - 0.5).abs() < 1e-12);
        assert!((ps[1].ratio_f1.unwrap() - 1.0).abs() < 1e-12);
        assert!((ps[1].ratio_f4.unwrap() - 2.0).abs() < 1e-12);
        assert_eq!((ps[1].paper_sigma_f1, ps[1].paper_sigma_f4), (2.16, 1.34));
        let fig = ProfilesFigure::Written(vec![
            "profiles_internal_force.png".into(),
            "profiles_internal_force.svg".into(),
        ]);
        let md = profiles_markdown(&ps, &fig);
        assert!(md.starts_with("## Profiles\n"), "{md}");
        assert!(
            md.contains("| ideal | `unbiased` | params/world_paper.yaml | 1.080 | 2.16 | 0.50 | 0.670 | 1.34 | 0.50 |"),
            "{md}"
        );
        assert!(
            md.contains("| hardware | `unbiased_hardware` | params/world_paper_hardware.yaml | 2.160 | 2.16 | 1.00 | 2.680 | 1.34 | 2.00 |"),
            "{md}"
        );
        assert!(md.contains("![profiles_internal_force.png](profiles_internal_force.png)"));
        // the combined report: one comparison row per run and claim, the section after the table,
        // the JSON with the profiles and the figure
        let (rep, full) = combine(&runs, &fig);
        assert_eq!(rep.profiles, ps);
        assert_eq!(rep.figures.len(), 2);
        assert_eq!(
            rep.runs
                .iter()
                .map(|r| r.profile.as_str())
                .collect::<Vec<_>>(),
            ["ideal", "ideal", "hardware", "hardware"]
        );
        let rows = |run: &str| full.matches(&format!("\n| {run} | ")).count();
        assert_eq!(rows("unbiased"), 4);
        assert_eq!(rows("unbiased_hardware"), 4);
        assert_eq!(rows("biased_hardware"), 3);
        let (table, profiles, run_sec) = (
            full.find("| run | claim |").unwrap(),
            full.find("## Profiles").unwrap(),
            full.find("## Run `unbiased` (ideal profile)").unwrap(),
        );
        assert!(table < profiles && profiles < run_sec, "{full}");
        assert!(full.contains("## Run `biased_hardware` (hardware profile)"));
    }

    #[test]
    fn profiles_section_says_when_a_profile_is_missing() {
        let runs: Vec<_> = four_runs().into_iter().take(2).collect();
        let ps = profile_summaries(&runs);
        assert_eq!(ps.len(), 2);
        assert_eq!(ps[1].profile, "hardware");
        assert!(ps[1].run_name.is_none() && ps[1].sigma_f1.is_none() && ps[1].ratio_f4.is_none());
        let dir =
            std::env::temp_dir().join(format!("coop_analysis_prof_miss_{}", std::process::id()));
        let fig = draw_profiles_figure(&runs, &dir).unwrap();
        assert_eq!(
            fig,
            ProfilesFigure::Skipped(
                "the report has no unbiased run of the hardware profile".into()
            )
        );
        assert!(!dir.join("profiles_internal_force.png").exists());
        let md = profiles_markdown(&ps, &fig);
        assert!(
            md.contains("| hardware | none | - | - | 2.16 | - | - | 1.34 | - |"),
            "{md}"
        );
        assert!(
            md.contains("The report has no unbiased run of the hardware profile."),
            "{md}"
        );
        assert!(
            md.contains("Figure profiles_internal_force skipped"),
            "{md}"
        );
        assert!(!md.contains("!["), "{md}");
        let (rep, _) = combine(&runs, &fig);
        assert!(rep.figures.is_empty());
        // the ideal profile missing (hardware runs only) is said the same way
        let hw: Vec<_> = four_runs().into_iter().skip(2).collect();
        let ps = profile_summaries(&hw);
        assert_eq!(
            (ps[0].profile.as_str(), ps[0].run_name.as_deref()),
            ("ideal", None)
        );
        let md = profiles_markdown(&ps, &draw_profiles_figure(&hw, &dir).unwrap());
        assert!(md.contains("no unbiased run of the ideal profile"), "{md}");
    }
}
