//! The event queue: integer-ms times, ACT-R priorities, first-in first-out
//! among equals (spec §5.1).

use std::cmp::Ordering;
use std::collections::BinaryHeap;
use std::sync::atomic::{AtomicU64, Ordering as AtomicOrdering};
use std::sync::Arc;

use crate::time::Ms;

/// An event priority. `MAX` runs before every number, `MIN` after.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct Priority(pub i64);

impl Priority {
    pub const MAX: Priority = Priority(i64::MAX);
    pub const MIN: Priority = Priority(i64::MIN);
    pub const fn num(p: i64) -> Priority {
        Priority(p)
    }
}

/// A handle to a scheduled event, to cancel it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct EventId {
    seq: u64,
    slot: u32,
}

/// The ordering key of a scheduled event; the action itself waits in a
/// slab, so queue operations move 32 bytes, not whole events.
#[derive(Clone, Copy)]
struct Key {
    time: Ms,
    priority: Priority,
    seq: u64,
    slot: u32,
}

impl Key {
    /// Whether this event runs before `other`: earlier, then higher
    /// priority, then scheduled first.
    #[inline]
    fn runs_before(&self, other: &Key) -> bool {
        if self.time != other.time {
            return self.time < other.time;
        }
        if self.priority != other.priority {
            return self.priority > other.priority;
        }
        self.seq < other.seq
    }
}

impl PartialEq for Key {
    fn eq(&self, other: &Self) -> bool {
        self.seq == other.seq
    }
}
impl Eq for Key {}
impl PartialOrd for Key {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}
impl Ord for Key {
    // BinaryHeap is a max-heap: the "greatest" key is the next to run.
    fn cmp(&self, other: &Self) -> Ordering {
        other
            .time
            .cmp(&self.time)
            .then(self.priority.cmp(&other.priority))
            .then(other.seq.cmp(&self.seq))
    }
}

/// How many events the sorted list holds before new ones go to the heap.
/// A model has a few dozen events waiting at most; inserting into a short
/// sorted list (scanned from its soon end) and popping its last element
/// cost a fraction of a heap's sift down and up. Beyond it the heap keeps
/// every operation logarithmic.
const NEAR_CAPACITY: usize = 64;

/// An action waiting in the slab, with the sequence number of its event.
#[derive(Clone)]
struct Slot<A> {
    seq: u64,
    action: Option<A>,
}

/// A priority queue of actions of type `A`.
#[derive(Clone)]
pub struct Queue<A> {
    /// Up to [`NEAR_CAPACITY`] keys sorted so that the last runs first.
    near: Vec<Key>,
    /// The keys that did not fit into `near`.
    heap: BinaryHeap<Key>,
    slots: Vec<Slot<A>>,
    free: Vec<u32>,
    next_seq: u64,
    /// Keys of cancelled events still queued.
    cancelled: usize,
    /// With several models on one clock, the sequence numbers all their
    /// queues share, so same-time events of different models run in the
    /// order they were scheduled.
    shared_seq: Option<Arc<AtomicU64>>,
}

impl<A> Default for Queue<A> {
    fn default() -> Self {
        Queue {
            near: Vec::new(),
            heap: BinaryHeap::new(),
            slots: Vec::new(),
            free: Vec::new(),
            next_seq: 0,
            cancelled: 0,
            shared_seq: None,
        }
    }
}

impl<A> Queue<A> {
    pub fn schedule(&mut self, time: Ms, priority: Priority, action: A) -> EventId {
        let seq = match &self.shared_seq {
            None => {
                let seq = self.next_seq;
                self.next_seq += 1;
                seq
            }
            Some(counter) => counter.fetch_add(1, AtomicOrdering::Relaxed),
        };
        let slot = match self.free.pop() {
            Some(i) => {
                self.slots[i as usize] = Slot {
                    seq,
                    action: Some(action),
                };
                i
            }
            None => {
                self.slots.push(Slot {
                    seq,
                    action: Some(action),
                });
                self.slots.len() as u32 - 1
            }
        };
        let key = Key {
            time,
            priority,
            seq,
            slot,
        };
        if self.near.len() < NEAR_CAPACITY {
            // Most events run soon: the scan from the soon end is short.
            // Each key passed moves up one place (no call to move memory).
            let mut i = self.near.len();
            self.near.push(key);
            while i > 0 && self.near[i - 1].runs_before(&key) {
                self.near[i] = self.near[i - 1];
                i -= 1;
            }
            self.near[i] = key;
        } else {
            self.heap.push(key);
        }
        EventId { seq, slot }
    }

