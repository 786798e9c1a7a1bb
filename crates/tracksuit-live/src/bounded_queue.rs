//! [`BoundedQueue`]: the queue between a source's receiving thread and the engine, which keeps
//! the newest `capacity` items: when the engine falls behind, the oldest arrivals go (and are
//! counted), so what the engine works on is never more than `capacity` arrivals old.

use std::collections::VecDeque;
use std::sync::{Condvar, Mutex};
use std::time::Duration;

/// A thread-safe FIFO of at most `capacity` items that drops the oldest when full.
#[derive(Debug)]
pub struct BoundedQueue<T> {
    items: Mutex<VecDeque<T>>,
    ready: Condvar,
    capacity: usize,
}

impl<T> BoundedQueue<T> {
    /// An empty queue of `capacity` items (at least one).
    pub fn new(capacity: usize) -> Self {
        let capacity = capacity.max(1);
        Self {
            items: Mutex::new(VecDeque::with_capacity(capacity)),
            ready: Condvar::new(),
            capacity,
        }
    }

    /// Adds `item`; returns whether an older item was dropped to make room.
    pub fn push(&self, item: T) -> bool {
        let Ok(mut items) = self.items.lock() else {
            return true;
        };
        let dropped = items.len() >= self.capacity;
        if dropped {
            items.pop_front();
        }
        items.push_back(item);
        drop(items);
        self.ready.notify_one();
        dropped
    }

    /// The oldest item, waiting at most `timeout` for one.
    pub fn pop(&self, timeout: Duration) -> Option<T> {
        let items = self.items.lock().ok()?;
        let (mut items, _) = self
            .ready
            .wait_timeout_while(items, timeout, |items| items.is_empty())
            .ok()?;
        items.pop_front()
    }

    /// Items waiting now.
    pub fn len(&self) -> usize {
        self.items.lock().map_or(0, |items| items.len())
    }

    /// Whether nothing waits.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::Arc;

    #[test]
    fn a_full_queue_keeps_the_newest() {
        let queue = BoundedQueue::new(3);
        let dropped: Vec<bool> = (0..5).map(|i| queue.push(i)).collect();
        assert_eq!(dropped, [false, false, false, true, true]);
        let left: Vec<i32> = std::iter::from_fn(|| queue.pop(Duration::ZERO)).collect();
        assert_eq!(left, [2, 3, 4]);
    }

    #[test]
    fn pop_waits_for_a_push_from_another_thread_and_times_out_when_none_comes() {
        let queue = Arc::new(BoundedQueue::new(4));
        assert_eq!(queue.pop(Duration::from_millis(10)), None);
        let sender = Arc::clone(&queue);
        let thread = std::thread::spawn(move || {
            std::thread::sleep(Duration::from_millis(20));
            sender.push(7)
        });
        assert_eq!(queue.pop(Duration::from_secs(5)), Some(7));
        assert!(!thread.join().unwrap());
    }
}
