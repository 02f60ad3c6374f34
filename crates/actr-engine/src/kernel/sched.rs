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

/// A handle to a scheduled event, to cancel it: its sequence number as it
/// was scheduled.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct EventId {
    seq: u64,
}

/// A scheduled event with its ordering key. The action waits in the list
/// itself: taking it from a slab and keeping a free list cost more than
/// moving the few entries an insertion passes (small `Copy` values, moved
/// without a call to move memory).
#[derive(Clone, Copy)]
pub(crate) struct Entry<A> {
    pub(crate) time: Ms,
    priority: Priority,
    seq: u64,
    pub(crate) action: A,
}

impl<A> Entry<A> {
    /// Whether this event runs before `other`: earlier, then higher
    /// priority, then scheduled first.
    #[inline]
    fn runs_before(&self, other: &Entry<A>) -> bool {
        if self.time != other.time {
            return self.time < other.time;
        }
        if self.priority != other.priority {
            return self.priority > other.priority;
        }
        self.seq < other.seq
    }
}

impl<A> PartialEq for Entry<A> {
    fn eq(&self, other: &Self) -> bool {
        self.seq == other.seq
    }
}
impl<A> Eq for Entry<A> {}
impl<A> PartialOrd for Entry<A> {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}
impl<A> Ord for Entry<A> {
    // BinaryHeap is a max-heap: the "greatest" entry is the next to run.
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
/// sorted list (at either end, mostly) and popping its first element
/// cost a fraction of a heap's sift down and up. Beyond it the heap keeps
/// every operation logarithmic.
const NEAR_CAPACITY: usize = 64;

/// A priority queue of actions of type `A`.
#[derive(Clone)]
pub struct Queue<A> {
    /// Up to [`NEAR_CAPACITY`] waiting events, `near[head..]`, sorted so
    /// that the first runs first. The places before `head` are of events
    /// that ran: an event that runs before all waiting ones takes one, and
    /// one that runs after all is pushed (neither moves another).
    near: Vec<Entry<A>>,
    head: usize,
    /// The events that did not fit into `near`.
    heap: BinaryHeap<Entry<A>>,
    next_seq: u64,
    /// With several models on one clock, the sequence numbers all their
    /// queues share, so same-time events of different models run in the
    /// order they were scheduled.
    shared_seq: Option<Arc<AtomicU64>>,
    /// When sharing began: the handles numbered below `.0` (by this
    /// queue's own counter) name the events renumbered by `.1`.
    renumbered: Option<(u64, u64)>,
}

impl<A> Default for Queue<A> {
    fn default() -> Self {
        Queue {
            near: Vec::new(),
            head: 0,
            heap: BinaryHeap::new(),
            next_seq: 0,
            shared_seq: None,
            renumbered: None,
        }
    }
}

impl<A: Copy> Queue<A> {
    pub fn schedule(&mut self, time: Ms, priority: Priority, action: A) -> EventId {
        let seq = match &self.shared_seq {
            None => {
                let seq = self.next_seq;
                self.next_seq += 1;
                seq
            }
            Some(counter) => counter.fetch_add(1, AtomicOrdering::Relaxed),
        };
        let entry = Entry {
            time,
            priority,
            seq,
            action,
        };
        let (head, len) = (self.head, self.near.len());
        if len - head >= NEAR_CAPACITY {
            self.heap.push(entry);
        } else if len == head || self.near[len - 1].runs_before(&entry) {
            // It runs after every waiting event: a push, in a place of an
            // event that ran if the list is full.
            if len == self.near.capacity() && head > 0 {
                self.near.drain(..head);
                self.head = 0;
            }
            self.near.push(entry);
        } else if head > 0 && entry.runs_before(&self.near[head]) {
            // It runs before every waiting event (at "now"): in the place
            // of the event that ran last.
            self.head = head - 1;
            self.near[head - 1] = entry;
        } else {
            // The scan from the late end is short; each entry passed moves
            // up one place (no call to move memory).
            let last = self.near[len - 1];
            self.near.push(last);
            let mut i = len - 1;
            while i > head && !self.near[i - 1].runs_before(&entry) {
                self.near[i] = self.near[i - 1];
                i -= 1;
            }
            self.near[i] = entry;
        }
        EventId { seq }
    }

    /// The event that runs next (of both the sorted list and the heap).
    #[inline]
    fn top(&self) -> Option<&Entry<A>> {
        match (self.near.get(self.head), self.heap.peek()) {
            (Some(n), Some(h)) => Some(if h.runs_before(n) { h } else { n }),
            (n, None) => n,
            (None, h) => h,
        }
    }

    /// Remove a scheduled event; it will not run. Its action, if it was
    /// still waiting.
    pub fn cancel(&mut self, id: EventId) -> Option<A> {
        let seq = match self.renumbered {
            Some((end, offset)) if id.seq < end => id.seq + offset,
            _ => id.seq,
        };
        // An event in the sorted list leaves it at once (a short scan; the
        // others keep their order); one in the heap (only with more than
        // the list holds waiting) is taken out of it. An event that already
        // ran is in neither: nothing happens.
        if let Some(i) = self.near[self.head..].iter().rposition(|e| e.seq == seq) {
            return Some(self.near.remove(self.head + i).action);
        }
        if !self.heap.iter().any(|e| e.seq == seq) {
            return None;
        }
        let mut entries = std::mem::take(&mut self.heap).into_vec();
        let i = entries.iter().position(|e| e.seq == seq)?;
        let e = entries.swap_remove(i);
        self.heap = entries.into();
        Some(e.action)
    }

