#!/usr/bin/env python3
"""What the profiling features cost, off and on, measured in the same minutes.

    scripts/profiling-cost.py OLD_BINARY NEW_BINARY [--rounds N] [--frames N] [--csv FILE]

Each round renders the built-in assembly and the engine (`render --frames N
--samples 1 --json`) with OLD (a build without the profiling features), NEW
as it is, and NEW with --trace, with --stats and with both; the order of
the variants rotates between rounds. Prints per scene and variant the
median over rounds of the frame time, the CPU recording time and the
G-buffer's GPU time, each as a ratio to OLD. These machines are noisy:
only ratios from the same run mean anything.
"""

import argparse
import csv
import json
import os
import statistics
import subprocess
import tempfile

MODELS = os.environ.get("PROJTEX_MODELS", os.path.join(os.path.dirname(__file__), "..", "..", "shared", "models"))
ENGINE = os.path.join(MODELS, "2CylinderEngine", "2CylinderEngine.gltf")


def render(binary, scene, frames, extra, tmp):
    cmd = [binary, "render", "--frames", str(frames), "--samples", "1", "--json", "--out", os.path.join(tmp, "o.png")]
    if scene:
        cmd.append(scene)
    cmd += extra
    r = json.loads(subprocess.run(cmd, check=True, capture_output=True, text=True).stdout)
    gbuffer = next(p["gpu_ms"] for p in r["passes"] if p["name"] == "gbuffer")
    return {"frame_ms": r["frame_ms"], "record_ms": r["record_ms"], "gbuffer_ms": gbuffer}


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("old")
    ap.add_argument("new")
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--frames", type=int, default=10)
    ap.add_argument("--csv")
    a = ap.parse_args()
    tmp = tempfile.mkdtemp(prefix="projtex-cost-")
    trace = ["--trace", os.path.join(tmp, "t.json")]
    variants = [
        ("old", a.old, []),
        ("new, off", a.new, []),
        ("new --trace", a.new, trace),
        ("new --stats", a.new, ["--stats"]),
        ("new --trace --stats", a.new, trace + ["--stats"]),
    ]
    scenes = [("assembly", None), ("engine", ENGINE)]
    samples = {}
    for k in range(a.rounds):
        order = variants[k % len(variants):] + variants[: k % len(variants)]
        for name, binary, extra in order:
            for scene_name, scene in scenes:
                r = render(binary, scene, a.frames, extra, tmp)
                for metric, value in r.items():
                    samples.setdefault((scene_name, name, metric), []).append(value)
        print(f"round {k + 1}/{a.rounds} done", flush=True)
    rows = []
    for scene_name, _ in scenes:
        for name, _, _ in variants:
            row = {"scene": scene_name, "variant": name}
            for metric in ["frame_ms", "record_ms", "gbuffer_ms"]:
                m = statistics.median(samples[(scene_name, name, metric)])
                base = statistics.median(samples[(scene_name, "old", metric)])
                row[metric] = round(m, 3)
                row[metric.replace("_ms", "_ratio")] = round(m / base, 3)
            rows.append(row)
    keys = list(rows[0].keys())
    print("  ".join(f"{k:>20}" for k in keys))
    for r in rows:
        print("  ".join(f"{str(r[k]):>20}" for k in keys))
    if a.csv:
        with open(a.csv, "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=keys)
            w.writeheader()
            w.writerows(rows)


if __name__ == "__main__":
    main()
