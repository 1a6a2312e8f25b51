#!/usr/bin/env python3
"""Draws a projtex trace (Chrome trace-event JSON, as `--trace` writes it)
as an SVG timeline: one band per track (the main thread, the GPU queue),
nested spans stacked inside it, a time axis in ms. With --last-frame it
also draws the last frame on its own, below the whole run.

    scripts/trace-svg.py TRACE.json OUT.svg [--title TEXT] [--last-frame]

For figures where Perfetto UI (which opens the same file) cannot be run.
Only the standard library is used.
"""
import argparse
import hashlib
import html
import math
import json

ROW = 16
WIDTH = 1100
LEFT = 120
PALETTE = ["#4e79a7", "#f28e2b", "#59a14f", "#e15759", "#76b7b2", "#edc948", "#b07aa1", "#ff9da7", "#9c755f"]


def colour(name):
    return PALETTE[int(hashlib.md5(name.encode()).hexdigest(), 16) % len(PALETTE)]


def load(path):
    data = json.load(open(path))
    events = data["traceEvents"]
    names = {e["tid"]: e["args"]["name"] for e in events if e["ph"] == "M" and e["name"] == "thread_name"}
    spans = [e for e in events if e["ph"] == "X"]
    return data, names, spans


def depths(spans):
    """Nesting depth of each span on its track (spans nest by time)."""
    out = {}
    for tid in {s["tid"] for s in spans}:
        stack = []
        for s in sorted((s for s in spans if s["tid"] == tid), key=lambda s: (s["ts"], -s["dur"])):
            while stack and stack[-1]["ts"] + stack[-1]["dur"] <= s["ts"] + 1e-6:
                stack.pop()
            out[id(s)] = len(stack)
            stack.append(s)
    return out


def panel(spans, names, t0, t1, y, title):
    """SVG elements for the spans within [t0, t1] µs, from height y."""
    parts = [f'<text x="4" y="{y + 12}" font-weight="bold">{html.escape(title)}</text>']
    y += 20
    scale = (WIDTH - LEFT - 10) / max(t1 - t0, 1e-9)
    # The axis: about ten ticks at a round step in ms.
    span_ms = (t1 - t0) / 1e3
    raw = max(span_ms / 8, 1e-6)
    mag = 10 ** math.floor(math.log10(raw))
    step = next(m * mag for m in (1, 2, 5, 10) if m * mag >= raw)
    k = 0
    while k * step <= span_ms:
        x = LEFT + k * step * 1e3 * scale
        parts.append(f'<line x1="{x:.1f}" y1="{y}" x2="{x:.1f}" y2="{y + 4}" stroke="#888"/>')
        parts.append(f'<text x="{x:.1f}" y="{y + 14}" font-size="9" text-anchor="middle">{k * step:g} ms</text>')
        k += 1
    y += 20
    d = depths(spans)
    for tid in sorted({s["tid"] for s in spans}, key=lambda t: (t >= 1_000_000, t)):
        track = [s for s in spans if s["tid"] == tid and s["ts"] + s["dur"] >= t0 and s["ts"] <= t1]
        if not track:
            continue
        rows = 1 + max(d[id(s)] for s in track)
        parts.append(f'<text x="4" y="{y + 12}">{html.escape(names.get(tid, str(tid)))}</text>')
        parts.append(
            f'<rect x="{LEFT}" y="{y}" width="{WIDTH - LEFT - 10}" height="{rows * ROW}" fill="#f4f4f4"/>'
        )
        for s in track:
            a = max(s["ts"], t0)
            b = min(s["ts"] + s["dur"], t1)
            x, w = LEFT + (a - t0) * scale, max((b - a) * scale, 0.5)
            top = y + d[id(s)] * ROW
            label = s["name"]
            tip = f'{label}: {s["dur"] / 1e3:.3f} ms'
            parts.append(
                f'<rect x="{x:.2f}" y="{top + 1}" width="{w:.2f}" height="{ROW - 2}" fill="{colour(label)}">'
                f"<title>{html.escape(tip)}</title></rect>"
            )
            if w > 7 * len(label):
                parts.append(
                    f'<text x="{x + 2:.2f}" y="{top + 12}" font-size="10" fill="white">{html.escape(label)}</text>'
                )
        y += rows * ROW + 6
    return parts, y + 10


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("trace")
    ap.add_argument("out")
    ap.add_argument("--title", default=None)
    ap.add_argument("--last-frame", action="store_true")
    a = ap.parse_args()
    data, names, spans = load(a.trace)
    t0 = min(s["ts"] for s in spans)
    t1 = max(s["ts"] + s["dur"] for s in spans)
    title = a.title or a.trace
    parts, y = panel(spans, names, t0, t1, 0, f"{title}: the whole run, {(t1 - t0) / 1e3:.1f} ms")
    if a.last_frame:
        frames = [s for s in spans if s["name"] == "frame"]
        if frames:
            f = max(frames, key=lambda s: s["ts"])
            more, y = panel(spans, names, f["ts"], f["ts"] + f["dur"], y, f"the last frame, {f['dur'] / 1e3:.2f} ms")
            parts += more
    clock = data.get("otherData", {}).get("gpu_clock", "")
    parts.append(f'<text x="4" y="{y + 4}" font-size="9" fill="#555">GPU clock: {html.escape(clock[:150])}</text>')
    y += 12
    with open(a.out, "w") as f:
        f.write(
            f'<svg xmlns="http://www.w3.org/2000/svg" width="{WIDTH}" height="{y}" font-family="sans-serif" '
            f'font-size="11"><rect width="100%" height="100%" fill="white"/>' + "".join(parts) + "</svg>\n"
        )


if __name__ == "__main__":
    main()
