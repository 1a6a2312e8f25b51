//! Timelines in the Chrome trace-event format (Perfetto UI and
//! `chrome://tracing` open them): CPU spans per thread and GPU spans on a
//! track of their own, all on CLOCK_MONOTONIC.
//!
//! Recording is process-wide, like any profiler's: spans are opened where
//! the work is (loading, recording, waiting) without a handle threaded
//! through every call. While no trace is recording, a span costs one
//! relaxed atomic load and records nothing; its name and arguments are
//! built only when one is.

use std::borrow::Cow;
use std::cell::Cell;
use std::sync::atomic::{AtomicBool, AtomicU32, Ordering};
use std::sync::Mutex;

use serde::Serialize;
use serde_json::Value;

/// Events kept at most (about 100 bytes each); later ones are counted as
/// dropped, so a window left recording for days stays bounded.
pub const MAX_EVENTS: usize = 1 << 20;

/// The track GPU spans are drawn on: a thread id no CPU thread gets.
pub const GPU_TID: u32 = 1_000_000;

static ON: AtomicBool = AtomicBool::new(false);
static RECORDING: Mutex<Option<Recording>> = Mutex::new(None);
static NEXT_TID: AtomicU32 = AtomicU32::new(1);

thread_local! {
    static TID: Cell<u32> = const { Cell::new(0) };
}

/// Nanoseconds of CLOCK_MONOTONIC: the clock every span is on, and the
/// host domain of VK_EXT_calibrated_timestamps.
pub fn now_ns() -> u64 {
    let t = rustix::time::clock_gettime(rustix::time::ClockId::Monotonic);
    t.tv_sec as u64 * 1_000_000_000 + t.tv_nsec as u64
}

/// Whether a trace is recording.
pub fn enabled() -> bool {
    ON.load(Ordering::Relaxed)
}

/// Starts recording (dropping anything recorded before); `process` names
/// the trace's process, e.g. "projtex render".
pub fn start(process: &str) {
    let mut r = lock();
    *r = Some(Recording::new(process));
    ON.store(true, Ordering::Relaxed);
}

/// Stops recording and hands over what was recorded.
pub fn finish() -> Option<Recording> {
    ON.store(false, Ordering::Relaxed);
    lock().take()
}

/// Adds a key to the trace's metadata (`otherData`).
pub fn metadata(key: &str, value: impl FnOnce() -> Value) {
    if enabled() {
        if let Some(r) = lock().as_mut() {
            r.metadata.insert(key.into(), value());
        }
    }
}

/// Whether the trace's metadata has `key` (false when not recording).
pub fn has_metadata(key: &str) -> bool {
    enabled() && lock().as_ref().is_some_and(|r| r.metadata.contains_key(key))
}

/// A CPU span on the calling thread, from now until the guard drops.
#[must_use = "the span ends when the guard drops"]
pub fn span(name: &'static str) -> Span {
    span_with(|| (Cow::Borrowed(name), None))
}

/// A CPU span whose name or arguments are built only while recording.
#[must_use = "the span ends when the guard drops"]
pub fn span_with(make: impl FnOnce() -> (Cow<'static, str>, Option<Value>)) -> Span {
    if !enabled() {
        return Span(None);
    }
    let (name, args) = make();
    Span(Some(Open {
        name,
        args,
        start_ns: now_ns(),
    }))
}

/// A span that already happened on the GPU, in CLOCK_MONOTONIC ns.
pub fn gpu_span(name: &str, start_ns: u64, end_ns: u64, args: Option<Value>) {
    if enabled() {
        push(Event {
            name: Cow::Owned(name.into()),
            tid: GPU_TID,
            start_ns,
            dur_ns: end_ns.saturating_sub(start_ns),
            args,
        });
    }
}

struct Open {
    name: Cow<'static, str>,
    args: Option<Value>,
    start_ns: u64,
}

/// An open CPU span; it is recorded when dropped.
pub struct Span(Option<Open>);

impl Drop for Span {
    fn drop(&mut self) {
        if let Some(o) = self.0.take() {
            let end = now_ns();
            push(Event {
                name: o.name,
                tid: thread_tid(),
                start_ns: o.start_ns,
                dur_ns: end - o.start_ns,
                args: o.args,
            });
        }
    }
}

/// This thread's track: numbered in the order threads first record, and
/// named after the thread.
fn thread_tid() -> u32 {
    TID.with(|t| {
        if t.get() == 0 {
            let tid = NEXT_TID.fetch_add(1, Ordering::Relaxed);
            t.set(tid);
            let name = std::thread::current().name().unwrap_or("thread").to_owned();
            if let Some(r) = lock().as_mut() {
                r.threads.push((tid, name));
            }
        }
        t.get()
    })
}

fn push(e: Event) {
    if let Some(r) = lock().as_mut() {
        r.push(e);
    }
}

fn lock() -> std::sync::MutexGuard<'static, Option<Recording>> {
    // A panic while holding the lock leaves a recording that is still
    // well-formed: every push is one `Vec::push`.
    RECORDING.lock().unwrap_or_else(|p| p.into_inner())
}

/// One complete span.
#[derive(Clone, Debug)]
pub struct Event {
    pub name: Cow<'static, str>,
    pub tid: u32,
    pub start_ns: u64,
    pub dur_ns: u64,
    pub args: Option<Value>,
}

/// What a trace recorded.
#[derive(Debug)]
pub struct Recording {
    process: String,
    threads: Vec<(u32, String)>,
    pub events: Vec<Event>,
    pub dropped: u64,
    limit: usize,
    metadata: serde_json::Map<String, Value>,
}