    /// The key that runs next (of both the sorted list and the heap).
    #[inline]
    fn top(&self) -> Option<&Key> {
        match (self.near.last(), self.heap.peek()) {
            (Some(n), Some(h)) => Some(if h.runs_before(n) { h } else { n }),
            (n, None) => n,
            (None, h) => h,
        }
    }

    /// Remove the key that runs next. Inlined into every pop (the
    /// compiler had kept it a call); a run that never fills the sorted
    /// list has an empty heap and pops the list at once.
    #[inline(always)]
    fn pop_key(&mut self) -> Option<Key> {
        if self.heap.is_empty() {
            return self.near.pop();
        }
        let from_heap = match (self.near.last(), self.heap.peek()) {
            (Some(n), Some(h)) => h.runs_before(n),
            (None, Some(_)) => true,
            (_, None) => false,
        };
        if from_heap {
            self.heap.pop()
        } else {
            self.near.pop()
        }
    }

    /// Remove a scheduled event; it will not run.
    pub fn cancel(&mut self, id: EventId) {
        // Only an event still waiting can be cancelled: its slot still holds
        // its action (a slot is reused only after its event left the queue).
        let Some(s) = self.slots.get_mut(id.slot as usize) else {
            return;
        };
        if s.seq != id.seq || s.action.take().is_none() {
            return;
        }
        // A key in the sorted list leaves it at once (a short scan; the
        // others keep their order), so the list's top is always live and
        // its slot is free again; a key in the heap waits until it comes up.
        match self.near.iter().rposition(|k| k.seq == id.seq) {
            Some(i) => {
                self.near.remove(i);
                self.free.push(id.slot);
            }
            None => self.cancelled += 1,
        }
    }

    fn take(&mut self, slot: u32) -> Option<A> {
        self.free.push(slot);
        self.slots[slot as usize].action.take()
    }

    /// Pop the cancelled keys on top (most calls find none cancelled).
    #[inline]
    fn drop_cancelled(&mut self) {
        if self.cancelled > 0 {
            self.drop_cancelled_on_top();
        }
    }

    #[inline]
    fn drop_cancelled_on_top(&mut self) {
        while self.cancelled > 0 {
            let Some(top) = self.top() else { break };
            if self.slots[top.slot as usize].action.is_some() {
                break;
            }
            let slot = top.slot;
            self.pop_key();
            self.free.push(slot);
            self.cancelled -= 1;
        }
    }

    /// Take sequence numbers from `counter` from now on, which other
    /// queues share. The events already waiting keep their order and come
    /// after every event the counter numbered before (they were scheduled
    /// later); their handles stay valid.
    /// Whether the sequence numbers are shared with other models' queues.
    pub fn shares_sequence(&self) -> bool {
        self.shared_seq.is_some()
    }

    pub fn share_sequence(&mut self, counter: &Arc<AtomicU64>) {
        if self.shared_seq.is_some() {
            return;
        }
        let offset = counter.fetch_add(self.next_seq, AtomicOrdering::Relaxed);
        if offset > 0 {
            // The same offset for every key keeps the sorted list sorted.
            for k in &mut self.near {
                k.seq += offset;
            }
            let keys = std::mem::take(&mut self.heap).into_vec();
            self.heap = keys
                .into_iter()
                .map(|mut k| {
                    k.seq += offset;
                    k
                })
                .collect();
        }
        self.shared_seq = Some(Arc::clone(counter));
    }

    /// The ordering key of the next event to run: time, priority and
    /// scheduling sequence (earlier first, higher priority first, lower
    /// sequence first).
    pub fn next_key(&mut self) -> Option<(Ms, Priority, u64)> {
        self.drop_cancelled();
        self.top().map(|e| (e.time, e.priority, e.seq))
    }

    /// The time of the next event to run.
    pub fn next_time(&mut self) -> Option<Ms> {
        self.drop_cancelled();
        self.top().map(|e| e.time)
    }

    pub fn pop(&mut self) -> Option<(Ms, A)> {
        // Cancelled events are skipped here rather than by a separate scan:
        // after `next_time` the top is live, so this pops once.
        loop {
            let key = self.pop_key()?;
            match self.take(key.slot) {
                Some(action) => return Some((key.time, action)),
                None => self.cancelled -= 1,
            }
        }
    }

