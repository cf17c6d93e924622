//! Lockstep: the start waits for a recorder over DDS (`recorder.node`). A recorder process is a late
//! joiner: it subscribes to a topic once it has discovered it. While the hardware holds step 0 the
//! writers keep what they wrote for it (their transient-local history, `coop_runtime::qos::offered`),
//! and the recorder says on its status topic (`coop_graph::recorder_status`) which topics it holds
//! from their first message. RUNNING waits until it holds every topic of the team's steps that way,
//! so its bag misses nothing; a recorder that cannot any more (it reports messages missing) or does
//! not answer within `recorder.timeout` is waited for no longer, with a warning (its summary counts
//! what it lacks).

use std::time::{Duration, Instant};

use coop_graph::recorder_status::{status_topic, Held};
use coop_graph::topics;
use coop_msgs::diagnostic_msgs::DiagnosticArray;
use coop_runtime::{qos, NodeHandle, Subscription};

use crate::NodeError;

/// What the recorder's last status says of the required topics.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Judgement {
    /// Every required topic is held from its first message.
    Ready,
    /// These required topics are not (yet) in the status or have no message yet.
    Waiting(Vec<String>),
    /// These required topics miss messages: the bag cannot be complete any more.
    Missing(Vec<String>),
}

/// The judgement of one status `values` (topic, value) against `required` topics.
pub fn judge<'a>(
    values: impl Iterator<Item = (&'a str, &'a str)> + Clone,
    required: &[String],
) -> Judgement {
    let held = |t: &str| {
        values
            .clone()
            .find(|(k, _)| *k == t)
            .and_then(|(_, v)| Held::parse(v))
    };
    let missing: Vec<String> = required
        .iter()
        .filter(|t| matches!(held(t), Some(Held::Missing(_))))
        .cloned()
        .collect();
    if !missing.is_empty() {
        return Judgement::Missing(missing);
    }
    let waiting: Vec<String> = required
        .iter()
        .filter(|t| held(t) != Some(Held::FromFirst))
        .cloned()
        .collect();
    if waiting.is_empty() {
        Judgement::Ready
    } else {
        Judgement::Waiting(waiting)
    }
}

/// The topics a lockstep team writes for every step: what the recorder must hold from step 0 on.
pub fn step_topics(arms: &[String], platforms: &[String], internal_wrench: bool) -> Vec<String> {
    let mut t: Vec<String> = [
        topics::CLOCK,
        topics::OBJECT_POSE,
        topics::OBJECT_DESIRED_POSE,
        topics::OBJECT_DESIRED_TWIST,
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    if internal_wrench {
        t.push(topics::OBJECT_INTERNAL_WRENCH.to_string());
    }
    for a in arms {
        t.extend([
            topics::joint_states(a),
            topics::wrench(a),
            topics::joint_reference(a),
            topics::ee_pose(a),
        ]);
    }
    for p in platforms {
        t.extend([
            topics::cmd_vel(p),
            topics::ee_compensation(p),
            topics::odom(p),
            topics::ground_truth(p),
        ]);
    }
    t
}

/// What [`RecorderWait::verdict`] decides.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Verdict {
    /// Keep the hardware at step 0.
    Wait,
    /// Start: the recorder holds every step topic from its first message (or no recorder is waited for).
    Start,
    /// Start, but the bag will lack messages: why.
    StartWithout(String),
}

/// The wait for one recorder.
pub struct RecorderWait {
    sub: Option<Subscription<DiagnosticArray>>,
    node: String,
    timeout: Duration,
    last: Option<DiagnosticArray>,
    since: Option<Instant>,
    decided: bool,
    /// What was decided and after how long (wall s): the supervisor's summary.
    outcome: Option<(String, f64)>,
}

impl RecorderWait {
    /// Subscribes to `<recorder_node>/status`; an empty `recorder_node` waits for nothing.
    pub fn new(
        handle: &NodeHandle,
        recorder_node: &str,
        timeout: Duration,
    ) -> Result<RecorderWait, NodeError> {
        let sub = if recorder_node.is_empty() {
            None
        } else {
            Some(handle.subscription(&status_topic(recorder_node), qos::latched())?)
        };
        Ok(RecorderWait {
            sub,
            node: recorder_node.to_string(),
            timeout,
            last: None,
            since: None,
            decided: false,
            outcome: None,
        })
    }

