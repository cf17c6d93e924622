//! Runs a [`ContainerSpec`]: one `Container` (one DDS participant), every node built in
//! order on it with its own arguments. With `--executor single` (the default) every node that
//! runs in turns is stepped by ONE thread ([`coop_runtime::Executor`], round-robin in start
//! order, woken by one shared notify); a node that only has a blocking loop gets its own
//! thread. With `--executor threads` every node has its own named thread.
//!
//! Lifetime, as a ROS 2 launch with every node `required`: when any node's loop returns
//! (the sim bridge reached its duration, or a node failed) or on SIGINT/SIGTERM, the
//! container's shutdown is triggered and every other loop ends; the result is the worst
//! exit code (0 all fine, 1 a runtime failure, 2 a bad configuration).

use std::time::Duration;

use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Arc;

use coop_runtime::executor::{spin_alone_on, Ended, Executor, ExecutorStats, Notify};
use coop_runtime::{log_error, log_info, Container, ContainerOptions, NodeHandle, Shutdown};

use crate::components::{Component, Failure, Runner, Stepped};
use crate::spec::{ContainerSpec, ExecutorKind, RtPolicy};

/// What happened to each node.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RunReport {
    /// (fully qualified name, result) in start order.
    pub nodes: Vec<(String, Result<(), Failure>)>,
    /// Threads that got SCHED_FIFO.
    pub realtime_threads: usize,
    /// Threads the nodes ran on.
    pub node_threads: usize,
    /// Nodes the single-thread executor stepped (0 with `--executor threads`).
    pub executor_nodes: usize,
    /// The single-thread executor's counts (rounds, turns, sleeps), if it ran.
    pub executor_stats: Option<ExecutorStats>,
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
    let shared = (spec.executor == ExecutorKind::Single).then(Notify::new);
    let mut built = vec![];
    let mut comps = vec![];
    for (i, n) in spec.nodes.iter().enumerate() {
        let comp = Component::from_kind(&n.kind).ok_or_else(|| {
            Failure::config(format!("node {}: unknown component '{}'", i + 1, n.kind))
        })?;
        comps.push((i, n, comp));
    }
    // The recorder first: the publishers of the nodes built after it get their recording taps.
    comps.sort_by_key(|(_, _, comp)| !comp.builds_first());
    for (i, n, comp) in comps {
        let mut b = comp.declare(c.node(comp.default_name()).with_args(n.args.clone()));
        if let (Some(shared), true) = (&shared, comp.is_stepped()) {
            b = b.with_notify(Arc::clone(shared));
        }
        let r = b
            .build()
            .map_err(|e| Failure::config(e.to_string()))
            .and_then(|node| {
                let rt = wants_rt(spec.rt, comp, &node);
                let batch = rt.is_none() && wants_batch(spec.rt, &node);
                comp.instantiate(node.clone()).map(|run| Built {
                    node,
                    rt,
                    batch,
                    run,
                })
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
    if built.iter().any(|b| b.rt.is_some()) {
        let prio = coop_runtime::realtime::priority::DDS;
        match coop_runtime::realtime::set_dds_threads_fifo(prio) {
            Ok(n) => eprintln!("coop_container: {n} DDS threads at SCHED_FIFO priority {prio}"),
            Err(e) => eprintln!("coop_container: DDS threads at normal priority: {e}"),
        }
    }
    let stop = c.shutdown().clone();
    let (tx, rx) = std::sync::mpsc::channel::<()>();
    let rt_count = Arc::new(AtomicUsize::new(0));
    let n_nodes = built.len();
    // Jobs: one per thread, each a list of (start index, node).
    let mut alone: Vec<(usize, Built)> = vec![];
    let mut together: Vec<(usize, Built)> = vec![];
    let mut passive: Vec<(usize, Built)> = vec![];
    for (idx, b) in built.into_iter().enumerate() {
        if matches!(b.run, Runner::Passive(_)) {
            passive.push((idx, b));
        } else if shared.is_some() && matches!(b.run, Runner::Stepped(_)) {
            together.push((idx, b));
        } else {
            alone.push((idx, b));
        }
    }
    let executor_nodes = together.len();
    let mut threads: Vec<std::thread::JoinHandle<Ends>> = vec![];
    let spawn_err = |name: &str, e: std::io::Error| Failure {
        message: format!("cannot start the thread of {name}: {e}"),
        exit_code: 1,
    };
    let stats = Arc::new(std::sync::Mutex::new(None));
    if let Some(shared) = shared.filter(|_| !together.is_empty()) {
        let (tx, stop, rtc, stats) = (tx.clone(), stop.clone(), rt_count.clone(), stats.clone());
        let rt = together.iter().find_map(|(_, b)| b.rt);
        let batch = rt.is_none() && together.iter().any(|(_, b)| b.batch);
        let h = std::thread::Builder::new()
            .name("coop_executor".into())
            .spawn(move || {
                let first = together[0].1.node.clone();
                // the executor's thread is the sim's stepping loop once the sim runs in turns
                let rt = rt.map(|_| coop_runtime::realtime::priority::SIM);
                set_policy(&first, rt, batch, &rtc);
                let r = run_together(together, shared, &stop, &stats);
                stop.trigger();
                let _ = tx.send(());
                r
            })
            .map_err(|e| spawn_err("the executor", e))?;
        threads.push(h);
    }
    for (idx, b) in alone {
        let name = b.node.fully_qualified_name().to_string();
        let tname: String = name
            .trim_start_matches('/')
            .replace('/', ".")
            .chars()
            .take(15)
            .collect();
        let (tx, stop, rtc) = (tx.clone(), stop.clone(), rt_count.clone());
        let h = std::thread::Builder::new()
            .name(tname)
            .spawn(move || {
                set_policy(&b.node, b.rt, b.batch, &rtc);
                let r = match b.run {
                    Runner::Blocking(f) | Runner::Passive(f) => f(),
                    // a failed turn is finished too (the node reports it: STOPPED, summary)
                    Runner::Stepped(mut s) => {
                        let _ = spin_alone_on(&mut s, b.node.notify(), &stop);
                        s.finish()
                    }
                };
                report_end(&b.node, &r, &stop);
                stop.trigger();
                let _ = tx.send(());
                vec![(idx, r)]
            })
            .map_err(|e| spawn_err(&name, e))?;
        threads.push(h);
    }
    drop(tx);
    let node_threads = threads.len();
    // Wait until every thread reported (one ending triggers the shutdown of the others).
    while rx.recv().is_ok() {}
    if node_threads == 0 {
        // only passive nodes (a container that just records): until SIGINT/SIGTERM
        while !stop.wait_timeout(Duration::from_millis(100)) {}
    }
    let mut results: Vec<Option<Result<(), Failure>>> = vec![None; n_nodes];
    for h in threads {
        // a panicked thread's nodes are reported as such below
        if let Ok(list) = h.join() {
            for (idx, r) in list {
                results[idx] = Some(r);
            }
        }
    }
    // Every other node has ended: the passive ones (the recorder) take what they published.
    while let Some((idx, b)) = passive.pop() {
        if let Runner::Passive(f) = b.run {
            let r = f();
            report_end(&b.node, &r, &stop);
            results[idx] = Some(r);
        }
    }
    let names = c.node_names();
    let nodes = results
        .into_iter()
        .enumerate()
        .map(|(i, r)| {
            (
                names.get(i).cloned().unwrap_or_default(),
                r.unwrap_or_else(|| {
                    Err(Failure {
                        message: "the node's thread panicked".into(),
                        exit_code: 1,
                    })
                }),
            )
        })
        .collect();
    c.close(Duration::from_millis(200));
    let executor_stats = *stats.lock().unwrap();
    Ok(RunReport {
        nodes,
        realtime_threads: rt_count.load(Ordering::Relaxed),
        node_threads,
        executor_nodes,
        executor_stats,
    })
}

/// What a node thread returns: (start index, result) of each of its nodes.
type Ends = Vec<(usize, Result<(), Failure>)>;

struct Built {
    node: NodeHandle,
    rt: Option<i32>,
    batch: bool,
    run: Runner,
}

fn set_policy(node: &NodeHandle, rt: Option<i32>, batch: bool, rtc: &AtomicUsize) {
    if let Some(p) = rt {
        if coop_runtime::realtime::try_realtime(node.logger(), p) {
            rtc.fetch_add(1, Ordering::Relaxed);
        }
    } else if batch {
        if let Err(e) = coop_runtime::realtime::set_current_thread_batch() {
            coop_runtime::log_warn!(node.logger(), "SCHED_BATCH refused: {e}");
        }
    }
}

fn report_end(node: &NodeHandle, r: &Result<(), Failure>, stop: &Shutdown) {
    if let Err(f) = r {
        log_error!(node.logger(), "{}", f.message);
    } else if !stop.is_triggered() {
        log_info!(
            node.logger(),
            "finished: stopping the container's other nodes"
        );
    }
}

/// The executor thread: every stepped node in start order; the first to end (done or failed)
/// stops the others, as a launch with every node `required`.
fn run_together(
    nodes: Vec<(usize, Built)>,
    notify: Arc<Notify>,
    stop: &Shutdown,
    stats: &std::sync::Mutex<Option<ExecutorStats>>,
) -> Ends {
    let mut ex: Executor<Box<dyn Stepped>> = Executor::new(notify, stop.clone());
    let mut meta = vec![];
    for (idx, b) in nodes {
        if let Runner::Stepped(s) = b.run {
            ex.add(s);
            meta.push((idx, b.node));
        }
    }
    ex.spin(|i, r| {
        let as_unit = r.clone().map(|_| ());
        if !matches!(r, Ok(Ended::Shutdown)) {
            report_end(&meta[i].1, &as_unit, stop);
            stop.trigger();
        }
    });
    *stats.lock().unwrap() = Some(ex.stats());
    // A failed turn is finished too (the node reports it: STOPPED, summary; its result is the failure).
    // Last started, first finished (as a launch shuts down): the sim bridge, started last, publishes
    // STOPPED and writes its summary before a node started earlier closes the container in its own
    // finishing step (the internal wrench node's close used to delay the sim's summary by its linger).
    let mut finishing: Vec<_> = ex.into_nodes().into_iter().zip(meta).collect();
    let mut ends = Vec::with_capacity(finishing.len());
    while let Some((s, (idx, _))) = finishing.pop() {
        ends.push((idx, s.finish()));
    }
    ends
}
