//! A ROS node inside a container: its names, parameters and parameter services, clock,
//! logger, publishers and subscriptions.

use std::sync::{Arc, Mutex, Weak};

use ros2_client::parameters::raw;
use ros2_client::{MessageTypeName, Name, NodeName, NodeOptions};

use crate::args::{LogLevel, ParamRule, RemapRule, RosArgs};
use crate::builtin_msgs::{clock_nanos, ClockMsg};
use crate::clock::Clock;
use crate::container::Container;
use crate::errors::{NameError, RuntimeError};
use crate::executor::Notify;
use crate::logging::Logger;
use crate::message::{split_type_name, Message};
use crate::names;
use crate::params::yaml::{load_file, FileSection};
use crate::params::{CellValue, Param, ParamCell, ParamStore, ParamView, ParamWatcher};
use crate::pubsub::{
    attach_local, make_subscription, FanoutItem, NewMember, Publisher, Subscription,
};
use crate::qos::QosProfile;
use crate::shutdown::Shutdown;

/// Declares a node: namespace, parameters, validator.
pub struct NodeBuilder {
    c: Container,
    default_name: String,
    namespace: String,
    decls: Vec<Param>,
    validator: Option<Box<crate::params::Validator>>,
    skip_unknown_in_wildcard: bool,
    local_args: Option<RosArgs>,
    use_global_arguments: bool,
    notify: Option<Arc<Notify>>,
}

/// The arguments a node resolves with: the container's (global) ones and its own.
struct EffectiveArgs {
    /// Node-name rules: global first, the node's own after (the last `__ns`/`__node` wins).
    node_remaps: Vec<RemapRule>,
    /// Topic rules: the node's own first (the first matching rule wins).
    topic_remaps: Vec<RemapRule>,
    files: Vec<FileSection>,
    /// `-p` rules: global first, the node's own after (the last one wins).
    params: Vec<ParamRule>,
    rosout_logs: bool,
    stdout_logs: bool,
    log_level: Option<LogLevel>,
    logger_levels: Vec<(String, LogLevel)>,
}

impl EffectiveArgs {
    fn merge(
        global: &RosArgs,
        global_files: &[FileSection],
        local: Option<&RosArgs>,
        use_global: bool,
    ) -> Result<EffectiveArgs, RuntimeError> {
        let empty = RosArgs::default();
        let g = if use_global { global } else { &empty };
        let gfiles: &[FileSection] = if use_global { global_files } else { &[] };
        let l = local.unwrap_or(&empty);
        let mut files = gfiles.to_vec();
        for f in &l.params_files {
            files.extend(load_file(f)?);
        }
        let mut logger_levels = g.logger_levels.clone();
        logger_levels.extend(l.logger_levels.iter().cloned());
        Ok(EffectiveArgs {
            node_remaps: g.remaps.iter().chain(&l.remaps).cloned().collect(),
            topic_remaps: l.remaps.iter().chain(&g.remaps).cloned().collect(),
            files,
            params: g.params.iter().chain(&l.params).cloned().collect(),
            rosout_logs: g.rosout_logs && l.rosout_logs,
            stdout_logs: g.stdout_logs && l.stdout_logs,
            log_level: l.log_level.or(g.log_level),
            logger_levels,
        })
    }

    fn level_for(&self, logger: &str) -> LogLevel {
        crate::args::level_for(&self.logger_levels, self.log_level, logger)
    }
}

impl NodeBuilder {
    pub(crate) fn new(c: Container, default_name: &str) -> Self {
        NodeBuilder {
            c,
            default_name: default_name.to_string(),
            namespace: "/".to_string(),
            decls: vec![],
            validator: None,
            skip_unknown_in_wildcard: false,
            local_args: None,
            use_global_arguments: true,
            notify: None,
        }
    }

    /// The node's own ROS arguments, as a component's `--ros-args` section in a container
    /// (rclcpp `NodeOptions::arguments`): `-r __ns:=/arm1`, `-r __node:=left`, topic
    /// remaps, `--params-file`, `-p`, `--log-level`. They apply to this node only, on top
    /// of the container's (global) arguments: its remaps are tried before the global ones,
    /// its files and `-p` rules come after the global ones (so they win), its
    /// `__ns`/`__node` override the global ones. Files are read by `build()`; a malformed
    /// one is an error naming it.
    pub fn with_args(mut self, args: RosArgs) -> Self {
        self.local_args = Some(args);
        self
    }

    /// Whether the container's arguments apply to this node too (default true, as
    /// rclcpp's `use_global_arguments`).
    pub fn use_global_arguments(mut self, yes: bool) -> Self {
        self.use_global_arguments = yes;
        self
    }

