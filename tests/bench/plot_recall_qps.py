#!/usr/bin/env python3
"""Recall-qps plot (SVG) of one `index_bench --faiss --json` run.

Reads the bench's output (its last line is the JSON object; earlier lines are
ignored) and draws recall@k (x) against queries per second (y, log scale):
radish's plain search (`radish_curve`: the default and the --sweep rows) and
one curve per FAISS index (`faiss.indexes`, one point per efSearch), with the
recall targets of `versus_faiss` as dashed lines.

    build/tests/bench/index_bench ... --faiss --json > run.txt
    tests/bench/plot_recall_qps.py run.txt docs/figures/recall-qps-540.svg

Only the standard library: the SVG is written by hand.
"""

import argparse
import json
import math
import sys
from xml.sax.saxutils import escape

WIDTH, HEIGHT = 720, 460
LEFT, RIGHT, TOP, BOTTOM = 70, 210, 40, 50
COLOURS = ["#1f77b4", "#ff7f0e", "#2ca02c", "#9467bd", "#8c564b", "#e377c2",
           "#7f7f7f", "#bcbd22", "#17becf"]
RADISH_COLOUR = "#d62728"


class PlotError(Exception):
    pass


def load_run(text):
    """The JSON object on the last non-empty line of `text`."""
    lines = [line for line in text.splitlines() if line.strip()]
    if not lines:
        raise PlotError("no output to read (expected index_bench --json)")
    try:
        run = json.loads(lines[-1])
    except json.JSONDecodeError as e:
        raise PlotError(f"the last line is not JSON ({e}); run index_bench "
                        "with --json") from e
    if not isinstance(run, dict) or "radish_curve" not in run:
        raise PlotError("no radish_curve in the JSON: not an index_bench run")
    indexes = (run.get("faiss") or {}).get("indexes") or []
    if not indexes:
        raise PlotError("no FAISS indexes in the run: run index_bench "
                        "with --faiss")
    return run


def series_of(run):
    """[(label, colour, [(recall, qps), ...])], radish first."""
    out = [("radish (plain search)", RADISH_COLOUR,
            sorted((p["recall_at_k"], p["qps"]) for p in run["radish_curve"]))]
    for i, x in enumerate(run["faiss"]["indexes"]):
        points = sorted((r["recall_at_k"], r["qps"]) for r in x["rows"])
        label = f"FAISS HNSW M={x['m']} efC={x['ef_construction']}"
        out.append((label, COLOURS[i % len(COLOURS)], points))
    return out


