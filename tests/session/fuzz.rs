//! The session property test: seeded random scripts of events and steps
//! through `Session::handle` on the built-in assembly, with validation on
//! (see `examples/fuzz/session.rs` for the properties). A bounded run; the
//! long one is `cargo run --release --example fuzz -- --kind session
//! --seconds N`. `PROJTEX_SESSION_FUZZ=N` sets the count of cases.

#[path = "../../examples/fuzz/session.rs"]
mod session_fuzz;

use crate::common;

#[test]
fn random_sessions_keep_their_properties() {
    let cases: u64 = std::env::var("PROJTEX_SESSION_FUZZ")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(16);
    let work = common::temp_dir("session-fuzz");
    let keep = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("target/fuzz-failures");
    let fuzzer = session_fuzz::Fuzzer::new(&work).unwrap();
    let mut report = session_fuzz::Report::default();
    // A fixed seed: the suite runs the same cases every time.
    for index in 0..cases {
        fuzzer.run_case(0x5e55_1011, index, 40, &keep, &mut report);
    }
    eprintln!(
        "{} cases, {} events ({} refused by the session, {} by the script format), {} undo steps taken back",
        report.cases, report.events, report.refused, report.unparsed, report.undone
    );
    assert!(report.failures.is_empty(), "{}", report.failures.join("\n\n"));
    // The cases exercised the history, not only refusals.
    assert!(report.undone > cases, "only {} undo steps", report.undone);
    std::fs::remove_dir_all(&work).ok();
}
