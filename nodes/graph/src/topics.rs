//! Topic names and types (ARCHITECTURE.md, Topic graph). Names are templates: `{arm}` is an arm's
//! namespace (`arm1`), `{platform}` a platform's (`platform1`), `{robot}` a robot's (`robot1`).

/// QoS preset of a topic, as the runtime maps it onto DDS.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Qos {
    /// Best effort, keep last 5, volatile: high-rate sensor data.
    SensorData,
    /// Reliable, keep last 10, volatile: commands and state.
    Reliable,
    /// Reliable, transient local, keep last 1: descriptions late joiners need.
    Latched,
}

impl Qos {
    pub fn as_str(self) -> &'static str {
        match self {
            Qos::SensorData => "sensor data (best effort, depth 5)",
            Qos::Reliable => {
                "reliable (depth 10; the writer keeps a history for late joiners that ask for it)"
            }
            Qos::Latched => "latched (reliable, transient local, depth 1)",
        }
    }
}

/// One topic of the graph.
#[derive(Clone, Copy, Debug)]
pub struct TopicSpec {
    /// Name template (absolute after substitution).
    pub name: &'static str,
    /// ROS 2 type name, `pkg/msg/Type`.
    pub type_name: &'static str,
    pub publisher: &'static str,
    pub subscribers: &'static str,
    pub qos: Qos,
    /// What it carries, with the paper's equation.
    pub content: &'static str,
}

pub const CLOCK: &str = "/clock";
pub const OBJECT_DESIRED_POSE: &str = "/object/desired_pose";
pub const OBJECT_DESIRED_TWIST: &str = "/object/desired_twist";
pub const OBJECT_POSE: &str = "/object/pose";
pub const OBJECT_INTERNAL_WRENCH: &str = "/object/internal_wrench";
pub const OBJECT_DESCRIPTION: &str = "/object/robot_description";
pub const TEAM_STATUS: &str = "/team/status";
pub const TEAM_RESUME: &str = "/team/resume";
pub const TEAM_MARKERS: &str = "/team/markers";
pub const DIAGNOSTICS: &str = "/diagnostics";
pub const TF: &str = "/tf";
/// The default recorder node's status ([`crate::recorder_status::status_topic`] of `/recorder`).
pub const RECORDER_STATUS: &str = "/recorder/status";

/// `/{arm}/joint_states`
pub fn joint_states(arm: &str) -> String {
    format!("/{arm}/joint_states")
}
/// `/{arm}/wrench`
pub fn wrench(arm: &str) -> String {
    format!("/{arm}/wrench")
}
/// `/{arm}/joint_reference`
pub fn joint_reference(arm: &str) -> String {
    format!("/{arm}/joint_reference")
}
/// `/{arm}/ee_pose`
pub fn ee_pose(arm: &str) -> String {
    format!("/{arm}/ee_pose")
}
/// `/{arm}/sensor_offset`
pub fn sensor_offset(arm: &str) -> String {
    format!("/{arm}/sensor_offset")
}
/// `/{arm}/grasp_estimate`
pub fn grasp_estimate(arm: &str) -> String {
    format!("/{arm}/grasp_estimate")
}
/// `/{platform}/cmd_vel`
pub fn cmd_vel(platform: &str) -> String {
    format!("/{platform}/cmd_vel")
}
/// `/{platform}/ee_compensation`
pub fn ee_compensation(platform: &str) -> String {
    format!("/{platform}/ee_compensation")
}
/// `/{platform}/odom`
pub fn odom(platform: &str) -> String {
    format!("/{platform}/odom")
}
/// `/{platform}/ground_truth`
pub fn ground_truth(platform: &str) -> String {
    format!("/{platform}/ground_truth")
}
/// `/{robot}/robot_description`
pub fn robot_description(robot: &str) -> String {
    format!("/{robot}/robot_description")
}

