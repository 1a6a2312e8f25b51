//! A virtual display (Xvfb), the `projtex view` process on it, real input
//! through xdotool, and window screenshots through ImageMagick's `import`.
//! The window prints one JSON line per frame on stderr
//! (`PROJTEX_VIEW_TRACE=1`), which is how a test knows what it shows.

use std::io::{BufRead, BufReader};
use std::path::Path;
use std::process::{Child, Command, ExitStatus, Stdio};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use serde_json::Value;

/// How long a window gets for anything (lavapipe on a busy machine).
pub const PATIENCE: Duration = Duration::from_secs(300);

fn have(tool: &str) -> bool {
    Command::new("sh")
        .args(["-c", &format!("command -v {tool}")])
        .stdout(Stdio::null())
        .status()
        .is_ok_and(|s| s.success())
}

/// Xvfb on a display number it picks itself (`-displayfd`), killed on drop.
pub struct Xvfb {
    child: Child,
    pub display: String,
}

impl Xvfb {
    /// `None` (with a message) where Xvfb, xdotool or ImageMagick are
    /// missing; in CI they must be there.
    pub fn start() -> Option<Self> {
        let missing: Vec<&str> = ["Xvfb", "xdotool", "import"].into_iter().filter(|t| !have(t)).collect();
        if !missing.is_empty() {
            let msg = format!("window tests need {missing:?}: apt-get install xvfb xdotool imagemagick");
            if std::env::var_os("CI").is_some() {
                panic!("{msg}; CI needs them");
            }
            eprintln!("skipping: {msg}");
            return None;
        }
        let mut child = Command::new("Xvfb")
            .args(["-displayfd", "1", "-screen", "0", "1600x1200x24", "-nolisten", "tcp"])
            .stdout(Stdio::piped())
            .stderr(Stdio::null())
            .spawn()
            .expect("Xvfb starts");
        let mut line = String::new();
        let mut out = BufReader::new(child.stdout.take().expect("piped"));
        out.read_line(&mut line).expect("Xvfb reports its display");
        let n: u32 = line.trim().parse().expect("a display number");
        Some(Self {
            child,
            display: format!(":{n}"),
        })
    }

    pub fn command(&self, program: &str) -> Command {
        let mut c = Command::new(program);
        c.env("DISPLAY", &self.display);
        c
    }
}

impl Drop for Xvfb {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// A running `projtex view`.
pub struct View<'x> {
    child: Option<Child>,
    traces: Arc<Mutex<Vec<Value>>>,
    other: Arc<Mutex<Vec<String>>>,
    pub window: String,
    x: &'x Xvfb,
}

impl<'x> View<'x> {
    /// Starts the window and waits for its first scene frame.
    pub fn start(x: &'x Xvfb, dir: &Path, args: &[&str]) -> Self {
        Self::start_with_env(x, dir, args, &[])
    }

    /// [`View::start`] with these environment variables set.
    pub fn start_with_env(x: &'x Xvfb, dir: &Path, args: &[&str], env: &[(&str, &str)]) -> Self {
        let mut child = x
            .command(env!("CARGO_BIN_EXE_projtex"))
            .arg("view")
            .args(args)
            .envs(env.iter().copied())
            .env("PROJTEX_VIEW_TRACE", "1")
            .env("RUST_LOG", "warn")
            .current_dir(dir)
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .expect("projtex view starts");
        let traces = Arc::new(Mutex::new(Vec::new()));
        let other = Arc::new(Mutex::new(Vec::new()));
        let err = child.stderr.take().expect("piped");
        let (t, o) = (traces.clone(), other.clone());
        std::thread::spawn(move || {
            for line in BufReader::new(err).lines().map_while(Result::ok) {
                match line.strip_prefix("trace ") {
                    Some(j) => t
                        .lock()
                        .unwrap()
                        .push(serde_json::from_str(j).expect("trace lines are JSON")),
                    None => o.lock().unwrap().push(line),
                }
            }
        });
        let mut v = Self {
            child: Some(child),
            traces,
            other,
            window: String::new(),
            x,
        };
        let first = v.wait_for("the first frame", |t| t["scene_frames"].as_u64() >= Some(1));
        v.window = first["window_id"].to_string();
        // With the focus from the start, no later click races its arrival.
        v.focus();
        v
    }

    pub fn pid(&self) -> u32 {
        self.child.as_ref().expect("running").id()
    }

    /// The last frame's trace.
    pub fn last(&self) -> Value {
        self.traces.lock().unwrap().last().cloned().unwrap_or(Value::Null)
    }

    /// The trace of frame `i` (0 is the first).
    pub fn trace(&self, i: usize) -> Value {
        self.traces.lock().unwrap()[i].clone()
    }

