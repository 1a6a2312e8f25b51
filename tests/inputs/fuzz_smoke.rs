//! A bounded run of the mutation fuzzer (`examples/fuzz`) inside the test
//! suite: a few hundred cases per input kind, each in a child process (this
//! test binary, re-run with one case) under a time limit and a memory cap.
//! The timed campaigns are `cargo run --release --example fuzz -- --seconds N`.

#[path = "../../examples/fuzz/engine.rs"]
mod engine;
#[path = "../../examples/fuzz/kinds.rs"]
mod kinds;

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Duration;

use engine::Kind;

use crate::common;

const CHILD_ENV: &str = "PROJTEX_FUZZ_CASE";
const MEMORY_CAP: u64 = 8 << 30;

/// The child side: does nothing unless the parent named a case.
#[test]
fn fuzz_child() {
    let Some(case) = std::env::var_os(CHILD_ENV) else {
        return;
    };
    let case = case.to_string_lossy().into_owned();
    let (kind, path) = case.split_once('\t').expect("KIND\\tPATH");
    engine::cap_memory(MEMORY_CAP);
    let _ = engine::run_target(Kind::parse(kind).expect("a kind"), Path::new(path));
}

fn run(kind: Kind, count: u64) {
    let repo = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let models = common::models_dir();
    let seeds = engine::seeds(kind, &repo, models.as_deref());
    if seeds.is_empty() && kind == Kind::Draco && std::env::var_os("CI").is_none() {
        eprintln!("skipped: the shared models are missing (set PROJTEX_MODELS)");
        return;
    }
    assert!(!seeds.is_empty(), "no {} seeds", kind.name());
    let exe = std::env::current_exe().unwrap();
    let args = common::self_test_args(module_path!(), "fuzz_child");
    let child = |k: Kind, p: &Path| {
        let mut c = Command::new(&exe);
        c.args(&args);
        c.env(CHILD_ENV, format!("{}\t{}", k.name(), p.display()));
        c.env("RUST_LOG", "off");
        c
    };
    let work = common::temp_dir(&format!("fuzz-{}", kind.name()));
    let keep = repo.join("target/fuzz-failures");
    // A fixed seed: the suite runs the same cases every time.
    let plan = engine::Plan {
        kind,
        seeds: &seeds,
        base_seed: 0x5eed_0011,
        first: 0,
        count: Some(count),
        time: None,
        timeout: Duration::from_secs(30),
        work: &work,
        keep: &keep,
    };
    let c = engine::campaign(&plan, &child);
    let _ = std::fs::remove_dir_all(&work);
    eprintln!("{}: {} cases in {:.1} s", kind.name(), c.cases, c.elapsed.as_secs_f64());
    let report: Vec<String> = c
        .failures
        .iter()
        .map(|(label, i, why, dir)| format!("{label} case {i}: {why} (kept in {})", dir.display()))
        .collect();
    assert!(report.is_empty(), "{}", report.join("\n\n"));
    assert_eq!(c.cases, count);
}

#[test]
fn fuzz_models_bounded() {
    run(Kind::Model, 200);
}

/// Mutated Draco streams of the gearbox: the header reader and the limits
/// before the decoder, and the decoder under the memory cap.
#[test]
fn fuzz_draco_bounded() {
    run(Kind::Draco, 200);
}

#[test]
fn fuzz_styles_bounded() {
    run(Kind::Style, 200);
}

/// Devices, FIFOs, huge sparse files and loops where styles, scripts and
/// CSVs are expected.
#[test]
fn fuzz_paths_bounded() {
    run(Kind::Paths, 100);
}

#[test]
fn fuzz_scripts_bounded() {
    run(Kind::Script, 200);
}