/// The whole graph.
pub const TOPICS: &[TopicSpec] = &[
    TopicSpec {
        name: CLOCK,
        type_name: "rosgraph_msgs/msg/Clock",
        publisher: "sim_bridge",
        subscribers: "all",
        qos: Qos::Reliable,
        content: "simulated time",
    },
    TopicSpec {
        name: OBJECT_DESIRED_POSE,
        type_name: "geometry_msgs/msg/PoseStamped",
        publisher: "object_trajectory",
        subscribers: "arms",
        qos: Qos::Reliable,
        content: "desired object pose x_obj,d (5)",
    },
    TopicSpec {
        name: OBJECT_DESIRED_TWIST,
        type_name: "geometry_msgs/msg/TwistStamped",
        publisher: "object_trajectory",
        subscribers: "arms",
        qos: Qos::Reliable,
        content: "desired object twist in the object frame (5)",
    },
    TopicSpec {
        name: "/{arm}/joint_states",
        type_name: "sensor_msgs/msg/JointState",
        publisher: "sim_bridge",
        subscribers: "arm",
        qos: Qos::Reliable,
        content: "q_i, q_i-dot (encoders)",
    },
    TopicSpec {
        name: "/{arm}/wrench",
        type_name: "geometry_msgs/msg/WrenchStamped",
        publisher: "sim_bridge",
        subscribers: "arm",
        qos: Qos::Reliable,
        content: "wrist F/T sensor: wrench on the end effector, sensor frame",
    },
    TopicSpec {
        name: "/{arm}/joint_reference",
        type_name: "trajectory_msgs/msg/JointTrajectory",
        publisher: "arm",
        subscribers: "sim_bridge",
        qos: Qos::Reliable,
        content: "q_r, q_r-dot, q_r-ddot (15), tracked by computed torque (12)-(13)",
    },
    TopicSpec {
        name: "/{arm}/sensor_offset",
        type_name: "geometry_msgs/msg/WrenchStamped",
        publisher: "arm",
        subscribers: "internal_wrench, recorder",
        qos: Qos::Latched,
        content: "the wrist sensor's offset the arm subtracts (its tare, coop_control::tare), sensor frame; on every change, stamped with its step",
    },
    TopicSpec {
        name: "/{arm}/ee_pose",
        type_name: "geometry_msgs/msg/PoseStamped",
        publisher: "arm",
        subscribers: "base_coordinator",
        qos: Qos::Reliable,
        content: "x_i in the platform frame",
    },
    TopicSpec {
        name: "/{platform}/cmd_vel",
        type_name: "geometry_msgs/msg/TwistStamped",
        publisher: "base_coordinator (realtime, in a stop: the supervisor for a silent one)",
        subscribers: "sim_bridge, supervisor",
        qos: Qos::Reliable,
        content: "platform velocity (32), stamped with its step",
    },
    TopicSpec {
        name: "/{platform}/ee_compensation",
        type_name: "geometry_msgs/msg/TwistStamped",
        publisher: "base_coordinator (realtime, in a stop: the supervisor for a silent one)",
        subscribers: "its two arms",
        qos: Qos::Reliable,
        content: "delta x-dot_i,b (33)",
    },
    TopicSpec {
        name: "/{platform}/odom",
        type_name: "nav_msgs/msg/Odometry",
        publisher: "sim_bridge",
        subscribers: "anyone",
        qos: Qos::Reliable,
        content: "platform pose (30) as its odometry says: the wheel encoders' dead reckoning with the nominal radius where the world models wheels (drifts), else the true pose",
    },
    TopicSpec {
        name: "/{platform}/ground_truth",
        type_name: "nav_msgs/msg/Odometry",
        publisher: "sim_bridge",
        subscribers: "analysis, recorder",
        qos: Qos::Reliable,
        content: "the simulator's true platform pose and body twist, every step (what Gazebo's p3d plugin gives)",
    },
    TopicSpec {
        name: OBJECT_POSE,
        type_name: "geometry_msgs/msg/PoseStamped",
        publisher: "sim_bridge",
        subscribers: "anyone",
        qos: Qos::Reliable,
        content: "true object pose",
    },
    TopicSpec {
        name: TF,
        type_name: "tf2_msgs/msg/TFMessage",
        publisher: "sim_bridge",
        subscribers: "anyone",
        qos: Qos::Reliable,
        content: "world, platforms, arm links, object",
    },
    TopicSpec {
        name: "/{robot}/robot_description",
        type_name: "std_msgs/msg/String",
        publisher: "sim_bridge",
        subscribers: "Foxglove, RViz",
        qos: Qos::Latched,
        content: "URDF of each robot",
    },
    TopicSpec {
        name: OBJECT_DESCRIPTION,
        type_name: "std_msgs/msg/String",
        publisher: "sim_bridge (object_description)",
        subscribers: "RViz, Foxglove, Lichtblick",
        qos: Qos::Latched,
        content: "URDF of the object (the paper's 1.20 m x 0.80 m frame with its handholds), drawn in the object frame",
    },
    TopicSpec {
        name: OBJECT_INTERNAL_WRENCH,
        type_name: "coop_msgs/msg/InternalWrenchArray",
        publisher: "internal_wrench",
        subscribers: "anyone",
        qos: Qos::Reliable,
        content: "f_int per arm (24)",
    },
    TopicSpec {
        name: "/{arm}/grasp_estimate",
        type_name: "coop_msgs/msg/GraspEstimate",
        publisher: "arm (grasp_estimation.enabled)",
        subscribers: "recorder, anyone",
        qos: Qos::Reliable,
        content: "online grasp estimate rho_i, eta_i and its convergence state (issue 9)",
    },
    TopicSpec {
        name: TEAM_STATUS,
        type_name: "coop_msgs/msg/TeamStatus",
        publisher: "supervisor",
        subscribers: "sim_bridge, object_trajectory, base_coordinators, anyone",
        qos: Qos::Latched,
        content: "team state (waiting, running, holding, stopped) and why; again every 50 ms (the fail safe's heartbeat)",
    },
    TopicSpec {
        name: TEAM_RESUME,
        type_name: "std_msgs/msg/String",
        publisher: "operator (ros2 topic pub --once)",
        subscribers: "supervisor",
        qos: Qos::Reliable,
        content: "explicit resume after a safe stop (data: why); restarting a node never resumes",
    },
    TopicSpec {
        name: TEAM_MARKERS,
        type_name: "visualization_msgs/msg/MarkerArray",
        publisher: "markers (launch_scripts/team.sh --markers)",
        subscribers: "RViz, Foxglove, Lichtblick, recorder",
        qos: Qos::Reliable,
        content: "every `period` of the node clock: the object frame's outline, each arm's internal force f_int,i (24) as an arrow from its grasp point rho_i, the desired and actual object paths, the team status",
    },
    TopicSpec {
        name: DIAGNOSTICS,
        type_name: "diagnostic_msgs/msg/DiagnosticArray",
        publisher: "arms, base_coordinators, sim_bridge",
        subscribers: "anyone (rqt_runtime_monitor, Foxglove)",
        qos: Qos::Reliable,
        content: "1 Hz: dropped inputs per topic and reason, holding / fault state",
    },
    TopicSpec {
        name: RECORDER_STATUS,
        type_name: "diagnostic_msgs/msg/DiagnosticArray",
        publisher: "recorder_node (a recorder process over DDS)",
        subscribers: "supervisor (`recorder.node` set)",
        qos: Qos::Latched,
        content: "per recorded topic: no message yet, from the first message, or how many are missing (`coop_graph::recorder_status`)",
    },
];

