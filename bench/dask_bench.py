#!/usr/bin/python3
"""The dataset bench of `sddt bench` on a Dask cluster: every (shape, solver, seed) fit is one
task, and the results are written exactly as `sddt bench` writes them (the same CSV columns and
values, the same Markdown summary beside it), by the same C++ code through the sddt module.

    bench/dask_bench.py datasets/silhouettes --solvers default --repeat 3 -o results.csv
    bench/dask_bench.py DIR --solvers default,ipopt --scheduler tcp://HOST:8786 -o results.csv

Without --scheduler a LocalCluster of worker processes (one thread each) runs on this machine.
The client reads the outlines and ships their points with each task, so workers need the sddt
Python package but not the dataset. Each fit runs single-threaded, as in `sddt bench`.

Run it with the interpreter the module is built for (/usr/bin/python3, Debian's
python3-distributed), with PYTHONPATH=build/python in a build tree.
"""
import argparse
import os
import sys
import time


def run_task(task):
    """One fit and its evaluation on a worker: a results row (dict of column -> text)."""
    import sddt

    # One network thread per fit, as `sddt bench`; the results do not depend on it.
    sddt.set_threads(1)
    return sddt.bench_run(task["name"], task["points"], task["method"], task["seed"],
                          max_time=task["max_time"], contact=task["contact"],
                          models_dir=task["models_dir"], stroke_starts=task["stroke_starts"])


def make_tasks(shapes, methods, repeat, settings):
    """The tasks of `sddt bench` in its order: shape-major, then method, then seed 0..repeat-1."""
    return [dict(name=shape["name"], points=shape["points"], stroke_starts=shape["stroke_starts"],
                 method=method, seed=seed, **settings)
            for shape in shapes for method in methods for seed in range(repeat)]


def parse_args(argv):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("dataset", metavar="DATASET_DIR",
                   help="manifest.csv and <name>.csv outlines, or a folder of outline files")
    p.add_argument("--solvers", default="default", help="comma-separated Fit solvers")
    p.add_argument("--baselines", action="store_true",
                   help="also the base-system and neural-ode baselines")
    p.add_argument("--shapes", default="", help="only these shapes (comma-separated)")
    p.add_argument("--repeat", type=int, default=1, help="seeds 0..R-1 per (shape, method)")
    p.add_argument("--max-time", type=float, default=120.0, help="wall-time budget per fit, s")
    p.add_argument("--no-contact", action="store_true", help="skip the rollout evaluation")
    p.add_argument("--models", default="", help="also save every model in this directory")
    p.add_argument("--scheduler", default="",
                   help="address of a running Dask scheduler (tcp://HOST:PORT); default: a "
                        "LocalCluster on this machine")
    p.add_argument("--workers", type=int, default=os.cpu_count() or 1,
                   help="LocalCluster worker processes (default: all cores)")
    p.add_argument("-o", "--output", required=True, help="CSV to write (.md summary beside it)")
    p.add_argument("-q", "--quiet", action="store_true", help="no progress output")
    args = p.parse_args(argv)
    if args.repeat < 1:
        p.error("--repeat: expected a positive integer")
    if not args.max_time > 0:
        p.error("--max-time: expected a positive number of seconds")
    if args.workers < 1:
        p.error("--workers: expected a positive integer")
    return args


def main(argv=None):
    args = parse_args(sys.argv[1:] if argv is None else argv)
    import sddt
    from dask.distributed import Client, LocalCluster, as_completed

    methods = [m for m in args.solvers.split(",") if m]
    unknown = [m for m in methods if m not in sddt.solvers()]
    if unknown:
        print(f"dask_bench: unknown solver(s) {', '.join(unknown)}: expected one of "
              f"{', '.join(sddt.solvers())}", file=sys.stderr)
        return 2
    if args.baselines:
        methods += ["base-system", "neural-ode"]
    try:
        shapes = sddt.bench_shapes(args.dataset, [s for s in args.shapes.split(",") if s])
    except sddt.InputError as e:
        print(f"dask_bench: {e}", file=sys.stderr)
        return 1
    if args.models:
        os.makedirs(args.models, exist_ok=True)
    settings = dict(max_time=args.max_time, contact=not args.no_contact,
                    models_dir=os.path.abspath(args.models) if args.models else "")
    tasks = make_tasks(shapes, methods, args.repeat, settings)

    start = time.monotonic()
    cluster = None
    if args.scheduler:
        client = Client(args.scheduler)
    else:
        cluster = LocalCluster(n_workers=args.workers, threads_per_worker=1, processes=True,
                               dashboard_address=None)
        client = Client(cluster)
    try:
        futures = client.map(run_task, tasks, pure=False)
        index = {f.key: i for i, f in enumerate(futures)}
        rows = [None] * len(tasks)
        for done, future in enumerate(as_completed(futures), 1):
            row = future.result()
            rows[index[future.key]] = row
            if not args.quiet:
                print(f"[{done}/{len(tasks)}] {row['shape']} {row['solver']} seed {row['seed']}: "
                      f"{row['status']} H {row['H']} {row['verdict']} ({row['time']} s)",
                      file=sys.stderr, flush=True)
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
    title = "sddt bench " + os.path.basename(os.path.normpath(args.dataset))
    sddt.bench_write(rows, args.output, title)
    if not args.quiet:
        print(f"dask_bench: {len(tasks)} runs in {time.monotonic() - start:.1f} s; wrote "
              f"{args.output} and {os.path.splitext(args.output)[0]}.md", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
