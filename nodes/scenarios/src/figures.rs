//! The figure of one scenario (PNG + SVG, `coop_analysis::plots`): the smoothed internal force of every
//! arm without (dashed) and with (solid) the options, and, where an arm estimates its grasp, its
//! estimate's orientation error and grasp-point error over time.

use std::path::{Path, PathBuf};

use coop_analysis::plots::{write_figure, Line, Panel, PALETTE, SIZE};

use crate::{ScenarioError, Summary};

/// Writes `<dir>/figures.png` and `.svg` for the scenario's runs; returns the paths.
pub fn scenario_figure(
    dir: &Path,
    scenario: &str,
    off: Option<&Summary>,
    on: Option<&Summary>,
) -> Result<Vec<PathBuf>, ScenarioError> {
    let mut forces = vec![];
    for (variant, s) in [("off", off), ("on", on)] {
        let Some(s) = s else { continue };
        for (i, a) in s.arms.iter().enumerate() {
            let l = Line::new(
                format!("arm {} {variant}", i + 1),
                PALETTE[i % PALETTE.len()],
                a.series.clone(),
            );
            forces.push(if variant == "off" { l.dashed() } else { l });
        }
    }
    let mut panels = vec![Panel {
        title: format!(
            "{scenario}: internal force |f_int| (24) per arm, 300 ms moving average (dashed: options off)"
        ),
        x_label: "simulated time [s]".into(),
        y_label: "|f_int| [N]".into(),
        lines: forces,
        equal_aspect: false,
    }];
    if let Some(on) = on {
        let (mut angle, mut point) = (vec![], vec![]);
        for (k, (name, e)) in on.estimates.iter().enumerate() {
            // the arm's colour of the force panel ("armN"), else by order
            let i = name
                .trim_start_matches("arm")
                .parse::<usize>()
                .map_or(k, |n| n.saturating_sub(1));
            let c = PALETTE[i % PALETTE.len()];
            if e.angle_error_start_deg > 0.0 || e.angle_error_end_deg > 0.0 {
                angle.push(Line::new(
                    format!("{name} eta error"),
                    c,
                    e.series.iter().map(|x| (x.0, x.1)).collect(),
                ));
            }
            if e.rho_error_start > 0.0 || e.rho_error_end > 0.0 {
                point.push(Line::new(
                    format!("{name} rho error"),
                    c,
                    e.series.iter().map(|x| (x.0, 100.0 * x.2)).collect(),
                ));
            }
        }
        for (lines, what, unit) in [
            (
                angle,
                "grasp orientation estimate: angle to the true eta",
                "[deg]",
            ),
            (
                point,
                "grasp point estimate: distance to the true rho",
                "[cm]",
            ),
        ] {
            if !lines.is_empty() {
                panels.push(Panel {
                    title: format!("{scenario} (options on): {what}"),
                    x_label: "simulated time [s]".into(),
                    y_label: format!("error {unit}"),
                    lines,
                    equal_aspect: false,
                });
            }
        }
    }
    std::fs::create_dir_all(dir).map_err(|e| ScenarioError::File {
        path: dir.to_path_buf(),
        reason: e.to_string(),
    })?;
    let stem = dir.join("figures");
    write_figure(&stem, scenario, &panels, 1, SIZE).map_err(|e| ScenarioError::File {
        path: stem.clone(),
        reason: e.to_string(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{ArmForces, EstimateSummary};

    #[test]
    fn a_scenario_figure_is_written_as_png_and_svg_with_its_lines() {
        let arm = |k: f64| ArmForces {
            peak: k,
            peak_time: 1.0,
            std: 0.1,
            measured_end: [0.0; 3],
            end: k,
            series: (0..50)
                .map(|i| (i as f64 * 0.1, k * (i as f64 * 0.1).sin().abs()))
                .collect(),
        };
        let off = Summary {
            scenario: "transport".into(),
            variant: "off".into(),
            arms: vec![arm(20.0), arm(10.0)],
            ..Default::default()
        };
        let mut on = Summary {
            variant: "on".into(),
            arms: vec![arm(0.5), arm(0.4)],
            ..off.clone()
        };
        on.estimates.insert(
            "arm2".into(),
            EstimateSummary {
                angle_error_start_deg: 5.0,
                angle_error_end_deg: 0.4,
                series: (0..50)
                    .map(|i| (i as f64 * 0.1, 5.0 / (1.0 + i as f64), 0.0))
                    .collect(),
                ..Default::default()
            },
        );
        let dir = std::env::temp_dir().join(format!("coop_scenario_fig_{}", std::process::id()));
        let files = scenario_figure(&dir, "transport", Some(&off), Some(&on)).unwrap();
        assert_eq!(files.len(), 2);
        let svg = std::fs::read_to_string(&files[1]).unwrap();
        for label in ["arm 1 off", "arm 2 on", "arm2 eta error"] {
            assert!(svg.contains(label), "{label} missing from the SVG");
        }
        assert!(
            !svg.contains("rho error"),
            "no grasp-point panel without a grasp-point error"
        );
        assert!(
            std::fs::metadata(&files[0]).unwrap().len() > 10_000,
            "a real PNG"
        );
        let _ = std::fs::remove_dir_all(&dir);
    }
}
