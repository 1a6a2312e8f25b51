#!/usr/bin/env python3
"""Frame time of two projtex builds, interleaved in the same minutes.

    scripts/ab-frames.py OLD_BINARY NEW_BINARY [--rounds N] [--csv FILE]

Each round runs, old then new (the order alternating between rounds):
`render --frames 20` of the built-in assembly and of the engine (median
frame time, the G-buffer pass's GPU time), and `bench shading
--generated-only` (GPU frames per second of every shading model with and
without the enhancement). Prints the median over rounds of each
configuration for both builds and the ratio new/old of its time. These
machines are noisy: only ratios from the same run mean anything.
"""

import argparse
import csv
import json
import os
import statistics
import subprocess
import sys

MODELS = os.environ.get("PROJTEX_MODELS", os.path.join(os.path.dirname(__file__), "..", "..", "shared", "models"))
ENGINE = os.path.join(MODELS, "2CylinderEngine", "2CylinderEngine.gltf")


def run_json(cmd):
    out = subprocess.run(cmd, check=True, capture_output=True, text=True).stdout
    return json.loads(out)


def render(binary, scene):
    cmd = [binary, "render", "--frames", "20", "--samples", "1", "--json", "--out", "/tmp/ab-frames.png"]
    if scene:
        cmd.insert(2, scene)
    r = run_json(cmd)
    gbuffer = next(p["gpu_ms"] for p in r["passes"] if p["name"] == "gbuffer")
    name = "engine" if scene else "assembly"
    return {f"render {name} frame ms": r["frame_ms"], f"render {name} gbuffer ms": gbuffer}


def shading(binary):
    r = run_json([binary, "bench", "shading", "--generated-only", "--frames", "10", "--json"])
    out = {}
    for row in r["rows"]:
        key = f"shading {row['dataset']} {row['technique']}{' +enhance' if row['enhance'] else ''} ms"
        out[key] = 1000.0 / row["gpu_fps"]
    return out


def measure(binary):
    m = {}
    m.update(render(binary, None))
    m.update(render(binary, ENGINE))
    m.update(shading(binary))
    return m


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("old")
    ap.add_argument("new")
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--csv")
    a = ap.parse_args()
    samples = {"old": [], "new": []}
    for k in range(a.rounds):
        order = ["old", "new"] if k % 2 == 0 else ["new", "old"]
        for side in order:
            samples[side].append(measure(getattr(a, side)))
        print(f"round {k + 1}/{a.rounds} done", file=sys.stderr)
    keys = list(samples["old"][0].keys())
    rows = []
    for key in keys:
        old = statistics.median(s[key] for s in samples["old"])
        new = statistics.median(s[key] for s in samples["new"])
        rows.append((key, old, new, new / old))
    width = max(len(r[0]) for r in rows)
    print(f"{'configuration':<{width}}  {'old':>9}  {'new':>9}  new/old")
    for key, old, new, ratio in rows:
        print(f"{key:<{width}}  {old:9.3f}  {new:9.3f}  {ratio:7.3f}")
    ratios = [r[3] for r in rows]
    print(f"median ratio {statistics.median(ratios):.3f}, worst {max(ratios):.3f} over {len(rows)} configurations")
    if a.csv:
        with open(a.csv, "w", newline="") as f:
            w = csv.writer(f)
            w.writerow(["configuration", "old_ms", "new_ms", "ratio"])
            w.writerows(rows)


if __name__ == "__main__":
    main()
