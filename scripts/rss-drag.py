# RSS over a 2,000-frame orbit drag, with and without the validation layer:
# what moves when every counted resource stays equal.
import json, subprocess, time, os, threading, math, sys
# usage: DISPLAY=:N python3 scripts/rss-drag.py target/release/projtex
BIN = sys.argv[1]
env = dict(os.environ, PROJTEX_VIEW_TRACE="1", RUST_LOG="warn")
def xdo(*a): subprocess.run(["xdotool", *a], env=env, check=True)
def run(extra, label, envx={}):
    e = dict(env, **envx)
    p = subprocess.Popen([BIN, "view", "--width", "400", "--height", "240", "--samples", "1", *extra], env=e,
                         stderr=subprocess.PIPE, stdout=subprocess.DEVNULL, text=True, cwd=os.getcwd())
    traces = []
    def reader():
        for line in p.stderr:
            if line.startswith("trace "): traces.append(json.loads(line[6:]))
    threading.Thread(target=reader, daemon=True).start()
    while not traces: time.sleep(0.05)
    time.sleep(2)
    w = str(traces[-1]["window_id"])
    xdo("windowfocus", "--sync", w); time.sleep(0.3); xdo("key", "Tab"); time.sleep(1)
    start = traces[-1]["scene_frames"]
    xdo("mousemove", "--window", w, "200", "120", "mousedown", "3")
    k = 0; marks = {}
    while traces[-1]["scene_frames"] < start + 2000:
        args = []
        for _ in range(25):
            k += 1; a = k * 0.05
            args += ["mousemove", "--window", w, str(int(200 + 50 * math.cos(a))), str(int(120 + 50 * math.sin(a))), "sleep", "0.004"]
        xdo(*args)
        n = traces[-1]["scene_frames"] - start
        for m in (300, 1000, 2000):
            if n >= m and m not in marks:
                t = traces[-1]; marks[m] = (t["rss_kb"], t["vk_objects"], t["gpu_allocations"], t["gpu_bytes"])
    xdo("mouseup", "3")
    p.kill(); p.wait()
    print(label, {m: v for m, v in sorted(marks.items())}, f"rise 300->2000: {(marks[2000][0]-marks[300][0])/1024:.1f} MB", flush=True)
run(["--validate"], "validate")
run([], "no-validate")
run([], "no-validate MALLOC_ARENA_MAX=1", {"MALLOC_ARENA_MAX": "1"})
