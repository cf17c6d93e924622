//! results.json: its schema, the goals of issues 7 and 10 evaluated on it, its validation (every figure
//! finite and positive) and the table the README holds.

use serde_json::{json, Value};

use crate::errors::BenchError;

/// Schema name of results.json.
pub const SCHEMA: &str = "coop_bench/1";
/// Internal force bound of a settled team, N (the paper's team stays below ~2 N; a team that does not
/// settle, or fights itself, goes far above).
pub const INTERNAL_FORCE_BOUND_N: f64 = 10.0;

fn num(v: &Value, k: &str) -> f64 {
    v.get(k).and_then(Value::as_f64).unwrap_or(f64::NAN)
}

fn cases<'a>(r: &'a Value, group: &str) -> Vec<&'a Value> {
    r.get(group)
        .and_then(Value::as_array)
        .map(|a| a.iter().collect())
        .unwrap_or_default()
}

fn find<'a>(r: &'a Value, group: &str, shape: &str, arms: Option<u64>) -> Option<&'a Value> {
    cases(r, group).into_iter().find(|c| {
        c["shape"].as_str() == Some(shape) && arms.is_none_or(|a| c["arms"].as_u64() == Some(a))
    })
}

/// The figure a case's runs are ordered by: the on-time share of a realtime run, else the speed.
fn rank_key(v: &Value) -> f64 {
    v["realtime"]["on_time_share"]
        .as_f64()
        .unwrap_or_else(|| num(v, "speed"))
}

/// One case's figures from its runs (`--repeat`): the median run (by [`rank_key`], the lower middle
/// of an even count; among the successful runs if any), with `repeats` (each run's speed, CPU,
/// on-time share, worst-arm p99 and log directory, in run order) and `range` (min and max of speed and on-time
/// share over the successful runs). One run: that run, unchanged.
pub fn median_run(mut runs: Vec<Value>) -> Value {
    if runs.len() <= 1 {
        return runs.pop().unwrap_or(Value::Null);
    }
    let brief: Vec<Value> = runs
        .iter()
        .map(|v| {
            json!({
                "ok": v["ok"],
                "speed": v["speed"],
                "cpu_s_per_sim_s": v["cpu_s_per_sim_s"],
                "on_time_share": v["realtime"]["on_time_share"],
                "p99_us": v["latency_worst_arm_us"]["p99"],
                "log_dir": v["log_dir"],
            })
        })
        .collect();
    let ok: Vec<usize> = (0..runs.len())
        .filter(|&i| runs[i]["ok"].as_bool() == Some(true))
        .collect();
    let mut pool = if ok.is_empty() {
        (0..runs.len()).collect()
    } else {
        ok
    };
    let range = |k: &str| -> Value {
        let xs: Vec<f64> = pool.iter().filter_map(|&i| brief[i][k].as_f64()).collect();
        if xs.is_empty() {
            return Value::Null;
        }
        let lo = xs.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = xs.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        json!([lo, hi])
    };
    let ranges = json!({ "speed": range("speed"), "on_time_share": range("on_time_share") });
    pool.sort_by(|&a, &b| rank_key(&runs[a]).total_cmp(&rank_key(&runs[b])));
    let mid = pool[(pool.len() - 1) / 2];
    let n = runs.len();
    let mut v = runs.swap_remove(mid);
    v["repeats"] = json!(brief);
    v["range"] = ranges;
    v["median_of"] = json!(n);
    v
}

/// "a (lo-hi)" when the case was repeated, else "a".
fn with_range(c: &Value, key: &str, shown: String, scale: f64, d: usize) -> String {
    match c["range"][key].as_array() {
        Some(r) if r.len() == 2 => format!(
            "{shown} ({}-{})",
            fx(r[0].as_f64().unwrap_or(f64::NAN) * scale, d),
            fx(r[1].as_f64().unwrap_or(f64::NAN) * scale, d)
        ),
        _ => shown,
    }
}

