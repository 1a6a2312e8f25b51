//! How long Vulkan objects live: a count of the live ones, kept by the
//! owning wrappers, and a deletion queue for frames in flight.
//!
//! The count is exact (every wrapper adds its handles when it takes them
//! and subtracts them when it destroys them), so a window can show that a
//! long drag or repeated edits leave as many objects as they found.
//!
//! A window presents frames while the session keeps editing: an edit that
//! replaces the renderer's output image must not destroy it while a frame
//! in flight still blits from it. Instead of waiting for every frame before
//! each edit, a presenter turns deferral on; then memory-backed objects
//! (images and buffers, the only ones a frame in flight can still read
//! from a replaced renderer) that are dropped between two frames are
//! destroyed once the next frame's fence has signalled. A fence's signal
//! follows every earlier submission on the queue, so by then no frame
//! uses them. Without a presenter they are destroyed at once.

use std::sync::atomic::{AtomicI64, Ordering};
use std::sync::Mutex;

use super::Device;

/// Destroys one retired object.
pub type Retired = Box<dyn FnOnce(&Device) + Send>;

#[derive(Default)]
struct Queue {
    enabled: bool,
    /// The serial of the frame being recorded next: objects retired now
    /// wait for its fence.
    frame: u64,
    pending: Vec<(u64, Retired)>,
}

#[derive(Default)]
pub struct Lifetimes {
    live: AtomicI64,
    /// Bytes of GPU memory allocated and not yet freed, as asked for (the
    /// allocator's own report counts alignment padding, which depends on
    /// where each allocation lands).
    bytes: AtomicI64,
    queue: Mutex<Queue>,
}

impl Lifetimes {
    pub fn created(&self, n: i64) {
        self.live.fetch_add(n, Ordering::Relaxed);
    }

    pub fn destroyed(&self, n: i64) {
        self.live.fetch_sub(n, Ordering::Relaxed);
    }

    pub fn allocated(&self, bytes: u64, freed: bool) {
        let signed = if freed { -(bytes as i64) } else { bytes as i64 };
        self.bytes.fetch_add(signed, Ordering::Relaxed);
    }

    pub fn allocated_bytes(&self) -> u64 {
        self.bytes.load(Ordering::Relaxed).max(0) as u64
    }

    pub fn live(&self) -> i64 {
        self.live.load(Ordering::Relaxed)
    }

    pub fn pending(&self) -> usize {
        self.queue.lock().map_or(0, |q| q.pending.len())
    }

    /// Queues `destroy` for the next frame's fence, or returns it to be run
    /// now where no presenter defers.
    fn defer(&self, destroy: Retired) -> Option<Retired> {
        let Ok(mut q) = self.queue.lock() else {
            return Some(destroy);
        };
        if !q.enabled {
            return Some(destroy);
        }
        let frame = q.frame;
        q.pending.push((frame, destroy));
        None
    }

    /// Takes what waits for frames up to `done` (all of it with `u64::MAX`).
    fn take(&self, done: u64) -> Vec<Retired> {
        let Ok(mut q) = self.queue.lock() else {
            return Vec::new();
        };
        let (ready, wait): (Vec<_>, Vec<_>) = q.pending.drain(..).partition(|(f, _)| *f <= done);
        q.pending = wait;
        ready.into_iter().map(|(_, r)| r).collect()
    }
}

impl Device {
    /// Destroys an object now, or after the next presented frame's fence
    /// where a presenter defers (see the module's note).
    pub fn retire(&self, destroy: Retired) {
        if let Some(now) = self.lifetimes.defer(destroy) {
            now(self);
        }
    }

    /// Live Vulkan objects made through this device's wrappers, the device
    /// itself not counted.
    pub fn live_objects(&self) -> i64 {
        self.lifetimes.live()
    }

    /// Objects waiting in the deletion queue.
    pub fn retired_pending(&self) -> usize {
        self.lifetimes.pending()
    }

    /// Starts deferring: from now on retired images and buffers wait for
    /// the frame recorded next (see [`Device::frame_recorded`]).
    pub fn defer_destruction(&self, on: bool) {
        if let Ok(mut q) = self.lifetimes.queue.lock() {
            q.enabled = on;
        }
        if !on {
            self.destroy_retired(u64::MAX);
        }
    }

    /// A frame with serial `frame` is being submitted: what is retired
    /// from now on waits for the one after it.
    pub fn frame_recorded(&self, frame: u64) {
        if let Ok(mut q) = self.lifetimes.queue.lock() {
            q.frame = frame + 1;
        }
    }

    /// Destroys what waited for frames up to `done`, whose fences have
    /// signalled.
    pub fn destroy_retired(&self, done: u64) {
        for r in self.lifetimes.take(done) {
            r(self);
        }
    }

    /// GPU memory the allocator has handed out: allocations and their bytes.
    pub fn allocation_report(&self) -> (usize, u64) {
        self.allocator_report()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::atomic::AtomicUsize;
    use std::sync::Arc;

    #[test]
    fn deferred_objects_wait_for_the_frame_after_their_retirement() {
        let l = Lifetimes::default();
        let ran = Arc::new(AtomicUsize::new(0));
        let job = |ran: &Arc<AtomicUsize>| -> Retired {
            let r = ran.clone();
            Box::new(move |_: &Device| {
                r.fetch_add(1, Ordering::Relaxed);
            })
        };
        // Off: handed back to be run at once.
        assert!(l.defer(job(&ran)).is_some());
        l.queue.lock().unwrap().enabled = true;
        l.queue.lock().unwrap().frame = 5;
        assert!(l.defer(job(&ran)).is_none());
        assert!(l.take(4).is_empty(), "frame 4's fence says nothing of frame 5");
        assert_eq!(l.pending(), 1);
        assert_eq!(l.take(5).len(), 1);
        assert_eq!(l.pending(), 0);
    }

    #[test]
    fn the_count_follows_creation_and_destruction() {
        let l = Lifetimes::default();
        l.created(3);
        l.destroyed(1);
        assert_eq!(l.live(), 2);
    }
}
