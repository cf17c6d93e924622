//! Demo node of the runtime, used by the interop tests.
//!
//! Node `demo`: parameters of every type (a validated f64 `stiffness` with range and an
//! impedance stability check at `sample_time`), echoes `input` (std_msgs/String) to
//! `output` as "echo: <data>", publishes `wrench` (geometry_msgs/WrenchStamped) at `rate_hz`
//! with force = (stiffness, damping, mass) so a parameter set is visible on the wire.
//! With the user argument `--with-relay`, a second node `relay` in the same container
//! (same participant) takes `output` in memory and republishes it on `relay_out` as
//! "relay: <data>".
//! With `--extra-params N [--extra-len L]`, the node also declares N f64-array parameters
//! `extra_00`, `extra_01`, ... of L elements each (default 16), so a `ros2 param dump`
//! reply can be made as large as a test needs.
//!
//! Exit codes: 0 on SIGINT/SIGTERM, 2 on bad arguments or parameters.

use std::process::ExitCode;
use std::time::{Duration, Instant};

use coop_msgs::geometry_msgs::WrenchStamped;
use coop_msgs::std_msgs::{Header, String as StringMsg};
use coop_runtime::errors::ArgsError;
use coop_runtime::params::{Param, ParamView};
use coop_runtime::{log_info, log_throttle, qos, select, Container, LogLevel, RuntimeError};

/// Stability of the impedance M x'' + D x' + K x = f discretised with semi-implicit Euler at
/// step `ts` (x_{k+1} = x_k + ts v_{k+1}): characteristic polynomial
/// z^2 - (2 - ts D/M - ts^2 K/M) z + (1 - ts D/M); the Jury conditions give
/// K > 0, 0 < ts D/M < 2 and 2 ts D + ts^2 K < 4 M.
fn impedance_stable(m: f64, d: f64, k: f64, ts: f64) -> Result<(), String> {
    if k <= 0.0 || d <= 0.0 || m <= 0.0 {
        return Err(format!(
            "impedance needs mass, damping and stiffness > 0 (M={m}, D={d}, K={k})"
        ));
    }
    if ts * d / m >= 2.0 || 2.0 * ts * d + ts * ts * k >= 4.0 * m {
        return Err(format!(
            "stiffness {k} makes the impedance unstable at Ts={ts} s (M={m}, D={d}: need 2 Ts D + Ts^2 K < 4 M, i.e. K < {:.1})",
            (4.0 * m - 2.0 * ts * d) / (ts * ts)
        ));
    }
    Ok(())
}

fn validate(v: &ParamView) -> Result<(), String> {
    let get = |n: &str| v.f64(n).ok_or_else(|| format!("{n} missing"));
    impedance_stable(
        get("mass")?,
        get("damping")?,
        get("stiffness")?,
        get("sample_time")?,
    )
}

