//! [`LocalBus`]: the in-memory fan-out of one topic inside a container, from its publishers
//! straight into the queues of its subscriptions (no serialisation).

use std::sync::{Arc, Mutex, OnceLock, RwLock};

use ros2_client::qos::Durability;

use super::sink::Sink;
use crate::loan::{pool_size, Pool};
use crate::message::Message;
use crate::qos::QosProfile;
use crate::record_tap::TopicTap;

/// In-memory fan-out of one topic inside a container.
pub(crate) struct LocalBus<T> {
    pub(super) sinks: RwLock<Vec<Sink<T>>>,
    /// Last message of a transient-local publisher, for late local subscribers.
    pub(super) latched: Mutex<Option<T>>,
    /// Free list of messages ([`crate::loan`]).
    pub(super) pool: Arc<Pool<T>>,
    /// The container's recording tap of this topic ([`crate::record_tap`]), once a publisher
    /// of a selected topic exists.
    pub(crate) record: OnceLock<Arc<TopicTap<T>>>,
}

impl<T: Clone + Send + 'static> LocalBus<T> {
    pub(super) fn new() -> Self {
        LocalBus {
            sinks: RwLock::new(vec![]),
            latched: Mutex::new(None),
            pool: Arc::new(Pool::new()),
            record: OnceLock::new(),
        }
    }

    /// The topic's message pool.
    pub(crate) fn pool(&self) -> Arc<Pool<T>> {
        Arc::clone(&self.pool)
    }

    pub(super) fn add_sink(&self, sink: Sink<T>, transient_local: bool) {
        sink.set_pool(Arc::clone(&self.pool));
        if transient_local {
            let m = self
                .latched
                .lock()
                .unwrap()
                .as_ref()
                .map(|l| self.pool.copy_of(l));
            if let Some(m) = m {
                sink.push(m);
            }
        }
        let mut sinks = self.sinks.write().unwrap();
        sinks.push(sink);
        let depths = sinks
            .iter()
            .filter(|s| s.is_alive())
            .map(|s| s.capacity())
            .sum();
        drop(sinks);
        self.pool.reserve(pool_size(depths));
    }

    /// Delivers copies (`clone_from` into pooled messages) to every live local subscription;
    /// returns how many.
    pub(super) fn deliver(&self, msg: &T) -> usize {
        let sinks = self.sinks.read().unwrap();
        let n = sinks
            .iter()
            .filter(|s| s.is_alive() && s.push(self.pool.copy_of(msg)))
            .count();
        let dead = n < sinks.len();
        drop(sinks);
        self.prune(dead);
        n
    }

    /// Delivers `msg` itself to the last local subscription and copies (`clone_from` into
    /// pooled messages) to the others. With no subscription `msg` goes back to the pool.
    pub(super) fn deliver_owned(&self, msg: T) -> usize {
        let sinks = self.sinks.read().unwrap();
        let Some((last, rest)) = sinks.split_last() else {
            drop(sinks);
            self.pool.give(msg);
            return 0;
        };
        let mut n = rest
            .iter()
            .filter(|s| s.is_alive() && s.push(self.pool.copy_of(&msg)))
            .count();
        n += usize::from(last.push(msg));
        let dead = n < sinks.len();
        drop(sinks);
        self.prune(dead);
        n
    }

    fn prune(&self, dead: bool) {
        if dead {
            self.sinks.write().unwrap().retain(|s| s.is_alive());
        }
    }
}

/// Attaches a new subscription's sink to its topic's bus (a transient-local one gets the
/// latched message at once).
pub(crate) fn attach_local<T: Message>(bus: &LocalBus<T>, sink: Sink<T>, qos: &QosProfile) {
    bus.add_sink(sink, qos.durability == Durability::TransientLocal);
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::pubsub::testing::{sub, text};
    use coop_msgs::std_msgs::String as Text;

    #[test]
    fn owned_delivery_moves_the_message_into_the_last_subscription() {
        let bus = LocalBus::<Text>::new();
        let (a, sa) = sub(1);
        let (b, sb) = sub(2);
        bus.add_sink(sa, false);
        bus.add_sink(sb, false);
        assert_eq!(bus.deliver_owned(text("m")), 2);
        assert_eq!(a.try_recv().unwrap().data, "m");
        assert_eq!(b.try_recv().unwrap().data, "m");
        drop(a);
        assert_eq!(bus.deliver_owned(text("n")), 1);
        assert_eq!(
            bus.sinks.read().unwrap().len(),
            1,
            "the dead sink is pruned"
        );
        assert_eq!(b.try_recv().unwrap().data, "n");
        assert_eq!(LocalBus::<Text>::new().deliver_owned(text("x")), 0);
    }
}
