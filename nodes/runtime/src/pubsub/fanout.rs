//! [`DdsFanout`]: one DDS reader per topic and container, each sample fanned out to every
//! (volatile) subscription of the topic in the container, each through its link faults.

use std::sync::{Arc, Mutex};

use ros2_client::dds::rustdds::mio1::{self, event::Source, Interest};
use ros2_client::Gid;

use super::sink::Sink;
use crate::loan::Pool;
use crate::message::Message;
use crate::pump::PumpItem;
use crate::qos::QosProfile;

/// How strong a subscription's QoS is for sharing a DDS reader: reliable beats best effort,
/// then the deeper history. The shared reader is the strongest subscription's.
fn qos_rank(qos: &QosProfile) -> u64 {
    let reliable = matches!(
        qos.reliability,
        ros2_client::qos::Reliability::Reliable { .. }
    );
    (u64::from(reliable) << 32) | crate::qos::depth(qos) as u64
}

/// One subscription of a [`DdsFanout`]: its own DDS reader (so every node shows its
/// subscription in the ROS graph, as `ros2 node info` expects), its queue and its link faults.
struct Member<T: Message> {
    id: u64,
    rank: u64,
    reader: ros2_client::Subscription<T>,
    sink: Sink<T>,
    /// Link faults of this subscription (`crate::link_faults`), if a rule matches its topic.
    faults: Option<Arc<crate::link_faults::FaultLine<T>>>,
}

/// What a subscription brings to a [`DdsFanout`].
pub(crate) struct NewMember<T: Message> {
    pub(crate) reader: ros2_client::Subscription<T>,
    pub(crate) qos: QosProfile,
    pub(crate) sink: Sink<T>,
    pub(crate) faults: Option<Arc<crate::link_faults::FaultLine<T>>>,
}

struct FanoutState<T: Message> {
    members: Vec<Member<T>>,
    /// Index (in `members`) of the member whose reader the pump takes from; the other
    /// readers stay unread (rustdds keeps one topic cache per participant and topic, so an
    /// unread reader holds no samples of its own).
    active: Option<usize>,
    /// The pump's registry and this fan-out's token, once the pump added it.
    reg: Option<(mio1::Registry, mio1::Token)>,
    /// Per writer, the newest sequence number handed out: a reader taking over from another
    /// one skips what its predecessor delivered already.
    last_sn: Vec<(Gid, i64)>,
    /// The last member left: a new subscription of the topic starts a new fan-out.
    closed: bool,
    next_id: u64,
    /// Samples taken from DDS (other participants' writers), for
    /// [`Subscription::dds_samples_taken`](super::Subscription::dds_samples_taken).
    taken: u64,
}

/// The DDS side of one topic in a container: ONE reader taken by the pump, each sample
/// fanned out to every (volatile) subscription of the topic in the container, as the
/// [`LocalBus`](super::local_bus::LocalBus) does for in-memory publishers (the 2nd..Nth
/// copies by `clone_from` from the topic's pool). Every subscription still creates its own
/// DDS reader for the graph, but only the strongest one's ([`qos_rank`]: reliable, then
/// deepest) is read; each sink keeps its own depth and link faults. A dropped subscription
/// takes its reader away at once; if it was the one being read, the next strongest takes
/// over (skipping what was already handed out, by writer sequence number). The fan-out ends
/// with its last subscription. Transient-local subscriptions get a fan-out of their own
/// (their history is per reader).
pub(crate) struct DdsFanout<T: Message> {
    state: Mutex<FanoutState<T>>,
    topic: String,
    /// GUID prefix of this container's participant (first 12 bytes of a Gid).
    own_prefix: [u8; 12],
    pool: Arc<Pool<T>>,
}

impl<T: Message> DdsFanout<T> {
    /// A fan-out with its first subscription (member id 0); the pump registers it.
    pub(super) fn new(
        topic: &str,
        own_prefix: [u8; 12],
        pool: Arc<Pool<T>>,
        first: NewMember<T>,
    ) -> Arc<Self> {
        let f = Arc::new(DdsFanout {
            state: Mutex::new(FanoutState {
                members: Vec::with_capacity(4),
                active: None,
                reg: None,
                last_sn: Vec::with_capacity(4),
                closed: false,
                next_id: 0,
                taken: 0,
            }),
            topic: topic.to_string(),
            own_prefix,
            pool,
        });
        let mut st = f.state.lock().unwrap();
        f.push(&mut st, first);
        drop(st);
        f
    }

    fn push(&self, st: &mut FanoutState<T>, m: NewMember<T>) -> u64 {
        let id = st.next_id;
        st.next_id += 1;
        st.members.push(Member {
            id,
            rank: qos_rank(&m.qos),
            reader: m.reader,
            sink: m.sink,
            faults: m.faults,
        });
        self.choose_active(st);
        id
    }

    /// Adds a subscription. `Err` gives it back when this fan-out has ended (its last
    /// subscription left): the caller starts a new one.
    pub(super) fn join(&self, m: Box<NewMember<T>>) -> Result<u64, Box<NewMember<T>>> {
        let mut st = self.state.lock().unwrap();
        if st.closed {
            return Err(m);
        }
        Ok(self.push(&mut st, *m))
    }

