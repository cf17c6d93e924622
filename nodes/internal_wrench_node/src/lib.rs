//! # coop_internal_wrench_node: the internal wrench of the team, live
//!
//! Subscribes to every arm's wrist wrench (`/{arm}/wrench`), less the offset its arm subtracted at that
//! step (`/{arm}/sensor_offset`, the arm's sensor tare, stamped with the step it applies from: [`offsets`];
//! zero before any), brings each into the object frame with the arm's
//! ESTIMATED grasp (see [`analysis`] for how and why no joint state is needed), splits the stacked wrench into
//! its internal (24) and external (26) parts with the no-squeeze inverse (25) (`coop_control`), and publishes
//! one `coop_msgs/msg/InternalWrenchArray` per step on `/object/internal_wrench` (stamp = the step's,
//! frame_id `object`; each arm's entry names the grasp point rho_i of `grasp.rho` its wrenches are reduced
//! to). A step is computed exactly once, when the wrenches of that step from every arm are in
//! ([`collect`]: one slot per step, so no step is skipped when one arm's queue runs ahead); a full resend
//! of a computed step by the lockstep sim bridge republishes the results of that step and the one before;
//! a newer complete step supersedes an incomplete older one (no waiting in realtime). The node is a
//! sequence of non-blocking turns ([`InternalWrenchNode::spin_once`]); [`InternalWrenchNode::run`] turns
//! on its own thread.
//!
//! Parameters: `mode`, `ts`, `arms` (namespaces, arm_id order), `grasp.rho` (3 per arm), `grasp.eta`
//! (4 per arm, w x y z), `urdfs`, `root_links`, `tip_links`, `sensor_links` (one per arm; the constant
//! sensor -> end-effector transform comes from the URDF), `filter_window` (s, the paper's 300 ms moving average
//! used for the summary statistics), `summary_file` (JSON at exit: per arm max and standard deviation of
//! |f_int| force, raw and smoothed).

#[rustfmt::skip]
pub mod parameters_generated;
pub mod analysis;
pub mod collect;
pub mod offsets;

use std::path::PathBuf;
use std::time::{Duration, Instant};

use coop_control::internal::MovingAverage;
use coop_graph::frames;
use coop_lockstep::StepClock;
use coop_msgs::builtin_interfaces::Time;
use coop_msgs::geometry_msgs::{Point, Wrench, WrenchStamped};
use coop_msgs::msg::{InternalWrench, InternalWrenchArray};
use coop_msgs::std_msgs::Header;
use coop_runtime::{log_info, qos, NodeBuilder, NodeHandle, Publisher, Subscription};
use nalgebra::{Isometry3, Quaternion, SVector, UnitQuaternion, Vector3, Vector6};

use analysis::{split, ArmGeometry, ArmWrenches};
use collect::{Collector, Offer, MAX_ARMS};

pub use coop_runtime::executor::{Spin, Turn};

/// Default node name.
pub const DEFAULT_NAME: &str = "internal_wrench";

/// Queue depth of each arm's wrench subscription, messages: 1 s of a 1 kHz team, past the realtime
/// silence bound (0.3 s) after which the team is stopped anyway. Every step's internal wrench is a
/// force-limit check of the supervisor, so a node woken late must still find every step: with a queue
/// as deep as the ring (64), a node starved for more than 64 ms on a loaded 2-core machine lost the
/// oldest wrenches to keep-last, and a 20 ms force spike on one sensor fell into the lost steps (17 577
/// of a 30 s run's 30 000 steps published, the spike never judged, the team never stopped).
pub const WRENCH_QUEUE_DEPTH: usize = 1000;