    /// The wake-up every message of this node's subscriptions signals (default: one of its
    /// own). A single-thread executor gives all of its nodes the same one
    /// ([`crate::executor::Executor`]).
    pub fn with_notify(mut self, notify: Arc<Notify>) -> Self {
        self.notify = Some(notify);
        self
    }

    /// Default namespace (`-r __ns:=` overrides it).
    pub fn namespace(mut self, ns: &str) -> Self {
        self.namespace = ns.to_string();
        self
    }

    /// Declares a parameter.
    pub fn declare(mut self, p: Param) -> Self {
        self.decls.push(p);
        self
    }

    /// Node-level check of every proposed parameter state (start-up and each set):
    /// cross-parameter rules. Return `Err(reason)` to refuse.
    pub fn validator(
        mut self,
        f: impl Fn(&ParamView<'_>) -> Result<(), String> + Send + Sync + 'static,
    ) -> Self {
        self.validator = Some(Box::new(f));
        self
    }

    /// Skip (instead of refusing) parameters of wildcard file sections (`/**`) this node
    /// does not declare: for a parameter file shared by the different nodes of a container.
    pub fn skip_unknown_in_wildcard(mut self, yes: bool) -> Self {
        self.skip_unknown_in_wildcard = yes;
        self
    }

    /// Resolves names and parameters (errors name the file/parameter/reason), creates the
    /// ROS node on the container's participant and starts its parameter services.
    pub fn build(self) -> Result<NodeHandle, RuntimeError> {
        let c = self.c.clone();
        let mut reserved = None;
        let r = self.build_inner(&mut reserved);
        if let (Err(_), Some(fqn)) = (&r, reserved) {
            c.inner.nodes.lock().unwrap().retain(|n| *n != fqn);
        }
        r
    }

    fn build_inner(self, reserved: &mut Option<String>) -> Result<NodeHandle, RuntimeError> {
        let ci = &self.c.inner;
        let args = EffectiveArgs::merge(
            &ci.args,
            &ci.files,
            self.local_args.as_ref(),
            self.use_global_arguments,
        )?;
        let (ns, name) =
            names::resolve_node(&self.default_name, &self.namespace, &args.node_remaps)?;
        let fqn = names::fully_qualified(&ns, &name);
        {
            let mut nodes = ci.nodes.lock().unwrap();
            if nodes.contains(&fqn) {
                return Err(NameError {
                    name: fqn,
                    reason: "a node of this name already exists in this container".into(),
                }
                .into());
            }
            nodes.push(fqn.clone());
            *reserved = Some(fqn.clone());
        }
        let store = Arc::new(ParamStore::build_with(
            &fqn,
            &[self.default_name.as_str(), name.as_str()],
            self.decls,
            self.validator,
            &args.files,
            &args.params,
            self.skip_unknown_in_wildcard,
        )?);
        let opts = NodeOptions::new()
            .enable_rosout(args.rosout_logs)
            .start_parameter_services(false);
        let node_name = NodeName::new(&ns, &name).map_err(|e| NameError {
            name: fqn.clone(),
            reason: e.to_string(),
        })?;
        let mut rn = ci
            .ctx
            .new_node(node_name, opts)
            .map_err(RuntimeError::dds)?;
        crate::param_services::start(&mut rn, &fqn, &store, &ci.pump)?;
        let pe_topic = ci.ctx.get_parameter_events_topic();
        let pe_pub: ros2_client::Publisher<raw::ParameterEvent> = rn
            .create_publisher(&pe_topic, None)
            .map_err(RuntimeError::dds)?;
        let clock = Clock {
            use_sim: store.cell::<bool>(crate::params::store::USE_SIM_TIME)?,
            sim: Arc::clone(&ci.sim),
        };
        let lname = names::logger_name(&ns, &name);
        let rosout = if args.rosout_logs {
            Some(rn.logging_handle())
        } else {
            None
        };
        let logger = Logger::new(
            lname.clone(),
            args.level_for(&lname),
            rosout,
            args.stdout_logs,
            clock.clone(),
        );
        let notify = self.notify.unwrap_or_default();
        ci.shutdown.wake_on_trigger(&notify);
        let inner = Arc::new(NodeInner {
            notify,
            ros: Mutex::new(rn),
            container: self.c.clone(),
            name,
            namespace: ns,
            fqn: fqn.clone(),
            original: self.default_name,
            topic_remaps: args.topic_remaps,
            clock_sub: Mutex::new(None),
            params: Arc::clone(&store),
            logger,
            clock: clock.clone(),
        });
        let weak: Weak<NodeInner> = Arc::downgrade(&inner);
        let hook_clock = clock.clone();
        store.set_hook(Box::new(move |changes| {
            let ev = raw::ParameterEvent {
                stamp: ros2_client::builtin_interfaces::Time::from_nanos(hook_clock.now_nanos()),
                node: fqn.clone(),
                new_parameters: vec![],
                changed_parameters: changes
                    .iter()
                    .map(|c| raw::Parameter {
                        name: c.name.clone(),
                        value: c.value.clone().into(),
                    })
                    .collect(),
                deleted_parameters: vec![],
            };
            let _ = pe_pub.publish(ev);
            let sim_on = changes.iter().any(|c| {
                c.name == crate::params::store::USE_SIM_TIME
                    && c.value == crate::params::ParamValue::Boolean(true)
            });
            if sim_on {
                // Runs on the pump thread: subscribe from another thread.
                let w = weak.clone();
                std::thread::spawn(move || {
                    if let Some(n) = w.upgrade() {
                        let h = NodeHandle { inner: n };
                        if let Err(e) = h.ensure_clock_subscription() {
                            crate::log_error!(h.logger(), "cannot subscribe to /clock: {e}");
                        }
                    }
                });
            }
        }));
        let h = NodeHandle { inner };
        if clock.is_sim() {
            h.ensure_clock_subscription()?;
        }
        Ok(h)
    }
}

pub(crate) struct NodeInner {
    ros: Mutex<ros2_client::Node>,
    container: Container,
    name: String,
    namespace: String,
    fqn: String,
    original: String,
    topic_remaps: Vec<RemapRule>,
    /// This node's /clock subscription (sim time), as each rclcpp node has its own: `ros2 node info`
    /// shows it on every node whichever process the node runs in.
    clock_sub: Mutex<Option<Subscription<ClockMsg>>>,
    params: Arc<ParamStore>,
    logger: Logger,
    clock: Clock,
    notify: Arc<Notify>,
}

/// A ROS node of a container. Cheap to clone; usable from any thread.
#[derive(Clone)]
pub struct NodeHandle {
    inner: Arc<NodeInner>,
}

impl NodeHandle {
    /// The ros2-client node (for the runtime's servers).
    pub(crate) fn ros_node(&self) -> std::sync::MutexGuard<'_, ros2_client::Node> {
        self.inner.ros.lock().unwrap()
    }
    /// The container's pump (the thread that serves DDS readers and services).
    pub(crate) fn pump(&self) -> &crate::pump::Pump {
        &self.inner.container.inner.pump
    }
    pub fn name(&self) -> &str {
        &self.inner.name
    }
    pub fn namespace(&self) -> &str {
        &self.inner.namespace
    }
    pub fn fully_qualified_name(&self) -> &str {
        &self.inner.fqn
    }
    pub fn logger(&self) -> &Logger {
        &self.inner.logger
    }
    pub fn clock(&self) -> &Clock {
        &self.inner.clock
    }
    pub fn shutdown(&self) -> &Shutdown {
        self.inner.container.shutdown()
    }
    pub fn container(&self) -> &Container {
        &self.inner.container
    }
    /// The wake-up its subscriptions signal (and the shutdown): what
    /// [`crate::executor::spin_alone`] sleeps on.
    pub fn notify(&self) -> &Arc<Notify> {
        &self.inner.notify
    }
    /// The node's parameters (values, descriptors, local sets, change channel).
    pub fn params(&self) -> &Arc<ParamStore> {
        &self.inner.params
    }
    /// Lock-free handle on a scalar parameter: `param::<f64>("stiffness")?.get()`.
    pub fn param<T: CellValue>(&self, name: &str) -> Result<ParamCell<T>, RuntimeError> {
        Ok(self.inner.params.cell::<T>(name)?)
    }
    /// Tells the loop (one atomic load) that parameters changed since the last check.
    pub fn param_watcher(&self) -> ParamWatcher {
        self.inner.params.watcher()
    }

