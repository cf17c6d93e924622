//! The with/without-options report: per scenario the quantities of issue 9 for the off and on
//! variants beside the targets, and its markdown table.

use serde::{Deserialize, Serialize};

use crate::summary::Summary;

/// Pushes of params/world_push.yaml: 20 N along +x, 30 N m about z.
pub const PUSH_FORCE: f64 = 20.0;
pub const PUSH_TORQUE: f64 = 30.0;
/// Requested object stiffness of the impedance scenario (nodes/scenarios/gen_params.py `OBJECT_K`):
/// translational `K_o,tt` [N/m] and rotational about z [N m/rad].
pub const IMPEDANCE_SCENARIO_K_T: f64 = 1600.0;
pub const IMPEDANCE_SCENARIO_K_RZ: f64 = 400.0;

/// One line of the report: a quantity, the target, off, on, verdict.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct Line {
    pub scenario: String,
    pub quantity: String,
    pub target: String,
    pub off: Option<f64>,
    pub on: Option<f64>,
    pub unit: String,
    pub met: Option<bool>,
}

/// One [`Line`].
fn line(
    sc: &str,
    q: &str,
    target: &str,
    off: Option<f64>,
    on: Option<f64>,
    unit: &str,
    met: Option<bool>,
) -> Line {
    Line {
        scenario: sc.into(),
        quantity: q.into(),
        target: target.into(),
        off,
        on,
        unit: unit.into(),
        met,
    }
}

/// The report lines of a scenario from its off/on summaries (either may be missing).
pub fn report_lines(off: Option<&Summary>, on: Option<&Summary>) -> Vec<Line> {
    let sc = off.or(on).map(|s| s.scenario.clone()).unwrap_or_default();
    let g = |s: Option<&Summary>, f: &dyn Fn(&Summary) -> Option<f64>| s.and_then(f);
    let est = |s: &Summary, arm: &str| s.estimates.get(arm).cloned();
    let arm4 = "arm4";
    let mut v = vec![];
    match sc.as_str() {
        "transport" => {
            let p10 = |s: &Summary| Some(s.peak_internal_force_10s);
            v.push(line(
                &sc,
                "peak |f_int| in the first 10 s (smoothed)",
                "off: tens of N",
                g(off, &p10),
                g(on, &p10),
                "N",
                g(off, &p10).map(|x| x >= 10.0),
            ));
            let pk = |s: &Summary| Some(s.peak_internal_force);
            v.push(line(
                &sc,
                "peak |f_int| (smoothed, all arms, whole run)",
                "on: < 10 N",
                g(off, &pk),
                g(on, &pk),
                "N",
                g(on, &pk).map(|x| x < 10.0),
            ));
            let a_end = |s: &Summary| est(s, arm4).map(|e| e.angle_error_end_deg);
            v.push(line(
                &sc,
                "arm 4 bias estimate error at the end",
                "on: < 0.5 deg",
                None,
                g(on, &a_end),
                "deg",
                g(on, &a_end).map(|x| x < 0.5),
            ));
            let a_t = |s: &Summary| est(s, arm4).and_then(|e| e.angle_settle_time);
            v.push(line(
                &sc,
                "time after which the arm 4 estimate stays within 0.5 deg",
                "on: < 10 s",
                None,
                g(on, &a_t),
                "s",
                Some(g(on, &a_t).is_some_and(|x| x < 10.0)),
            ));
            let pe = |s: &Summary| Some(s.path_error_max);
            v.push(line(
                &sc,
                "object path error (max)",
                "on: < 3 cm",
                g(off, &pe),
                g(on, &pe),
                "m",
                g(on, &pe).map(|x| x < 0.03),
            ));
        }
        "arc" => {
            let pk = |s: &Summary| Some(s.peak_internal_force);
            v.push(line(
                &sc,
                "peak |f_int| (smoothed)",
                "on: bounded (below off)",
                g(off, &pk),
                g(on, &pk),
                "N",
                g(off, &pk).zip(g(on, &pk)).map(|(a, b)| b < a),
            ));
            let r_end = |s: &Summary| est(s, arm4).map(|e| e.rho_error_end);
            v.push(line(
                &sc,
                "arm 4 grasp-point error at the end",
                "on: < 1 cm",
                None,
                g(on, &r_end),
                "m",
                g(on, &r_end).map(|x| x < 0.01),
            ));
            let r_t = |s: &Summary| est(s, arm4).and_then(|e| e.rho_settle_time);
            v.push(line(
                &sc,
                "time after which it stays under 1 cm",
                "-",
                None,
                g(on, &r_t),
                "s",
                None,
            ));
        }
        "push" => {
            let dx = |s: &Summary| s.push_deflection_x;
            let dy = |s: &Summary| s.push_deflection_yaw;
            let same = |f: &dyn Fn(&Summary) -> Option<f64>| {
                g(off, f)
                    .zip(g(on, f))
                    .map(|(a, b)| (a - b).abs() <= 0.05 * a.abs().max(1e-9))
            };
            v.push(line(
                &sc,
                "deflection under the 20 N push (x)",
                "on = off (within 5 %)",
                g(off, &dx),
                g(on, &dx),
                "m",
                same(&dx),
            ));
            v.push(line(
                &sc,
                "deflection under the 30 N m push (yaw)",
                "on = off (within 5 %)",
                g(off, &dy),
                g(on, &dy),
                "rad",
                same(&dy),
            ));
        }
        "impedance" => {
            // on: every arm's impedance from the requested object impedance (gen_params.py OBJECT_K): the
            // plateau deflection is the push over the requested object stiffness; off: the paper's arms
            // (K_o = 800 N/m, 216.08 N m/rad about z: slower, not settled inside the windows)
            let dx = |s: &Summary| s.push_deflection_x;
            let dy = |s: &Summary| s.push_deflection_yaw;
            for (q, f, want, unit) in [
                (
                    "deflection under the 20 N push (x)",
                    &dx as &dyn Fn(&Summary) -> Option<f64>,
                    PUSH_FORCE / IMPEDANCE_SCENARIO_K_T,
                    "m",
                ),
                (
                    "deflection under the 30 N m push (yaw)",
                    &dy,
                    PUSH_TORQUE / IMPEDANCE_SCENARIO_K_RZ,
                    "rad",
                ),
            ] {
                v.push(line(
                    &sc,
                    q,
                    &format!("on = push / requested K_o = {want:.4} {unit} (within 10 %)"),
                    g(off, f),
                    g(on, f),
                    unit,
                    g(on, f).map(|b| (b - want).abs() <= 0.1 * want),
                ));
            }
        }
        "load" => {
            for (i, want) in [30.0, 20.0, 20.0, 30.0].iter().enumerate() {
                let f = move |s: &Summary| s.arms.get(i).map(|a| -a.measured_end[2]);
                // on (shares + feedback to the distribution's internal part): within 1 N; off (the
                // shares in the gravity compensation only, the paper's kinematic errors uncorrected):
                // within 2.5 N, as tests/tests/integration/scenarios.rs
                let ok = |x: f64, tol: f64| (x - want).abs() <= tol;
                v.push(line(
                    &sc,
                    &format!("arm {} vertical load (last 1 s)", i + 1),
                    &format!("{want} N (on: within 1 N; off: within 2.5 N)"),
                    g(off, &f),
                    g(on, &f),
                    "N",
                    g(off, &f)
                        .zip(g(on, &f))
                        .map(|(a, b)| ok(a, 2.5) && ok(b, 1.0)),
                ));
            }
        }
        "eight" => {
            let s4 = |s: &Summary| s.arms.get(3).map(|a| a.std);
            let red = g(off, &s4).zip(g(on, &s4)).map(|(a, b)| b <= 0.2 * a);
            v.push(line(
                &sc,
                "sigma(f4) (smoothed, vector)",
                "on at least 80 % below off",
                g(off, &s4),
                g(on, &s4),
                "N",
                red,
            ));
            let pk = |s: &Summary| Some(s.peak_internal_force);
            v.push(line(
                &sc,
                "peak |f_int|",
                "-",
                g(off, &pk),
                g(on, &pk),
                "N",
                None,
            ));
        }
        _ => {}
    }
    v
}