/// Errors: configuration (exit 2) or runtime (exit 1).
#[derive(Debug, thiserror::Error)]
pub enum NodeError {
    #[error("parameter '{param}': {reason}")]
    Param { param: String, reason: String },
    #[error("arm '{arm}': cannot load {} ({root} -> {tip}): {reason}", file.display())]
    Urdf {
        arm: String,
        file: PathBuf,
        root: String,
        tip: String,
        reason: String,
    },
    #[error(transparent)]
    Runtime(#[from] coop_runtime::RuntimeError),
    #[error("cannot write '{}': {reason}", file.display())]
    Output { file: PathBuf, reason: String },
}

impl NodeError {
    pub fn exit_code(&self) -> u8 {
        match self {
            NodeError::Runtime(coop_runtime::RuntimeError::Dds(_))
            | NodeError::Runtime(coop_runtime::RuntimeError::Io(_))
            | NodeError::Runtime(coop_runtime::RuntimeError::Topic { .. })
            | NodeError::Output { .. } => 1,
            _ => 2,
        }
    }
}

impl coop_runtime::ExitStatus for NodeError {
    fn exit_code(&self) -> u8 {
        NodeError::exit_code(self)
    }
}

/// Declares every parameter (the schema `nodes/internal_wrench_node/parameters.yaml`).
pub fn declare(b: NodeBuilder) -> NodeBuilder {
    parameters_generated::declare_parameters(b)
}

fn bad(param: &str, reason: impl Into<String>) -> NodeError {
    NodeError::Param {
        param: param.into(),
        reason: reason.into(),
    }
}

/// Pose of `sensor_link` in `tip_link` from the URDF chain `root -> tip` (forward kinematics at q = 0: only
/// fixed joints lie between them on the suite's arms; checked).
pub fn sensor_in_ee(
    file: &std::path::Path,
    root: &str,
    tip: &str,
    sensor: &str,
    arm: &str,
) -> Result<Isometry3<f64>, NodeError> {
    let err = |reason: String| NodeError::Urdf {
        arm: arm.to_string(),
        file: file.to_path_buf(),
        root: root.to_string(),
        tip: tip.to_string(),
        reason,
    };
    let model =
        coop_model::Model::from_urdf_chain(file, root, tip).map_err(|e| err(e.to_string()))?;
    let t = model
        .frame_id(tip)
        .ok_or_else(|| err(format!("no link '{tip}'")))?;
    let s = model
        .frame_id(sensor)
        .ok_or_else(|| err(format!("sensor link '{sensor}' is not on the chain")))?;
    if model.frames()[t].parent != model.frames()[s].parent {
        return Err(err(format!(
            "a moving joint lies between '{sensor}' and '{tip}'"
        )));
    }
    let mut data = coop_model::Data::new(&model);
    coop_model::forward_kinematics(&model, &mut data, &vec![0.0; model.nq()]);
    let pt = coop_model::frame_placement(&model, &data, t);
    let ps = coop_model::frame_placement(&model, &data, s);
    Ok(pt.inverse() * ps)
}

/// `(force; torque)` of a wrench message.
fn wrench_of(w: &Wrench) -> Vector6<f64> {
    Vector6::new(
        w.force.x, w.force.y, w.force.z, w.torque.x, w.torque.y, w.torque.z,
    )
}

/// Statistics per arm over the run.
#[derive(Debug, Clone)]
struct Stats {
    n: u64,
    max_raw: f64,
    max_smooth: f64,
    sum: f64,
    sum_sq: f64,
    filter: MovingAverage<3>,
}

/// Counts of the run (also in the summary file).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Counts {
    /// Steps computed and published (once each).
    pub published: u64,
    /// Republications of already computed steps after a full resend of the sim bridge.
    pub republished: u64,
    /// Incomplete steps dropped because a newer one completed first (0 in lockstep without loss).
    pub superseded: u64,
    /// Wrenches dropped: older than a published step.
    pub late: u64,
    /// Wrenches dropped: a non-finite value (never reaches the internal wrench, nor the supervisor).
    pub non_finite: u64,
}

/// The node.
pub struct InternalWrenchNode {
    node: NodeHandle,
    clock: StepClock,
    arms: Vec<String>,
    geometry: Vec<ArmGeometry>,
    subs: Vec<Subscription<WrenchStamped>>,
    /// Each arm's `/{arm}/sensor_offset` and the offsets heard, by the step each applies from.
    offset_subs: Vec<Subscription<WrenchStamped>>,
    offsets: offsets::SensorOffsets,
    publisher: Publisher<InternalWrenchArray>,
    summary_file: String,
    stats: Vec<Stats>,
    collector: Collector,
    rho: Vec<Vector3<f64>>,
    f_obj: Vec<Vector6<f64>>,
    out: Vec<ArmWrenches>,
    msg: InternalWrenchArray,
    counts: Counts,
    finished: bool,
}

