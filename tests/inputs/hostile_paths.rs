//! Style, script and CSV files a person names get the checks model files
//! get: regular files only (after following symlinks), opened without
//! blocking, held to a size limit per kind before anything is read. Each
//! case of issue 23 gives a clean error in under a second with a small
//! resident set. And every output flag refuses to replace a FIFO.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::Instant;

use crate::common::{stderr, temp_dir};

/// What a refusal may take: the issue's goal is under a second and under
/// 50 MB of RSS (the cases used to read 6 to 10 GB in 20 s, or hang).
const MAX_SECONDS: f64 = 1.0;
const MAX_RSS_KB: u64 = 50 * 1024;

fn fifo(path: &Path) {
    rustix::fs::mknodat(
        rustix::fs::CWD,
        path,
        rustix::fs::FileType::Fifo,
        rustix::fs::Mode::from_raw_mode(0o600),
        0,
    )
    .unwrap();
}

fn is_fifo(path: &Path) -> bool {
    use std::os::unix::fs::FileTypeExt;
    std::fs::symlink_metadata(path).is_ok_and(|m| m.file_type().is_fifo())
}

/// Runs `projtex ARGS` through a small Python wrapper that reports the
/// child's peak RSS; fails past 10 s (a hang). Returns stderr, seconds and
/// the peak RSS in kB.
fn run(dir: &Path, args: &[&str]) -> (std::process::Output, f64, u64) {
    let wrapper = "import resource, subprocess, sys\n\
                   r = subprocess.run(sys.argv[1:], stdin=subprocess.DEVNULL, timeout=10)\n\
                   print(resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss, file=sys.stdout)\n\
                   sys.exit(r.returncode)";
    let t = Instant::now();
    let o = Command::new("/usr/bin/python3")
        .arg("-c")
        .arg(wrapper)
        .arg(env!("CARGO_BIN_EXE_projtex"))
        .args(args)
        .current_dir(dir)
        .env_remove("DISPLAY")
        .env_remove("WAYLAND_DISPLAY")
        .stdin(Stdio::null())
        .output()
        .expect("python3 runs");
    let secs = t.elapsed().as_secs_f64();
    let rss = String::from_utf8_lossy(&o.stdout)
        .lines()
        .last()
        .and_then(|l| l.trim().parse().ok())
        .unwrap_or_else(|| panic!("projtex {args:?}: no RSS reported (a hang?): {}", stderr(&o)));
    (o, secs, rss)
}

fn assert_refused(dir: &Path, args: &[&str], needles: &[&str]) {
    let (o, secs, rss) = run(dir, args);
    let e = stderr(&o);
    assert!(!o.status.success(), "projtex {args:?} succeeded: {e}");
    assert!(!e.contains("panicked"), "projtex {args:?} panicked: {e}");
    for n in needles {
        assert!(e.contains(n), "projtex {args:?}: stderr lacks {n:?}: {e}");
    }
    assert!(secs < MAX_SECONDS + 0.5, "projtex {args:?} took {secs:.2} s");
    assert!(rss < MAX_RSS_KB, "projtex {args:?} reached {rss} kB of RSS");
    eprintln!(
        "{args:?}: {secs:.3} s, {rss} kB: {}",
        e.lines().next().unwrap_or_default()
    );
}

