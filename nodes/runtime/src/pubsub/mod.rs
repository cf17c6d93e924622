//! Publishers and subscriptions. A subscription is a bounded channel (keep-last: the
//! oldest message is dropped when full) fed by two paths:
//! - DDS: the container's pump takes samples of remote writers (samples of writers of this
//!   container's own participant are skipped: they came in memory already);
//! - in memory: a publisher of the same container and topic clones the message straight
//!   into the channel, no serialisation.
//!
//! Every message thus wakes a waiting loop exactly once; `crossbeam_channel::select!` over
//! several [`Subscription::receiver`]s and [`crate::Shutdown::receiver`] with a timeout is
//! how a node loop blocks on several inputs.
//!
//! Loaned messages ([`crate::loan`]): [`Publisher::loan`] takes a message from the topic's
//! pool, [`Subscription::recycle`] gives a received one back; the local bus copies for the
//! 2nd..Nth subscriber by `clone_from` into pooled messages. Steady-state cycles allocate
//! nothing.
//!
//! # How a publish travels
//!
//! [`Publisher::publish`] (`publisher.rs`) hands the message to the topic's `LocalBus`
//! (`local_bus.rs`), which pushes a copy into the `Sink` (`sink.rs`) of every subscription of
//! the same container, and writes it to DDS when a reader outside the container is known or
//! the publisher is transient-local (when nothing goes to DDS, the last sink gets the message
//! itself). In every other container the pump hands each DDS sample of the topic to its
//! `DdsFanout` (`fanout.rs`): one reader per topic and container, the sample copied into the
//! sink of each subscription there, through its link faults ([`crate::link_faults`]). A sink
//! queues for its [`Subscription`] (`subscription.rs`), marks the subscription's bit of its
//! [`WaitSet`] (`wait_set.rs`), if any, and wakes the owning node; inside a [`Batch`]
//! (`batch.rs`) of the pushing thread it holds the message until the batch ends, so that each
//! node is woken once. A container's `LocalRegistry` (`registry.rs`) maps each topic to its
//! bus and its fan-out.

mod batch;
mod fanout;
mod local_bus;
mod publisher;
mod registry;
mod sink;
mod subscription;
mod wait_set;

pub use batch::Batch;
pub use publisher::Publisher;
pub use subscription::Subscription;
pub use wait_set::WaitSet;

pub(crate) use fanout::{prefix_of, FanoutItem, NewMember};
pub(crate) use local_bus::attach_local;
pub(crate) use registry::LocalRegistry;
pub(crate) use sink::{Sink, Tap};
pub(crate) use subscription::make_subscription;

/// Subscriptions and their sinks for the unit tests of this module's files.
#[cfg(test)]
mod testing {
    use super::{make_subscription, Sink, Subscription};
    use coop_msgs::std_msgs::String as Text;

    pub(super) fn text(s: &str) -> Text {
        Text { data: s.into() }
    }

    pub(super) fn sub(owner: usize) -> (Subscription<Text>, Sink<Text>) {
        make_subscription::<Text>(
            "/t",
            &crate::qos::reliable_state(),
            None,
            owner,
            crate::executor::Notify::new(),
        )
    }
}
