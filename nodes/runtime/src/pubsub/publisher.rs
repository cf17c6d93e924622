//! [`Publisher`]: one `publish` reaches the container's own subscriptions through the topic's
//! [`LocalBus`] and everyone else through the DDS writer.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

use super::local_bus::LocalBus;
use crate::errors::RuntimeError;
use crate::message::Message;

/// A publisher: in memory to subscriptions of the same container, on DDS to everyone else.
pub struct Publisher<T: Message> {
    pub(crate) dds: ros2_client::Publisher<T>,
    pub(crate) bus: Arc<LocalBus<T>>,
    pub(crate) topic: String,
    pub(crate) transient_local: bool,
    /// True while a reader outside this container's participant exists on the topic.
    pub(crate) remote: Arc<AtomicBool>,
    /// The topic's publish counts in this container ([`crate::published`]).
    pub(crate) published: Arc<crate::published::TopicCounter>,
}

impl<T: Message> Publisher<T> {
    /// Publishes a message. Local subscriptions get a clone each, synchronously; DDS gets
    /// the original when a reader outside the container exists (always for transient-local
    /// publishers, whose history late joiners need).
    pub fn publish(&self, msg: T) -> Result<(), RuntimeError> {
        self.published.published.fetch_add(1, Ordering::Relaxed);
        if let Some(tap) = self.bus.record.get() {
            tap.push(&msg);
        }
        if self.transient_local {
            let mut latched = self.bus.latched.lock().unwrap();
            match &mut *latched {
                Some(l) => l.clone_from(&msg),
                None => *latched = Some(msg.clone()),
            }
        }
        if !self.transient_local && !self.remote.load(Ordering::Acquire) {
            self.bus.deliver_owned(msg);
            return Ok(());
        }
        self.bus.deliver(&msg);
        self.dds
            .publish(msg)
            .map(|()| {
                self.published.on_dds.fetch_add(1, Ordering::Relaxed);
            })
            .map_err(|e| RuntimeError::Topic {
                topic: self.topic.clone(),
                reason: format!("DDS write failed: {e}"),
            })
    }

    /// A message to fill and [`Publisher::publish`]: one from the topic's pool
    /// ([`crate::loan`]), else `T::default()`. Its contents are an earlier message's: set every
    /// field (`clone_from`, `clear` + `extend`, so the capacity is reused).
    pub fn loan(&self) -> T
    where
        T: Default,
    {
        self.bus.pool.take().unwrap_or_default()
    }

    /// Publishes a copy of `msg` made in a loaned message (`clone_from`: no allocation once
    /// the pool's messages have `msg`'s sizes), for a node that keeps its output message.
    pub fn publish_from(&self, msg: &T) -> Result<(), RuntimeError> {
        self.publish(self.bus.pool.copy_of(msg))
    }

    /// Messages in the topic's pool now, and how many it can hold ([`crate::loan`]).
    pub fn pool_status(&self) -> (usize, usize) {
        (self.bus.pool.len(), self.bus.pool.capacity())
    }

    /// The resolved topic name.
    pub fn topic(&self) -> &str {
        &self.topic
    }

    /// Is a reader outside this container known (DDS discovery, polled every 100 ms)?
    pub fn has_remote_subscribers(&self) -> bool {
        self.remote.load(Ordering::Acquire)
    }

    /// Number of in-memory subscriptions currently attached.
    pub fn local_subscription_count(&self) -> usize {
        self.bus
            .sinks
            .read()
            .unwrap()
            .iter()
            .filter(|s| s.is_alive())
            .count()
    }
}
