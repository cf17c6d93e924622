# The parameters of recorder: each written once (type, default, bounds, read-only, description), in the
# format of ros2_controllers' generate_parameter_library. `cargo run -p coop_param_schema -- --write`
# generates from this file the node's src/parameters_generated.rs (its declarations and typed Params),
# its role-default file under params/ and its table in the README; a test fails when one differs.
recorder:
  output:
    type: string
    default_value: ""
    read_only: true
    description: "Bag folder to create (must not exist or be empty); default rosbag2_YYYY_MM_DD-HH_MM_SS"
  topics:
    type: string_array
    default_value: []
    read_only: true
    description: "Topics to record (absolute, or relative to /)"
  all:
    type: bool
    default_value: false
    read_only: true
    description: "Record every topic that appears (known types)"
  regex:
    type: string
    default_value: ""
    read_only: true
    description: "Also record topics whose full name matches this regex (whole name)"
  exclude:
    type: string
    default_value: ""
    read_only: true
    description: "Do not record topics matching this regex (with all/regex)"
  compression:
    type: string
    default_value: "zstd"
    read_only: true
    description: "Chunk compression: zstd, lz4 or none"
  chunk_size:
    type: int
    default_value: 786432
    read_only: true
    description: "Target uncompressed chunk size [bytes]"
    validation:
      bounds<>: [4096, 1073741824]
  flush_interval:
    type: double
    default_value: 1.0
    read_only: true
    description: "Finish and flush the current chunk at least this often [s] (what a SIGKILL can lose)"
    validation:
      bounds<>: [0.01, 1.0]
  queue_depth:
    type: int
    default_value: 1000
    read_only: true
    description: "History depth of each DDS reader (samples held between takes); in a container, the messages each topic's batch holds between two takes of the recorder"
    validation:
      bounds<>: [1, 100000]
  discovery_period:
    type: double
    default_value: 0.1
    read_only: true
    description: "How often to look for new topics [s]"
    validation:
      bounds<>: [0.01, 10.0]
  reliability:
    type: string
    default_value: "auto"
    read_only: true
    description: "auto: reliable when every publisher offers reliable (loses nothing, as rosbag2; a reliable reader acknowledges, so a recorder starved of CPU can slow reliable publishers); best_effort: never back-pressures publishers, may miss samples (counted from sequence gaps)"
  summary_file:
    type: string
    default_value: ""
    read_only: true
    description: "Write the recording's per-topic counts (published, in the bag, missing) as JSON to this file at the end (empty: none)"
  publisher_counts:
    type: string
    default_value: ""
    read_only: true
    description: "Directory of the team processes' publish counts (COOP_PUBLISHED_REPORT, written as each closes: published, and of those written to DDS); when set, a topic they count has its published messages from them, exact, instead of from the newest sequence numbers the recorder took (a lower bound when the last samples are lost), and those never sent (no reader outside the publisher yet) apart from the missing. Stop the recorder after the team (empty: sequence numbers only)"
  queue_full:
    type: string
    default_value: "wait"
    read_only: true
    description: "In a container (the recorder as a component): what a publish does when its topic's batch is full: wait (lockstep: the bag loses nothing, the step waits for the recorder) or drop (realtime: the control path never waits; the drops are counted)"
  msg_paths:
    type: string_array
    default_value: []
    read_only: true
    description: "Share directories holding PKG/msg/TYPE.msg for types coop_msgs does not know (searched before AMENT_PREFIX_PATH/share)"
