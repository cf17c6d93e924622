//! The recorder as a ROS node process: arguments, parameters, participant, signals.

use std::sync::Arc;
use std::time::{SystemTime, UNIX_EPOCH};

use coop_runtime::container::{domain_from_env, localhost_from_env};
use coop_runtime::params::yaml::load_file;
use coop_runtime::params::ParamStore;
use coop_runtime::{names, RosArgs, RuntimeError, Shutdown};
use ros2_client::dds::rustdds::DomainParticipantBuilder;
use ros2_client::{Context, NodeName, NodeOptions};

use crate::config::{declarations, short_form_rules, RecorderConfig, DEFAULT_NAME};
use crate::errors::RecorderError;
use crate::recorder::{LogFn, RecordSummary, Recorder};
use crate::status::StatusPublisher;
use coop_msgs::diagnostic_msgs::DiagnosticArray;

/// A stderr logger in the rcutils console format `[LEVEL] [secs.nanos] [logger]: text`.
pub fn stderr_logger(logger: String) -> LogFn {
    Arc::new(move |level: &str, msg: &str| {
        let t = SystemTime::now()
            .duration_since(UNIX_EPOCH)
            .unwrap_or_default();
        eprintln!(
            "[{level}] [{}.{:09}] [{logger}]: {msg}",
            t.as_secs(),
            t.subsec_nanos()
        );
    })
}

/// Resolves the node's names and parameters from ROS arguments (plus the short form).
pub fn configure(args: &RosArgs) -> Result<(String, String, RecorderConfig), RecorderError> {
    let mut rules = args.params.clone();
    rules.extend(short_form_rules(&args.user_args)?);
    let mut files = vec![];
    for f in &args.params_files {
        files.extend(load_file(f).map_err(RuntimeError::from)?);
    }
    let (ns, name) =
        names::resolve_node(DEFAULT_NAME, "/", &args.remaps).map_err(RuntimeError::from)?;
    let fqn = names::fully_qualified(&ns, &name);
    let store = ParamStore::build(
        &fqn,
        &[DEFAULT_NAME, name.as_str()],
        declarations(),
        None,
        &files,
        &rules,
    )
    .map_err(RuntimeError::from)?;
    Ok((ns, name, RecorderConfig::from_params(&store)?))
}

/// Runs the recorder node until SIGINT/SIGTERM: one DDS participant (domain from
/// `ROS_DOMAIN_ID`, loopback only with `ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST`), the ROS
/// node `/recorder` in the graph, the recording.
pub fn run_node(args: RosArgs) -> Result<RecordSummary, RecorderError> {
    let (ns, name, config) = configure(&args)?;
    let log = stderr_logger(names::logger_name(&ns, &name));
    let shutdown = Shutdown::new();
    shutdown
        .install_signal_handlers()
        .map_err(RuntimeError::from)?;
    let domain = domain_from_env()?;
    let mut b = DomainParticipantBuilder::new(domain);
    if localhost_from_env()? {
        b = b.with_only_networks([std::net::Ipv4Addr::LOCALHOST]);
    }
    let dp = b.build().map_err(RecorderError::dds)?;
    let ctx = Context::from_domain_participant(dp.clone()).map_err(RecorderError::dds)?;
    let node_name = NodeName::new(&ns, &name).map_err(RecorderError::dds)?;
    // the node makes the recorder visible in the ROS graph (`ros2 node list`)
    let mut node = ctx
        .new_node(
            node_name,
            NodeOptions::new()
                .enable_rosout(false)
                .start_parameter_services(false),
        )
        .map_err(RecorderError::dds)?;
    let status = status_publisher(&mut node, &names::fully_qualified(&ns, &name))?;
    let dir = config.output.clone();
    let summary_file = config.summary_file.clone();
    let recorder =
        Recorder::new(config, dp, shutdown.clone(), Arc::clone(&log))?.with_status(status);
    let summary = recorder.run(&shutdown)?;
    log("INFO", summary.report(&dir).trim_end());
    summary.write_json(summary_file.as_deref(), &dir, "dds")?;
    Ok(summary)
}

/// The latched `<node>/status` publisher ([`crate::status`]).
fn status_publisher(
    node: &mut ros2_client::Node,
    fqn: &str,
) -> Result<StatusPublisher, RecorderError> {
    let topic = coop_graph::recorder_status::status_topic(fqn);
    let name = ros2_client::Name::parse(&topic).map_err(RecorderError::dds)?;
    let qos = coop_runtime::qos::latched();
    let t = node
        .create_topic(
            &name,
            ros2_client::MessageTypeName::new("diagnostic_msgs", "DiagnosticArray"),
            &qos,
        )
        .map_err(RecorderError::dds)?;
    let p = node
        .create_publisher::<DiagnosticArray>(&t, Some(qos))
        .map_err(RecorderError::dds)?;
    Ok(StatusPublisher::new(p, fqn))
}
