# Edit latency: a click on object 1's visibility checkbox -> the first trace
# frame whose undo count shows the edit. Two builds, interleaved, 3 x 8 clicks.
import json, subprocess, sys, time, os, threading
# usage: DISPLAY=:N python3 scripts/edit-latency.py OLD_BINARY NEW_BINARY OLD_Y NEW_Y
# (OLD_Y, NEW_Y: the window y of object 1's visibility checkbox in each build)
BIN = {"old": sys.argv[1], "new": sys.argv[2]}
ROW = {"old": sys.argv[3], "new": sys.argv[4]}
DISPLAY = os.environ.get("DISPLAY", ":0")
env = dict(os.environ, DISPLAY=DISPLAY, PROJTEX_VIEW_TRACE="1", RUST_LOG="warn")
def xdo(*a): subprocess.run(["xdotool", *a], env=env, check=True)
def run(which, n):
    p = subprocess.Popen([BIN[which], "view", "--width", "800", "--height", "600", "--samples", "1"], env=env,
                         stderr=subprocess.PIPE, stdout=subprocess.DEVNULL, text=True, cwd=os.getcwd())
    traces = []
    def reader():
        for line in p.stderr:
            if line.startswith("trace "):
                traces.append((time.perf_counter(), json.loads(line[6:])))
    threading.Thread(target=reader, daemon=True).start()
    while not traces: time.sleep(0.05)
    time.sleep(3)
    w = str(traces[-1][1]["window_id"])
    xdo("windowfocus", "--sync", w); time.sleep(0.5)
    xdo("mousemove", "--window", w, "240", "300", "click", "--repeat", "2", "--delay", "80", "1"); time.sleep(2)
    f = [x for x in traces[-1][1]["widgets"] if x["name"] == "f"][0]["rect"]
    fx, fy = str(int(f[0] + f[2] / 2)), str(int(f[1] + f[3] / 2))
    lat = []
    # The visibility checkbox of object 1 in the object list: one edit per
    # click in both builds.
    for k in range(1, n + 1):
        u = traces[-1][1]["undo"]
        time.sleep(0.8)
        t0 = time.perf_counter(); xdo("mousemove", "--window", w, "495", ROW[which], "click", "1")
        deadline = time.perf_counter() + 20
        while not any(t >= t0 and d["undo"] > u for t, d in traces) and time.perf_counter() < deadline: time.sleep(0.002)
        hits = [t for t, d in traces if t >= t0 and d["undo"] > u]
        if not hits: print(which, "edit", k, "not seen", flush=True); continue
        lat.append((min(hits) - t0) * 1e3)
    p.kill(); p.wait()
    return lat
res = {"old": [], "new": []}
for rep in range(3):
    for which in ["old", "new"]:
        res[which] += run(which, 8)
import statistics as st
for k, v in res.items():
    print(f"{k}: median {st.median(v):.1f} ms, mean {st.mean(v):.1f} ms, n={len(v)}")
print(f"ratio new/old (median): {st.median(res['new'])/st.median(res['old']):.2f}")
