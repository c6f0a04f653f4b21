#!/usr/bin/python3
"""Speed of the Python module, measured side by side in one run:

1. Policy.velocity on (N, 3) arrays (points per second, medians of --repeat calls) for a fitted
   model at the default architecture, with 1 and with all network threads, beside the loop a
   user would otherwise write (velocity_jacobian's single-point path, per point);
2. two fits in two Python threads against the same two fits one after the other (wall time of
   each arrangement, medians of --repeat; the models must be identical).

    PYTHONPATH=build/python /usr/bin/python3 bench/python_bench.py -o bench/results/python

Writes results.json and results.md into the output folder, with the machine's description.
"""
import argparse
import json
import os
import platform
import statistics
import subprocess
import threading
import time

import numpy as np

import sddt

HERE = os.path.dirname(os.path.abspath(__file__))
DATA = os.path.join(HERE, "..", "datasets", "silhouettes")


def median_rate(f, points, repeat):
    rates = []
    for _ in range(repeat):
        start = time.perf_counter()
        f(points)
        rates.append(len(points) / (time.perf_counter() - start))
    return statistics.median(rates)


def velocity_bench(model, repeat):
    cycle = model.cycle(997)
    rows = []
    for n in (10_000, 100_000, 1_000_000):
        rng = np.random.default_rng(n)
        k = rng.integers(0, len(cycle), n)
        # Points about the learned cycle, off the surface: where a controller queries the field.
        P = np.c_[cycle[k, 0] * rng.uniform(0.7, 1.3, n), rng.uniform(-1, 1, n) * 50,
                  cycle[k, 1] * rng.uniform(0.7, 1.3, n)]
        row = {"points": n}
        for threads in (1, os.cpu_count() or 1):
            sddt.set_threads(threads)
            policy = sddt.Policy(model)
            row[f"velocity_{threads}_threads_per_s"] = median_rate(policy.velocity, P, repeat)
        sddt.set_threads(1)
        policy = sddt.Policy(model)
        row["single_point_path_per_s"] = median_rate(policy.velocity_jacobian, P[:5000], repeat)
        rows.append(row)
    return rows


def fit_pair(sketches, parallel):
    models = [None, None]

    def work(i):
        models[i] = sddt.fit(sketches[i], seed=0, threads=1)[0]

    start = time.perf_counter()
    if parallel:
        threads = [threading.Thread(target=work, args=(i,)) for i in range(2)]
        for t in threads:
            t.start()
        for t in threads:
            t.join()
    else:
        for i in range(2):
            work(i)
    return time.perf_counter() - start, models


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("-o", "--output", default=os.path.join(HERE, "results", "python"))
    p.add_argument("--repeat", type=int, default=5)
    args = p.parse_args()
    os.makedirs(args.output, exist_ok=True)

    model, _ = sddt.fit(sddt.read_sketch(os.path.join(DATA, "star.csv")), seed=0)
    velocity = velocity_bench(model, args.repeat)

    sketches = [sddt.read_sketch(os.path.join(DATA, n)) for n in ("star.csv", "knight.csv")]
    sequential, parallel = [], []
    for _ in range(max(1, args.repeat // 2)):
        t_seq, m_seq = fit_pair(sketches, parallel=False)
        t_par, m_par = fit_pair(sketches, parallel=True)
        assert all(np.array_equal(a.parameters, b.parameters) for a, b in zip(m_seq, m_par))
        sequential.append(t_seq)
        parallel.append(t_par)
    fits = {"shapes": ["star", "knight"], "sequential_s": statistics.median(sequential),
            "two_threads_s": statistics.median(parallel),
            "speedup": statistics.median(sequential) / statistics.median(parallel),
            "runs": len(sequential), "identical_models": True}

    # The build tree the module came from (build/python/sddt/__init__.py), for its build type.
    build = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(sddt.__file__))))
    machine = subprocess.run(["bash", os.path.join(HERE, "machine.sh"), build,
                              "PYTHONPATH=build/python /usr/bin/python3 bench/python_bench.py"],
                             capture_output=True, text=True).stdout
    results = {"architecture": model.architecture, "cpu_count": os.cpu_count(),
               "python": platform.python_version(), "numpy": np.__version__,
               "load_average_at_end": os.getloadavg(), "velocity": velocity, "fits": fits}
    with open(os.path.join(args.output, "results.json"), "w") as f:
        json.dump(results, f, indent=2)
    threads = os.cpu_count() or 1
    lines = ["# Python module speed (bench/python_bench.py)", "",
             f"Model: the star fitted with seed 0, {model.architecture}. Python "
             f"{platform.python_version()}, numpy {np.__version__}; medians of {args.repeat} "
             f"calls. Load average at the end: {', '.join(f'{x:.2f}' for x in os.getloadavg())}.",
             "", "## Policy.velocity, points per second", "",
             f"| points | 1 thread | {threads} threads | single-point path (per point) |",
             "|---:|---:|---:|---:|"]
    for row in velocity:
        lines.append(f"| {row['points']:,} | {row['velocity_1_threads_per_s'] / 1e6:.2f} M/s | "
                     f"{row[f'velocity_{threads}_threads_per_s'] / 1e6:.2f} M/s | "
                     f"{row['single_point_path_per_s'] / 1e6:.3f} M/s |")
    lines += ["", "## Two fits in two Python threads", "",
              f"star and knight, seed 0, one network thread each: one after the other "
              f"{fits['sequential_s']:.2f} s, in two threads {fits['two_threads_s']:.2f} s "
              f"(x{fits['speedup']:.2f}; medians of {fits['runs']}); the models are identical.",
              "", machine.strip().replace("# Machine", "## Machine", 1), ""]
    with open(os.path.join(args.output, "results.md"), "w") as f:
        f.write("\n".join(lines))
    print("\n".join(lines))


if __name__ == "__main__":
    main()