fn run() -> Result<(), RuntimeError> {
    let c = Container::from_env()?;
    let user = &c.args().user_args;
    let with_relay = user.iter().any(|a| a == "--with-relay");
    let count_arg = |flag: &str, default: usize| -> Result<usize, RuntimeError> {
        match user.iter().position(|a| a == flag) {
            None => Ok(default),
            Some(i) => user
                .get(i + 1)
                .and_then(|v| v.parse().ok())
                .ok_or_else(|| ArgsError::MissingValue(flag.to_string()).into()),
        }
    };
    let extra_params = count_arg("--extra-params", 0)?;
    let extra_len = count_arg("--extra-len", 16)?;
    let mut builder = c.node("demo");
    for i in 0..extra_params {
        let values: Vec<f64> = (0..extra_len)
            .map(|j| i as f64 + j as f64 * 0.001)
            .collect();
        builder = builder.declare(
            Param::f64_array(&format!("extra_{i:02}"), &values)
                .description("Extra parameter (size tests of the parameter services)"),
        );
    }
    let node = builder
        .declare(
            Param::f64("stiffness", 200.0)
                .range(0.0, 10000.0, 0.0)
                .description("Translational impedance stiffness K [N/m]")
                .constraints("2 Ts D + Ts^2 K < 4 M (discrete stability)"),
        )
        .declare(
            Param::f64("damping", 20.0)
                .range(0.0, 1000.0, 0.0)
                .description("Translational impedance damping D [N s/m]"),
        )
        .declare(
            Param::f64("mass", 6.0)
                .range(0.01, 100.0, 0.0)
                .description("Apparent mass M [kg]"),
        )
        .declare(
            Param::f64("sample_time", 0.001)
                .range(1e-5, 0.1, 0.0)
                .description("Control period Ts [s]"),
        )
        .declare(
            Param::i64("rate_hz", 20)
                .int_range(1, 1000, 0)
                .description("Wrench publishing rate [Hz]"),
        )
        .declare(Param::string("frame_id", "demo_ft_sensor").description("Frame of the wrench"))
        .declare(
            Param::string("robot_name", "demo_robot")
                .read_only()
                .description("Fixed at start"),
        )
        .declare(Param::bool("enabled", true).description("Publish the wrench"))
        .declare(Param::f64_array("gains", &[1.0, 2.0, 3.0]))
        .declare(Param::i64_array("ids", &[1, 2]))
        .declare(Param::string_array("joint_names", &["j1", "j2"]))
        .declare(Param::bool_array("flags", &[true, false]))
        .validator(validate)
        .build()?;

    let stiffness = node.param::<f64>("stiffness")?;
    let damping = node.param::<f64>("damping")?;
    let mass = node.param::<f64>("mass")?;
    let rate = node.param::<i64>("rate_hz")?;
    let enabled = node.param::<bool>("enabled")?;
    let changes = node.params().subscribe();
    let mut frame_id = node.params().get_string("frame_id").unwrap_or_default();

    let input = node.subscription::<StringMsg>("input", qos::reliable_state())?;
    let output = node.publisher::<StringMsg>("output", qos::reliable_state())?;
    let wrench = node.publisher::<WrenchStamped>("wrench", qos::reliable_state())?;

    let relay = if with_relay {
        let r = c.node("relay").build()?;
        let sub = r.subscription::<StringMsg>(output.topic(), qos::reliable_state())?;
        let publ = r.publisher::<StringMsg>("relay_out", qos::reliable_state())?;
        log_info!(r.logger(), "relay up: {} -> {}", sub.topic(), publ.topic());
        Some((r, sub, publ))
    } else {
        None
    };

    log_info!(
        node.logger(),
        "demo up as {} on domain {} (localhost only: {}), input {}, output {}, wrench {}",
        node.fully_qualified_name(),
        c.domain_id(),
        c.localhost_only(),
        input.topic(),
        output.topic(),
        wrench.topic()
    );

    let stop = c.shutdown().clone();
    let never = coop_runtime::never::<StringMsg>();
    let relay_rx = relay
        .as_ref()
        .map(|(_, s, _)| s.receiver())
        .unwrap_or(&never);
    let mut next = Instant::now();
    let mut count: u64 = 0;
    loop {
        let timeout = next.saturating_duration_since(Instant::now());
        select! {
            recv(stop.receiver()) -> _ => break,
            recv(input.receiver()) -> m => {
                if let Ok(m) = m {
                    output.publish(StringMsg { data: format!("echo: {}", m.data) })?;
                }
            }
            recv(relay_rx) -> m => {
                if let (Ok(m), Some((_, _, p))) = (m, &relay) {
                    p.publish(StringMsg { data: format!("relay: {}", m.data) })?;
                }
            }
            default(timeout) => {
                while let Ok(ch) = changes.try_recv() {
                    log_info!(node.logger(), "parameter {} set to {:?}", ch.name, ch.value);
                    if ch.name == "frame_id" {
                        frame_id = node.params().get_string("frame_id").unwrap_or_default();
                    }
                }
                if enabled.get() {
                    count += 1;
                    let (sec, nanosec) = node.clock().now();
                    let mut w = WrenchStamped {
                        header: Header::default(),
                        ..Default::default()
                    };
                    w.header.stamp.sec = sec;
                    w.header.stamp.nanosec = nanosec;
                    w.header.frame_id = frame_id.clone();
                    w.wrench.force.x = stiffness.get();
                    w.wrench.force.y = damping.get();
                    w.wrench.force.z = mass.get();
                    w.wrench.torque.z = count as f64;
                    wrench.publish(w)?;
                    log_throttle!(node.logger(), LogLevel::Info, Duration::from_secs(2),
                        "published {count} wrenches (K = {})", stiffness.get());
                }
                next += Duration::from_secs_f64(1.0 / rate.get().max(1) as f64);
                if next < Instant::now() {
                    next = Instant::now();
                }
            }
        }
    }
    log_info!(node.logger(), "shutting down after {count} wrenches");
    c.close(Duration::from_millis(300));
    Ok(())
}

fn main() -> ExitCode {
    match run() {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("coop_demo_node: error: {e}");
            ExitCode::from(2)
        }
    }
}