impl Spin for InternalWrenchNode {
    type Error = NodeError;
    fn spin_once(&mut self, now: Instant) -> Result<Turn, NodeError> {
        InternalWrenchNode::spin_once(self, now)
    }
}

impl InternalWrenchNode {
    pub fn new(node: NodeHandle) -> Result<InternalWrenchNode, NodeError> {
        let p = parameters_generated::Params::from_store(node.params())?;
        // both modes compute each complete step; the value is still checked as every node checks it
        coop_lockstep::Mode::parse(&p.mode).map_err(|e| bad("mode", e))?;
        let ts = p.ts;
        let arms = p.arms.clone();
        let n = arms.len();
        if n == 0 || n > MAX_ARMS {
            return Err(bad("arms", format!("{n} arms; 1..={MAX_ARMS} supported")));
        }
        let (rho, eta) = (&p.grasp.rho, &p.grasp.eta);
        if rho.len() != 3 * n {
            return Err(bad(
                "grasp.rho",
                format!("{} values, expected 3 per arm ({})", rho.len(), 3 * n),
            ));
        }
        if eta.len() != 4 * n {
            return Err(bad(
                "grasp.eta",
                format!("{} values, expected 4 per arm ({})", eta.len(), 4 * n),
            ));
        }
        let lists = [
            ("urdfs", &p.urdfs),
            ("root_links", &p.root_links),
            ("tip_links", &p.tip_links),
            ("sensor_links", &p.sensor_links),
        ];
        for (name, v) in &lists {
            if v.len() != n {
                return Err(bad(
                    name,
                    format!("{} entries, expected one per arm ({n})", v.len()),
                ));
            }
        }
        let mut geometry = vec![];
        for i in 0..n {
            let q = &eta[4 * i..4 * i + 4];
            let norm = q.iter().map(|x| x * x).sum::<f64>().sqrt();
            if !(0.99..=1.01).contains(&norm) {
                return Err(bad(
                    "grasp.eta",
                    format!("quaternion of arm {} has norm {norm:.4}", i + 1),
                ));
            }
            let sie = sensor_in_ee(
                std::path::Path::new(&lists[0].1[i]),
                &lists[1].1[i],
                &lists[2].1[i],
                &lists[3].1[i],
                &arms[i],
            )?;
            geometry.push(ArmGeometry {
                rho: Vector3::new(rho[3 * i], rho[3 * i + 1], rho[3 * i + 2]),
                eta: UnitQuaternion::from_quaternion(Quaternion::new(q[0], q[1], q[2], q[3])),
                sensor_in_ee: sie,
            });
        }
        let subs = arms
            .iter()
            .map(|a| {
                node.subscription::<WrenchStamped>(
                    &coop_graph::topics::wrench(a),
                    qos::reliable_state().history(qos::History::KeepLast {
                        depth: WRENCH_QUEUE_DEPTH,
                    }),
                )
            })
            .collect::<Result<Vec<_>, _>>()?;
        let offset_subs = arms
            .iter()
            .map(|a| {
                node.subscription::<WrenchStamped>(
                    &coop_graph::topics::sensor_offset(a),
                    qos::latched(),
                )
            })
            .collect::<Result<Vec<_>, _>>()?;
        let publisher = node.publisher(
            coop_graph::topics::OBJECT_INTERNAL_WRENCH,
            qos::reliable_state(),
        )?;
        let window = ((p.filter_window / ts).round() as usize).max(1);
        let stats = vec![
            Stats {
                n: 0,
                max_raw: 0.0,
                max_smooth: 0.0,
                sum: 0.0,
                sum_sq: 0.0,
                filter: MovingAverage::new(window),
            };
            n
        ];
        let msg = InternalWrenchArray {
            header: Header {
                stamp: Time::default(),
                frame_id: frames::OBJECT.to_string(),
            },
            arms: arms
                .iter()
                .enumerate()
                .map(|(i, a)| InternalWrench {
                    header: Header {
                        stamp: Time::default(),
                        frame_id: frames::OBJECT.to_string(),
                    },
                    arm_id: i as u32 + 1,
                    arm_name: a.clone(),
                    // rho_i of grasp.rho: the point the split reduced this arm's wrenches to
                    grasp_point: Point {
                        x: rho[3 * i],
                        y: rho[3 * i + 1],
                        z: rho[3 * i + 2],
                    },
                    ..Default::default()
                })
                .collect(),
        };
        Ok(InternalWrenchNode {
            collector: Collector::new(n),
            rho: geometry.iter().map(|g| g.rho).collect(),
            f_obj: vec![Vector6::zeros(); n],
            out: vec![ArmWrenches::default(); n],
            msg,
            counts: Counts::default(),
            finished: false,
            clock: StepClock::from_secs(ts),
            summary_file: p.summary_file.clone(),
            arms,
            geometry,
            subs,
            offset_subs,
            offsets: offsets::SensorOffsets::default(),
            publisher,
            stats,
            node,
        })
    }

