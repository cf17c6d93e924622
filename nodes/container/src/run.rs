//! Runs a [`ContainerSpec`]: one `Container` (one DDS participant), every node built in
//! order on it with its own arguments, each node's loop on its own named thread.
//!
//! Lifetime, as a ROS 2 launch with every node `required`: when any node's loop returns
//! (the sim bridge reached its duration, or a node failed) or on SIGINT/SIGTERM, the
//! container's shutdown is triggered and every other loop ends; the result is the worst
//! exit code (0 all fine, 1 a runtime failure, 2 a bad configuration).

use std::time::Duration;

use coop_runtime::{log_error, log_info, Container, ContainerOptions, NodeHandle};

use crate::components::{Component, Failure};
use crate::spec::{ContainerSpec, RtPolicy};

/// What happened to each node.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RunReport {
    /// (fully qualified name, result) in start order.
    pub nodes: Vec<(String, Result<(), Failure>)>,
    /// Threads that got SCHED_FIFO.
    pub realtime_threads: usize,
}

impl RunReport {
    /// 0, or the largest exit code of a failed node.
    pub fn exit_code(&self) -> u8 {
        self.nodes
            .iter()
            .filter_map(|(_, r)| r.as_ref().err().map(|f| f.exit_code))
            .max()
            .unwrap_or(0)
    }
}

/// With `--rt batch`, lockstep nodes run on `SCHED_BATCH` (see
/// [`coop_runtime::realtime::set_current_thread_batch`] and [`RtPolicy::Batch`]).
fn wants_batch(policy: RtPolicy, node: &NodeHandle) -> bool {
    policy == RtPolicy::Batch
        && matches!(
            node.params().get("mode"),
            Some(coop_runtime::params::ParamValue::String(m)) if m == "lockstep"
        )
}

fn wants_rt(policy: RtPolicy, c: Component, node: &NodeHandle) -> Option<i32> {
    let prio = c.rt_priority()?;
    match policy {
        RtPolicy::Off => None,
        RtPolicy::Always => Some(prio),
        RtPolicy::Auto | RtPolicy::Batch => {
            let realtime = matches!(
                node.params().get("mode"),
                Some(coop_runtime::params::ParamValue::String(m)) if m == "realtime"
            );
            realtime.then_some(prio)
        }
    }
}

/// Builds and runs the container until every node is done. `opts` as for a binary
/// ([`ContainerOptions::for_binary`]) or a test. A build failure stops the nodes already
/// started and is reported as that node's failure.
pub fn run_container(spec: &ContainerSpec, opts: ContainerOptions) -> Result<RunReport, Failure> {
    let c =
        Container::new(spec.global.clone(), opts).map_err(|e| Failure::config(e.to_string()))?;
    run_on(&c, spec)
}

/// As [`run_container`] on an existing container.
pub fn run_on(c: &Container, spec: &ContainerSpec) -> Result<RunReport, Failure> {
    let mut built = vec![];
    for (i, n) in spec.nodes.iter().enumerate() {
        let comp = Component::from_kind(&n.kind).ok_or_else(|| {
            Failure::config(format!("node {}: unknown component '{}'", i + 1, n.kind))
        })?;
        let b = comp.declare(c.node(comp.default_name()).with_args(n.args.clone()));
        let r = b
            .build()
            .map_err(|e| Failure::config(e.to_string()))
            .and_then(|node| {
                let rt = wants_rt(spec.rt, comp, &node);
                let batch = rt.is_none() && wants_batch(spec.rt, &node);
                comp.instantiate(node.clone())
                    .map(|run| (node, rt, batch, run))
            });
        match r {
            Ok(x) => built.push(x),
            Err(f) => {
                let f = Failure {
                    message: format!("node {} ('{}'): {}", i + 1, n.kind, f.message),
                    exit_code: f.exit_code,
                };
                c.shutdown().trigger();
                c.close(Duration::from_millis(0));
                return Err(f);
            }
        }
    }
    if built.iter().any(|(_, rt, _, _)| rt.is_some()) {
        let prio = coop_runtime::realtime::priority::DDS;
        match coop_runtime::realtime::set_dds_threads_fifo(prio) {
            Ok(n) => eprintln!("coop_container: {n} DDS threads at SCHED_FIFO priority {prio}"),
            Err(e) => eprintln!("coop_container: DDS threads at normal priority: {e}"),
        }
    }
    let (tx, rx) = std::sync::mpsc::channel::<usize>();
    let mut threads = vec![];
    let rt_count = std::sync::Arc::new(std::sync::atomic::AtomicUsize::new(0));
    for (idx, (node, rt, batch, run)) in built.into_iter().enumerate() {
        let name = node.fully_qualified_name().to_string();
        let tname: String = name
            .trim_start_matches('/')
            .replace('/', ".")
            .chars()
            .take(15)
            .collect();
        let (tx, stop, rtc) = (tx.clone(), c.shutdown().clone(), rt_count.clone());
        let h = std::thread::Builder::new()
            .name(tname)
            .spawn(move || {
                if let Some(p) = rt {
                    if coop_runtime::realtime::try_realtime(node.logger(), p) {
                        rtc.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                    }
                } else if batch {
                    if let Err(e) = coop_runtime::realtime::set_current_thread_batch() {
                        coop_runtime::log_warn!(node.logger(), "SCHED_BATCH refused: {e}");
                    }
                }
                let r = run();
                if let Err(f) = &r {
                    log_error!(node.logger(), "{}", f.message);
                } else if !stop.is_triggered() {
                    log_info!(
                        node.logger(),
                        "finished: stopping the container's other nodes"
                    );
                }
                stop.trigger();
                let _ = tx.send(idx);
                r
            })
            .map_err(|e| Failure {
                message: format!("cannot start the thread of {name}: {e}"),
                exit_code: 1,
            })?;
        threads.push((name, h));
    }
    drop(tx);
    // Wait until every thread reported (one ending triggers the shutdown of the others).
    while rx.recv().is_ok() {}
    let mut nodes = vec![];
    for (name, h) in threads {
        let r = h.join().unwrap_or_else(|_| {
            Err(Failure {
                message: "the node's thread panicked".into(),
                exit_code: 1,
            })
        });
        nodes.push((name, r));
    }
    c.close(Duration::from_millis(200));
    Ok(RunReport {
        nodes,
        realtime_threads: rt_count.load(std::sync::atomic::Ordering::Relaxed),
    })
}
