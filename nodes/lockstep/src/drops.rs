//! Dropped inputs, counted per (topic, reason) (protocol: refused inputs are counted per topic and reason
//! and published on `/diagnostics` at 1 Hz).

/// One counter.
#[derive(Debug, Clone)]
struct Entry {
    topic: String,
    reason: &'static str,
    count: u64,
    /// Part of [`DropTable::total`] ("dropped total" of the diagnostics).
    in_total: bool,
}

/// Counters of dropped inputs per (topic, reason), in the order they were registered or first counted.
///
/// The capacity is fixed at construction: counting allocates nothing ([`DropTable::add`] by index, or
/// [`DropTable::count`] by name for a pair seen before); a new pair beyond the capacity is counted in
/// [`DropTable::overflow`].
#[derive(Debug, Clone)]
pub struct DropTable {
    entries: Vec<Entry>,
    capacity: usize,
    overflow: u64,
}

impl DropTable {
    /// An empty table for `capacity` (topic, reason) pairs.
    pub fn with_capacity(capacity: usize) -> DropTable {
        DropTable {
            entries: Vec::with_capacity(capacity),
            capacity,
            overflow: 0,
        }
    }

    fn push(&mut self, topic: &str, reason: &'static str, in_total: bool) -> Option<usize> {
        if self.entries.len() == self.capacity {
            return None;
        }
        self.entries.push(Entry {
            topic: topic.to_string(),
            reason,
            count: 0,
            in_total,
        });
        Some(self.entries.len() - 1)
    }

    /// Registers a counter (listed from the start, at 0) that is part of the total; returns its index
    /// for [`DropTable::add`]. Panics beyond the capacity (a node's fixed counters are a programming
    /// matter).
    pub fn register(&mut self, topic: &str, reason: &'static str) -> usize {
        self.push(topic, reason, true)
            .expect("DropTable: more registered counters than its capacity")
    }

    /// Registers a counter that is listed but not part of the total (protocol drops such as a past step,
    /// held steps); returns its index.
    pub fn register_aside(&mut self, topic: &str, reason: &'static str) -> usize {
        self.push(topic, reason, false)
            .expect("DropTable: more registered counters than its capacity")
    }

    /// Counts one drop on the counter `id` (from [`DropTable::register`]).
    pub fn add(&mut self, id: usize) {
        self.entries[id].count += 1;
    }

    /// Counts one drop of (`topic`, `reason`), a new counter (part of the total) if the pair is new.
    pub fn count(&mut self, topic: &str, reason: &'static str) {
        let found = self
            .entries
            .iter()
            .position(|e| e.topic == topic && e.reason == reason);
        match found.or_else(|| self.push(topic, reason, true)) {
            Some(i) => self.entries[i].count += 1,
            None => self.overflow += 1,
        }
    }

    /// The count of counter `id`.
    pub fn get(&self, id: usize) -> u64 {
        self.entries[id].count
    }

    /// Drops of the counters that are part of the total, and the overflow.
    pub fn total(&self) -> u64 {
        self.entries
            .iter()
            .filter(|e| e.in_total)
            .map(|e| e.count)
            .sum::<u64>()
            + self.overflow
    }

    /// Drops of pairs that did not fit in the capacity.
    pub fn overflow(&self) -> u64 {
        self.overflow
    }

    /// (topic, reason, count) of every counter, in order.
    pub fn entries(&self) -> impl Iterator<Item = (&str, &'static str, u64)> + '_ {
        self.entries
            .iter()
            .map(|e| (e.topic.as_str(), e.reason, e.count))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn registered_counters_are_listed_in_order_and_counted_by_index() {
        let mut d = DropTable::with_capacity(3);
        let a = d.register("joint_states", "non-finite");
        let b = d.register_aside("joint_states", "past step");
        d.add(a);
        d.add(b);
        d.add(b);
        assert_eq!((d.get(a), d.get(b)), (1, 2));
        assert_eq!(d.total(), 1, "the past step is listed, not in the total");
        let e: Vec<_> = d.entries().collect();
        assert_eq!(
            e,
            [
                ("joint_states", "non-finite", 1),
                ("joint_states", "past step", 2)
            ]
        );
    }

    #[test]
    fn pairs_counted_by_name_appear_when_first_seen_and_overflow_beyond_the_capacity() {
        let mut d = DropTable::with_capacity(2);
        d.count("/arm1/joint_reference", "non-finite");
        d.count("/arm1/joint_reference", "non-finite");
        d.count("/platform1/cmd_vel", "out-of-order");
        d.count("/arm2/joint_reference", "future step"); // no room
        assert_eq!(d.total(), 4);
        assert_eq!(d.overflow(), 1);
        let e: Vec<_> = d.entries().collect();
        assert_eq!(
            e,
            [
                ("/arm1/joint_reference", "non-finite", 2),
                ("/platform1/cmd_vel", "out-of-order", 1)
            ]
        );
    }

    #[test]
    #[should_panic(expected = "capacity")]
    fn registering_beyond_the_capacity_is_a_bug() {
        let mut d = DropTable::with_capacity(1);
        d.register("a", "x");
        d.register("b", "x");
    }
}
