//! The README's node main(), compiled so it stays true.

use coop_msgs::geometry_msgs::WrenchStamped;
use coop_runtime::{log_info, params::Param, qos, select, Container, RuntimeError};
use std::{process::ExitCode, time::Duration};

fn run() -> Result<(), RuntimeError> {
    let c = Container::from_env()?; // --ros-args, ROS_DOMAIN_ID, discovery range, SIGINT/SIGTERM
    let node = c
        .node("arm") // -r __node:=, -r __ns:= apply
        .declare(
            Param::f64("stiffness", 200.0)
                .range(0.0, 1e4, 0.0)
                .description("K [N/m]"),
        )
        .declare(Param::f64("sample_time", 0.001).read_only())
        .validator(|p| match (p.f64("stiffness"), p.f64("sample_time")) {
            (Some(k), Some(ts)) if ts * ts * k > 24.0 => Err(format!("K={k} unstable at Ts={ts}")),
            _ => Ok(()),
        })
        .build()?; // bad file / -p / validation: Err naming file+param
    let k = node.param::<f64>("stiffness")?; // lock-free, sees `ros2 param set`
    let wrench = node.subscription::<WrenchStamped>("wrench", qos::sensor_data())?;
    let out = node.publisher::<WrenchStamped>("~/filtered", qos::reliable_state())?;
    let stop = c.shutdown().clone();
    loop {
        select! {
            recv(stop.receiver()) -> _ => break,
            recv(wrench.receiver()) -> m => { let mut m = m.unwrap(); m.wrench.force.x *= k.get(); out.publish(m)?; }
            default(Duration::from_millis(100)) => log_info!(node.logger(), "no wrench"),
        }
    }
    c.close(Duration::from_millis(300)); // reliable writers get a moment to deliver
    Ok(())
}

fn main() -> ExitCode {
    match run() {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("arm: error: {e}");
            ExitCode::from(2)
        }
    }
}