    /// Whether the sequence numbers are shared with other models' queues.
    pub fn shares_sequence(&self) -> bool {
        self.shared_seq.is_some()
    }

    /// Take sequence numbers from `counter` from now on, which other
    /// queues share. The events already waiting keep their order and come
    /// after every event the counter numbered before (they were scheduled
    /// later); their handles stay valid.
    pub fn share_sequence(&mut self, counter: &Arc<AtomicU64>) {
        if self.shared_seq.is_some() {
            return;
        }
        let offset = counter.fetch_add(self.next_seq, AtomicOrdering::Relaxed);
        if offset > 0 {
            // The same offset for every event keeps the sorted list sorted.
            for e in &mut self.near[self.head..] {
                e.seq += offset;
            }
            let entries = std::mem::take(&mut self.heap).into_vec();
            self.heap = entries
                .into_iter()
                .map(|mut e| {
                    e.seq += offset;
                    e
                })
                .collect();
            // The counter hands out numbers from offset + next_seq on, so
            // the handles below next_seq are all of this queue's own.
            self.renumbered = Some((self.next_seq, offset));
        }
        self.shared_seq = Some(Arc::clone(counter));
    }

    /// The ordering key of the next event to run: time, priority and
    /// scheduling sequence (earlier first, higher priority first, lower
    /// sequence first).
    pub fn next_key(&self) -> Option<(Ms, Priority, u64)> {
        self.top().map(|e| (e.time, e.priority, e.seq))
    }

    /// The time of the next event to run.
    #[inline]
    pub fn next_time(&self) -> Option<Ms> {
        self.top().map(|e| e.time)
    }

    /// Remove the event that runs next (the tests' view of `pop_entry`).
    #[cfg(test)]
    pub fn pop(&mut self) -> Option<(Ms, A)> {
        self.pop_entry().map(|e| (e.time, e.action))
    }

    /// Remove the event that runs next, as the entry itself: the run loop
    /// reads its time and action in place (no copy into a pair). A run that
    /// never fills the sorted list has an empty heap and pops the list at
    /// once.
    #[inline]
    pub(crate) fn pop_entry(&mut self) -> Option<Entry<A>> {
        if self.heap.is_empty() {
            self.pop_near()
        } else {
            self.pop_either()
        }
    }

    /// Remove the first waiting event of the sorted list.
    #[inline]
    fn pop_near(&mut self) -> Option<Entry<A>> {
        let e = *self.near.get(self.head)?;
        self.head += 1;
        if self.head == self.near.len() {
            self.near.clear();
            self.head = 0;
        }
        Some(e)
    }

    #[cold]
    fn pop_either(&mut self) -> Option<Entry<A>> {
        let from_heap = match (self.near.get(self.head), self.heap.peek()) {
            (Some(n), Some(h)) => h.runs_before(n),
            (None, Some(_)) => true,
            (_, None) => false,
        };
        if from_heap {
            self.heap.pop()
        } else {
            self.pop_near()
        }
    }

    /// The actions still waiting, each with its scheduling sequence number
    /// (in no particular order).
    pub fn waiting(&self) -> impl Iterator<Item = (u64, &A)> {
        self.near[self.head..]
            .iter()
            .chain(self.heap.iter())
            .map(|e| (e.seq, &e.action))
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
        // A new event after the cancellations: an old handle, cancelled
        // already, does not cancel it.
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
    fn events_at_now_and_later_keep_the_order_as_places_are_reused() {
        // As a run schedules: mostly at the current time (high or low
        // priority) or later than everything waiting, popping one event
        // at a time; the order must be a full sort's.
        let mut q = Queue::default();
        let mut expected: Vec<(Ms, std::cmp::Reverse<Priority>, u64)> = Vec::new();
        let mut now = 0;
        let mut seq = 0u64;
        for round in 0..2000u64 {
            let n = 1 + round % 3;
            for j in 0..n {
                let (delay, priority) = match (round * 7 + j * 3) % 5 {
                    0 => (0, Priority::MAX),
                    1 => (0, Priority::MIN),
                    2 => (0, Priority::num(0)),
                    3 => (50, Priority::num(0)),
                    _ => (1 + (round % 13), Priority::num(-1)),
                };
                q.schedule(now + delay, priority, seq);
                expected.push((now + delay, std::cmp::Reverse(priority), seq));
                seq += 1;
            }
            for _ in 0..n.min(2) {
                expected.sort();
                if expected.is_empty() {
                    break;
                }
                let first = expected.remove(0);
                now = first.0;
                assert_eq!(q.pop(), Some((first.0, first.2)));
            }
        }
        expected.sort();
        let rest: Vec<_> = std::iter::from_fn(|| q.pop()).collect();
        let want: Vec<_> = expected.iter().map(|e| (e.0, e.2)).collect();
        assert_eq!(rest, want);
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
