#!/usr/bin/env python3
"""The fit issue's measurements, each a set of `sddt fit` runs side by side in one run.

    bench/fit_study.py [--build build] [--out bench/results] [--jobs 2] [--only scale,size,...]

Studies (every number is the fit's own CPU time, `cpu_time_in_seconds`, which a shared machine
inflates much less than wall time; H is the exact Hausdorff distance / bounding-box diagonal):
  accuracy  the paper's eight shapes, default pipeline, seeds 0..2: medians
  adam      default pipeline vs our Adam baseline (the paper's method) on the same samples, in the
            same run: the CPU time Adam needs to reach the default's final sample max distance
  scale     input sketches of 100..5000 points (resampling included), default pipeline; and the
            cost of one evaluation when n = m = the number of points (the solver's real work)
  size      accuracy and time against parameter count (fixed architectures, growth off)
  phases    phase variables vs re-assignment to the nearest cycle sample (--no-phases)
Writes OUT/fit_study.csv (one row per run) and OUT/fit_study.md (the tables).
Standard library only (the machine has no numpy).
"""
import argparse
import concurrent.futures as futures
import csv
import json
import math
import os
import statistics
import subprocess
import sys
import tempfile
import time

PAPER = ["star", "pentagon", "arrow", "knight", "flower", "whale", "dog", "eagle"]
TARGETS = {"star": 0.005, "pentagon": 0.005, "arrow": 0.005, "knight": 0.01, "flower": 0.01,
           "whale": 0.02, "dog": 0.02, "eagle": 0.02}


def read_points(path):
    points = []
    with open(path) as f:
        for line in f:
            parts = line.strip().split(",")
            try:
                points.append((float(parts[0]), float(parts[1])))
            except (ValueError, IndexError):
                continue  # header
    return points


def resample(points, n):
    """n points equally spaced by arc length along the closed polyline."""
    closed = points + [points[0]]
    lengths = [0.0]
    for a, b in zip(closed, closed[1:]):
        lengths.append(lengths[-1] + math.dist(a, b))
    total, out, seg = lengths[-1], [], 0
    for k in range(n):
        s = total * k / n
        while lengths[seg + 1] < s:
            seg += 1
        a, b = closed[seg], closed[seg + 1]
        t = (s - lengths[seg]) / max(lengths[seg + 1] - lengths[seg], 1e-300)
        out.append((a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])))
    return out


def fit(build, sketch, extra, workdir, tag):
    summary = os.path.join(workdir, tag + ".summary.json")
    model = os.path.join(workdir, tag + ".model.json")
    cmd = [os.path.join(build, "sddt"), "fit", sketch, "-q", "-o", model, "--summary", summary]
    cmd += extra
    wall = time.time()
    proc = subprocess.run(cmd, capture_output=True, text=True)
    wall = time.time() - wall
    if proc.returncode != 0 or not os.path.exists(summary):
        return {"status": "exit %d" % proc.returncode, "error": proc.stderr.strip()[-300:],
                "wall": wall}
    with open(summary) as f:
        s = json.load(f)
    s["wall"] = wall
    s["status"] = s["termination"]
    return s


