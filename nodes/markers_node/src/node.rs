//! The markers node: subscribes to `/object/internal_wrench`, `/object/desired_pose`, `/object/pose` and
//! `/team/status`, keeps the [`Scene`] and publishes it as one `visualization_msgs/MarkerArray` on
//! `/team/markers` at most once per `period` of its clock (sim time with `use_sim_time`: in lockstep a
//! marker array per `period` of simulated time, whatever the speed), and only when an input brought
//! something new. Once warm (the paths full, the publisher's pool holding their sizes) a publication
//! allocates nothing: the kept message is rebuilt in place and copied into a loaned one.

use std::time::{Duration, Instant};

use coop_graph::topics;
use coop_msgs::builtin_interfaces::Time;
use coop_msgs::geometry_msgs::PoseStamped;
use coop_msgs::msg::{InternalWrenchArray, TeamStatus};
use coop_msgs::visualization_msgs::MarkerArray;
use coop_runtime::{
    log_info, log_throttle_wall, qos, LogLevel, NodeError, NodeHandle, Publisher, Spin,
    Subscription, Turn,
};

use crate::markers::Style;
use crate::parameters::Params;
use crate::scene::{Counts, Path, Scene};

/// The node.
pub struct MarkersNode {
    node: NodeHandle,
    scene: Scene,
    msg: MarkerArray,
    sub_wrench: Subscription<InternalWrenchArray>,
    sub_desired: Subscription<PoseStamped>,
    sub_pose: Subscription<PoseStamped>,
    sub_status: Subscription<TeamStatus>,
    publisher: Publisher<MarkerArray>,
    period_ns: i64,
    /// Clock time of the last publication (None: none yet).
    last: Option<i64>,
    published: u64,
    warned: Counts,
}

impl Spin for MarkersNode {
    type Error = NodeError;
    fn spin_once(&mut self, now: Instant) -> Result<Turn, NodeError> {
        MarkersNode::spin_once(self, now)
    }
}

impl MarkersNode {
    pub fn new(node: NodeHandle) -> Result<MarkersNode, NodeError> {
        let p = Params::from_store(node.params())?;
        let style = Style::from(&p);
        let scene = Scene::new(style, p.path.min_spacing, p.path.max_points as usize);
        let state = qos::reliable_state();
        Ok(MarkersNode {
            sub_wrench: node.subscription(topics::OBJECT_INTERNAL_WRENCH, state.clone())?,
            sub_desired: node.subscription(topics::OBJECT_DESIRED_POSE, state.clone())?,
            sub_pose: node.subscription(topics::OBJECT_POSE, state.clone())?,
            sub_status: node.subscription(topics::TEAM_STATUS, qos::latched())?,
            publisher: node.publisher(topics::TEAM_MARKERS, state)?,
            period_ns: (p.period * 1e9).round() as i64,
            last: None,
            published: 0,
            warned: Counts::default(),
            msg: MarkerArray::default(),
            scene,
            node,
        })
    }

    /// Marker arrays published so far.
    pub fn published(&self) -> u64 {
        self.published
    }

    /// Inputs skipped so far (non-finite: never drawn).
    pub fn counts(&self) -> Counts {
        self.scene.counts()
    }

    /// One non-blocking turn ([`Spin::spin_once`]): takes every queued input into the scene, then
    /// publishes if something is new and `period` has passed on the node's clock since the last
    /// publication (or the clock went back: a new simulation); on sim time, not before the first
    /// /clock. Idle until the next message; with the wall clock and news waiting, until the period is up.
    pub fn spin_once(&mut self, now: Instant) -> Result<Turn, NodeError> {
        let mut busy = false;
        while let Some(m) = self.sub_wrench.try_recv() {
            busy = true;
            self.scene.on_internal_wrench(&m);
            self.sub_wrench.recycle(m);
        }
        for (sub, which) in [
            (&self.sub_desired, Path::Desired),
            (&self.sub_pose, Path::Actual),
        ] {
            while let Some(m) = sub.try_recv() {
                busy = true;
                self.scene.on_pose(which, &m);
                sub.recycle(m);
            }
        }
        while let Some(m) = self.sub_status.try_recv() {
            busy = true;
            self.scene.on_status(&m);
            self.sub_status.recycle(m);
        }
        self.warn_bad_input();
        let idle = |until: Option<Instant>| {
            if busy {
                Turn::Busy
            } else {
                Turn::Idle { until }
            }
        };
        if !self.scene.is_fresh() {
            return Ok(idle(None));
        }
        let clock = self.node.clock();
        if clock.is_sim() && !clock.sim_started() {
            // no simulated time before the first /clock (the team's hardware has not started; a
            // recorder over DDS has a moment to match): that /clock wakes the node
            return Ok(idle(None));
        }
        let t = clock.now_nanos();
        if let Some(last) = self.last {
            let due = last + self.period_ns;
            if (last..due).contains(&t) {
                // sim time: the next /clock wakes the node; wall time: the period's end does
                let wait = Duration::from_nanos((due - t) as u64);
                return Ok(idle((!clock.is_sim()).then(|| now + wait)));
            }
        }
        self.scene.fill(&Time::from_nanos(t), &mut self.msg);
        self.publisher.publish_from(&self.msg)?;
        self.last = Some(t);
        self.published += 1;
        Ok(Turn::Busy)
    }

    fn warn_bad_input(&mut self) {
        let c = self.scene.counts();
        if c != self.warned {
            self.warned = c;
            log_throttle_wall!(
                self.node.logger(),
                LogLevel::Warn,
                Duration::from_secs(1),
                "skipped non-finite input (never drawn): {} internal wrench entries, {} poses so far",
                c.bad_wrenches,
                c.bad_poses
            );
        }
    }

    /// After the last turn: logs what it published and skipped.
    pub fn finish(&mut self) -> Result<(), NodeError> {
        let c = self.counts();
        log_info!(
            self.node.logger(),
            "published {} marker arrays on {}; skipped {} non-finite internal wrench entries, {} non-finite poses",
            self.published,
            topics::TEAM_MARKERS,
            c.bad_wrenches,
            c.bad_poses
        );
        Ok(())
    }

    /// Turns on this thread until shutdown ([`coop_runtime::spin_alone`]), then [`Self::finish`].
    pub fn run(mut self) -> Result<(), NodeError> {
        let h = self.node.clone();
        coop_runtime::spin_alone(&mut self, &h)?;
        self.finish()
    }
}