def render_svg(run):
    series = series_of(run)
    points = [p for _, _, pts in series for p in pts]
    if not points:
        raise PlotError("no points to plot")
    if any(q <= 0 for _, q in points):
        raise PlotError("a qps figure is not positive: cannot plot on a log "
                        "scale")
    x_lo = min(0.9, math.floor(min(r for r, _ in points) * 20) / 20)
    x_hi = 1.0
    y_lo = 10 ** math.floor(math.log10(min(q for _, q in points)))
    y_hi = 10 ** math.ceil(math.log10(max(q for _, q in points)))
    if y_hi <= y_lo:
        y_hi = y_lo * 10
    plot_w, plot_h = WIDTH - LEFT - RIGHT, HEIGHT - TOP - BOTTOM

    def px(recall):
        return LEFT + (recall - x_lo) / (x_hi - x_lo) * plot_w

    def py(qps):
        t = (math.log10(qps) - math.log10(y_lo)) / (
            math.log10(y_hi) - math.log10(y_lo))
        return TOP + (1 - t) * plot_h

    out = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{WIDTH}" '
           f'height="{HEIGHT}" font-family="sans-serif" font-size="12">',
           f'<rect width="{WIDTH}" height="{HEIGHT}" fill="white"/>']
    title = (f"recall@{run.get('k', 10)} against queries per second: "
             f"n = {run.get('n'):,}, {run.get('dim')} floats, "
             f"profile {run.get('profile')}, {run.get('threads')} threads")
    out.append(f'<text x="{LEFT}" y="22" font-size="14">{escape(title)}</text>')
    # Axes and grid.
    out.append(f'<rect x="{LEFT}" y="{TOP}" width="{plot_w}" height="{plot_h}" '
               'fill="none" stroke="black"/>')
    steps = round((x_hi - x_lo) / 0.01)
    for i in range(steps + 1):
        r = x_lo + i * 0.01
        if i % max(1, steps // 10):
            continue
        x = px(r)
        out.append(f'<line x1="{x:.1f}" y1="{TOP}" x2="{x:.1f}" '
                   f'y2="{TOP + plot_h}" stroke="#ddd"/>')
        out.append(f'<text x="{x:.1f}" y="{TOP + plot_h + 16}" '
                   f'text-anchor="middle">{r:.2f}</text>')
    decade = y_lo
    while decade <= y_hi * 1.0001:
        y = py(decade)
        out.append(f'<line x1="{LEFT}" y1="{y:.1f}" x2="{LEFT + plot_w}" '
                   f'y2="{y:.1f}" stroke="#ddd"/>')
        out.append(f'<text x="{LEFT - 6}" y="{y + 4:.1f}" text-anchor="end">'
                   f'{decade:g}</text>')
        decade *= 10
    out.append(f'<text x="{LEFT + plot_w / 2:.1f}" y="{HEIGHT - 12}" '
               f'text-anchor="middle">recall@{run.get("k", 10)} against the '
               'exact ranking</text>')
    out.append(f'<text x="16" y="{TOP + plot_h / 2:.1f}" text-anchor="middle" '
               f'transform="rotate(-90 16 {TOP + plot_h / 2:.1f})">'
               'queries per second (log)</text>')
    # Recall targets.
    for v in run.get("versus_faiss") or []:
        target = v.get("recall_at_least")
        if target is not None and x_lo <= target <= x_hi:
            x = px(target)
            out.append(f'<line x1="{x:.1f}" y1="{TOP}" x2="{x:.1f}" '
                       f'y2="{TOP + plot_h}" stroke="black" '
                       'stroke-dasharray="4 3"/>')
    # Curves and the legend.
    for i, (label, colour, pts) in enumerate(series):
        coords = " ".join(f"{px(r):.1f},{py(q):.1f}" for r, q in pts)
        out.append(f'<polyline class="series" fill="none" stroke="{colour}" '
                   f'stroke-width="2" points="{coords}">'
                   f'<title>{escape(label)}</title></polyline>')
        for r, q in pts:
            out.append(f'<circle cx="{px(r):.1f}" cy="{py(q):.1f}" r="3" '
                       f'fill="{colour}"/>')
        ly = TOP + 14 + 18 * i
        lx = LEFT + plot_w + 12
        out.append(f'<line x1="{lx}" y1="{ly - 4}" x2="{lx + 18}" '
                   f'y2="{ly - 4}" stroke="{colour}" stroke-width="2"/>')
        out.append(f'<text x="{lx + 24}" y="{ly}">{escape(label)}</text>')
    out.append("</svg>")
    return "\n".join(out) + "\n"


def main(argv):
    parser = argparse.ArgumentParser(
        description="Recall-qps plot (SVG) of an index_bench --faiss --json "
                    "run.")
    parser.add_argument("run", help="index_bench output (its last line is "
                                    "the JSON); - for standard input")
    parser.add_argument("svg", help="the SVG file to write")
    args = parser.parse_args(argv)
    try:
        text = (sys.stdin.read() if args.run == "-" else
                open(args.run, encoding="utf-8").read())
        svg = render_svg(load_run(text))
    except (OSError, PlotError) as e:
        print(f"plot_recall_qps: {e}", file=sys.stderr)
        return 1
    with open(args.svg, "w", encoding="utf-8") as f:
        f.write(svg)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
