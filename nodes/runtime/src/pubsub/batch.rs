//! [`Batch`]: a thread's publishes held back and handed to the in-memory subscriptions
//! grouped by receiving node, so each node is woken once per batch.

use std::cell::RefCell;
use std::sync::Arc;

/// What a [`Batch`] holds back: a sink with a pending message.
pub(super) trait Flush: Send + Sync {
    fn owner(&self) -> usize;
    fn flush(&self);
}

struct BatchState {
    depth: usize,
    pending: Vec<Arc<dyn Flush>>,
}

thread_local! {
    static BATCH: RefCell<BatchState> = RefCell::new(BatchState {
        depth: 0,
        pending: Vec::with_capacity(64),
    });
}

pub(super) fn batch_open() -> bool {
    BATCH.with(|b| b.borrow().depth > 0)
}

pub(super) fn batch_defer(f: Arc<dyn Flush>) {
    BATCH.with(|b| b.borrow_mut().pending.push(f));
}

/// Publishes of this thread held back until the guard drops, then handed to the in-memory
/// subscriptions grouped by receiving node (first node first, in publish order within a
/// node). A node thread blocked in `select!` is woken when its first input lands; handing
/// all of its inputs over back to back means it finds them all on that one wake instead of
/// being woken again for each (a step's outputs of the sim: joint states, wrenches, clock...).
/// DDS writes are not held back. Nested batches flush when the outermost ends. A second
/// message for the same subscription inside one batch sends the first one at once (order
/// kept). Costs no allocation once the thread's list has grown to its batch size.
///
/// ```no_run
/// # fn f(a: &coop_runtime::Publisher<coop_msgs::std_msgs::String>, m: coop_msgs::std_msgs::String) {
/// let _batch = coop_runtime::Batch::begin();
/// a.publish(m.clone()).unwrap();
/// a.publish(m).unwrap();
/// // dropped here: every local subscriber gets its messages now
/// # }
/// ```
pub struct Batch {
    _not_send: std::marker::PhantomData<*const ()>,
}

impl Batch {
    /// Opens a batch on the calling thread.
    pub fn begin() -> Batch {
        BATCH.with(|b| b.borrow_mut().depth += 1);
        Batch {
            _not_send: std::marker::PhantomData,
        }
    }

    /// Runs `f` inside a batch.
    pub fn run<R>(f: impl FnOnce() -> R) -> R {
        let _b = Batch::begin();
        f()
    }
}

impl Drop for Batch {
    fn drop(&mut self) {
        BATCH.with(|b| {
            let mut st = b.borrow_mut();
            st.depth -= 1;
            if st.depth > 0 {
                return;
            }
            // Group by owner, in order of first appearance (n is a few dozen: quadratic is fine
            // and needs no allocation).
            let p = &st.pending;
            for i in 0..p.len() {
                let owner = p[i].owner();
                if p[..i].iter().any(|e| e.owner() == owner) {
                    continue; // its group went with its first entry
                }
                for e in &p[i..] {
                    if e.owner() == owner {
                        e.flush();
                    }
                }
            }
            st.pending.clear();
        });
    }
}

#[cfg(test)]
mod tests {
    use std::sync::Mutex;

    use super::*;
    use crate::pubsub::testing::{sub, text};
    use crate::pubsub::WaitSet;

    #[test]
    fn a_batch_holds_messages_until_it_ends() {
        let (a, sa) = sub(1);
        let (b, sb) = sub(2);
        {
            let _batch = Batch::begin();
            assert!(sa.push(text("a1")));
            assert!(sb.push(text("b1")));
            {
                let _inner = Batch::begin();
                assert!(sa.push(text("a2"))); // second for the same sink: a1 goes at once
            }
            assert_eq!(a.try_recv().map(|m| m.data), Some("a1".into()));
            assert!(a.try_recv().is_none(), "a2 held until the outer batch ends");
            assert!(b.try_recv().is_none(), "b1 held until the outer batch ends");
        }
        assert_eq!(a.try_recv().map(|m| m.data), Some("a2".into()));
        assert_eq!(b.try_recv().map(|m| m.data), Some("b1".into()));
        // without a batch: at once
        assert!(sb.push(text("b2")));
        assert_eq!(b.try_recv().map(|m| m.data), Some("b2".into()));
    }

    #[test]
    fn a_batch_is_per_thread() {
        let (a, sa) = sub(1);
        let _batch = Batch::begin();
        std::thread::spawn(move || assert!(sa.push(text("x"))))
            .join()
            .unwrap();
        assert_eq!(a.try_recv().map(|m| m.data), Some("x".into()));
    }

    struct Recorder {
        owner: usize,
        name: &'static str,
        log: Arc<Mutex<Vec<&'static str>>>,
    }

    impl Flush for Recorder {
        fn owner(&self) -> usize {
            self.owner
        }
        fn flush(&self) {
            self.log.lock().unwrap().push(self.name);
        }
    }

    #[test]
    fn a_batch_flushes_grouped_by_node_in_order_of_first_appearance() {
        let log = Arc::new(Mutex::new(vec![]));
        {
            let _batch = Batch::begin();
            for (owner, name) in [(1, "1a"), (2, "2b"), (1, "1c"), (3, "3d"), (2, "2e")] {
                batch_defer(Arc::new(Recorder {
                    owner,
                    name,
                    log: Arc::clone(&log),
                }));
            }
        }
        assert_eq!(*log.lock().unwrap(), ["1a", "1c", "2b", "2e", "3d"]);
    }

    #[test]
    fn a_batch_hands_each_node_its_messages_together() {
        // Owner 1 gets two messages published around one of owner 2: at the end of the batch
        // owner 1's two arrive back to back, before owner 2's.
        let (a1, sa1) = sub(1);
        let (a2, sa2) = sub(1);
        let (b, sb) = sub(2);
        let ws = WaitSet::new();
        let bits = [
            a1.wake_in(&ws).unwrap(),
            a2.wake_in(&ws).unwrap(),
            b.wake_in(&ws).unwrap(),
        ];
        assert_eq!(bits, [1, 2, 4]);
        {
            let _batch = Batch::begin();
            sa1.push(text("a1"));
            sb.push(text("b"));
            sa2.push(text("a2"));
            assert_eq!(ws.ready(), 0, "nothing handed over inside the batch");
        }
        assert_eq!(ws.ready(), 7);
        assert!(a1.try_recv().is_some() && a2.try_recv().is_some() && b.try_recv().is_some());
    }
}