    /// Removes a subscription (its reader goes with it). False if it was not a member.
    pub(crate) fn leave(&self, id: u64) -> bool {
        let mut st = self.state.lock().unwrap();
        let Some(i) = st.members.iter().position(|m| m.id == id) else {
            return false;
        };
        if st.active == Some(i) {
            Self::deregister(&mut st);
        }
        let gone = st.members.remove(i);
        if let Some(a) = st.active {
            if a > i {
                st.active = Some(a - 1);
            }
        }
        if st.members.is_empty() {
            st.closed = true;
        } else {
            self.choose_active(&mut st);
        }
        drop(st);
        drop(gone); // the DDS reader, outside the lock
        true
    }

    /// Samples this fan-out took from DDS so far.
    pub(crate) fn taken(&self) -> u64 {
        self.state.lock().unwrap().taken
    }

    fn deregister(st: &mut FanoutState<T>) {
        if let (Some(a), Some((reg, _))) = (st.active, &st.reg) {
            if let Err(e) = reg.deregister(&mut st.members[a].reader) {
                eprintln!("coop_runtime: DDS reader deregistration failed: {e}");
            }
        }
        st.active = None;
    }

    /// Makes the strongest member (the first of equals: the earliest) the one read, and
    /// (re)registers its reader with the pump when it changed.
    fn choose_active(&self, st: &mut FanoutState<T>) {
        let mut best: Option<usize> = None;
        for (i, m) in st.members.iter().enumerate() {
            if best.is_none_or(|b| m.rank > st.members[b].rank) {
                best = Some(i);
            }
        }
        if best == st.active {
            return;
        }
        Self::deregister(st);
        st.active = best;
        if let (Some(b), Some((reg, tok))) = (best, &st.reg) {
            if let Err(e) = reg.register(&mut st.members[b].reader, *tok, Interest::READABLE) {
                eprintln!(
                    "coop_runtime: {}: DDS reader registration failed: {e}",
                    self.topic
                );
            }
            // The new reader may hold samples already: drain it now (what its predecessor
            // handed out is skipped by sequence number).
            self.drain(st);
        }
    }

    /// Takes everything the active reader has and hands it to every member. False once the
    /// fan-out has ended.
    fn drain(&self, st: &mut FanoutState<T>) -> bool {
        let Some(a) = st.active else {
            return !st.closed;
        };
        let mut errors = 0;
        crate::pump::count(&self.topic, 2);
        loop {
            let taken = st.members[a].reader.take();
            match taken {
                Ok(Some((msg, info))) => {
                    let gid = info.publisher_gid();
                    if prefix_of(gid) == self.own_prefix {
                        crate::pump::count(&self.topic, 1);
                        self.pool.give(msg);
                        continue; // came in memory
                    }
                    let sn = info.sequence_number();
                    match st.last_sn.iter_mut().find(|(g, _)| *g == gid) {
                        Some((_, last)) if sn <= *last => {
                            self.pool.give(msg);
                            continue; // handed out by the reader read before this one
                        }
                        Some((_, last)) => *last = sn,
                        None => st.last_sn.push((gid, sn)),
                    }
                    crate::pump::count(&self.topic, 0);
                    st.taken += 1;
                    self.fan_out(&st.members, msg);
                }
                Ok(None) => return true,
                Err(e) => {
                    eprintln!(
                        "coop_runtime: {}: dropped a sample that failed to deserialize: {e:?}",
                        self.topic
                    );
                    errors += 1;
                    if errors > 64 {
                        return true;
                    }
                }
            }
        }
    }

    /// Copies for the first members (`clone_from` into pooled messages), the message itself
    /// for the last; each through its link faults.
    fn fan_out(&self, members: &[Member<T>], msg: T) {
        let Some((last, rest)) = members.split_last() else {
            self.pool.give(msg);
            return;
        };
        for m in rest {
            if m.sink.is_alive() {
                Self::admit(m, self.pool.copy_of(&msg));
            }
        }
        Self::admit(last, msg);
    }

    fn admit(m: &Member<T>, msg: T) {
        match &m.faults {
            Some(f) => f.admit(msg),
            None => m.sink.push(msg),
        };
    }
}

/// The pump's side of a [`DdsFanout`].
pub(crate) struct FanoutItem<T: Message> {
    pub(crate) fanout: Arc<DdsFanout<T>>,
}

impl<T: Message> PumpItem for FanoutItem<T> {
    fn source(&mut self) -> &mut dyn Source {
        unreachable!("a fan-out registers its active reader itself (PumpItem::register)")
    }

    fn register(&mut self, registry: &mio1::Registry, token: mio1::Token) -> std::io::Result<()> {
        let mut st = self.fanout.state.lock().unwrap();
        // A member that joined before the pump added the fan-out was chosen unregistered.
        st.active = None;
        st.reg = Some((registry.try_clone()?, token));
        self.fanout.choose_active(&mut st);
        Ok(())
    }

    fn on_ready(&mut self) -> bool {
        let mut st = self.fanout.state.lock().unwrap();
        self.fanout.drain(&mut st)
    }
}

pub(crate) fn prefix_of(g: Gid) -> [u8; 12] {
    let mut p = [0u8; 12];
    p.copy_from_slice(&g.as_bytes()[..12]);
    p
}