    pub fn frames(&self) -> usize {
        self.traces.lock().unwrap().len()
    }

    /// Waits until a frame's trace satisfies `ok`; fails naming `what`.
    pub fn wait_for(&mut self, what: &str, ok: impl Fn(&Value) -> bool) -> Value {
        let t0 = Instant::now();
        loop {
            if let Some(v) = self.traces.lock().unwrap().iter().rev().find(|v| ok(v)) {
                return v.clone();
            }
            if let Some(status) = self.child.as_mut().and_then(|c| c.try_wait().ok().flatten()) {
                panic!("the window exited ({status}) waiting for {what}: {}", self.stderr());
            }
            assert!(
                t0.elapsed() < PATIENCE,
                "timed out waiting for {what}; last: {}",
                self.last()
            );
            std::thread::sleep(Duration::from_millis(50));
        }
    }

    /// Waits until no frame has been drawn for `quiet`.
    pub fn settle(&mut self, quiet: Duration) {
        let t0 = Instant::now();
        let mut n = self.frames();
        let mut since = Instant::now();
        while since.elapsed() < quiet {
            std::thread::sleep(Duration::from_millis(50));
            let m = self.frames();
            if m != n {
                n = m;
                since = Instant::now();
            }
            assert!(t0.elapsed() < PATIENCE, "the window never went idle");
        }
    }

    /// Lines on stderr other than traces.
    pub fn stderr(&self) -> String {
        self.other.lock().unwrap().join("\n")
    }

    /// Runs xdotool with these arguments (`WIN` is replaced by the window).
    pub fn xdotool(&self, args: &[&str]) {
        let args: Vec<&str> = args
            .iter()
            .map(|&a| if a == "WIN" { self.window.as_str() } else { a })
            .collect();
        let s = self.x.command("xdotool").args(&args).status().expect("xdotool runs");
        assert!(s.success(), "xdotool {args:?} failed");
    }

    /// Moves the pointer to window pixel (x, y).
    pub fn move_to(&self, x: u32, y: u32) {
        self.xdotool(&["mousemove", "--window", "WIN", &x.to_string(), &y.to_string()]);
    }

    /// Presses keys (space-separated, e.g. `ctrl+z d`); they go to the
    /// window with the focus, and no window manager gives it one.
    pub fn key(&mut self, keys: &str) {
        self.focus();
        let mut args = vec!["key"];
        args.extend(keys.split_whitespace());
        self.xdotool(&args);
    }

    /// Gives the window the keyboard focus, which it drops keys without
    /// (and egui its text focus when it changes).
    pub fn focus(&mut self) {
        if self.last()["focused"] != true {
            self.act(
                "the keyboard focus",
                |v| v.xdotool(&["windowfocus", "--sync", "WIN"]),
                |t| t["focused"] == true,
            );
        }
    }

    /// Does something and waits for a frame drawn after it that satisfies `ok`.
    pub fn act(&mut self, what: &str, f: impl FnOnce(&mut Self), ok: impl Fn(&Value) -> bool) -> Value {
        let before = self.last()["frame"].as_u64().unwrap_or(0);
        f(self);
        self.wait_for(what, |v| v["frame"].as_u64() > Some(before) && ok(v))
    }

    /// The window's pixels as the X server has them.
    pub fn screenshot(&self) -> image::RgbImage {
        let out = self
            .x
            .command("import")
            .args(["-window", &self.window, "png:-"])
            .stderr(Stdio::null())
            .output()
            .expect("import runs");
        assert!(out.status.success(), "import failed");
        image::load_from_memory(&out.stdout)
            .expect("import writes a PNG")
            .to_rgb8()
    }

    /// Ctrl+Q, and the exit status with everything it printed. Unsaved
    /// edits make the window ask instead of quitting: a test that leaves
    /// some answers the prompt ([`View::exit`] after a click on it).
    pub fn quit(mut self) -> (ExitStatus, String) {
        self.key("ctrl+q");
        self.exit()
    }

    /// Waits for the window to exit; fails if it asks about unsaved edits.
    pub fn exit(mut self) -> (ExitStatus, String) {
        let mut child = self.child.take().expect("running");
        let t0 = Instant::now();
        let status = loop {
            if let Some(s) = child.try_wait().expect("waitable") {
                break s;
            }
            // A click on the prompt's answer takes a frame or two; a prompt
            // still up after that was not answered.
            if self.last()["prompt"] == true && t0.elapsed() > Duration::from_secs(20) {
                let _ = child.kill();
                let _ = child.wait();
                panic!("the window asks about unsaved edits: {}", self.stderr());
            }
            assert!(t0.elapsed() < PATIENCE, "the window did not quit");
            std::thread::sleep(Duration::from_millis(50));
        };
        // The reader thread finishes with the pipe.
        std::thread::sleep(Duration::from_millis(200));
        (status, self.stderr())
    }