/// The goals of issues 7 and 10 with the measured figure and whether it is met.
pub fn goals(r: &Value) -> Value {
    let mut g = vec![];
    let mut goal = |name: &str, measured: f64, target: &str, met: bool| {
        g.push(json!({ "goal": name, "measured": measured, "target": target, "met": met && measured.is_finite() }));
    };
    let speed = |shape| find(r, "lockstep", shape, None).map_or(f64::NAN, |c| num(c, "speed"));
    let s = speed("process");
    goal(
        "issue 7: lockstep over DDS, paper team, one process per node",
        s,
        ">= 2x",
        s >= 2.0,
    );
    let s = speed("robot");
    goal(
        "issue 10: lockstep, one container per robot",
        s,
        ">= 4x",
        s >= 4.0,
    );
    let s = speed("team");
    goal(
        "issue 10: lockstep, whole team in one container",
        s,
        ">= 20x",
        s >= 20.0,
    );
    if let Some(c) = find(r, "recording", "team", None) {
        let ratio = num(c, "speed") / speed("team");
        goal(
            "issue 20: lockstep speed with the recorder component / without, team shape",
            ratio,
            ">= 0.8",
            ratio >= 0.8,
        );
        let missing = c["recording"]["missing"].as_f64().unwrap_or(f64::NAN);
        goal(
            "issue 20: messages missing from the bag, team shape, lockstep",
            missing,
            "0",
            missing == 0.0,
        );
    }
    let s = find(r, "scaling", "team", Some(16)).map_or(f64::NAN, |c| num(c, "speed"));
    goal(
        "issue 10: lockstep, 16 arms in one container",
        s,
        ">= 5x",
        s >= 5.0,
    );
    for shape in ["process", "robot", "team"] {
        if let Some(c) = find(r, "realtime", shape, None) {
            let on = c["realtime"]["on_time_share"].as_f64().unwrap_or(f64::NAN);
            goal(
                &format!("issue 7: realtime 1 kHz on time, {shape} shape"),
                on,
                ">= 0.999",
                on >= 0.999,
            );
            let p99 = num(&c["latency_worst_arm_us"], "p99");
            goal(
                &format!("issue 7: sensor-to-reference p99 (worst arm), {shape} shape, us"),
                p99,
                "< 1000",
                p99 < 1000.0,
            );
            if shape == "robot" {
                goal(
                    "issue 10: sensor-to-reference p99 (worst arm), robot shape, us",
                    p99,
                    "< 500",
                    p99 < 500.0,
                );
            }
        }
    }
    for shape in ["team", "process"] {
        let base = find(r, "scaling", shape, Some(4)).map(|c| num(c, "arm_throughput"));
        for c in cases(r, "scaling")
            .into_iter()
            .filter(|c| c["shape"].as_str() == Some(shape))
        {
            let n = c["arms"].as_u64().unwrap_or(0);
            if n == 4 {
                continue;
            }
            let ratio = base.map_or(f64::NAN, |b| num(c, "arm_throughput") / b);
            goal(
                &format!("issue 7: per-arm throughput of {n} arms / 4 arms, {shape} shape"),
                ratio,
                "within 0.8 .. 1.2",
                (0.8..=1.2).contains(&ratio),
            );
        }
    }
    for c in cases(r, "scaling") {
        let fm = num(c, "internal_force_max_n");
        goal(
            &format!(
                "settled: max |f_int|, {} arms, {} shape, N",
                c["arms"],
                c["shape"].as_str().unwrap_or("")
            ),
            fm,
            &format!("< {INTERNAL_FORCE_BOUND_N}"),
            fm < INTERNAL_FORCE_BOUND_N,
        );
    }
    Value::Array(g)
}

fn positive(path: &str, v: Option<f64>, errs: &mut Vec<String>) {
    match v {
        Some(x) if x.is_finite() && x > 0.0 => {}
        other => errs.push(format!("{path} = {other:?}: not a finite positive number")),
    }
}

/// Checks results.json: schema name, every group present with at least one case, every case ok, and every
/// figure finite and positive (speeds, times, CPU, peak RSS, latencies; realtime shares in (0, 1]; internal
/// forces below [`INTERNAL_FORCE_BOUND_N`]).
pub fn validate(r: &Value) -> Result<(), BenchError> {
    validate_allowing_failures(r, &[])
}

