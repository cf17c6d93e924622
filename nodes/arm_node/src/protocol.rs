//! The arm node's side of the lockstep protocol (docs/lockstep_protocol.md) on the rules of
//! `coop_lockstep`: its per-step input rings, which step to compute next and with which inputs
//! ([`Steps::next_step`]: lockstep waits for every input of the step, realtime takes the newest and holds
//! on stale ones), past / duplicate / future inputs ([`Steps::arrival`], [`StepClass`]), the step grid of
//! the joint states ([`OFF_GRID_LIMIT`]), the realtime silence check, and the drop accounting (module
//! [`drop`], a [`DropTable`]) with its throttled log.

use std::sync::atomic::{AtomicI64, Ordering};
use std::time::{Duration, Instant};

use coop_graph::topics;
use coop_lockstep::{DropTable, Mode, StepClass, StepClock, StepRing};
use coop_msgs::builtin_interfaces::Time;
use coop_runtime::{log_throttle, LogLevel, NodeHandle};
use nalgebra::Vector6;

use crate::inputs::JointStateProblem;
use crate::kinematics::ARM_DOF;
use crate::topics::own_topic;
use crate::NodeError;

/// The arm's drop counters: indices into its [`DropTable`] ([`Steps::drops`], `ArmNode::drops`), in the order of its
/// diagnostics. Part of the total ("dropped total", the bad inputs): malformed or off-grid inputs; listed
/// aside: past steps, held steps and held non-finite outputs.
pub mod drop {
    pub const JOINT_STATE_NON_FINITE: usize = 0;
    pub const JOINT_STATE_LENGTH: usize = 1;
    pub const JOINT_STATE_NAMES: usize = 2;
    /// Joint states off this node's step grid (stamp not a multiple of `ts`) or skipping steps in lockstep.
    pub const JOINT_STATE_OFF_GRID: usize = 3;
    pub const WRENCH_NON_FINITE: usize = 4;
    pub const TWIST_NON_FINITE: usize = 5;
    /// Desired twists older than the last computed step (realtime: out of order).
    pub const TWIST_PAST_STEP: usize = 6;
    pub const COMPENSATION_NON_FINITE: usize = 7;
    /// Compensations older than the step before the last computed one (realtime: out of order).
    pub const COMPENSATION_PAST_STEP: usize = 8;
    /// Joint states and wrenches of a step older than the last computed one.
    pub const PAST_STEP: usize = 9;
    pub const HELD_STEPS: usize = 10;
    pub const OUTPUT_NON_FINITE: usize = 11;
}

/// The arm's counters (module [`drop`]) of its topics.
fn drop_table(platform: &str) -> DropTable {
    let js = own_topic(topics::joint_states);
    let wr = own_topic(topics::wrench);
    let tw = topics::OBJECT_DESIRED_TWIST;
    let comp = topics::ee_compensation(platform);
    let mut d = DropTable::with_capacity(12);
    let ids = [
        d.register(&js, "non-finite"),
        d.register(&js, "wrong length"),
        d.register(&js, "unknown joint names"),
        d.register(&js, "off the step grid"),
        d.register(&wr, "non-finite"),
        d.register(tw, "non-finite"),
        d.register_aside(tw, "past step"),
        d.register(&comp, "non-finite"),
        d.register_aside(&comp, "past step"),
        d.register_aside(&js, "past step (joint_states/wrench)"),
        d.register_aside("joint_reference", "held steps"),
        d.register_aside("joint_reference", "non-finite output held"),
    ];
    debug_assert_eq!(ids, std::array::from_fn::<usize, 12, _>(|i| i));
    d
}

/// Consecutive joint states off the step grid after which the node refuses to run (`ts` differs from the
/// sim bridge's): one stray packet is only dropped and counted.
pub const OFF_GRID_LIMIT: u32 = 3;

/// What a received joint state or wrench of step `k` is against the last computed step ([`StepClass`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Arrival {
    /// Not computed yet: buffered until its step comes.
    New,
    /// The computed step again (a resend): its cached outputs are republished.
    Resend,
    /// Older than the computed step: dropped and counted.
    Past,
}