def first_time_below(log, level):
    for row in log:
        if row["max_distance"] <= level:
            return row["time_in_seconds"]
    return None


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--build", default="build")
    ap.add_argument("--out", default="bench/results/fit_study")
    ap.add_argument("--dataset", default="datasets/silhouettes")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--only", default="accuracy,adam,scale,size,phases")
    ap.add_argument("--adam-time", type=float, default=120.0)
    args = ap.parse_args()
    studies = set(args.only.split(","))
    os.makedirs(args.out, exist_ok=True)
    work = tempfile.mkdtemp(prefix="sddt-fit-study-")
    shape = lambda name: os.path.join(args.dataset, name + ".csv")

    tasks = []  # (study, label, shape, sketch path, extra args, seed)
    if studies & {"accuracy", "adam", "phases"}:
        for s in PAPER:
            for seed in range(3):
                tasks.append(("accuracy", "default", s, shape(s), ["--seed", str(seed)], seed))
    if "adam" in studies:
        for s in PAPER:
            tasks.append(("adam", "adam", s, shape(s),
                          ["--solver", "adam", "--max-time", str(args.adam_time),
                           "--max-iterations", "1000000"], 0))
    if "phases" in studies:
        for s in PAPER:
            for seed in range(3):
                tasks.append(("phases", "no-phases", s, shape(s),
                              ["--no-phases", "--seed", str(seed)], seed))
    if "scale" in studies:
        for s in ["star", "whale", "dog"]:
            points = read_points(shape(s))
            for n in [100, 250, 500, 1000, 2500, 5000]:
                path = os.path.join(work, "%s-%d.csv" % (s, n))
                with open(path, "w") as f:
                    f.write("x,y\n")
                    for x, y in resample(points, n):
                        f.write("%.9g,%.9g\n" % (x, y))
                tasks.append(("scale", "input %d" % n, s, path, [], 0))
                tasks.append(("scale-evals", "n=m=%d" % n, s, path,
                              ["--samples", str(n), "--cycle-samples", str(n),
                               "--max-iterations", "250"], 0))
    if "size" in studies:
        sizes = [("4x16", ["--blocks", "4", "--width", "16"]),
                 ("8x16", ["--blocks", "8", "--width", "16"]),
                 ("12x16", ["--blocks", "12", "--width", "16"]),
                 ("16x24", ["--blocks", "16", "--width", "24"])]
        for s in PAPER:
            for label, extra in sizes:
                tasks.append(("size", label, s, shape(s), extra, 0))

    rows = []
    t0 = time.time()
    with futures.ThreadPoolExecutor(max_workers=args.jobs) as pool:
        jobs = {}
        for i, (study, label, s, path, extra, seed) in enumerate(tasks):
            tag = "%d-%s-%s" % (i, study, s)
            jobs[pool.submit(fit, args.build, path, extra, work, tag)] = (study, label, s, seed)
        for done, job in enumerate(futures.as_completed(jobs), 1):
            study, label, s, seed = jobs[job]
            r = job.result()
            r.update(study=study, label=label, shape=s, seed=seed)
            rows.append(r)
            print("[%d/%d] %s %s %s seed %d: H %s, CPU %s s (%.0f s elapsed)" % (
                done, len(tasks), study, label, s, seed, r.get("hausdorff_normalised", "-"),
                r.get("cpu_time_in_seconds", "-"), time.time() - t0), file=sys.stderr)

    fields = ["study", "label", "shape", "seed", "status", "hausdorff_normalised",
              "cpu_time_in_seconds", "total_time_in_seconds", "function_evaluations",
              "num_parameters", "architecture", "complexity", "sketch_samples", "cycle_samples"]
    tmp = os.path.join(args.out, "fit_study.csv.tmp")
    with open(tmp, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(fields)
        for r in sorted(rows, key=lambda r: (r["study"], r["shape"], r["label"], r["seed"])):
            w.writerow([r.get(k, "") for k in fields])
    os.replace(tmp, os.path.join(args.out, "fit_study.csv"))

    def pick(study, label=None, s=None):
        return [r for r in rows if r["study"] == study and (label is None or r["label"] == label)
                and (s is None or r["shape"] == s) and "hausdorff_normalised" in r]

    med = lambda xs: statistics.median(xs) if xs else float("nan")
    md = ["# Fit study (`bench/fit_study.py`)", "",
          "Every time is the fit's CPU time (one thread); H is the exact Hausdorff distance over the "
          "bounding-box diagonal. Machine: see `machine.md` in this directory; "
          "this run took %.0f s with %d parallel jobs on %d cores." % (
              time.time() - t0, args.jobs, os.cpu_count()), ""]
    if pick("accuracy"):
        md += ["## Default pipeline on the paper's shapes (seeds 0, 1, 2)", "",
               "| shape | complexity | n = m | architecture | H median | H worst | target | CPU s median |",
               "|---|---|---|---|---|---|---|---|"]
        all_t = []
        for s in PAPER:
            rs = pick("accuracy", "default", s)
            if not rs:
                continue
            hs = [r["hausdorff_normalised"] for r in rs]
            ts = [r["cpu_time_in_seconds"] for r in rs]
            all_t += ts
            md.append("| %s | %.2f | %d | %s | %.4f | %.4f | %.3f | %.2f |" % (
                s, rs[0]["complexity"], rs[0]["sketch_samples"],
                rs[0]["architecture"].split(", subnets")[0] + ", %d params" % rs[0]["num_parameters"],
                med(hs), max(hs), TARGETS[s], med(ts)))
        md += ["", "Median CPU time over all %d fits: %.2f s." % (len(all_t), med(all_t)), ""]
    if pick("adam"):
        md += ["## Default pipeline vs the Adam baseline (same samples, same run)", "",
               "Adam is the paper's method (Adam, lr 1e-3, on the exact discrete max) on our "
               "network and samples, given %.0f s. *Reach* is the CPU time at which Adam's sample "
               "max distance first falls to the default's final one (seed 0); '>' when it never "
               "does, with Adam's whole run as the lower bound." % args.adam_time, "",
               "| shape | default H | default CPU s | Adam H | Adam CPU s | Adam reach s | speed-up |",
               "|---|---|---|---|---|---|---|"]
        ratios = []
        for s in PAPER:
            d = [r for r in pick("accuracy", "default", s) if r["seed"] == 0]
            a = pick("adam", "adam", s)
            if not d or not a:
                continue
            d, a = d[0], a[0]
            level = min(row["max_distance"] for row in d["log"]) if d.get("log") else None
            reach = first_time_below(a.get("log", []), level) if level is not None else None
            # The log's times are wall times since the start; scale them to CPU time.
            cpu_per_wall = a["cpu_time_in_seconds"] / max(a["total_time_in_seconds"], 1e-9)
            if reach is not None:
                reach_cpu = reach * cpu_per_wall
                ratio = reach_cpu / d["cpu_time_in_seconds"]
                text_reach, text_ratio = "%.1f" % reach_cpu, "%.0fx" % ratio
            else:
                ratio = a["cpu_time_in_seconds"] / d["cpu_time_in_seconds"]
                text_reach, text_ratio = "> %.0f" % a["cpu_time_in_seconds"], "> %.0fx" % ratio
            ratios.append(ratio)
            md.append("| %s | %.4f | %.2f | %.4f | %.1f | %s | %s |" % (
                s, d["hausdorff_normalised"], d["cpu_time_in_seconds"], a["hausdorff_normalised"],
                a["cpu_time_in_seconds"], text_reach, text_ratio))
        md += ["", "Median speed-up: %.0fx (a lower bound where Adam never reached it)." % med(ratios), ""]
    if pick("scale"):
        md += ["## Scale: input points 100 to 5 000", "",
               "Default pipeline on the outline resampled to N points (resampling, validation and "
               "the distance tree included). The fit's own sample count follows the shape's "
               "complexity, not N, so the time is nearly flat in N. The second block sets "
               "n = m = N and measures CPU time per evaluation (250 evaluations): the solver's "
               "work per step, linear in the number of samples.", "",
               "| shape | N | default: CPU s | H | n = m = N: CPU ms / evaluation |",
               "|---|---|---|---|---|"]
        for s in ["star", "whale", "dog"]:
            for n in [100, 250, 500, 1000, 2500, 5000]:
                a = pick("scale", "input %d" % n, s)
                b = pick("scale-evals", "n=m=%d" % n, s)
                if not a or not b:
                    continue
                a, b = a[0], b[0]
                md.append("| %s | %d | %.2f | %.4f | %.2f |" % (
                    s, n, a["cpu_time_in_seconds"], a["hausdorff_normalised"],
                    1e3 * b["cpu_time_in_seconds"] / max(b["function_evaluations"], 1)))
        md.append("")
    if pick("size"):
        md += ["## Accuracy and time against parameter count (seed 0, growth off)", "",
               "| shape | " + " | ".join("%s (%d params)" % (l, r["num_parameters"]) for l, r in
                                          [(l, pick("size", l)[0]) for l in
                                           ["4x16", "8x16", "12x16", "16x24"] if pick("size", l)])
               + " |", "|---" * 5 + "|"]
        for s in PAPER:
            cells = []
            for l in ["4x16", "8x16", "12x16", "16x24"]:
                r = pick("size", l, s)
                cells.append("%.4f / %.1f s" % (r[0]["hausdorff_normalised"],
                                                r[0]["cpu_time_in_seconds"]) if r else "-")
            md.append("| %s | %s |" % (s, " | ".join(cells)))
        md += ["", "Cells: H / CPU s. Blocks x width; every subnet is 1 hidden layer, tanh, "
               "Fourier k <= 6.", ""]
    if pick("phases"):
        md += ["## Phase variables vs re-assignment (seeds 0, 1, 2; medians)", "",
               "| shape | phases: H | CPU s | re-assigned: H | CPU s |", "|---|---|---|---|---|"]
        for s in PAPER:
            a, b = pick("accuracy", "default", s), pick("phases", "no-phases", s)
            if not a or not b:
                continue
            md.append("| %s | %.4f | %.2f | %.4f | %.2f |" % (
                s, med([r["hausdorff_normalised"] for r in a]),
                med([r["cpu_time_in_seconds"] for r in a]),
                med([r["hausdorff_normalised"] for r in b]),
                med([r["cpu_time_in_seconds"] for r in b])))
        md.append("")
    tmp = os.path.join(args.out, "fit_study.md.tmp")
    with open(tmp, "w") as f:
        f.write("\n".join(md) + "\n")
    os.replace(tmp, os.path.join(args.out, "fit_study.md"))
    print("fit_study.py: wrote %s/fit_study.csv and fit_study.md" % args.out, file=sys.stderr)


if __name__ == "__main__":
    main()