/// As [`validate`], except that runs of the shapes in `may_fail` may have failed (`ok: false` with an
/// `error` saying why): their figures are not checked. Every other run must be ok and valid.
pub fn validate_allowing_failures(r: &Value, may_fail: &[&str]) -> Result<(), BenchError> {
    let mut errs = vec![];
    if r["schema"].as_str() != Some(SCHEMA) {
        errs.push(format!("schema is {:?}, expected {SCHEMA:?}", r["schema"]));
    }
    for group in ["lockstep", "recording", "realtime", "scaling"] {
        let cs = cases(r, group);
        // (the recording case is optional: an older results.json, or --only without it)
        if cs.is_empty() && group != "recording" {
            errs.push(format!("{group}: no cases"));
        }
        for c in cs {
            let name = c["name"].as_str().unwrap_or("?").to_string();
            if c["ok"].as_bool() != Some(true) {
                let shape = c["shape"].as_str().unwrap_or("");
                if !(may_fail.contains(&shape)
                    && c["error"].as_str().is_some_and(|e| !e.is_empty()))
                {
                    errs.push(format!("{name}: not ok: {}", c["error"]));
                }
                continue;
            }
            for k in [
                "speed",
                "wall_time_s",
                "sim_time_s",
                "arm_throughput",
                "total_cpu_s",
                "cpu_s_per_sim_s",
                "cpu_per_arm",
                "peak_rss_mib_max",
            ] {
                positive(&format!("{name}.{k}"), c[k].as_f64(), &mut errs);
            }
            let procs = c["processes"].as_array().cloned().unwrap_or_default();
            if procs.is_empty() {
                errs.push(format!("{name}: no processes"));
            }
            for p in &procs {
                let pn = format!("{name}.processes[{}]", p["name"].as_str().unwrap_or("?"));
                positive(
                    &format!("{pn}.cpu_total_s"),
                    p["cpu_total_s"].as_f64(),
                    &mut errs,
                );
                positive(
                    &format!("{pn}.peak_rss_mib"),
                    p["peak_rss_mib"].as_f64(),
                    &mut errs,
                );
                match p["cpu_s"].as_f64() {
                    Some(x) if x.is_finite() && x >= 0.0 => {}
                    other => errs.push(format!("{pn}.cpu_s = {other:?}")),
                }
            }
            let lat = c["latency_us"].as_object().cloned().unwrap_or_default();
            if lat.len() != c["arms"].as_u64().unwrap_or(0) as usize {
                errs.push(format!(
                    "{name}: latency for {} arms, expected {}",
                    lat.len(),
                    c["arms"]
                ));
            }
            for (arm, h) in &lat {
                for k in ["median_us", "p99_us", "p999_us", "max_us", "mean_us"] {
                    positive(
                        &format!("{name}.latency_us.{arm}.{k}"),
                        h[k].as_f64(),
                        &mut errs,
                    );
                }
                let (m, p99, p999, mx) = (
                    num(h, "median_us"),
                    num(h, "p99_us"),
                    num(h, "p999_us"),
                    num(h, "max_us"),
                );
                if !(m <= p99 && p99 <= p999 && p999 <= mx) {
                    errs.push(format!(
                        "{name}.latency_us.{arm}: quantiles not ordered ({m}, {p99}, {p999}, {mx})"
                    ));
                }
            }
            if group == "realtime" {
                let on = c["realtime"]["on_time_share"].as_f64();
                positive(&format!("{name}.realtime.on_time_share"), on, &mut errs);
                if on.is_some_and(|x| x > 1.0) {
                    errs.push(format!("{name}.realtime.on_time_share > 1"));
                }
                for k in ["late_cycles", "missed_cycles"] {
                    if c["realtime"][k].as_u64().is_none() {
                        errs.push(format!("{name}.realtime.{k} missing"));
                    }
                }
                positive(
                    &format!("{name}.realtime.max_lateness_us"),
                    c["realtime"]["max_lateness_us"].as_f64(),
                    &mut errs,
                );
            }
            if group == "scaling" {
                let fm = c["internal_force_max_n"].as_f64();
                positive(&format!("{name}.internal_force_max_n"), fm, &mut errs);
                if fm.is_some_and(|x| x >= INTERNAL_FORCE_BOUND_N) {
                    errs.push(format!("{name}: max internal force {fm:?} N >= {INTERNAL_FORCE_BOUND_N} N (not settled)"));
                }
            }
        }
    }
    if errs.is_empty() {
        Ok(())
    } else {
        Err(BenchError::Schema(errs.join("\n  ")))
    }
}

