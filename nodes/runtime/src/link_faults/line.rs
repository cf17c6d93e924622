//! [`FaultLine`]: one faulty subscription, its decider and delay line in front of its sink;
//! messages due later wait for the container's timer thread.

use std::sync::{Arc, Mutex};
use std::time::Instant;

use super::config::LinkFaultRule;
use super::decider::{stream_seed, Decider};
use super::delay_line::DelayLine;
use super::report::LineReport;
use super::timer::TimerShared;
use crate::pubsub::Sink;

/// One faulty subscription as the timer sees it.
pub(super) trait Line: Send + Sync {
    /// Pushes what is due into the subscription's queue.
    fn release(&self, now: Instant);
    fn report(&self) -> LineReport;
}

struct LineState<T> {
    decider: Decider,
    line: DelayLine<T>,
}

/// A subscription's fault line: the decider and schedule, the sink it feeds, the timer it uses.
pub(crate) struct FaultLine<T> {
    state: Mutex<LineState<T>>,
    sink: Sink<T>,
    timer: Arc<TimerShared>,
    id: usize,
    topic: String,
    node: String,
    pattern: String,
}

impl<T: Send + 'static> FaultLine<T> {
    /// The line of `node`'s subscription to `topic` under `rule`: its own random stream (from
    /// `seed`, the topic and the node), feeding `sink`; `id` is its index in the timer's lines.
    pub(super) fn new(
        rule: &LinkFaultRule,
        seed: u64,
        topic: &str,
        node: &str,
        sink: &Sink<T>,
        timer: Arc<TimerShared>,
        id: usize,
    ) -> Self {
        FaultLine {
            state: Mutex::new(LineState {
                decider: Decider::new(rule.spec, stream_seed(seed, topic, node)),
                line: DelayLine::new(rule.spec.hold),
            }),
            sink: sink.clone(),
            timer,
            id,
            topic: topic.to_string(),
            node: node.to_string(),
            pattern: rule.pattern.clone(),
        }
    }

    /// Takes one message from DDS (pump thread). False when the subscription is gone.
    pub(crate) fn admit(&self, msg: T) -> bool {
        let now = Instant::now();
        let mut alive = true;
        let wake = {
            let mut st = self.state.lock().unwrap();
            let v = st.decider.decide();
            let sink = &self.sink;
            st.line.admit(msg, v, now, &mut |m| alive &= sink.push(m))
        };
        if let Some(due) = wake {
            self.timer.schedule(due, self.id);
        }
        alive && self.sink.is_alive()
    }
}

impl<T: Send + 'static> Line for FaultLine<T> {
    fn release(&self, now: Instant) {
        let mut st = self.state.lock().unwrap();
        let sink = &self.sink;
        st.line.release_due(now, &mut |m| {
            sink.push(m);
        });
    }

    fn report(&self) -> LineReport {
        let st = self.state.lock().unwrap();
        LineReport {
            topic: self.topic.clone(),
            node: self.node.clone(),
            pattern: self.pattern.clone(),
            counts: st.line.counts(),
            pending: st.line.pending() as u64,
        }
    }
}