    /// The counts so far.
    pub fn counts(&self) -> Counts {
        Counts {
            superseded: self.collector.superseded(),
            late: self.collector.late(),
            ..self.counts
        }
    }

    /// One non-blocking turn ([`Spin::spin_once`]): drains the arms' wrench queues one message per
    /// arm at a time (a backlog of [`WRENCH_QUEUE_DEPTH`] steps completes step by step within the
    /// collector's ring of [`collect::RING`]), publishes each step that completes (once) and
    /// republishes on a full resend. Busy if a message was handled, else Idle until a message comes
    /// (no timer).
    pub fn spin_once(&mut self, _now: Instant) -> Result<Turn, NodeError> {
        let mut busy = false;
        loop {
            let mut took = false;
            for i in 0..self.offset_subs.len() {
                while let Some(m) = self.offset_subs[i].try_recv() {
                    let h = wrench_of(&m.wrench);
                    // a non-finite offset is never applied (the arm never publishes one)
                    if h.iter().all(|x| x.is_finite()) {
                        let k = self
                            .clock
                            .step_of(m.header.stamp.sec, m.header.stamp.nanosec);
                        self.offsets.record(i, k, h);
                    }
                    self.offset_subs[i].recycle(m);
                    took = true;
                }
            }
            for i in 0..self.subs.len() {
                if let Some(m) = self.subs[i].try_recv() {
                    took = true;
                    self.on_wrench(i, &m)?;
                    self.subs[i].recycle(m); // back to the topic's pool (coop_runtime::loan)
                }
            }
            if !took {
                break;
            }
            busy = true;
        }
        Ok(if busy {
            Turn::Busy
        } else {
            Turn::Idle { until: None }
        })
    }

    fn on_wrench(&mut self, i: usize, m: &WrenchStamped) -> Result<(), NodeError> {
        let (sec, nanosec) = (m.header.stamp.sec, m.header.stamp.nanosec);
        let k = self.clock.step_of(sec, nanosec);
        let h = wrench_of(&m.wrench);
        if !h.iter().all(|x| x.is_finite()) {
            self.counts.non_finite += 1;
            return Ok(());
        }
        match self.collector.offer(i, k, (sec, nanosec), h) {
            Offer::Complete(k) => self.compute(k),
            Offer::Resent(k) => {
                // what a waiting arm needs is k-1 (its team input of step k); k for one a step behind
                for s in [k - 1, k] {
                    if self.fill(s) {
                        self.publisher.publish_from(&self.msg)?;
                        self.counts.republished += 1;
                    }
                }
                Ok(())
            }
            Offer::Pending | Offer::Late | Offer::UnknownArm => Ok(()),
        }
    }