/// The README's topic table.
pub fn topic_table() -> String {
    let rows: Vec<Vec<String>> = TOPICS
        .iter()
        .map(|t| {
            vec![
                format!("`{}`", t.name),
                format!("`{}`", t.type_name),
                format!("{} -> {}", t.publisher, t.subscribers),
                t.qos.as_str().to_string(),
                t.content.to_string(),
            ]
        })
        .collect();
    crate::markdown_table(
        &["topic", "type", "from -> to", "QoS", "content (paper eq.)"],
        &rows,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_are_unique_and_absolute() {
        let mut names: Vec<&str> = TOPICS.iter().map(|t| t.name).collect();
        assert!(names.iter().all(|n| n.starts_with('/')));
        names.sort();
        let n = names.len();
        names.dedup();
        assert_eq!(n, names.len());
    }

    #[test]
    fn templates_match_builders() {
        let has = |n: &str| TOPICS.iter().any(|t| t.name == n);
        for built in [
            joint_states("{arm}"),
            wrench("{arm}"),
            joint_reference("{arm}"),
            ee_pose("{arm}"),
            sensor_offset("{arm}"),
            grasp_estimate("{arm}"),
            cmd_vel("{platform}"),
            ee_compensation("{platform}"),
            odom("{platform}"),
            ground_truth("{platform}"),
            robot_description("{robot}"),
        ] {
            assert!(has(&built), "{built} missing from TOPICS");
        }
    }

    #[test]
    fn type_names_are_ros2_style() {
        for t in TOPICS {
            let parts: Vec<&str> = t.type_name.split('/').collect();
            assert_eq!(parts.len(), 3, "{}", t.type_name);
            assert_eq!(parts[1], "msg");
        }
    }
}

#[cfg(test)]
mod readme {
    /// The README's topic table is the generated one, letter for letter.
    #[test]
    fn readme_holds_the_generated_topic_table() {
        let readme =
            std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../../README.md"))
                .expect("README.md at the workspace root");
        let begin = readme
            .find("<!-- topics:begin -->\n")
            .expect("topics:begin marker");
        let end = readme
            .find("<!-- topics:end -->")
            .expect("topics:end marker");
        let table = &readme[begin + "<!-- topics:begin -->\n".len()..end];
        assert_eq!(
            table,
            super::topic_table(),
            "README topic table is stale: regenerate with `cargo run -p coop_graph -- topics`"
        );
    }
}
