//! Soak: many frames and many edits in one process, with the resident set
//! measured after a warm-up and at the end, and the validation layer on.
//! `PROJTEX_SOAK=N` sets both counts: 10,000 by default, as issue 11 asks
//! (about a minute of frames on lavapipe); 2,000 when `CI` is set, to keep
//! the suite short. The full run: `PROJTEX_SOAK=10000 cargo test --release
//! --test session soak:: -- --nocapture`.
//! Both phases run in one test, in a child process of its own: RSS is per
//! process, and the other tests of this binary, running in parallel in
//! its process, would disturb it.

use projtex::app::RenderJob;
use projtex::interact::Session;
use projtex::render::FrameRequest;
use projtex::scene::default_scene::default_scene;
use projtex::script::Script;
use projtex::style::Style;
use serde_json::{json, Value};
use std::path::Path;
use std::time::Instant;

use crate::common;

/// RSS growth allowed after the warm-up: allocator slack and caches, not a
/// per-frame or per-edit leak (10,000 × even 1 KB would be 10 MB).
const MAX_GROWTH: u64 = 4 << 20;

fn rss_bytes() -> u64 {
    let statm = std::fs::read_to_string("/proc/self/statm").expect("Linux /proc");
    let pages: u64 = statm.split_whitespace().nth(1).unwrap().parse().unwrap();
    pages * 4096
}

fn count() -> usize {
    let default = if std::env::var_os("CI").is_some() {
        2_000
    } else {
        10_000
    };
    std::env::var("PROJTEX_SOAK")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

fn open(extent: [u32; 2]) -> Session {
    let job = RenderJob {
        validate: true,
        ..RenderJob::new(extent)
    };
    Session::new(default_scene(), Style::default(), &job).unwrap()
}

fn close(s: Session) {
    let log = s.validation().unwrap().clone();
    drop(s);
    common::assert_log_clean(&log);
}

fn replay(s: &mut Session, events: Vec<Value>) {
    let script = Script::from_value(&json!({ "events": events }), "soak.json", Path::new(".")).unwrap();
    projtex::script::run(s, &script, Path::new("unused.png")).unwrap();
}

/// Set in the child process that runs the soak.
const CHILD_ENV: &str = "PROJTEX_SOAK_CHILD";

#[test]
fn frames_and_edits_do_not_grow_memory() {
    if std::env::var_os(CHILD_ENV).is_none() {
        let args = common::self_test_args(module_path!(), "frames_and_edits_do_not_grow_memory");
        let o = std::process::Command::new(std::env::current_exe().unwrap())
            .args(&args)
            .env(CHILD_ENV, "1")
            .output()
            .expect("the soak's child process runs");
        // Through the harness's capture: shown with --nocapture or on failure.
        print!("{}", String::from_utf8_lossy(&o.stdout));
        eprint!("{}", String::from_utf8_lossy(&o.stderr));
        assert!(o.status.success(), "the soak failed in its child process: {}", o.status);
        return;
    }
    let n = count();
    // lavapipe and the allocator settle over the first few hundred frames
    // (RSS steps by about 6 MB once, then stays flat over 10,000 frames).
    let warmup = (n / 4).clamp(1, 500);

    // Frames: every 100th reads the image back as well.
    let mut s = open([64, 48]);
    // The warm-up reads back too, so that the read-back's first allocations
    // are made before the measurement.
    for k in 0..warmup {
        s.render(FrameRequest {
            output: k % 10 == 0,
            ..FrameRequest::default()
        })
        .unwrap();
    }
    let (before, t) = (rss_bytes(), Instant::now());
    let mut samples = vec![before];
    for k in 0..n {
        let out = s
            .render(FrameRequest {
                output: k % 100 == 0,
                ..FrameRequest::default()
            })
            .unwrap();
        assert_eq!(out.image.is_some(), k % 100 == 0);
        if k % 100 == 99 {
            samples.push(rss_bytes());
        }
    }
    assert_bounded(
        &samples,
        &format!("{n} frames at 64×48"),
        t.elapsed().as_secs_f64(),
        100,
    );
    close(s);

    // Edits: n gradient edits, each undone, redone and undone again, so the
    // history stays short and the end state is the start state.
    let mut s = open([64, 48]);
    replay(&mut s, vec![json!({"type": "select", "ids": [1, 2, 3]})]);
    let first = s.screenshot().unwrap();
    let edits = |range: std::ops::Range<usize>| -> Vec<Value> {
        range
            .flat_map(|k| {
                [
                    json!({"type": "set", "gradient": {"q": k % 17, "f": (k % 10) as f64 / 10.0}}),
                    json!({"type": "undo"}),
                    json!({"type": "redo"}),
                    json!({"type": "undo"}),
                ]
            })
            .collect()
    };
    // The warm-up is two full chunks, each with a frame read back: a
    // chunk's parsed script is the largest allocation of this phase, and the
    // allocator settles after the first ones.
    let chunk = 250;
    for _ in 0..2 {
        replay(&mut s, edits(0..chunk));
        s.screenshot().unwrap();
    }
    let (before, t) = (rss_bytes(), Instant::now());
    let mut samples = vec![before];
    for start in (0..n).step_by(chunk) {
        replay(&mut s, edits(start..(start + chunk).min(n)));
        s.render(FrameRequest::default()).unwrap();
        samples.push(rss_bytes());
    }
    assert_bounded(
        &samples,
        &format!("{n} edits with undo/redo"),
        t.elapsed().as_secs_f64(),
        chunk,
    );
    assert!(
        s.screenshot().unwrap() == first,
        "undoing every edit restores the first image"
    );
    close(s);
}

/// RSS `samples` taken every `step` iterations stay bounded. RSS swings
/// by several MB from sample to sample (transient allocations, the
/// allocator trimming and growing its heap, lavapipe's pools), so the two
/// halves' peaks are compared: a leak raises the second half's. The heap
/// also grows in single steps of up to about 9 MB, with nothing before or
/// after (seen in CI and here under load); a leak rises in every step, so
/// a larger rise passes when it came in at most two steps.
fn assert_bounded(samples: &[u64], what: &str, seconds: f64, step: usize) {
    let half = samples.len() / 2;
    let peak = |s: &[u64]| s.iter().copied().max().unwrap_or(0);
    let (first, second) = (peak(&samples[..half]), peak(&samples[half..]));
    let grew = second.saturating_sub(first);
    let rising = samples.windows(2).filter(|w| w[1] > w[0] + (64 << 10)).count();
    if std::env::var_os("PROJTEX_SOAK_TRACE").is_some() {
        let mb: Vec<f64> = samples.iter().map(|&b| (b as f64 / 1e5).round() / 10.0).collect();
        eprintln!("{what}: RSS every {step}: {mb:?} MB");
    }
    eprintln!(
        "{what} in {seconds:.1} s: RSS peaks {:.1} MB in the first half, {:.1} MB in the second ({} samples, every {step}; rising in {rising} steps)",
        first as f64 / 1e6,
        second as f64 / 1e6,
        samples.len()
    );
    assert!(
        grew < MAX_GROWTH || (rising <= 2 && grew < 4 * MAX_GROWTH),
        "{what}: the RSS peak grew by {grew} bytes from the first half to the second, rising in {rising} steps"
    );
}
