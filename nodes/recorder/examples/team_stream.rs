//! A load generator shaped like the paper's team at 1 kHz: per arm `joint_states`
//! (sensor_msgs/JointState, 7 joints), `wrench` (geometry_msgs/WrenchStamped) and
//! `joint_reference` (trajectory_msgs/JointTrajectory, one point), reliable keep-last 10, from
//! one coop_runtime container (one DDS participant), on absolute deadlines.
//!
//!   cargo run --release -p coop_recorder --example team_stream -- \
//!       [--arms 4] [--rate 1000] [--duration 10] [--pad BYTES] [--wait-subscribers S]
//!
//! `--rate 0` publishes as fast as it can; `--pad` adds BYTES to every frame_id (bigger
//! messages, for MB/s). Prints one JSON line: messages and bytes published, elapsed, steps late,
//! samples the writers refused (\"would block\").
//! tests/python/recorder_measure.py drives it against recorder_node.

use std::time::{Duration, Instant};

use coop_msgs::builtin_interfaces::{Duration as RosDuration, Time};
use coop_msgs::geometry_msgs::{Vector3, Wrench, WrenchStamped};
use coop_msgs::sensor_msgs::JointState;
use coop_msgs::std_msgs::Header;
use coop_msgs::trajectory_msgs::{JointTrajectory, JointTrajectoryPoint};
use coop_runtime::{qos, Container, RosArgs};

fn arg<T: std::str::FromStr>(args: &[String], flag: &str, default: T) -> T {
    args.iter()
        .position(|a| a == flag)
        .and_then(|i| args.get(i + 1))
        .map(|v| {
            v.parse()
                .unwrap_or_else(|_| panic!("{flag}: cannot parse '{v}'"))
        })
        .unwrap_or(default)
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let arms: usize = arg(&args, "--arms", 4);
    let rate: f64 = arg(&args, "--rate", 1000.0);
    let duration: f64 = arg(&args, "--duration", 10.0);
    let pad: usize = arg(&args, "--pad", 0);
    let wait: f64 = arg(&args, "--wait-subscribers", 3.0);
    let c = Container::new(
        RosArgs::default(),
        coop_runtime::ContainerOptions::default(),
    )?;
    let node = c.node("team_stream").build()?;
    let mut pubs = vec![];
    for a in 1..=arms {
        let ns = format!("/arm{a}");
        pubs.push((
            node.publisher::<JointState>(&format!("{ns}/joint_states"), qos::reliable_state())?,
            node.publisher::<WrenchStamped>(&format!("{ns}/wrench"), qos::reliable_state())?,
            node.publisher::<JointTrajectory>(
                &format!("{ns}/joint_reference"),
                qos::reliable_state(),
            )?,
        ));
    }
    // the recorder discovers us and subscribes; give the readers time to match
    std::thread::sleep(Duration::from_secs_f64(wait));
    let names: Vec<String> = (1..=7).map(|j| format!("joint_{j}")).collect();
    let frame = format!("ft_sensor{}", "x".repeat(pad));
    let steps = (duration * if rate > 0.0 { rate } else { 1e9 }) as u64;
    let t0 = Instant::now();
    let (mut msgs, mut bytes, mut late, mut refused) = (0u64, 0u64, 0u64, 0u64);
    let mut k = 0u64;
    while k < steps {
        if rate <= 0.0 && t0.elapsed().as_secs_f64() >= duration {
            break;
        }
        let header = Header {
            stamp: Time {
                sec: (k / 1000) as i32,
                nanosec: ((k % 1000) * 1_000_000) as u32,
            },
            frame_id: frame.clone(),
        };
        let q: Vec<f64> = (0..7).map(|j| 0.1 * j as f64 + 1e-6 * k as f64).collect();
        for (js, w, jr) in &pubs {
            let m_js = JointState {
                header: header.clone(),
                name: names.clone(),
                position: q.clone(),
                velocity: q.clone(),
                effort: q.clone(),
            };
            let m_w = WrenchStamped {
                header: header.clone(),
                wrench: Wrench {
                    force: Vector3 {
                        x: k as f64,
                        y: 1.0,
                        z: -9.81,
                    },
                    torque: Vector3::default(),
                },
            };
            let m_jr = JointTrajectory {
                header: header.clone(),
                joint_names: names.clone(),
                points: vec![JointTrajectoryPoint {
                    positions: q.clone(),
                    velocities: q.clone(),
                    accelerations: q.clone(),
                    effort: vec![],
                    time_from_start: RosDuration::default(),
                }],
            };
            bytes += (coop_msgs::to_cdr(&m_js)?.len()
                + coop_msgs::to_cdr(&m_w)?.len()
                + coop_msgs::to_cdr(&m_jr)?.len()) as u64;
            // a reliable writer that cannot send refuses the sample ("would block"):
            // count it as not published and go on (this is a load generator)
            for ok in [js.publish(m_js), w.publish(m_w), jr.publish(m_jr)] {
                match ok {
                    Ok(()) => msgs += 1,
                    Err(_) => refused += 1,
                }
            }
        }
        k += 1;
        if rate > 0.0 {
            let next = t0 + Duration::from_secs_f64(k as f64 / rate);
            match next.checked_duration_since(Instant::now()) {
                Some(d) => std::thread::sleep(d),
                None => late += 1,
            }
        }
    }
    let elapsed = t0.elapsed().as_secs_f64();
    println!(
        "{{\"messages\": {msgs}, \"bytes\": {bytes}, \"steps\": {k}, \"elapsed\": {elapsed:.4}, \"late_steps\": {late}, \"refused\": {refused}, \"topics\": {}}}",
        3 * arms
    );
    // let reliable writers deliver what is unacknowledged
    c.close(Duration::from_millis(1500));
    Ok(())
}
