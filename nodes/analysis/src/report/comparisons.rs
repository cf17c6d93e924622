//! The paper's claims (section IV-B) next to our numbers for one run: sigma(f1), sigma(f4), the
//! peak times at the reversal points, the offset on f4, and for the biased run the drift (9) of
//! end effector 4 and the signs of the internal x-forces per loop.

use super::format::f;
use super::paper;
use crate::schema::*;

fn sign_word(v: f64) -> &'static str {
    if v > 0.0 {
        "+x"
    } else if v < 0.0 {
        "-x"
    } else {
        "0"
    }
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
    let (a1, a4) = arms_1_and_4(r);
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
        // every time on the paper's axis (the ramp's shift taken out: TrajectoryReport::task_time)
        let task = |t: f64| r.trajectory.to_task_time(t);
        let mut ours_peaks: Vec<(u32, f64, f64)> = Vec::new();
        for a in [a1, a4].into_iter().flatten() {
            for p in &a.peaks {
                ours_peaks.push((a.arm_id, task(p.t), p.value));
            }
        }
        let mut reversals: Vec<f64> = r.trajectory.x_reversals.iter().map(|t| task(*t)).collect();
        for p in &r.platforms {
            reversals.extend(p.x_reversals.iter().map(|t| task(*t)));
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
                        "the paper's {tp} s peak is {} s from our nearest (arm {arm}, t = {} s on the paper's axis, {} N{})",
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
                    .map(|(a, t, _)| format!("arm {a}: {} s (paper's axis)", f(*t, 2)))
                    .collect::<Vec<_>>()
                    .join(", ")
            },
            ours_value: None,
            paper_value: None,
            agrees: Some(all_near),
            sentence: format!("{}.", parts.join("; ")),
        });
        if let Some(a) = a4 {
            // distinct: the norm of arm 4's mean above its spread and above every other arm's mean, with the
            // estimated grasps (the paper's rotation) and, where known, with the true ones too
            let norm = |m: [f64; 3]| (m[0] * m[0] + m[1] * m[1] + m[2] * m[2]).sqrt();
            let offset = |st: &dyn Fn(&crate::schema::ArmReport) -> Option<Vec3Stats>| {
                let own = st(a)?;
                let others = r
                    .arms
                    .iter()
                    .filter(|x| x.name != a.name)
                    .map(|x| st(x).map(|s| norm(s.mean)))
                    .collect::<Option<Vec<f64>>>()?;
                let om = others.iter().copied().fold(0.0, f64::max);
                let mn = norm(own.mean);
                Some((mn, own.std_vector, om, mn > own.std_vector && mn > om))
            };
            let est =
                offset(&|x| Some(x.internal_force.clone())).expect("estimates are always there");
            let tru = offset(&|x| x.internal_force_true_grasp.clone());
            let (mn, sd, om, has_est) = est;
            let has = has_est && tru.is_none_or(|t| t.3);
            let with_true = tru.map_or(String::new(), |(m, s, o, h)| {
                format!(
                    "; rotated with the true grasps: norm of the mean {} N, std {} N, largest other {} N ({})",
                    f(m, 3),
                    f(s, 3),
                    f(o, 3),
                    if h { "distinct" } else { "not distinct" }
                )
            });
            out.push(Comparison {
                id: "offset_f4".into(),
                run_name: name.clone(),
                quantity: format!("offset (mean) of the internal force of arm {}", a.arm_id),
                paper: "a distinct offset on f4 (gripper jaw tension)".into(),
                ours: format!(
                    "norm of the mean {} N, std {} N, largest other norm of the mean {} N{with_true}",
                    f(mn, 3),
                    f(sd, 3),
                    f(om, 3)
                ),
                ours_value: Some(mn),
                paper_value: None,
                agrees: Some(has),
                sentence: if has {
                    format!(
                        "Arm {} shows an offset: its mean {} N exceeds both its spread {} N and every other arm's mean ({} N at most){with_true}.",
                        a.arm_id, f(mn, 3), f(sd, 3), f(om, 3)
                    )
                } else {
                    format!(
                        "Arm {} shows no distinct offset: norm of the mean {} N against a spread of {} N and other arms' means up to {} N{with_true}.",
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

/// Arms 1 and 4 of a run as the comparisons take them (arm 4: the biased arm, else id 4, else the
/// last).
pub(crate) fn arms_1_and_4(r: &RunReport) -> (Option<&ArmReport>, Option<&ArmReport>) {
    let a4 = r
        .variant
        .biased_arm
        .as_ref()
        .and_then(|b| r.arms.iter().find(|a| &a.name == b))
        .or_else(|| arm_by_id(r, 4, true));
    (arm_by_id(r, 1, false), a4)
}

#[cfg(test)]
mod tests {
    use super::comparisons;
    use crate::report::tests::{run, IDEAL};

    fn offset(r: &crate::schema::RunReport) -> crate::schema::Comparison {
        comparisons(r)
            .into_iter()
            .find(|c| c.id == "offset_f4")
            .unwrap()
    }

    /// Arm 4's offset is distinct only when it is with the estimated grasps AND, where the true grasps are
    /// known, with them too (a wrong estimate rotates a force into the mean).
    #[test]
    fn the_offset_of_f4_is_judged_with_the_estimated_and_the_true_grasps() {
        let mut r = run("unbiased", false, IDEAL, 0.3, 0.3);
        r.arms[3].internal_force.mean = [1.0, 0.0, 0.0];
        let c = offset(&r);
        assert_eq!(c.agrees, Some(true), "{}", c.sentence);
        assert!(!c.sentence.contains("true grasps"), "{}", c.sentence);

        for a in r.arms.iter_mut() {
            a.internal_force_true_grasp = Some(a.internal_force.clone());
        }
        let c = offset(&r);
        assert_eq!(c.agrees, Some(true), "{}", c.sentence);
        assert!(
            c.sentence
                .contains("rotated with the true grasps: norm of the mean 1.000 N"),
            "{}",
            c.sentence
        );

        r.arms[3].internal_force_true_grasp.as_mut().unwrap().mean = [0.2, 0.0, 0.0];
        let c = offset(&r);
        assert_eq!(c.agrees, Some(false), "{}", c.sentence);
        assert!(c.sentence.contains("(not distinct)"), "{}", c.sentence);
    }
}
