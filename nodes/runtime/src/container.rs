//! The container: one DDS participant per process, many ROS nodes on it, messages between
//! them in memory, every topic still on DDS for outside peers.

use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::time::Duration;

use ros2_client::dds::rustdds::{DomainParticipantBuilder, RTPSEntity};

use crate::args::RosArgs;
use crate::clock::SimTime;
use crate::errors::RuntimeError;
use crate::link_faults::{LineReport, LinkFaultConfig, LinkFaults};
use crate::node::NodeBuilder;
use crate::params::yaml::{load_file, FileSection};
use crate::published::PublishedCounts;
use crate::pubsub::{prefix_of, LocalRegistry};
use crate::pump::Pump;
use crate::shutdown::Shutdown;

/// How to build the participant.
#[derive(Debug, Clone, Default)]
pub struct ContainerOptions {
    /// Domain (default: ROS_DOMAIN_ID, else 0).
    pub domain_id: Option<u16>,
    /// Keep discovery on 127.0.0.1 (default: ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST or
    /// ROS_LOCALHOST_ONLY=1).
    pub localhost_only: Option<bool>,
    /// Trigger the shutdown on SIGINT/SIGTERM (binaries: yes; tests: no).
    pub signal_handlers: bool,
}

impl ContainerOptions {
    /// Options for a node binary: environment defaults, signal handlers on.
    pub fn for_binary() -> Self {
        ContainerOptions {
            signal_handlers: true,
            ..Default::default()
        }
    }
}

/// `ROS_DOMAIN_ID` (unset or empty: 0).
pub fn domain_from_env() -> Result<u16, RuntimeError> {
    match std::env::var("ROS_DOMAIN_ID") {
        Err(_) => Ok(0),
        Ok(v) if v.trim().is_empty() => Ok(0),
        Ok(v) => match v.trim().parse::<u16>() {
            Ok(d) if d <= 232 => Ok(d),
            _ => Err(RuntimeError::Env {
                var: "ROS_DOMAIN_ID",
                value: v,
                reason: "expected an integer in 0..=232".into(),
            }),
        },
    }
}

/// Whether discovery stays on 127.0.0.1, from the environment as ROS 2 Jazzy defines it
/// ([`discovery_localhost`] of `ROS_AUTOMATIC_DISCOVERY_RANGE`, `ROS_LOCALHOST_ONLY`, `ROS_STATIC_PEERS`).
pub fn localhost_from_env() -> Result<bool, RuntimeError> {
    let var = |v: &str| std::env::var(v).unwrap_or_default();
    discovery_localhost(
        &var("ROS_AUTOMATIC_DISCOVERY_RANGE"),
        &var("ROS_LOCALHOST_ONLY"),
        &var("ROS_STATIC_PEERS"),
    )
}