    /// Ctrl+Q over unsaved edits, then Discard in the prompt.
    pub fn quit_discarding(mut self) -> (ExitStatus, String) {
        let before = self.last()["frame"].as_u64().unwrap_or(0);
        self.key("ctrl+q");
        self.wait_for("the quit prompt", |t| {
            t["frame"].as_u64() > Some(before) && t["prompt"] == true
        });
        // egui lays a new window out on its first frame and shows it on the next.
        self.settle(Duration::from_millis(300));
        self.click_widget("quit_discard");
        self.exit()
    }

    /// Sends a signal (`TERM`, `INT`, `HUP`) and waits for the exit.
    pub fn signal(self, name: &str) -> (ExitStatus, String) {
        let s = Command::new("kill")
            .args([&format!("-{name}"), &self.pid().to_string()])
            .status()
            .expect("kill runs");
        assert!(s.success(), "kill -{name} failed");
        self.exit()
    }

    /// Scrolls the panel until a named widget is clear of its edges (the
    /// status line at the bottom covers the last rows); its centre.
    pub fn reveal(&mut self, name: &str) -> [u32; 2] {
        for _ in 0..60 {
            let [x, y] = self.widget(name);
            let t = self.last();
            let h = t["window"][1].as_u64().unwrap() as u32;
            let panel_x = t["image"][2].as_u64().unwrap() as u32 + 40;
            if y >= 24 && y + 80 <= h {
                return [x, y];
            }
            let notch = if y < 24 { "4" } else { "5" };
            self.move_to(panel_x, h / 2);
            self.xdotool(&["click", notch]);
            self.settle(Duration::from_millis(150));
        }
        panic!("{name} could not be scrolled into view");
    }

    /// Clicks the centre of a named panel widget.
    pub fn click_widget(&mut self, name: &str) {
        let [x, y] = self.reveal(name);
        self.move_to(x, y);
        self.xdotool(&["click", "1"]);
    }

    fn widget_json(&self, name: &str) -> Value {
        self.last()["widgets"]
            .as_array()
            .expect("widgets")
            .iter()
            .find(|w| w["name"] == name)
            .unwrap_or_else(|| panic!("the panel shows {name}: {}", self.last()["widgets"]))["rect"]
            .clone()
    }

    /// The centre of a named panel widget, in window pixels.
    pub fn widget(&self, name: &str) -> [u32; 2] {
        let r = self.widget_json(name);
        let c = |k: usize| (r[k].as_f64().unwrap() + r[k + 2].as_f64().unwrap() / 2.0) as u32;
        [c(0), c(1)]
    }
}

impl Drop for View<'_> {
    fn drop(&mut self) {
        if let Some(mut c) = self.child.take() {
            let _ = c.kill();
            let _ = c.wait();
        }
    }
}

/// CPU seconds a process has used (user + system, all threads).
pub fn cpu_seconds(pid: u32) -> f64 {
    let stat = std::fs::read_to_string(format!("/proc/{pid}/stat")).expect("the process is alive");
    // Fields after the command name, which is in parentheses.
    let rest = &stat[stat.rfind(')').expect("a command name") + 2..];
    let f: Vec<&str> = rest.split_whitespace().collect();
    let ticks: f64 = f[11].parse::<f64>().unwrap() + f[12].parse::<f64>().unwrap();
    let hz = Command::new("getconf")
        .arg("CLK_TCK")
        .output()
        .ok()
        .and_then(|o| String::from_utf8(o.stdout).ok())
        .and_then(|s| s.trim().parse::<f64>().ok())
        .unwrap_or(100.0);
    ticks / hz
}

/// The image area of a window screenshot.
pub fn image_area(shot: &image::RgbImage, trace: &Value) -> image::RgbImage {
    let r: Vec<u32> = trace["image"]
        .as_array()
        .expect("image rect")
        .iter()
        .map(|v| v.as_u64().unwrap() as u32)
        .collect();
    image::imageops::crop_imm(shot, r[0], r[1], r[2], r[3]).to_image()
}

/// Pixels where some channel differs by more than `tolerance`.
pub fn differing(a: &image::RgbImage, b: &image::RgbImage, tolerance: u8) -> usize {
    assert_eq!(a.dimensions(), b.dimensions(), "image sizes");
    a.pixels()
        .zip(b.pixels())
        .filter(|(p, q)| p.0.iter().zip(q.0).any(|(&x, y)| x.abs_diff(y) > tolerance))
        .count()
}

pub fn rgb(img: &image::RgbaImage) -> image::RgbImage {
    image::DynamicImage::ImageRgba8(img.clone()).to_rgb8()
}
