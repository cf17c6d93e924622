//! `recorder_node`: records topics into a rosbag2 bag folder (MCAP), like
//! `ros2 bag record -s mcap`. See the crate docs and `recorder_node --help`.
//!
//! Exit codes: 0 after a clean stop (SIGINT/SIGTERM; the bag is finished), 2 for a bad
//! configuration, 1 when recording failed (e.g. the disk is full; the message names the file).

fn main() {
    if std::env::args()
        .skip(1)
        .take_while(|a| a != "--ros-args")
        .any(|a| a == "-h" || a == "--help")
    {
        println!("{}", coop_recorder::config::USAGE);
        let names: Vec<String> = coop_recorder::declarations()
            .iter()
            .map(|p| p.name().to_string())
            .collect();
        println!(
            "parameters: {} (see coop_recorder::config)",
            names.join(", ")
        );
        return;
    }
    let code = match coop_runtime::RosArgs::from_env()
        .map_err(|e| coop_recorder::RecorderError::Runtime(e.into()))
        .and_then(coop_recorder::node::run_node)
    {
        Ok(_) => 0,
        Err(e) => {
            eprintln!("recorder_node: error: {e}");
            e.exit_code()
        }
    };
    std::process::exit(code);
}