    /// Resolves a topic name with this node's namespace, name and the remap rules.
    pub fn resolve_topic(&self, topic: &str) -> Result<String, RuntimeError> {
        Ok(names::resolve_topic(
            topic,
            &self.inner.namespace,
            &self.inner.name,
            &self.inner.original,
            &self.inner.topic_remaps,
        )?)
    }

    fn dds_topic<T: Message>(
        &self,
        rn: &mut ros2_client::Node,
        resolved: &str,
        qos: &QosProfile,
    ) -> Result<ros2_client::dds::rustdds::Topic, RuntimeError> {
        let (pkg, ty) = split_type_name(T::type_name()).ok_or_else(|| RuntimeError::Topic {
            topic: resolved.to_string(),
            reason: format!("type name '{}' is not pkg/msg/Type", T::type_name()),
        })?;
        let name = Name::parse(resolved).map_err(|e| NameError {
            name: resolved.to_string(),
            reason: e.to_string(),
        })?;
        rn.create_topic(&name, MessageTypeName::new(pkg, ty), qos)
            .map_err(RuntimeError::dds)
    }

    /// A publisher on `topic` (relative, `~/x` or absolute; remaps apply).
    pub fn publisher<T: Message>(
        &self,
        topic: &str,
        qos: QosProfile,
    ) -> Result<Publisher<T>, RuntimeError> {
        let resolved = self.resolve_topic(topic)?;
        let registry = &self.inner.container.inner.registry;
        let bus = registry.bus::<T>(&resolved)?;
        registry.tap_publisher(&resolved, &qos, &bus);
        let mut rn = self.inner.ros.lock().unwrap();
        let t = self.dds_topic::<T>(&mut rn, &resolved, &qos)?;
        let transient_local = qos.durability == ros2_client::qos::Durability::TransientLocal;
        let dds = rn
            .create_publisher::<T>(&t, Some(crate::qos::offered(&qos)))
            .map_err(RuntimeError::dds)?;
        let remote = self
            .inner
            .container
            .inner
            .gate
            .watch(&format!("rt{resolved}"));
        let published = self
            .inner
            .container
            .inner
            .published
            .counter(&resolved, T::type_name());
        Ok(Publisher {
            dds,
            bus,
            topic: resolved,
            transient_local,
            remote,
            published,
        })
    }

