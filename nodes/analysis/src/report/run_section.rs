//! The Markdown section of one run: the internal force (24) per arm, the end-effector paths
//! against the ideal path x*_i,d with the drift (9), object tracking, the desired path, the
//! platforms, the recording's completeness, figures and warnings.

use std::fmt::Write as _;

use super::format::{f, v3};
use crate::schema::*;

/// Markdown section of one run.
pub fn run_markdown(r: &RunReport) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "## Run `{}` ({} profile)\n", r.run_name, r.profile);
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
    if let Some([t, u]) = r
        .trajectory
        .task_time
        .iter()
        .find(|p| p[0] >= 0.5 * r.trajectory.motion_end)
    {
        let _ = writeln!(
            s,
            "Times in this section are seconds from t_s. The paper's time axis has no ramp from rest: \
             on it, a time is the desired path's length so far over its peak speed, so our {} s is the \
             paper's {} s ({} s earlier; the claims table compares peak times on the paper's axis).\n",
            f(*t, 2),
            f(*u, 2),
            f(t - u, 2)
        );
    }
    if !r.platforms.is_empty() {
        let _ = writeln!(
            s,
            "| platform | path length (m) | displacement (m) | max speed (m/s) | max yaw rate (rad/s) | yaw range (deg) | x reversals (s) | EE centre in platform frame mean / std (m) | odometry drift at the end (m, deg) |"
        );
        let _ = writeln!(s, "| --- | --- | --- | --- | --- | --- | --- | --- | --- |");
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
            let drift = match (p.odometry_drift_m, p.odometry_drift_deg) {
                (Some(m), Some(d)) => format!("{}, {}", f(m, 4), f(d, 3)),
                _ => "n/a".into(),
            };
            let _ = writeln!(
                s,
                "| {} | {} | {} | {} | {} | {} | {} | {} | {} |",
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
                c,
                drift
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
