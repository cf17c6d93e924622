//! The sensor offsets the arms subtract (`/{arm}/sensor_offset`, each stamped with the step it applies from):
//! which one was in force at a step, so that step `k` is computed with the offset its arm used for `k`, not
//! with whatever arrived last (in lockstep a tare's offsets must not depend on which message the node read
//! first). Preallocated: [`OFFSET_HISTORY`] entries per arm, the newest kept.

use nalgebra::Vector6;

use crate::collect::{MAX_ARMS, RING};

/// Offsets kept per arm: as many steps as the collector keeps (an older step is not computed any more).
pub const OFFSET_HISTORY: usize = RING;

/// Per arm, the last [`OFFSET_HISTORY`] offsets and the step each applies from.
#[derive(Debug, Clone)]
pub struct SensorOffsets {
    entries: [[(i64, Vector6<f64>); OFFSET_HISTORY]; MAX_ARMS],
    len: [usize; MAX_ARMS],
    head: [usize; MAX_ARMS],
}

impl Default for SensorOffsets {
    fn default() -> Self {
        SensorOffsets {
            entries: [[(i64::MIN, Vector6::zeros()); OFFSET_HISTORY]; MAX_ARMS],
            len: [0; MAX_ARMS],
            head: [0; MAX_ARMS],
        }
    }
}

impl SensorOffsets {
    /// Arm `arm`'s offset `offset` applies from step `from` on (an arm beyond [`MAX_ARMS`] is ignored).
    pub fn record(&mut self, arm: usize, from: i64, offset: Vector6<f64>) {
        if arm >= MAX_ARMS {
            return;
        }
        self.entries[arm][self.head[arm]] = (from, offset);
        self.head[arm] = (self.head[arm] + 1) % OFFSET_HISTORY;
        self.len[arm] = (self.len[arm] + 1).min(OFFSET_HISTORY);
    }

    /// The offset of arm `arm` in force at step `k`: the one with the latest start at or before `k`; zero
    /// before any.
    ///
    /// ```
    /// use coop_internal_wrench_node::offsets::SensorOffsets;
    /// use nalgebra::Vector6;
    /// let mut o = SensorOffsets::default();
    /// o.record(0, 10, Vector6::repeat(1.0));
    /// o.record(0, 20, Vector6::repeat(2.0));
    /// assert_eq!(o.at(0, 5), Vector6::zeros());
    /// assert_eq!(o.at(0, 15), Vector6::repeat(1.0));
    /// assert_eq!(o.at(0, 20), Vector6::repeat(2.0));
    /// assert_eq!(o.at(1, 20), Vector6::zeros()); // another arm
    /// ```
    pub fn at(&self, arm: usize, k: i64) -> Vector6<f64> {
        if arm >= MAX_ARMS {
            return Vector6::zeros();
        }
        self.entries[arm][..self.len[arm]]
            .iter()
            .filter(|(from, _)| *from <= k)
            .max_by_key(|(from, _)| *from)
            .map_or_else(Vector6::zeros, |(_, o)| *o)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_late_offset_does_not_change_an_earlier_step_and_the_history_keeps_the_newest() {
        let mut o = SensorOffsets::default();
        // a blend: a new offset every step from 100 on
        for k in 100..300 {
            o.record(2, k, Vector6::repeat(k as f64));
        }
        assert_eq!(o.at(2, 299), Vector6::repeat(299.0));
        assert_eq!(o.at(2, 250), Vector6::repeat(250.0));
        assert_eq!(o.at(2, 1000), Vector6::repeat(299.0));
        // older than what is kept: the oldest kept is the best known (steps that old are not computed)
        assert_eq!(o.at(2, 240), Vector6::repeat(240.0));
        // out of order arrival: the step decides, not the order
        let mut p = SensorOffsets::default();
        p.record(0, 20, Vector6::repeat(2.0));
        p.record(0, 10, Vector6::repeat(1.0));
        assert_eq!(p.at(0, 15), Vector6::repeat(1.0));
        assert_eq!(p.at(0, 25), Vector6::repeat(2.0));
        p.record(MAX_ARMS, 0, Vector6::repeat(9.0));
        assert_eq!(p.at(MAX_ARMS, 1), Vector6::zeros());
    }
}