    /// A subscription on `topic`: fed in memory by publishers of this container and over
    /// DDS by everyone else. Queue depth and keep-last come from `qos`.
    pub fn subscription<T: Message>(
        &self,
        topic: &str,
        qos: QosProfile,
    ) -> Result<Subscription<T>, RuntimeError> {
        self.subscription_with(topic, qos, None)
    }

    fn subscription_with<T: Message>(
        &self,
        topic: &str,
        qos: QosProfile,
        tap: Option<crate::pubsub::Tap<T>>,
    ) -> Result<Subscription<T>, RuntimeError> {
        let resolved = self.resolve_topic(topic)?;
        let ci = &self.inner.container.inner;
        let bus = ci.registry.bus::<T>(&resolved)?;
        let owner = Arc::as_ptr(&self.inner) as usize;
        let (mut sub, sink) =
            make_subscription::<T>(&resolved, &qos, tap, owner, Arc::clone(&self.inner.notify));
        let reader = {
            let mut rn = self.inner.ros.lock().unwrap();
            let t = self.dds_topic::<T>(&mut rn, &resolved, &qos)?;
            rn.create_subscription::<T>(&t, Some(qos.clone()))
                .map_err(RuntimeError::dds)?
        };
        attach_local(&bus, sink.clone(), &qos);
        let faults = ci
            .link_faults
            .as_ref()
            .and_then(|lf| lf.line_for(&resolved, &self.inner.fqn, &sink));
        // One DDS reader per (container, topic) is read; transient-local subscriptions keep
        // their own (a late joiner's history comes with its reader).
        let shared = qos.durability != ros2_client::qos::Durability::TransientLocal;
        let (fanout, id, new) = ci.registry.join_fanout(
            &resolved,
            shared,
            ci.own_prefix,
            bus.pool(),
            NewMember {
                reader,
                qos,
                sink,
                faults,
            },
        );
        sub.set_dds(Arc::clone(&fanout), id);
        if new {
            ci.pump.add(Box::new(FanoutItem { fanout }))?;
        }
        Ok(sub)
    }

    /// Subscribes this node to /clock, feeding the container's sim time (once per node).
    fn ensure_clock_subscription(&self) -> Result<(), RuntimeError> {
        let ci = &self.inner.container.inner;
        let mut slot = self.inner.clock_sub.lock().unwrap();
        if slot.is_some() {
            return Ok(());
        }
        let sim = Arc::clone(&ci.sim);
        let tap: crate::pubsub::Tap<ClockMsg> =
            Arc::new(move |m: &ClockMsg| sim.set(clock_nanos(m)));
        *slot =
            Some(self.subscription_with::<ClockMsg>("/clock", crate::qos::clock(), Some(tap))?);
        Ok(())
    }
}
