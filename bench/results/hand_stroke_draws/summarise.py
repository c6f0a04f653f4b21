#!/usr/bin/env python3
"""Summarises hand_stroke_draws output: per shape and jitter, each draw's H against the bar
(within 10 % or 0.002 of the diagonal of the clean outline's own fit), and counts over shapes:
draw 5 alone (the earlier study's single draw), the median of the draws, every draw, any draw.
  summarise.py raw_output.txt [more.txt ...]
With --floor FILE (smoother_floor's output): where the jitter-only strokes' worst points are, by
how much the outline turns there."""
import re
import statistics
import sys


def load_runs(paths):
    """The fits of hand_stroke_draws outputs, by shape in the order first seen: {"clean", "limit",
    "fits": {(jitter, draw): (H, verdict)}}; a fit that raised counts as H inf, "refused"."""
    shapes = {}
    for path in paths:
        for line in open(path):
            m = re.match(r"(\S+) clean ([\d.]+) limit ([\d.]+)$", line.strip())
            if m:
                shapes[m.group(1)] = {"clean": float(m.group(2)), "limit": float(m.group(3)), "fits": {}}
                continue
            m = re.match(r"(\S+) jitter ([\d.]+) draw (\d+) ([\d.]+) (\w+)$", line.strip())
            if m and m.group(1) in shapes:
                key = (float(m.group(2)), int(m.group(3)))
                shapes[m.group(1)]["fits"][key] = (float(m.group(4)), m.group(5))
            elif " refused: " in line:
                name, rest = line.split(" jitter ", 1)
                jitter, rest = rest.split(" draw ", 1)
                key = (float(jitter), int(rest.split(" ", 1)[0]))
                shapes[name]["fits"][key] = (float("inf"), "refused")
    return shapes


def summarise_floor(path):
    bins = [(0, 20), (20, 45), (45, 90), (90, 181)]
    rows = {"stroke->outline": [], "outline->stroke": []}
    for line in open(path):
        if line.startswith("jitter "):
            break  # the first run's strokes only
        m = re.search(r"^(\S+) .*stroke->outline ([\d.]+) .* turning +(\d+)  outline->stroke ([\d.]+) "
                      r".* turning +(\d+)$", line.strip())
        if m and not m.group(1).startswith("circle"):
            rows["stroke->outline"].append((float(m.group(2)), int(m.group(3))))
            rows["outline->stroke"].append((float(m.group(4)), int(m.group(5))))
    print()
    print("Worst points of the first run's strokes, by the outline's turning there (over +-6 px):")
    for direction, values in rows.items():
        cells = []
        for lo, hi in bins:
            d = [v for v, t in values if lo <= t < hi]
            median = f"{statistics.median(d):.2f} px" if d else "-"
            cells.append(f"{lo}-{min(hi, 180)} deg: {len(d)} (median {median})")
        print(f"  {direction}: " + "; ".join(cells))


def summarise(paths):
    shapes = load_runs(paths)
    jitters = sorted({j for s in shapes.values() for (j, _) in s["fits"]})
    draws = sorted({d for s in shapes.values() for (_, d) in s["fits"]})
    complete = [n for n in shapes if all((j, d) in shapes[n]["fits"] for j in jitters for d in draws)]
    print(f"{len(complete)} shapes with every fit ({len(draws)} draws: seeds {', '.join(map(str, draws))})")
    print()
    print("| jitter | draw 5 alone within the bar | median of the draws within | every draw within | any draw within | fits called good |")
    print("|---|---|---|---|---|---|")
    for j in jitters:
        single = median = every = anyone = good = total = 0
        for n in complete:
            s = shapes[n]
            hs = [s["fits"][(j, d)][0] for d in draws]
            ok = [h <= s["limit"] for h in hs]
            single += s["fits"][(j, draws[0])][0] <= s["limit"]
            median += statistics.median(hs) <= s["limit"]
            every += all(ok)
            anyone += any(ok)
            good += sum(s["fits"][(j, d)][1] == "good" for d in draws)
            total += len(draws)
        c = len(complete)
        print(f"| {j:.1f} px | {single} / {c} | **{median} / {c}** | {every} / {c} | {anyone} / {c} | {good} / {total} |")
    print()
    header = " | ".join(f"{j:.1f} px: draws (median)" for j in jitters)
    print(f"| shape | clean fit H | limit | {header} |")
    print("|---|---|---|" + "---|" * len(jitters))
    for n in complete:
        s = shapes[n]
        cells = []
        for j in jitters:
            hs = [s["fits"][(j, d)][0] for d in draws]
            med = statistics.median(hs)
            draw_text = ", ".join(f"{h:.4f}" + ("" if h <= s["limit"] else "✗") for h in hs)
            cells.append(f"{draw_text} ({med:.4f}{'' if med <= s['limit'] else ' ✗'})")
        print(f"| {n} | {s['clean']:.4f} | {s['limit']:.4f} | " + " | ".join(cells) + " |")
    print()
    print("✗: above the bar. Shapes not complete:", ", ".join(n for n in shapes if n not in complete) or "none")


if __name__ == "__main__":
    if sys.argv[1:2] == ["--floor"]:
        summarise_floor(sys.argv[2])
    else:
        summarise(sys.argv[1:] or ["raw_output.txt"])
