#!/usr/bin/python3
"""Fit a bundled silhouette from Python, plot the learned cycle and its vector field, and roll the
policy out from a few starts off the surface.

    PYTHONPATH=build/python /usr/bin/python3 examples/fit_and_plot.py            # the star
    PYTHONPATH=build/python /usr/bin/python3 examples/fit_and_plot.py datasets/silhouettes/whale.csv -o whale.png

(After `cmake --install`, no PYTHONPATH is needed.) Writes a PNG with three panels: the sketch and
the learned cycle, the policy's field on the surface with rollouts, and a rollout's height over
the surface against time.
"""
import argparse
import os
import sys

import matplotlib

matplotlib.use("Agg")  # a file, no window
import matplotlib.pyplot as plt
import numpy as np

import sddt

HERE = os.path.dirname(os.path.abspath(__file__))


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("sketch", nargs="?",
                   default=os.path.join(HERE, "..", "datasets", "silhouettes", "star.csv"))
    p.add_argument("-o", "--output", default="fit_and_plot.png")
    p.add_argument("--seed", type=int, default=0)
    args = p.parse_args()

    sketch = sddt.read_sketch(args.sketch)
    report = sddt.validate(sketch)
    if not report["admissible"]:
        sys.exit(f"{args.sketch}: not admissible: {'; '.join(report['errors'])}")

    def progress(row):
        if row["iteration"] % 200 == 0:
            print(f"  iter {row['iteration']:5d}  {row['stage']:<22s}  {row['time']:6.2f} s",
                  file=sys.stderr)

    model, summary = sddt.fit(sketch, seed=args.seed, progress=progress)
    print(f"H = {summary['hausdorff_normalised']:.4f} of the diagonal, verdict "
          f"{summary['verdict']}, {summary['total_time_in_seconds']:.1f} s")
    floquet = model.floquet()
    print("Floquet multipliers", np.round(floquet["numerical"], 6), "consistent:",
          floquet["consistent"])

    cycle = model.cycle(1000)
    policy = sddt.Policy(model)
    lo, hi = sketch.points.min(axis=0), sketch.points.max(axis=0)
    pad = 0.25 * (hi - lo)
    gx, gz = np.meshgrid(np.linspace(lo[0] - pad[0], hi[0] + pad[0], 40),
                         np.linspace(lo[1] - pad[1], hi[1] + pad[1], 40))
    grid = np.c_[gx.ravel(), np.zeros(gx.size), gz.ravel()]
    v = policy.velocity(grid)  # one call for the whole grid

    # Starts above the surface (y > 0) around the sketch; the exact flow needs no step size.
    size = np.linalg.norm(hi - lo)
    angles = np.linspace(0, 2 * np.pi, 6, endpoint=False)
    centre = sketch.points.mean(axis=0)
    starts = np.c_[centre[0] + 0.8 * size * np.cos(angles), np.full(6, 0.3 * size),
                   centre[1] + 0.8 * size * np.sin(angles)]
    t, x = sddt.rollout(model, starts, duration=3 * model.period, dt=model.period / 200)

    fig, axes = plt.subplots(1, 3, figsize=(15, 5))
    a = axes[0]
    a.plot(*sketch.points.T, color="tab:green", lw=3, alpha=0.5, label="sketch")
    a.plot(*cycle.T, color="tab:red", lw=1.2, label="learned cycle")
    a.set_title(f"H = {summary['hausdorff_normalised']:.4f} of the diagonal")
    a.legend()
    a = axes[1]
    a.streamplot(gx, gz, v[:, 0].reshape(gx.shape), v[:, 2].reshape(gx.shape), color="0.6",
                 density=1.2, linewidth=0.6)
    a.plot(*cycle.T, color="tab:red", lw=1.5)
    for k in range(len(starts)):
        a.plot(x[k, :, 0], x[k, :, 2], lw=1)
    a.set_title("policy on the surface, rollouts")
    a = axes[2]
    for k in range(len(starts)):
        a.plot(t, x[k, :, 1], lw=1)
    a.set_xlabel("t")
    a.set_title("height above the surface")
    for a in axes[:2]:
        a.set_aspect("equal")
    fig.tight_layout()
    fig.savefig(args.output, dpi=110)
    print("wrote", args.output)


if __name__ == "__main__":
    main()
