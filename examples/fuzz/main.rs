//! Mutation fuzzing of everything projtex reads from files someone sent:
//! glTF models (with their buffers), the gearbox's Draco streams, style
//! files (with a transfer image) and interaction scripts. Runs on stable
//! Rust; each case runs in a child process with a time limit and an
//! address-space cap. `--kind session` fuzzes the interactive session
//! instead: random event sequences in this process, on lavapipe with the
//! validation layer on (see `session.rs`).
//!
//! ```sh
//! cargo run --release --example fuzz -- --seconds 600 --kind model
//! cargo run --release --example fuzz -- --count 200        # every file kind
//! cargo run --release --example fuzz -- --kind session --seconds 600
//! ```
//!
//! Failing cases are kept under `target/fuzz-failures/KIND-SEED-INDEX/`,
//! and `--kind K --seed S --index I --count 1` replays one.

mod engine;
mod kinds;
mod session;

use std::path::{Path, PathBuf};
use std::process::{Command, ExitCode};
use std::time::Duration;

use clap::Parser;

use engine::Kind;

#[derive(Parser)]
struct Args {
    /// Time per input kind.
    #[arg(long)]
    seconds: Option<u64>,
    /// Cases per input kind (default 1000 when --seconds is not given).
    #[arg(long)]
    count: Option<u64>,
    /// model, draco, style, script, paths or session; every file kind when left out.
    #[arg(long)]
    kind: Option<String>,
    /// Base seed of the mutations (default: from the clock, printed).
    #[arg(long)]
    seed: Option<u64>,
    /// First case index (to replay a kept case).
    #[arg(long, default_value_t = 0)]
    index: u64,
    /// Time limit of one case.
    #[arg(long, default_value_t = 20_000)]
    timeout_ms: u64,
    /// Address-space cap of one case.
    #[arg(long, default_value_t = 8192)]
    mem_mb: u64,
    /// The shared models (default: $PROJTEX_MODELS or ../shared/models).
    #[arg(long)]
    models: Option<PathBuf>,
    /// Internal: load one case in this process.
    #[arg(long, num_args = 2, value_names = ["KIND", "PATH"])]
    child: Option<Vec<String>>,
}

fn main() -> ExitCode {
    let a = Args::parse();
    if let Some(c) = &a.child {
        engine::cap_memory(a.mem_mb << 20);
        let kind = c.first().and_then(|k| Kind::parse(k)).expect("--child KIND PATH");
        return if engine::run_target(kind, Path::new(&c[1])) {
            ExitCode::SUCCESS
        } else {
            ExitCode::from(engine::REFUSED as u8)
        };
    }
    let repo = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let models = a
        .models
        .clone()
        .or_else(|| std::env::var_os("PROJTEX_MODELS").map(PathBuf::from))
        .unwrap_or_else(|| repo.join("../shared/models"));
    let models = models.is_dir().then_some(models);
    if models.is_none() {
        eprintln!("shared models not found: fuzzing the built-in test model only");
    }
    let seed = a.seed.unwrap_or_else(|| {
        std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map_or(1, |d| d.as_nanos() as u64)
    });
    if a.kind.as_deref() == Some("session") {
        return fuzz_sessions(&a, seed, &repo);
    }
    let kinds: Vec<Kind> = match &a.kind {
        Some(k) => match Kind::parse(k) {
            Some(k) => vec![k],
            None => {
                eprintln!("unknown --kind {k}: expected model, draco, style, script, paths or session");
                return ExitCode::FAILURE;
            }
        },
        None => Kind::ALL.to_vec(),
    };
    let exe = std::env::current_exe().expect("the fuzzer knows its own path");
    let work = std::env::temp_dir().join(format!("projtex-fuzz-{}", std::process::id()));
    let keep = repo.join("target/fuzz-failures");
    let count = a.count.or(if a.seconds.is_none() { Some(1000) } else { None });
    let time = a.seconds.map(Duration::from_secs);
    let mem = a.mem_mb;
    let child = |kind: Kind, path: &Path| {
        let mut c = Command::new(&exe);
        c.arg("--mem-mb")
            .arg(mem.to_string())
            .arg("--child")
            .arg(kind.name())
            .arg(path);
        c.env("RUST_LOG", "off");
        c
    };
    println!("seed {seed}");
    let mut failed = 0;
    for kind in kinds {
        let seeds = engine::seeds(kind, &repo, models.as_deref());
        let plan = engine::Plan {
            kind,
            seeds: &seeds,
            base_seed: seed,
            first: a.index,
            count,
            time,
            timeout: Duration::from_millis(a.timeout_ms),
            work: &work,
            keep: &keep,
        };
        let c = engine::campaign(&plan, &child);
        println!(
            "{}: {} cases ({} accepted, the rest refused) from {} seed(s) in {:.1} s ({:.1} cases/s), {} failure(s)",
            kind.name(),
            c.cases,
            c.accepted,
            seeds.len(),
            c.elapsed.as_secs_f64(),
            c.cases as f64 / c.elapsed.as_secs_f64().max(1e-9),
            c.failures.len()
        );
        for (label, index, why, dir) in &c.failures {
            println!("  {label} case {index}: {why}\n  kept in {}", dir.display());
        }
        failed += c.failures.len();
    }
    let _ = std::fs::remove_dir_all(&work);
    if failed > 0 {
        ExitCode::FAILURE
    } else {
        ExitCode::SUCCESS
    }
}

/// `--kind session`: cases of [`session::random_script`] until the time or
/// the count is spent, each checked for its properties.
fn fuzz_sessions(a: &Args, seed: u64, repo: &Path) -> ExitCode {
    let work = std::env::temp_dir().join(format!("projtex-fuzz-session-{}", std::process::id()));
    let keep = repo.join("target/fuzz-failures");
    let fuzzer = match session::Fuzzer::new(&work) {
        Ok(f) => f,
        Err(e) => {
            eprintln!("cannot start a validated device: {e}");
            return ExitCode::FAILURE;
        }
    };
    let count = a.count.or(if a.seconds.is_none() { Some(100) } else { None });
    let deadline = a.seconds.map(|s| std::time::Instant::now() + Duration::from_secs(s));
    let start = std::time::Instant::now();
    println!("seed {seed}");
    let mut report = session::Report::default();
    let mut index = a.index;
    loop {
        if count.is_some_and(|c| index - a.index >= c) || deadline.is_some_and(|d| std::time::Instant::now() >= d) {
            break;
        }
        fuzzer.run_case(seed, index, 40, &keep, &mut report);
        index += 1;
    }
    let secs = start.elapsed().as_secs_f64();
    println!(
        "session: {} cases, {} events ({} refused by the session), {} undo steps taken back, in {secs:.1} s ({:.1} cases/s), {} failure(s)",
        report.cases,
        report.events,
        report.refused,
        report.undone,
        report.cases as f64 / secs.max(1e-9),
        report.failures.len()
    );
    for f in &report.failures {
        println!("  {f}");
    }
    let _ = std::fs::remove_dir_all(&work);
    if report.failures.is_empty() {
        ExitCode::SUCCESS
    } else {
        ExitCode::FAILURE
    }
}