/// Whether discovery stays on 127.0.0.1 (`true`) or reaches the subnet by multicast (`false`), given the
/// values of `ROS_AUTOMATIC_DISCOVERY_RANGE`, `ROS_LOCALHOST_ONLY` and `ROS_STATIC_PEERS` (empty: unset),
/// with rmw_fastrtps's meaning in Jazzy: `LOCALHOST`; `SUBNET`, `SYSTEM_DEFAULT` or unset (the subnet);
/// the deprecated `ROS_LOCALHOST_ONLY=1` when the range is unset. What RustDDS cannot do is refused, naming
/// the variable: `OFF` (no automatic discovery, static peers only) and any `ROS_STATIC_PEERS` (RustDDS has
/// no list of unicast initial peers), and a value ROS does not define.
///
/// ```
/// use coop_runtime::container::discovery_localhost;
/// assert_eq!(discovery_localhost("LOCALHOST", "", "").unwrap(), true);
/// assert_eq!(discovery_localhost("", "", "").unwrap(), false);
/// assert_eq!(discovery_localhost("", "1", "").unwrap(), true);
/// assert_eq!(discovery_localhost("SUBNET", "1", "").unwrap(), false);
/// assert!(discovery_localhost("OFF", "", "").is_err());
/// assert!(discovery_localhost("", "", "192.168.1.7").is_err());
/// assert!(discovery_localhost("LAN", "", "").is_err());
/// ```
pub fn discovery_localhost(
    range: &str,
    localhost_only: &str,
    static_peers: &str,
) -> Result<bool, RuntimeError> {
    if !static_peers.trim().is_empty() {
        return Err(RuntimeError::Env {
            var: "ROS_STATIC_PEERS",
            value: static_peers.to_string(),
            reason: "static (unicast) peers are not supported by coop_runtime (RustDDS has no initial-peers list): unset it and use ROS_AUTOMATIC_DISCOVERY_RANGE=SUBNET (multicast) or LOCALHOST".into(),
        });
    }
    match range.trim().to_ascii_uppercase().as_str() {
        "LOCALHOST" => Ok(true),
        "SUBNET" => Ok(false),
        "" | "SYSTEM_DEFAULT" => Ok(localhost_only.trim() == "1"),
        "OFF" => Err(RuntimeError::Env {
            var: "ROS_AUTOMATIC_DISCOVERY_RANGE",
            value: range.to_string(),
            reason: "OFF (no automatic discovery, static peers only) is not supported by coop_runtime: use LOCALHOST or SUBNET".into(),
        }),
        _ => Err(RuntimeError::Env {
            var: "ROS_AUTOMATIC_DISCOVERY_RANGE",
            value: range.to_string(),
            reason: "expected LOCALHOST, SUBNET, SYSTEM_DEFAULT or OFF".into(),
        }),
    }
}

/// Which published topics have a reader outside this participant (polled from the DDS
/// discovery database every 100 ms). A volatile publisher skips the DDS write (CDR
/// serialisation and a wake-up of the rustdds event loop) while nobody outside listens.
pub(crate) struct RemoteGate {
    watched: Arc<Mutex<Vec<Watched>>>,
    stop: Arc<AtomicBool>,
    dp: ros2_client::dds::rustdds::DomainParticipant,
}

/// A DDS topic name and its "has a remote reader" flag.
type Watched = (String, Arc<AtomicBool>);

const GATE_PERIOD: Duration = Duration::from_millis(100);

impl RemoteGate {
    fn start(ctx: &ros2_client::Context) -> std::io::Result<RemoteGate> {
        let watched: Arc<Mutex<Vec<Watched>>> = Arc::default();
        let stop = Arc::new(AtomicBool::new(false));
        let (w, st, dp) = (
            Arc::clone(&watched),
            Arc::clone(&stop),
            ctx.domain_participant(),
        );
        std::thread::Builder::new()
            .name("coop_remote_gate".into())
            .spawn(move || {
                while !st.load(Ordering::Acquire) {
                    std::thread::sleep(GATE_PERIOD);
                    let list = w.lock().unwrap().clone();
                    if list.is_empty() {
                        continue;
                    }
                    let readers = dp.discovered_readers();
                    for (name, flag) in list {
                        let any = readers
                            .iter()
                            .any(|r| r.subscription_topic_data.topic_name == name);
                        flag.store(any, Ordering::Release);
                    }
                }
            })?;
        Ok(RemoteGate {
            watched,
            stop,
            dp: ctx.domain_participant(),
        })
    }

    /// Is any reader of another participant known (discovery), that reliable data may still be
    /// on its way to?
    fn any_remote_reader(&self, own_prefix: &[u8; 12]) -> bool {
        self.dp
            .discovered_readers()
            .iter()
            .any(|r| r.reader_proxy.remote_reader_guid.to_bytes()[..12] != own_prefix[..])
    }