/// The inputs of the step to compute next ([`Steps::next_step`]).
#[derive(Debug, Clone, PartialEq)]
pub struct StepInputs {
    pub k: i64,
    /// Joint positions in the model's joint order.
    pub q: [f64; ARM_DOF],
    /// Wrist wrench (sensor frame).
    pub wrench: Vector6<f64>,
    /// Desired object twist (object frame).
    pub twist: Vector6<f64>,
    /// Platform compensation (33) of step `k-1` (zero for the first step).
    pub compensation: Vector6<f64>,
    /// Realtime: why the last reference is held instead (desired twist or compensation stale).
    pub hold: Option<String>,
}

/// The arm's protocol state: mode, step clock, input rings, last computed step, drop counters.
pub struct Steps {
    mode: Mode,
    clock: StepClock,
    platform: String,
    js: StepRing<[f64; ARM_DOF], 8>,
    wr: StepRing<Vector6<f64>, 8>,
    tw: StepRing<Vector6<f64>, 16>,
    comp: StepRing<Vector6<f64>, 8>,
    /// The last computed step.
    last: Option<i64>,
    drops: DropTable,
    /// (bad inputs, non-finite outputs) at the last drop report.
    reported: (u64, u64),
    drop_log: AtomicI64,
    /// Realtime: inputs older than this (step time; joint states: wall time) hold the last reference [s].
    /// Live-tunable (`crate::tuning`).
    pub stale_timeout: f64,
    /// Wall time of the last joint state (realtime stale check).
    last_js_wall: Option<Instant>,
    /// Last joint-state step on the grid and the consecutive off-grid count.
    last_js_step: Option<i64>,
    off_grid_run: u32,
    /// Realtime: why the last reference is held (no joint states), for the diagnostics.
    holding: Option<String>,
}

impl Steps {
    /// Nothing received, nothing computed; the drop counters of `platform`'s arm registered.
    pub fn new(mode: Mode, clock: StepClock, platform: &str, stale_timeout: f64) -> Steps {
        Steps {
            mode,
            clock,
            platform: platform.to_string(),
            js: StepRing::default(),
            wr: StepRing::default(),
            tw: StepRing::default(),
            comp: StepRing::default(),
            last: None,
            drops: drop_table(platform),
            reported: (0, 0),
            drop_log: AtomicI64::new(coop_runtime::logging::THROTTLE_INIT),
            stale_timeout,
            last_js_wall: None,
            last_js_step: None,
            off_grid_run: 0,
            holding: None,
        }
    }

    pub fn mode(&self) -> Mode {
        self.mode
    }

    pub fn clock(&self) -> StepClock {
        self.clock
    }

    /// The last computed step (None before the first).
    pub fn last_step(&self) -> Option<i64> {
        self.last
    }

    /// Step `k` is computed (its outputs are cached).
    pub fn computed(&mut self, k: i64) {
        self.last = Some(k);
    }

    /// Inputs dropped so far, per topic and reason (indices in [`drop`]).
    pub fn drops(&self) -> &DropTable {
        &self.drops
    }

    /// Counts one drop (an index of [`drop`]).
    pub fn count(&mut self, id: usize) {
        self.drops.add(id);
    }

    /// Counts a refused joint state.
    pub fn refuse_joint_state(&mut self, p: JointStateProblem) {
        match p {
            JointStateProblem::Length => self.drops.add(drop::JOINT_STATE_LENGTH),
            JointStateProblem::Names => self.drops.add(drop::JOINT_STATE_NAMES),
            JointStateProblem::NonFinite => self.drops.add(drop::JOINT_STATE_NON_FINITE),
        }
    }

    /// Why the last reference is held (realtime, no joint states), if it is.
    pub fn holding(&self) -> Option<&str> {
        self.holding.as_deref()
    }

