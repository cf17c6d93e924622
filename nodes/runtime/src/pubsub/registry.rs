//! [`LocalRegistry`]: a container's topics: each topic's [`LocalBus`] (one Rust type per
//! topic), its shared DDS reader ([`DdsFanout`]) and the recording tap.

use std::any::{Any, TypeId};
use std::collections::HashMap;
use std::sync::{Arc, Mutex, OnceLock};

use super::fanout::{DdsFanout, NewMember};
use super::local_bus::LocalBus;
use crate::errors::RuntimeError;
use crate::loan::Pool;
use crate::message::Message;
use crate::qos::QosProfile;
use crate::record_tap::RecordHub;

/// A type-erased bus with its Rust type and ROS type name.
type BusEntry = (TypeId, &'static str, Arc<dyn Any + Send + Sync>);

/// Per-container registry of local buses: topic -> (Rust type, ROS type, bus).
#[derive(Default)]
pub(crate) struct LocalRegistry {
    buses: Mutex<HashMap<String, BusEntry>>,
    /// Topic -> its shared DDS reader ([`DdsFanout`]); the type is the topic's bus's.
    fanouts: Mutex<HashMap<String, Arc<dyn Any + Send + Sync>>>,
    /// The recording tap ([`crate::record_tap`]), when a recorder runs in the container.
    recorder: OnceLock<Arc<RecordHub>>,
}

impl LocalRegistry {
    /// Joins `m` to the topic's shared DDS reader (`shared`: volatile subscriptions), else
    /// starts a fan-out (stored for the next subscription when `shared`). Returns the fan-out,
    /// the member id, and whether it is new (the caller hands new ones to the pump).
    pub(crate) fn join_fanout<T: Message>(
        &self,
        topic: &str,
        shared: bool,
        own_prefix: [u8; 12],
        pool: Arc<Pool<T>>,
        m: NewMember<T>,
    ) -> (Arc<DdsFanout<T>>, u64, bool) {
        let mut m = Box::new(m);
        let mut map = self.fanouts.lock().unwrap();
        if shared {
            let existing = map
                .get(topic)
                .and_then(|a| Arc::clone(a).downcast::<DdsFanout<T>>().ok());
            if let Some(f) = existing {
                match f.join(m) {
                    Ok(id) => return (f, id, false),
                    Err(back) => m = back,
                }
            }
        }
        let f = DdsFanout::new(topic, own_prefix, pool, *m);
        if shared {
            map.insert(
                topic.to_string(),
                Arc::clone(&f) as Arc<dyn Any + Send + Sync>,
            );
        }
        (f, 0, true)
    }

    /// Installs the container's recording tap; false if one is installed already.
    pub(crate) fn install_recorder(&self, hub: Arc<RecordHub>) -> bool {
        self.recorder.set(hub).is_ok()
    }

    /// Gives a new publisher's bus its recording tap when the recorder selects the topic.
    pub(crate) fn tap_publisher<T: Message>(
        &self,
        topic: &str,
        qos: &QosProfile,
        bus: &LocalBus<T>,
    ) {
        let Some(hub) = self.recorder.get() else {
            return;
        };
        if !hub.selects(topic) {
            return;
        }
        let tap = hub.tap_for(topic, qos, bus.record.get());
        let _ = bus.record.set(tap);
    }

    pub(crate) fn bus<T: Message>(&self, topic: &str) -> Result<Arc<LocalBus<T>>, RuntimeError> {
        let mut b = self.buses.lock().unwrap();
        let entry = b.entry(topic.to_string()).or_insert_with(|| {
            (
                TypeId::of::<T>(),
                T::type_name(),
                Arc::new(LocalBus::<T>::new()) as Arc<dyn Any + Send + Sync>,
            )
        });
        if entry.0 != TypeId::of::<T>() {
            return Err(RuntimeError::Topic {
                topic: topic.to_string(),
                reason: format!(
                    "already used in this container with type {} (a different Rust type than {} asked for now)",
                    entry.1,
                    T::type_name()
                ),
            });
        }
        Ok(Arc::clone(&entry.2)
            .downcast::<LocalBus<T>>()
            .expect("type id checked"))
    }
}
