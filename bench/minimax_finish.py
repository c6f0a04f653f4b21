#!/usr/bin/env python3
"""The minimax finish on the paper's eight shapes: the smooth fit alone and with each finish.

    bench/minimax_finish.py [--build build] [--seeds 0] [--solvers lbfgs-smooth,smooth+ipopt,smooth+mma]
                            [--out bench/results/minimax_finish]

One fit at a time (`sddt fit SKETCH --solver S --seed K --json`, under /usr/bin/time), so the
CPU times of the three pipelines on a shape are measured side by side. Per shape and seed: H /
bounding-box diagonal (exact) of each pipeline, and the extra CPU time of each finish over the
smooth fit alone, both as the fit's own CPU figure (`cpu_time_in_seconds`) and as the whole
process's user + sys. The smooth stages are deterministic, so a finish starts from exactly the
smooth fit's result. Writes OUT/minimax_finish.csv and OUT/minimax_finish.md. Standard library only.
"""
import argparse
import csv
import json
import os
import statistics
import subprocess
import sys
import tempfile

PAPER = ["star", "pentagon", "arrow", "knight", "flower", "whale", "dog", "eagle"]


def fit(build, sketch, solver, seed, work):
    model = os.path.join(work, "model.json")
    times = os.path.join(work, "time.txt")
    cmd = ["/usr/bin/time", "-f", "%U %S", "-o", times, os.path.join(build, "sddt"), "fit",
           sketch, "--solver", solver, "--seed", str(seed), "-o", model, "--json"]
    proc = subprocess.run(cmd, capture_output=True, text=True)
    if proc.returncode not in (0, 4):
        return {"status": "exit %d" % proc.returncode, "error": proc.stderr.strip()[-300:]}
    s = json.loads(proc.stdout)
    with open(times) as f:
        user, system = (float(v) for v in f.read().split()[-2:])
    s["process_cpu"] = user + system
    s["finish_rows"] = sum(1 for row in s.get("log", []) if row["stage"].startswith("finish:"))
    # The finish's own thread CPU time, from its message ("..., CPU 0.8 s").
    message = s.get("message", "")
    at = message.rfind("CPU ")
    s["finish_cpu"] = float(message[at + 4:].split()[0]) if "minimax finish" in message and at >= 0 else 0.0
    return s


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--build", default="build")
    ap.add_argument("--dataset", default="datasets/silhouettes")
    ap.add_argument("--seeds", default="0")
    ap.add_argument("--shapes", default=",".join(PAPER))
    ap.add_argument("--solvers", default="lbfgs-smooth,smooth+ipopt,smooth+mma")
    ap.add_argument("--out", default="bench/results/minimax_finish")
    ap.add_argument("--base-csv", default="",
                    help="take the first solver's rows from this earlier CSV instead of fitting "
                         "(the smooth stages are deterministic)")
    args = ap.parse_args()
    solvers = args.solvers.split(",")
    seeds = [int(s) for s in args.seeds.split(",")]
    shapes = args.shapes.split(",")
    os.makedirs(args.out, exist_ok=True)
    work = tempfile.mkdtemp(prefix="sddt-minimax-")
    rows = []
    if args.base_csv:
        with open(args.base_csv) as f:
            for r in csv.DictReader(f):
                if r["solver_name"] == solvers[0] and r["hausdorff_normalised"]:
                    for key in ("hausdorff_normalised", "cpu_time_in_seconds", "process_cpu",
                                "finish_cpu"):
                        r[key] = float(r[key] or 0.0)
                    r["seed"] = int(r["seed"])
                    rows.append(r)
    for shape in shapes:
        for seed in seeds:
            for solver in solvers:
                if args.base_csv and solver == solvers[0]:
                    continue
                r = fit(args.build, os.path.join(args.dataset, shape + ".csv"), solver, seed, work)
                r.update(shape=shape, seed=seed, solver_name=solver)
                rows.append(r)
                print("%s seed %d %s: H %s, CPU %s s (process %s s), %s finish rows | %s" % (
                    shape, seed, solver, r.get("hausdorff_normalised"), r.get("cpu_time_in_seconds"),
                    r.get("process_cpu"), r.get("finish_rows"), r.get("message", r.get("error"))),
                    file=sys.stderr, flush=True)
    fields = ["shape", "seed", "solver_name", "termination", "hausdorff_normalised",
              "cpu_time_in_seconds", "process_cpu", "finish_cpu", "finish_rows", "message"]
    with open(os.path.join(args.out, "minimax_finish.csv"), "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(fields)
        for r in rows:
            w.writerow([r.get(k, "") for k in fields])

    def get(shape, seed, solver):
        for r in rows:
            if (r["shape"], r["seed"], r["solver_name"]) == (shape, seed, solver):
                return r if "hausdorff_normalised" in r else None
        return None

    base, finishes = solvers[0], solvers[1:]
    head = "| shape | seed | %s H |" % base
    rule = "|---|---|---|"
    for s in finishes:
        head += " %s H | gain | finish CPU s | extra CPU s (fit / process) |" % s
        rule += "---|---|---|---|"
    md = ["# Minimax finish (`bench/minimax_finish.py`)", "",
          "H is the exact Hausdorff distance / bounding-box diagonal; gain = 1 - H(finish) / "
          "H(%s); extra CPU = the pipeline's CPU time minus that of %s on the same shape and seed "
          "(the fit's own figure / the whole process, user + sys: both carry the run-to-run noise of a "
          "shared machine); finish CPU = the finish's own thread CPU time, from its message." % (
              base, base), "", head, rule]
    gains = {s: [] for s in finishes}
    extras = {s: [] for s in finishes}
    for shape in shapes:
        for seed in seeds:
            b = get(shape, seed, base)
            if b is None:
                continue
            line = "| %s | %d | %.5f |" % (shape, seed, b["hausdorff_normalised"])
            for s in finishes:
                r = get(shape, seed, s)
                if r is None:
                    line += " - | - | - | - |"
                    continue
                gain = 1.0 - r["hausdorff_normalised"] / b["hausdorff_normalised"]
                extra = r["cpu_time_in_seconds"] - b["cpu_time_in_seconds"]
                extra_process = r["process_cpu"] - b["process_cpu"]
                gains[s].append(gain)
                extras[s].append(r["finish_cpu"])
                line += " %.5f | %.0f %% | %.2f | %.2f / %.2f |" % (
                    r["hausdorff_normalised"], 100 * gain, r["finish_cpu"], extra, extra_process)
            md.append(line)
    md.append("")
    for s in finishes:
        if gains[s]:
            md.append("%s: median gain %.0f %%, finish CPU median %.2f s, largest %.2f s." % (
                s, 100 * statistics.median(gains[s]), statistics.median(extras[s]), max(extras[s])))
    md.append("")
    with open(os.path.join(args.out, "minimax_finish.md"), "w") as f:
        f.write("\n".join(md))
    print("\n".join(md))


if __name__ == "__main__":
    main()
