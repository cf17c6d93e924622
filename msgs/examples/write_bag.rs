//! Writes a small rosbag2 bag (MCAP storage) of a wrench topic and /clock:
//! `cargo run -p coop_msgs --features bag --example write_bag -- /tmp/my_bag`
//! then `ros2 bag info /tmp/my_bag` (or open the .mcap in Foxglove).

use coop_msgs::bag::{BagWriter, QosProfile};
use coop_msgs::builtin_interfaces::Time;
use coop_msgs::geometry_msgs::WrenchStamped;
use coop_msgs::rosgraph_msgs::Clock;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let dir = std::env::args()
        .nth(1)
        .ok_or("usage: write_bag BAG_DIR (must not exist or be empty)")?;
    let mut bag = BagWriter::create(&dir)?;
    let clock = bag.add_typed_topic::<Clock>("/clock", &[QosProfile::best_effort(1)])?;
    let wrench =
        bag.add_typed_topic::<WrenchStamped>("/arm1/wrench", &[QosProfile::reliable(10)])?;
    let t0: u64 = 1_700_000_000_000_000_000;
    for k in 0..1000u64 {
        let stamp = Time::from_nanos((k * 1_000_000) as i64);
        let t = t0 + k * 1_000_000;
        bag.write_msg(
            clock,
            t,
            t,
            &Clock {
                clock: stamp.clone(),
            },
        )?;
        let mut w = WrenchStamped::default();
        w.header.stamp = stamp;
        w.header.frame_id = "arm1_ft_sensor".into();
        w.wrench.force.x = (k as f64 * 0.01).sin();
        bag.write_msg(wrench, t, t, &w)?;
    }
    let meta = bag.finish()?;
    println!("{dir}: {} messages", meta.message_count);
    Ok(())
}