    /// Step `k` is complete: (24)-(26), statistics, publish.
    fn compute(&mut self, k: i64) -> Result<(), NodeError> {
        let Some(raw) = self.collector.wrenches(k) else {
            return Ok(());
        };
        for (j, h) in raw.iter().enumerate() {
            // less the offset its arm subtracted at this step (its sensor tare)
            self.f_obj[j] = self.geometry[j].to_object(&(h - self.offsets.at(j, k)));
        }
        if let Err(e) = split(&self.rho, &self.f_obj, &mut self.out) {
            // sizes are checked in new(): unreachable, but never a panic
            return Err(bad("arms", e.to_string()));
        }
        self.collector.set_result(k, &self.out);
        for (j, o) in self.out.iter().enumerate() {
            let st = &mut self.stats[j];
            let f = SVector::<f64, 3>::new(o.internal[0], o.internal[1], o.internal[2]);
            let smooth = st.filter.push(f).norm();
            st.n += 1;
            st.max_raw = st.max_raw.max(f.norm());
            st.max_smooth = st.max_smooth.max(smooth);
            st.sum += smooth;
            st.sum_sq += smooth * smooth;
        }
        if self.fill(k) {
            self.publisher.publish_from(&self.msg)?;
            self.counts.published += 1;
        }
        Ok(())
    }

    /// Writes the stored result of step `k` into the message; false if `k` is not in the ring.
    fn fill(&mut self, k: i64) -> bool {
        let Some((res, (sec, nanosec))) = self.collector.result(k) else {
            return false;
        };
        let stamp = Time { sec, nanosec };
        self.msg.header.stamp = stamp.clone();
        for (e, r) in self.msg.arms.iter_mut().zip(res) {
            e.header.stamp = stamp.clone();
            set_wrench(&mut e.internal, &r.internal);
            set_wrench(&mut e.external, &r.external);
            set_wrench(&mut e.measured, &r.measured);
        }
        true
    }

    /// After the last turn: logs the counts, writes the summary, closes the container (once).
    pub fn finish(&mut self) -> Result<(), NodeError> {
        if self.finished {
            return Ok(());
        }
        self.finished = true;
        let c = self.counts();
        log_info!(
            self.node.logger(),
            "published {} internal wrench arrays ({} republished after resends, {} incomplete steps superseded, {} late wrenches)",
            c.published,
            c.republished,
            c.superseded,
            c.late
        );
        if !self.summary_file.is_empty() {
            self.write_summary(c)?;
        }
        self.node.container().close(Duration::from_millis(200));
        Ok(())
    }

    /// Turns on this thread until shutdown ([`coop_runtime::spin_alone`]: sleeps on the node's
    /// wake-up while idle), then [`Self::finish`].
    pub fn run(mut self) -> Result<(), NodeError> {
        let h = self.node.clone();
        coop_runtime::spin_alone(&mut self, &h)?;
        self.finish()
    }

    fn write_summary(&self, c: Counts) -> Result<(), NodeError> {
        let arms: Vec<serde_json::Value> = self
            .arms
            .iter()
            .zip(&self.stats)
            .map(|(a, s)| {
                let n = s.n.max(1) as f64;
                let mean = s.sum / n;
                let var = (s.sum_sq / n - mean * mean).max(0.0);
                serde_json::json!({
                    "arm": a,
                    "samples": s.n,
                    "max_internal_force": s.max_raw,
                    "max_internal_force_smoothed": s.max_smooth,
                    "mean_internal_force_smoothed": mean,
                    "std_internal_force_smoothed": var.sqrt(),
                })
            })
            .collect();
        let v = serde_json::json!({
            "published": c.published,
            "republished": c.republished,
            "non_finite_dropped": c.non_finite,
            "superseded": c.superseded,
            "late": c.late,
            "arms": arms,
        });
        let file = PathBuf::from(&self.summary_file);
        std::fs::write(
            &file,
            serde_json::to_string_pretty(&v).expect("json") + "\n",
        )
        .map_err(|e| NodeError::Output {
            file,
            reason: e.to_string(),
        })
    }
}

fn set_wrench(w: &mut Wrench, v: &Vector6<f64>) {
    w.force.x = v[0];
    w.force.y = v[1];
    w.force.z = v[2];
    w.torque.x = v[3];
    w.torque.y = v[4];
    w.torque.z = v[5];
}