#[test]
fn devices_fifos_folders_and_huge_files_are_refused_at_once() {
    let d = temp_dir("hostile-paths");
    let pipe = d.join("pipe");
    fifo(&pipe);
    let huge = d.join("huge.json");
    // Sparse: 300 MB that take no disk.
    std::fs::File::create(&huge).unwrap().set_len(300 << 20).unwrap();
    std::os::unix::fs::symlink("/dev/zero", d.join("zero-link.json")).unwrap();
    let p = |x: &Path| x.display().to_string();
    let (pipe_s, huge_s, dir_s) = (p(&pipe), p(&huge), p(&d));
    let device = "is a character device, not a regular file";
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (vec!["render", "--style", "/dev/zero"], device),
        (vec!["view", "--style", "/dev/zero"], device),
        (vec!["render", "--script", "/dev/zero"], device),
        (vec!["bench", "enhance", "--from-csv", "/dev/zero"], device),
        (vec!["bench", "overhead", "--from-csv", "/dev/zero"], device),
        (vec!["render", "--style", "zero-link.json"], device),
        (vec!["render", "--style", &pipe_s], "is a FIFO, not a regular file"),
        (vec!["view", "--style", &pipe_s], "is a FIFO, not a regular file"),
        (vec!["render", "--script", &pipe_s], "is a FIFO, not a regular file"),
        (
            vec!["bench", "overhead", "--from-csv", &pipe_s],
            "is a FIFO, not a regular file",
        ),
        (
            vec!["render", "--style", &huge_s],
            "has 314572800 bytes, more than the limit of 16777216",
        ),
        (
            vec!["render", "--script", &huge_s],
            "has 314572800 bytes, more than the limit of 67108864",
        ),
        (vec!["render", "--style", &dir_s], "is a directory, not a regular file"),
    ];
    for (args, needle) in &cases {
        assert_refused(&d, args, &[needle]);
    }
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn outputs_never_replace_a_fifo() {
    let d = temp_dir("hostile-outputs");
    let enhance_csv = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("docs/enhance.csv");
    let saved = enhance_csv.display().to_string();
    for name in ["out.csv", "plot.svg", "trace.json", "cap.rdc", "out.png"] {
        fifo(&d.join(name));
    }
    let refusing = "is a FIFO, not a regular file; refusing to replace it";
    let cases: Vec<Vec<&str>> = vec![
        vec!["bench", "enhance", "--from-csv", &saved, "--csv", "out.csv"],
        vec!["bench", "enhance", "--from-csv", &saved, "--plot", "plot.svg"],
        vec!["render", "--trace", "trace.json", "--out", "x.png"],
        vec!["render", "--capture", "cap.rdc", "--out", "x.png"],
        vec!["render", "--width", "32", "--height", "24", "--out", "out.png"],
    ];
    for args in &cases {
        let (o, _, _) = run(&d, args);
        let e = stderr(&o);
        assert!(!o.status.success(), "projtex {args:?} succeeded: {e}");
        assert!(e.contains(refusing) && !e.contains("panicked"), "projtex {args:?}: {e}");
    }
    // A script's screenshot and saved style, named as FIFOs beside --out.
    fifo(&d.join("shot.png"));
    fifo(&d.join("saved.json"));
    for (event, name) in [("screenshot", "shot.png"), ("save_style", "saved.json")] {
        let script = d.join(format!("{event}.json"));
        std::fs::write(
            &script,
            format!(r#"{{"viewport": [32, 24], "events": [{{"type": "{event}", "path": "{name}"}}]}}"#),
        )
        .unwrap();
        let (o, _, _) = run(
            &d,
            &[
                "render",
                "--script",
                &script.display().to_string(),
                "--out",
                "final.png",
            ],
        );
        let e = stderr(&o);
        assert!(!o.status.success(), "{event}: {e}");
        assert!(e.contains(refusing) && e.contains("events[0]"), "{event}: {e}");
    }
    for name in [
        "out.csv",
        "plot.svg",
        "trace.json",
        "cap.rdc",
        "out.png",
        "shot.png",
        "saved.json",
    ] {
        assert!(is_fifo(&d.join(name)), "{name} is no longer a FIFO");
    }
    std::fs::remove_dir_all(&d).ok();
}

/// The limits in the code are the ones docs/reliability.md lists.
#[test]
fn the_limits_are_those_the_docs_list() {
    assert_eq!(projtex::confine::STYLE_BYTES, 16 << 20);
    assert_eq!(projtex::confine::SCRIPT_BYTES, 64 << 20);
    assert_eq!(projtex::confine::CSV_BYTES, 256 << 20);
    let doc = std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/reliability.md")).unwrap();
    for row in [
        "16 MiB (`STYLE_BYTES`)",
        "64 MiB (`SCRIPT_BYTES`)",
        "256 MiB (`CSV_BYTES`)",
    ] {
        assert!(doc.contains(row), "docs/reliability.md lacks the row {row:?}");
    }
}