    /// The actions still waiting, each with its scheduling sequence number
    /// (in no particular order).
    pub fn waiting(&self) -> impl Iterator<Item = (u64, &A)> {
        self.slots
            .iter()
            .filter_map(|s| s.action.as_ref().map(|a| (s.seq, a)))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn orders_by_time_priority_then_fifo() {
        let mut q = Queue::default();
        q.schedule(10, Priority::num(0), "late");
        q.schedule(5, Priority::MIN, "min");
        q.schedule(5, Priority::num(10), "ten-a");
        q.schedule(5, Priority::MAX, "max");
        q.schedule(5, Priority::num(10), "ten-b");
        q.schedule(5, Priority::num(-2000), "low");
        let order: Vec<_> = std::iter::from_fn(|| q.pop().map(|(_, a)| a)).collect();
        assert_eq!(order, ["max", "ten-a", "ten-b", "low", "min", "late"]);
    }

    #[test]
    fn shared_sequence_orders_events_of_several_queues() {
        let counter = Arc::new(AtomicU64::new(0));
        let mut a = Queue::default();
        a.schedule(5, Priority::num(0), "a-first");
        a.share_sequence(&counter);
        let mut b = Queue::default();
        let early = b.schedule(5, Priority::num(0), "b-second");
        b.share_sequence(&counter);
        a.schedule(5, Priority::num(0), "a-third");
        let ka = a.next_key().map(|k| k.2);
        let kb = b.next_key().map(|k| k.2);
        assert!(ka < kb, "a's first event was scheduled before b's");
        a.pop();
        assert!(a.next_key().map(|k| k.2) > kb, "a's second came after b's");
        b.cancel(early);
        assert_eq!(
            b.next_time(),
            None,
            "a handle from before the sharing still cancels"
        );
    }

    #[test]
    fn many_events_run_in_order_across_list_and_heap() {
        // More events than the sorted list holds, in a scrambled order of
        // times and priorities: they must come out as a full sort says.
        let mut q = Queue::default();
        let mut expected = Vec::new();
        for i in 0..500u64 {
            let time = (i * 7919) % 61;
            let priority = Priority::num(((i * 31) % 5) as i64 - 2);
            q.schedule(time, priority, i);
            expected.push((time, std::cmp::Reverse(priority), i));
            if i % 3 == 0 {
                // Interleave pops with the scheduling, as a run does.
                expected.sort();
                let first = expected.remove(0);
                assert_eq!(q.pop(), Some((first.0, first.2)));
            }
        }
        expected.sort();
        let rest: Vec<_> = std::iter::from_fn(|| q.pop()).collect();
        let want: Vec<_> = expected.iter().map(|e| (e.0, e.2)).collect();
        assert_eq!(rest, want);
    }

    #[test]
    fn cancelling_in_the_list_and_the_heap_keeps_the_order() {
        // Enough events to fill the sorted list and spill into the heap;
        // every third cancelled, some twice: the rest run in full order.
        let mut q = Queue::default();
        let mut ids = Vec::new();
        let mut expected = Vec::new();
        for i in 0..200u64 {
            let time = (i * 7919) % 53;
            let priority = Priority::num(((i * 13) % 3) as i64 - 1);
            ids.push(q.schedule(time, priority, i));
            if i % 3 != 0 {
                expected.push((time, std::cmp::Reverse(priority), i));
            }
        }
        for (i, id) in ids.iter().enumerate() {
            if i % 3 == 0 {
                q.cancel(*id);
                q.cancel(*id);
            }
        }
        // A freed slot taken by a new event: the old handle no longer
        // cancels it.
        let late = q.schedule(60, Priority::num(0), 1000);
        expected.push((60, std::cmp::Reverse(Priority::num(0)), 1000));
        q.cancel(ids[0]);
        assert!(q.waiting().any(|(_, &a)| a == 1000));
        expected.sort();
        let got: Vec<_> = std::iter::from_fn(|| q.pop()).collect();
        let want: Vec<_> = expected.iter().map(|e| (e.0, e.2)).collect();
        assert_eq!(got, want);
        q.cancel(late);
        assert_eq!(q.next_time(), None);
    }

    #[test]
    fn cancelled_events_do_not_run() {
        let mut q = Queue::default();
        let a = q.schedule(1, Priority::num(0), 'a');
        q.schedule(2, Priority::num(0), 'b');
        q.cancel(a);
        assert_eq!(q.next_time(), Some(2));
        assert_eq!(q.pop(), Some((2, 'b')));
        assert_eq!(q.pop(), None);
    }

    #[test]
    fn waiting_lists_neither_cancelled_nor_executed_events() {
        let mut q = Queue::default();
        let a = q.schedule(1, Priority::num(0), 'a');
        q.schedule(2, Priority::num(0), 'b');
        q.schedule(3, Priority::num(0), 'c');
        q.cancel(a);
        q.pop();
        let mut left: Vec<char> = q.waiting().map(|(_, c)| *c).collect();
        left.sort_unstable();
        assert_eq!(left, ['c']);
    }
}