    /// Checks that a joint state of step `k` (stamped `stamp`) is on this node's step grid (and, in
    /// lockstep, the next step or a resend). Err after OFF_GRID_LIMIT consecutive ones: this node's `ts`
    /// is not the sim bridge's.
    pub fn check_grid(&mut self, stamp: &Time, k: i64) -> Result<bool, NodeError> {
        let ns = stamp.to_nanos();
        let off = !self.clock.on_grid(ns);
        let gap = self.mode == Mode::Lockstep && self.last_js_step.is_some_and(|l| k > l + 1);
        if !off && !gap {
            self.off_grid_run = 0;
            self.last_js_step = Some(self.last_js_step.map_or(k, |l| l.max(k)));
            return Ok(true);
        }
        self.drops.add(drop::JOINT_STATE_OFF_GRID);
        self.off_grid_run += 1;
        if self.off_grid_run >= OFF_GRID_LIMIT {
            let what = if off {
                format!(
                    "joint_states stamped {ns} ns are not multiples of ts = {} ns",
                    self.clock.ts_ns()
                )
            } else {
                format!(
                    "lockstep joint_states jump from step {} to step {k} (of ts = {} ns)",
                    self.last_js_step.unwrap_or(-1),
                    self.clock.ts_ns()
                )
            };
            return Err(NodeError::Config {
                param: "ts".into(),
                reason: format!("{what}, {OFF_GRID_LIMIT} times in a row: this node's ts differs from the sim bridge's (every node must use the same ts)"),
            });
        }
        Ok(false)
    }

    /// A joint state on the grid arrived (wall time of the realtime silence check): not holding.
    pub fn joint_state_arrived(&mut self) {
        self.last_js_wall = Some(Instant::now());
        self.holding = None;
    }

    /// Classifies the step `k` of a joint state or wrench ([`StepClass`]); a past one is counted.
    pub fn arrival(&mut self, k: i64) -> Arrival {
        match StepClass::of(k, self.last) {
            StepClass::Duplicate => Arrival::Resend,
            StepClass::Past => {
                self.drops.add(drop::PAST_STEP);
                Arrival::Past
            }
            _ => Arrival::New,
        }
    }

    /// Whether the joint state of step `k` is buffered already: a second one is the sim bridge's resend
    /// of the step this arm waits for.
    pub fn has_joint_state(&self, k: i64) -> bool {
        self.js.contains(k)
    }

    /// Buffers the joint positions of a new step.
    pub fn insert_joint_state(&mut self, k: i64, q: [f64; ARM_DOF]) {
        self.js.insert(k, q);
    }

    /// Buffers the wrench of a new step.
    pub fn insert_wrench(&mut self, k: i64, w: Vector6<f64>) {
        self.wr.insert(k, w);
    }

    /// Buffers the desired twist of step `k` unless it is past (lockstep: older than the last computed
    /// step; realtime: older than the newest one received), which is counted.
    pub fn offer_twist(&mut self, k: i64, v: Vector6<f64>) {
        let newest = match self.mode {
            Mode::Lockstep => self.last,
            Mode::Realtime => self.tw.latest_step(),
        };
        if StepClass::of(k, newest) == StepClass::Past {
            self.drops.add(drop::TWIST_PAST_STEP);
            return;
        }
        self.tw.insert(k, v);
    }

    /// Buffers the compensation of step `k` unless it is past, which is counted.
    pub fn offer_compensation(&mut self, k: i64, v: Vector6<f64>) {
        // step k uses ee_compensation(k-1): the bound is one step lower
        let newest = match self.mode {
            Mode::Lockstep => self.last.map(|l| l - 1),
            Mode::Realtime => self.comp.latest_step(),
        };
        if StepClass::of(k, newest) == StepClass::Past {
            self.drops.add(drop::COMPENSATION_PAST_STEP);
            return;
        }
        self.comp.insert(k, v);
    }