/// One entry of `traceEvents`: `X` (a complete span) or `M` (a name).
#[derive(Serialize)]
struct TraceEvent<'a> {
    name: &'a str,
    ph: &'static str,
    pid: u32,
    tid: u32,
    #[serde(skip_serializing_if = "Option::is_none")]
    ts: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    dur: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    args: Option<&'a Value>,
}

#[derive(Serialize)]
#[serde(rename_all = "camelCase")]
struct TraceFile<'a> {
    trace_events: Vec<TraceEvent<'a>>,
    display_time_unit: &'static str,
    other_data: &'a serde_json::Map<String, Value>,
}

impl Recording {
    pub fn new(process: &str) -> Self {
        Self {
            process: process.into(),
            threads: Vec::new(),
            events: Vec::new(),
            dropped: 0,
            limit: MAX_EVENTS,
            metadata: serde_json::Map::new(),
        }
    }

    pub fn push(&mut self, e: Event) {
        if self.events.len() < self.limit {
            self.events.push(e);
        } else {
            self.dropped += 1;
        }
    }

    /// The trace file's JSON: names first, then the spans by track and
    /// start, in µs (the format's unit; fractions keep the ns).
    pub fn to_json(&self) -> Vec<u8> {
        let names = [
            ("process_name", 0, self.process.clone()),
            ("thread_name", GPU_TID, "GPU queue".into()),
        ];
        let thread_names = self.threads.iter().map(|(t, n)| ("thread_name", *t, n.clone()));
        let name_args: Vec<(&str, u32, Value)> = names
            .into_iter()
            .chain(thread_names)
            .map(|(kind, tid, n)| (kind, tid, serde_json::json!({ "name": n })))
            .collect();
        let mut events: Vec<&Event> = self.events.iter().collect();
        // Parents before their children where two spans start together.
        events.sort_by_key(|e| (e.tid, e.start_ns, std::cmp::Reverse(e.dur_ns)));
        let mut trace_events: Vec<TraceEvent> = name_args
            .iter()
            .map(|(kind, tid, args)| TraceEvent {
                name: kind,
                ph: "M",
                pid: 1,
                tid: *tid,
                ts: None,
                dur: None,
                args: Some(args),
            })
            .collect();
        trace_events.extend(events.iter().map(|e| TraceEvent {
            name: &e.name,
            ph: "X",
            pid: 1,
            tid: e.tid,
            ts: Some(e.start_ns as f64 / 1e3),
            dur: Some(e.dur_ns as f64 / 1e3),
            args: e.args.as_ref(),
        }));
        let mut other = self.metadata.clone();
        other.insert("clock".into(), "CLOCK_MONOTONIC".into());
        other.insert("dropped_events".into(), self.dropped.into());
        let file = TraceFile {
            trace_events,
            display_time_unit: "ns",
            other_data: &other,
        };
        serde_json::to_vec(&file).expect("a trace serializes")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn event(name: &'static str, tid: u32, start_ns: u64, dur_ns: u64) -> Event {
        Event {
            name: Cow::Borrowed(name),
            tid,
            start_ns,
            dur_ns,
            args: None,
        }
    }

    #[test]
    fn json_has_names_then_sorted_spans_in_microseconds() {
        let mut r = Recording::new("projtex test");
        r.threads.push((1, "main".into()));
        r.push(event("child", 1, 2_000, 500));
        r.push(event("gbuffer", GPU_TID, 2_100, 100));
        r.push(event("parent", 1, 2_000, 1_500));
        let v: Value = serde_json::from_slice(&r.to_json()).unwrap();
        let ev = v["traceEvents"].as_array().unwrap();
        let names: Vec<&str> = ev.iter().map(|e| e["name"].as_str().unwrap()).collect();
        assert_eq!(
            names,
            [
                "process_name",
                "thread_name",
                "thread_name",
                "parent",
                "child",
                "gbuffer"
            ]
        );
        assert_eq!(ev[3]["ph"], "X");
        assert_eq!(ev[3]["ts"], 2.0);
        assert_eq!(ev[3]["dur"], 1.5);
        assert_eq!(ev[5]["tid"], GPU_TID);
        assert_eq!(v["otherData"]["clock"], "CLOCK_MONOTONIC");
        assert_eq!(v["displayTimeUnit"], "ns");
    }

    #[test]
    fn recording_is_bounded() {
        let mut r = Recording::new("bounded");
        r.limit = 10;
        for k in 0..13 {
            r.push(event("e", 1, k, 1));
        }
        assert_eq!(r.events.len(), 10);
        assert_eq!(r.dropped, 3);
    }

    #[test]
    fn without_a_recording_spans_build_and_keep_nothing() {
        // No unit test starts the process-wide recording.
        assert!(!enabled());
        let built = std::cell::Cell::new(false);
        let s = span_with(|| {
            built.set(true);
            ("never".into(), None)
        });
        assert!(s.0.is_none());
        drop(s);
        gpu_span("never", 1, 2, None);
        assert!(!built.get(), "a name was built while not recording");
        assert!(finish().is_none());
    }

    #[test]
    fn clock_is_monotonic_nanoseconds() {
        let a = now_ns();
        let t = std::time::Instant::now();
        std::thread::sleep(std::time::Duration::from_millis(2));
        let b = now_ns();
        let elapsed = t.elapsed().as_nanos() as u64;
        assert!(
            b > a && b - a >= 2_000_000 && b - a <= elapsed + 1_000_000,
            "{a} {b} {elapsed}"
        );
    }
}
