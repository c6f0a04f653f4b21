#!/usr/bin/env python3
"""Compares two runs of hand_stroke_draws shape by shape: per jitter level, how many shapes meet
the bar (within 10 % or 0.002 of the diagonal of the clean outline's own fit) with the median of
their draws, with draw 5 alone and with every draw; how many fits are called good; the spread of
H / bar over all fits; and the shapes whose median crosses the bar or whose verdict changes.
  compare.py OLD_RAW[,OLD_RAW_2] NEW_RAW[,NEW_RAW_2]"""
import statistics
import sys

from summarise import load_runs  # this folder's (the script's directory is on the path)


old, new = load_runs(sys.argv[1].split(",")), load_runs(sys.argv[2].split(","))
draws = sorted({d for s in old.values() for (_, d) in s["fits"]})
jitters = sorted({j for s in old.values() for (j, _) in s["fits"]})
names = [n for n in old if n in new and len(old[n]["fits"]) == len(new[n]["fits"]) == len(draws) * len(jitters)]
print(f"{len(names)} shapes in both runs")
print()
print("| jitter | run | median of the draws within | draw 5 within | every draw within | fits called good | H / bar: median, 90th percentile, largest |")
print("|---|---|---|---|---|---|---|")
for j in jitters:
    for tag, run in (("old", old), ("new", new)):
        h = lambda n, d: run[n]["fits"][(j, d)][0]
        median = sum(statistics.median([h(n, d) for d in draws]) <= run[n]["limit"] for n in names)
        first = sum(h(n, draws[0]) <= run[n]["limit"] for n in names)
        every = sum(all(h(n, d) <= run[n]["limit"] for d in draws) for n in names)
        good = sum(run[n]["fits"][(j, d)][1] == "good" for n in names for d in draws)
        ratios = sorted(h(n, d) / run[n]["limit"] for n in names for d in draws)
        finite = [r for r in ratios if r != float("inf")]
        print(f"| {j:.1f} px | {tag} | {median} / {len(names)} | {first} | {every} | {good} / {len(names) * len(draws)} | "
              f"{statistics.median(ratios):.3f}, {ratios[int(0.9 * len(ratios))]:.3f}, {max(finite):.2f}"
              f"{' (and one with no model)' if len(finite) < len(ratios) else ''} |")
print()
for j in jitters:
    for n in names:
        a = statistics.median([old[n]["fits"][(j, d)][0] for d in draws])
        b = statistics.median([new[n]["fits"][(j, d)][0] for d in draws])
        limit = old[n]["limit"]
        if (a <= limit) != (b <= limit):
            print(f"{j:.1f} px: {n}'s median {a:.4f} -> {b:.4f} (bar {limit:.4f})")
        for d in draws:
            (ha, va), (hb, vb) = old[n]["fits"][(j, d)], new[n]["fits"][(j, d)]
            if va != vb:
                print(f"{j:.1f} px: {n} draw {d} {va} -> {vb} (H {ha:.4f} -> {hb:.4f})")