/// Markdown table of report lines.
pub fn markdown(lines: &[Line]) -> String {
    let f = |x: Option<f64>| x.map_or("-".to_string(), |x| format!("{x:.4}"));
    let mut s = String::from("| scenario | quantity | issue target | off | on | unit | met |\n| --- | --- | --- | --- | --- | --- | --- |\n");
    for l in lines {
        s += &format!(
            "| {} | {} | {} | {} | {} | {} | {} |\n",
            l.scenario,
            l.quantity,
            l.target,
            f(l.off),
            f(l.on),
            l.unit,
            l.met.map_or("-", |m| if m { "yes" } else { "NO" })
        );
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ArmForces;

    #[test]
    fn report_verdicts_follow_the_targets() {
        let mut off = Summary {
            scenario: "eight".into(),
            variant: "off".into(),
            ..Default::default()
        };
        let arm = |std| ArmForces {
            peak: 1.0,
            peak_time: 0.0,
            std,
            measured_end: [0.0; 3],
            end: 0.0,
            series: vec![],
        };
        off.arms = vec![arm(1.0), arm(1.0), arm(1.0), arm(4.0)];
        let mut on = off.clone();
        on.variant = "on".into();
        on.arms[3].std = 0.5;
        let l = report_lines(Some(&off), Some(&on));
        assert_eq!(l[0].met, Some(true));
        on.arms[3].std = 1.0;
        assert_eq!(report_lines(Some(&off), Some(&on))[0].met, Some(false));
        assert!(markdown(&l).contains("| eight | sigma(f4)"));
    }
}