    /// A flag that is true while `dds_topic` has a remote reader.
    pub(crate) fn watch(&self, dds_topic: &str) -> Arc<AtomicBool> {
        let now = self
            .dp
            .discovered_readers()
            .iter()
            .any(|r| r.subscription_topic_data.topic_name == dds_topic);
        let flag = Arc::new(AtomicBool::new(now));
        self.watched
            .lock()
            .unwrap()
            .push((dds_topic.to_string(), Arc::clone(&flag)));
        flag
    }
}

impl Drop for RemoteGate {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::Release);
    }
}

pub(crate) struct ContainerInner {
    pub(crate) gate: RemoteGate,
    pub(crate) ctx: ros2_client::Context,
    pub(crate) pump: Pump,
    pub(crate) registry: LocalRegistry,
    pub(crate) args: RosArgs,
    pub(crate) files: Vec<FileSection>,
    pub(crate) own_prefix: [u8; 12],
    pub(crate) shutdown: Shutdown,
    pub(crate) sim: Arc<SimTime>,
    pub(crate) nodes: Mutex<Vec<String>>,
    /// Set by the first [`Container::close`]: later closes do not linger again.
    closed: AtomicBool,
    /// Link-fault injection on what this container takes from DDS (`COOP_LINK_FAULTS`).
    pub(crate) link_faults: Option<LinkFaults>,
    /// What its publishers published, per topic ([`crate::published`]).
    pub(crate) published: PublishedCounts,
    /// Where [`Container::close`] writes those counts (`COOP_PUBLISHED_REPORT`).
    published_report: Option<PathBuf>,
    domain_id: u16,
    localhost: bool,
}

/// One participant, many nodes. Cheap to clone.
#[derive(Clone)]
pub struct Container {
    pub(crate) inner: Arc<ContainerInner>,
}

impl Container {
    /// For a node binary: arguments from the command line, domain and discovery range
    /// from the environment, signal handlers installed.
    pub fn from_env() -> Result<Container, RuntimeError> {
        Container::new(RosArgs::from_env()?, ContainerOptions::for_binary())
    }

    /// A container with the given arguments. Parameter files are read here: a malformed
    /// file is an error naming it. Link faults come from `COOP_LINK_FAULTS` (see
    /// [`crate::link_faults`]); a malformed value is an error naming the entry.
    pub fn new(args: RosArgs, opts: ContainerOptions) -> Result<Container, RuntimeError> {
        let faults = LinkFaultConfig::from_env()?;
        Container::with_link_faults(args, opts, faults)
    }

    /// As [`Container::new`] with these link faults instead of the environment's (`None`: none).
    pub fn with_link_faults(
        args: RosArgs,
        opts: ContainerOptions,
        link_faults: Option<LinkFaultConfig>,
    ) -> Result<Container, RuntimeError> {
        let mut files = vec![];
        for f in &args.params_files {
            files.extend(load_file(f)?);
        }
        let domain_id = match opts.domain_id {
            Some(d) => d,
            None => domain_from_env()?,
        };
        let localhost = match opts.localhost_only {
            Some(l) => l,
            None => localhost_from_env()?,
        };
        let mut b = DomainParticipantBuilder::new(domain_id);
        if localhost {
            b = b.with_only_networks([std::net::Ipv4Addr::LOCALHOST]);
        }
        let dp = b.build().map_err(RuntimeError::dds)?;
        let own_prefix = prefix_of(ros2_client::Gid::from(dp.guid()));
        let ctx = ros2_client::Context::from_domain_participant(dp).map_err(RuntimeError::dds)?;
        let shutdown = Shutdown::new();
        if opts.signal_handlers {
            shutdown.install_signal_handlers()?;
        }
        Ok(Container {
            inner: Arc::new(ContainerInner {
                gate: RemoteGate::start(&ctx)?,
                ctx,
                pump: Pump::start()?,
                registry: LocalRegistry::default(),
                args,
                files,
                own_prefix,
                shutdown,
                sim: Arc::new(SimTime::default()),
                nodes: Mutex::new(vec![]),
                closed: AtomicBool::new(false),
                link_faults: match link_faults {
                    Some(cfg) => LinkFaults::start(cfg)?,
                    None => None,
                },
                published: PublishedCounts::default(),
                published_report: std::env::var_os(crate::published::ENV_REPORT)
                    .filter(|d| !d.is_empty())
                    .map(PathBuf::from),
                domain_id,
                localhost,
            }),
        })
    }