/// The shape, marked when the run failed (its figures are then those of the part that ran).
fn shape_cell(c: &Value) -> String {
    let s = c["shape"].as_str().unwrap_or("").to_string();
    if c["ok"].as_bool() == Some(true) {
        s
    } else {
        format!("{s} (FAILED)")
    }
}

fn fx(x: f64, d: usize) -> String {
    if x.is_finite() {
        format!("{x:.d$}")
    } else {
        "-".into()
    }
}

/// The short table (markdown) of a results.json.
pub fn table(r: &Value) -> String {
    let mut s = String::new();
    let m = &r["machine"];
    s.push_str(&format!(
        "coop-bench ({} mode), {} cores, load {} before / {} after{}\n\n",
        r["mode"].as_str().unwrap_or("?"),
        m["cores"],
        m["load_before"],
        m["load_after"],
        match r["repeat"].as_u64() {
            Some(n) if n > 1 =>
                format!("; every case run {n} times: its median run, (min-max) of the runs"),
            _ => String::new(),
        }
    ));
    s.push_str("Lockstep, paper team (4 arms): simulated s per wall s\n\n| shape | speed | CPU s / sim s | UDP datagrams per step | CPU per arm | peak RSS max (MiB) | processes |\n|---|---|---|---|---|---|---|\n");
    let lockstep_row = |c: &Value, suffix: &str| {
        format!(
            "| {}{suffix} | {} | {} | {} | {} | {} | {} |\n",
            shape_cell(c),
            with_range(c, "speed", format!("{}x", fx(num(c, "speed"), 2)), 1.0, 2),
            fx(num(c, "cpu_s_per_sim_s"), 3),
            fx(num(c, "udp_datagrams_per_step"), 1),
            fx(num(c, "cpu_per_arm"), 3),
            fx(num(c, "peak_rss_mib_max"), 1),
            c["processes"].as_array().map_or(0, |a| a.len())
        )
    };
    for c in cases(r, "lockstep") {
        s.push_str(&lockstep_row(c, ""));
    }
    for c in cases(r, "recording") {
        s.push_str(&lockstep_row(c, " + recorder component"));
        s.push_str(&format!(
            "\nRecorded (recorder component, in memory): {} messages on {} topics, {} missing from the bag\n\n",
            c["recording"]["messages"], c["recording"]["topics"], c["recording"]["missing"]
        ));
    }
    s.push_str("\nRealtime 1 kHz, paper team: cycles with every reference on time; sensor-to-reference latency (worst arm)\n\n| shape | on time | late cycles | missed cycles | median us | p99 us | p99.9 us | max us | CPU s / s |\n|---|---|---|---|---|---|---|---|---|\n");
    for c in cases(r, "realtime") {
        let l = &c["latency_worst_arm_us"];
        let rt = &c["realtime"];
        s.push_str(&format!(
            "| {} | {} | {} | {} | {} | {} | {} | {} | {} |\n",
            shape_cell(c),
            with_range(
                c,
                "on_time_share",
                format!(
                    "{} %",
                    fx(rt["on_time_share"].as_f64().unwrap_or(f64::NAN) * 100.0, 2)
                ),
                100.0,
                2
            ),
            rt["late_cycles"],
            rt["missed_cycles"],
            fx(num(l, "median"), 0),
            fx(num(l, "p99"), 0),
            fx(num(l, "p999"), 0),
            fx(num(l, "max"), 0),
            fx(num(c, "cpu_s_per_sim_s"), 2),
        ));
    }
    s.push_str("\nScaling, generated teams, lockstep\n\n| arms | shape | speed | arms x speed | vs 4 arms | CPU per arm (s / sim s) | max abs(f_int) N |\n|---|---|---|---|---|---|---|\n");
    for c in cases(r, "scaling") {
        let shape = c["shape"].as_str().unwrap_or("");
        let base =
            find(r, "scaling", shape, Some(4)).map_or(f64::NAN, |b| num(b, "arm_throughput"));
        s.push_str(&format!(
            "| {} | {} | {} | {} | {} | {} | {} |\n",
            c["arms"],
            shape_cell(c),
            with_range(c, "speed", format!("{}x", fx(num(c, "speed"), 2)), 1.0, 2),
            fx(num(c, "arm_throughput"), 2),
            fx(num(c, "arm_throughput") / base, 2),
            fx(num(c, "cpu_per_arm"), 3),
            fx(num(c, "internal_force_max_n"), 2),
        ));
    }
    if let Some(g) = r["goals"].as_array() {
        s.push_str("\nGoals\n\n| goal | measured | target | met |\n|---|---|---|---|\n");
        for x in g {
            s.push_str(&format!(
                "| {} | {} | {} | {} |\n",
                x["goal"].as_str().unwrap_or(""),
                fx(num(x, "measured"), 4),
                x["target"].as_str().unwrap_or(""),
                if x["met"].as_bool() == Some(true) {
                    "yes"
                } else {
                    "NO"
                }
            ));
        }
    }
    let failed: Vec<&str> = ["lockstep", "recording", "realtime", "scaling"]
        .iter()
        .flat_map(|g| cases(r, g))
        .filter(|c| c["ok"].as_bool() != Some(true))
        .map(|c| c["name"].as_str().unwrap_or("?"))
        .collect();
    if !failed.is_empty() {
        s.push_str(&format!("\nFAILED runs: {}\n", failed.join(", ")));
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    fn lockstep(speed: f64, ok: bool) -> Value {
        json!({ "ok": ok, "speed": speed, "cpu_s_per_sim_s": 1.0 / speed })
    }

    #[test]
    fn the_median_run_of_a_repeated_case_carries_every_run_and_the_range() {
        // odd count: the middle speed; the failed run counts neither for the median nor the range
        let v = median_run(vec![
            lockstep(1.2, true),
            lockstep(9.0, false),
            lockstep(1.6, true),
            lockstep(1.4, true),
        ]);
        assert_eq!(v["speed"], 1.4);
        assert_eq!(v["median_of"], 4);
        assert_eq!(v["range"]["speed"], json!([1.2, 1.6]));
        let speeds: Vec<f64> = v["repeats"]
            .as_array()
            .unwrap()
            .iter()
            .map(|r| r["speed"].as_f64().unwrap())
            .collect();
        assert_eq!(speeds, [1.2, 9.0, 1.6, 1.4], "every run, in run order");
        // even count: the lower middle
        assert_eq!(
            median_run(vec![lockstep(2.0, true), lockstep(1.0, true)])["speed"],
            1.0
        );
        // realtime runs are ranked by the on-time share, not the speed
        let rt = |share: f64, speed: f64| {
            json!({ "ok": true, "speed": speed, "realtime": { "on_time_share": share },
                    "latency_worst_arm_us": { "p99": 900.0 } })
        };
        let v = median_run(vec![rt(0.97, 1.0), rt(0.99, 0.9), rt(0.95, 1.1)]);
        assert_eq!(v["realtime"]["on_time_share"], 0.97);
        assert_eq!(v["range"]["on_time_share"], json!([0.95, 0.99]));
        let cell = with_range(&v, "on_time_share", "97.00 %".into(), 100.0, 2);
        assert_eq!(cell, "97.00 % (95.00-99.00)");
        // the median run's log directory, and every run's beside its figures
        let logged = |speed: f64, k: usize| {
            let mut v = lockstep(speed, true);
            v["log_dir"] = json!(format!("logs/case/run{k}"));
            v
        };
        let v = median_run(vec![logged(1.0, 1), logged(3.0, 2), logged(2.0, 3)]);
        assert_eq!(v["log_dir"], "logs/case/run3");
        let dirs: Vec<&str> = v["repeats"]
            .as_array()
            .unwrap()
            .iter()
            .map(|r| r["log_dir"].as_str().unwrap())
            .collect();
        assert_eq!(dirs, ["logs/case/run1", "logs/case/run2", "logs/case/run3"]);
        // one run: unchanged, no range
        let one = median_run(vec![lockstep(3.0, true)]);
        assert_eq!(one, lockstep(3.0, true));
        assert_eq!(with_range(&one, "speed", "3.00x".into(), 1.0, 2), "3.00x");
    }
}