    /// The next step whose inputs are complete, with its inputs; None while it waits. Lockstep: the
    /// oldest not yet computed step with its joint state, wrench, desired twist and the compensation of
    /// the step before (the first step: zero). Realtime: the newest step with a joint state and a wrench,
    /// with the newest twist and compensation, or a hold when those are older than `stale_timeout`.
    pub fn next_step(&self) -> Option<StepInputs> {
        let last = self.last;
        // the oldest not yet computed step with its joint state and wrench
        let mut k = self.js.first_after(last)?;
        if !self.wr.contains(k) {
            match self.mode {
                Mode::Lockstep => return None,
                Mode::Realtime => {
                    // realtime: the newest step with both
                    k = (k..=k + 8)
                        .rev()
                        .find(|s| self.js.contains(*s) && self.wr.contains(*s))?;
                }
            }
        }
        let q = self.js.get(k).expect("checked");
        let w = self.wr.get(k).expect("checked");
        let (twist, comp, hold) = match self.mode {
            Mode::Lockstep => {
                let tw = self.tw.get(k)?;
                let comp = if last.is_none() {
                    Vector6::zeros() // first step: no coordinator output yet (k = 0: zero)
                } else {
                    self.comp.get(k - 1)?
                };
                (tw, comp, None)
            }
            Mode::Realtime => {
                let age = |s: i64| (k - s) as f64 * self.clock.ts_ns() as f64 * 1e-9;
                let stale = self.stale_timeout;
                match (self.tw.latest(), self.comp.latest()) {
                    (None, _) => (
                        Vector6::zeros(),
                        Vector6::zeros(),
                        Some("no desired twist received yet".to_string()),
                    ),
                    (Some((st, _)), _) if age(st) > stale => (
                        Vector6::zeros(),
                        Vector6::zeros(),
                        Some(format!("desired twist is {:.3} s old", age(st))),
                    ),
                    (_, Some((sc, _))) if age(sc) > stale => (
                        Vector6::zeros(),
                        Vector6::zeros(),
                        Some(format!("compensation is {:.3} s old", age(sc))),
                    ),
                    (Some((_, t)), c) => (t, c.map_or(Vector6::zeros(), |c| c.1), None),
                }
            }
        };
        Some(StepInputs {
            k,
            q,
            wrench: w,
            twist,
            compensation: comp,
            hold,
        })
    }

    /// Realtime: no joint state/wrench for longer than `stale_timeout` (wall): the sim bridge holds this
    /// arm's last reference; say so (throttled) and in the diagnostics.
    pub fn check_silence(&mut self, node: &NodeHandle) {
        if self.mode != Mode::Realtime || self.last.is_none() {
            return;
        }
        if let Some(t) = self.last_js_wall {
            let age = t.elapsed().as_secs_f64();
            if age > self.stale_timeout {
                let why = format!("no joint_states/wrench for {age:.3} s (stale_timeout {} s): the last reference (step {}) is held", self.stale_timeout, self.last.unwrap_or(-1));
                log_throttle!(
                    node.logger(),
                    LogLevel::Warn,
                    Duration::from_secs(1),
                    "{why}"
                );
                self.holding = Some(why);
            }
        }
    }

    /// Lockstep: logs (throttled) which inputs the next step still waits for.
    pub fn report_waiting(&self, node: &NodeHandle) {
        let next = self.js.first_after(self.last);
        if let Some(k) = next {
            let mut missing = vec![];
            if !self.wr.contains(k) {
                missing.push(format!("wrench({k})"));
            }
            if !self.tw.contains(k) {
                missing.push(format!("{}({k})", topics::OBJECT_DESIRED_TWIST));
            }
            if self.last.is_some() && !self.comp.contains(k - 1) {
                missing.push(format!(
                    "{}({})",
                    topics::ee_compensation(&self.platform),
                    k - 1
                ));
            }
            if self.mode == Mode::Lockstep && !missing.is_empty() {
                coop_runtime::log_throttle_wall!(
                    node.logger(),
                    LogLevel::Info,
                    Duration::from_secs(2),
                    "step {k}: waiting for {}",
                    missing.join(", ")
                );
            }
        }
    }

    /// Logs the drop counters (throttled to 1 s) when they changed since the last report.
    pub fn report_drops(&mut self, node: &NodeHandle) {
        let d = &self.drops;
        let now = (d.total(), d.get(drop::OUTPUT_NON_FINITE));
        if now == self.reported {
            return;
        }
        let before = self.drop_log.load(Ordering::Relaxed);
        node.logger().log_throttle(LogLevel::Warn, Duration::from_secs(1), &self.drop_log, file!(), line!(), || {
            format!(
                "dropped inputs so far: joint_states non-finite {}, wrong length {}, unknown/missing joint names {}; wrench non-finite {}; desired twist non-finite {}; compensation non-finite {}; non-finite outputs held {}",
                d.get(drop::JOINT_STATE_NON_FINITE),
                d.get(drop::JOINT_STATE_LENGTH),
                d.get(drop::JOINT_STATE_NAMES),
                d.get(drop::WRENCH_NON_FINITE),
                d.get(drop::TWIST_NON_FINITE),
                d.get(drop::COMPENSATION_NON_FINITE),
                d.get(drop::OUTPUT_NON_FINITE)
            )
        });
        if self.drop_log.load(Ordering::Relaxed) != before {
            self.reported = now;
        }
    }
}