    /// Installs the container's recording tap ([`crate::record_tap`]): every publisher created
    /// from now on whose topic `opts` selects queues a copy of each message for the recorder.
    /// An error if a tap is installed already (one recorder per container).
    pub fn record_tap(
        &self,
        opts: crate::record_tap::TapOptions,
    ) -> Result<Arc<crate::record_tap::RecordHub>, RuntimeError> {
        let hub = crate::record_tap::RecordHub::new(opts);
        if self.inner.registry.install_recorder(Arc::clone(&hub)) {
            Ok(hub)
        } else {
            Err(RuntimeError::SecondRecorder)
        }
    }

    /// Starts declaring a node (default name; `-r __node:=`/`__ns:=` apply).
    pub fn node(&self, default_name: &str) -> NodeBuilder {
        NodeBuilder::new(self.clone(), default_name)
    }

    pub fn shutdown(&self) -> &Shutdown {
        &self.inner.shutdown
    }

    pub fn args(&self) -> &RosArgs {
        &self.inner.args
    }

    pub fn domain_id(&self) -> u16 {
        self.inner.domain_id
    }

    pub fn localhost_only(&self) -> bool {
        self.inner.localhost
    }

    /// Parameter files given on the command line.
    pub fn params_files(&self) -> Vec<PathBuf> {
        self.inner.args.params_files.clone()
    }

    /// Fully qualified names of the nodes built so far.
    pub fn node_names(&self) -> Vec<String> {
        self.inner.nodes.lock().unwrap().clone()
    }

    /// Ends DDS work: stops the pump, then waits `linger` so reliable writers can deliver
    /// what is still unacknowledged to readers in other participants. Only the first close
    /// waits (every node of a container closes it: the sim bridge, the internal wrench node and
    /// the container itself each used to add their linger), and only while a reader of another
    /// participant is known (a team alone in its container has nobody to deliver to). Nodes and
    /// the participant go when the last handle is dropped.
    ///
    /// Every close also writes the publish counts so far to `COOP_PUBLISHED_REPORT`'s directory
    /// ([`crate::published`]; a failure is printed, the close goes on): the last close of the
    /// container, after its last node stopped publishing, leaves the final counts.
    pub fn close(&self, linger: Duration) {
        self.inner.pump.stop();
        if let Some(dir) = &self.inner.published_report {
            if let Err(e) = crate::published::write_report(
                dir,
                std::process::id(),
                &self.inner.published.snapshot(),
            ) {
                eprintln!(
                    "coop_runtime: publish counts not written to {}: {e}",
                    dir.display()
                );
            }
        }
        if self.inner.closed.swap(true, Ordering::AcqRel) {
            return;
        }
        if let Some(lf) = &self.inner.link_faults {
            lf.finish(); // prints the counts
        }
        if self.inner.gate.any_remote_reader(&self.inner.own_prefix) {
            std::thread::sleep(linger);
        }
    }

    /// What this container's publishers published so far, per topic ([`crate::published`]).
    pub fn published_counts(&self) -> Vec<crate::published::TopicCount> {
        self.inner.published.snapshot()
    }

    /// Link-fault counts so far, one entry per subscription a rule matched (empty without faults).
    pub fn link_fault_reports(&self) -> Vec<LineReport> {
        self.inner
            .link_faults
            .as_ref()
            .map(|lf| lf.reports())
            .unwrap_or_default()
    }
}