    /// Takes the queued status messages (the newest counts); true if any came.
    pub fn drain(&mut self) -> bool {
        let Some(sub) = self.sub.as_mut() else {
            return false;
        };
        let mut any = false;
        while let Some(m) = sub.try_recv() {
            if let Some(old) = self.last.replace(m) {
                sub.recycle(old);
            }
            any = true;
        }
        any
    }

    /// Whether the start may go on, the team's step topics being `required`; the first call starts
    /// the timeout. Decides once: after a start it always says [`Verdict::Start`].
    pub fn verdict(&mut self, required: &[String], now: Instant) -> Verdict {
        if self.sub.is_none() || self.decided {
            return Verdict::Start;
        }
        let since = *self.since.get_or_insert(now);
        let judgement = match &self.last {
            None => Judgement::Waiting(vec![status_topic(&self.node)]),
            Some(m) => judge(
                m.status
                    .iter()
                    .flat_map(|s| s.values.iter())
                    .map(|kv| (kv.key.as_str(), kv.value.as_str())),
                required,
            ),
        };
        let v = match judgement {
            Judgement::Ready => Verdict::Start,
            Judgement::Missing(t) => Verdict::StartWithout(format!(
                "the recorder {} misses messages of {} already: its bag cannot be complete",
                self.node,
                t.join(", ")
            )),
            Judgement::Waiting(t) if now.saturating_duration_since(since) >= self.timeout => {
                Verdict::StartWithout(format!(
                    "the recorder {} did not hold {} from the first message within {:.1} s",
                    self.node,
                    t.join(", "),
                    self.timeout.as_secs_f64()
                ))
            }
            Judgement::Waiting(_) => Verdict::Wait,
        };
        self.decided = v != Verdict::Wait;
        if self.decided {
            let why = match &v {
                Verdict::StartWithout(why) => why.clone(),
                _ => "held every step topic from the first message".to_string(),
            };
            self.outcome = Some((why, now.saturating_duration_since(since).as_secs_f64()));
        }
        v
    }

    /// The summary's entry: the recorder waited for, the outcome, the wall time waited.
    pub fn summary(&self) -> serde_json::Value {
        serde_json::json!({
            "node": self.node,
            "outcome": self.outcome.as_ref().map(|o| o.0.clone()),
            "waited_s": self.outcome.as_ref().map(|o| o.1),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn req(t: &[&str]) -> Vec<String> {
        t.iter().map(|s| s.to_string()).collect()
    }

    #[test]
    fn ready_once_every_required_topic_is_held_from_its_first_message() {
        let first = Held::FromFirst.as_value();
        let none = Held::NoMessageYet.as_value();
        let values = [("/clock", first.as_str()), ("/a", none.as_str())];
        assert_eq!(
            judge(values.iter().copied(), &req(&["/clock"])),
            Judgement::Ready
        );
        assert_eq!(
            judge(values.iter().copied(), &req(&["/clock", "/a", "/b"])),
            Judgement::Waiting(req(&["/a", "/b"]))
        );
        let lost = Held::Missing(2).as_value();
        let values = [("/clock", lost.as_str()), ("/a", first.as_str())];
        assert_eq!(
            judge(values.iter().copied(), &req(&["/clock", "/a", "/b"])),
            Judgement::Missing(req(&["/clock"]))
        );
        // a topic the team does not step (a log) missing messages does not hold the start
        let values = [("/rosout", lost.as_str()), ("/clock", first.as_str())];
        assert_eq!(
            judge(values.iter().copied(), &req(&["/clock"])),
            Judgement::Ready
        );
    }

    #[test]
    fn the_step_topics_name_every_arm_and_platform() {
        let t = step_topics(&req(&["arm1", "arm2"]), &req(&["platform1"]), true);
        assert_eq!(t.len(), 5 + 2 * 4 + 4);
        assert!(t.contains(&"/arm2/ee_pose".to_string()));
        assert!(t.contains(&"/platform1/odom".to_string()));
        assert!(t.contains(&"/platform1/ground_truth".to_string()));
        assert!(t.contains(&"/object/internal_wrench".to_string()));
    }
}
