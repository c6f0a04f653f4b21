"""sddt: orbitally stable robot policies from one closed sketch.

A closed curve sketched on a camera image becomes a dynamical system whose trajectories approach
the surface and then trace the sketched cycle forever, robust to pushes: an invertible network F
morphs the circular limit cycle of a known orbitally stable base system g into the sketch, and
the policy f(x) = J_F(F^-1(x)) g(F^-1(x)) is stable by construction.

    import sddt
    sketch = sddt.read_sketch("datasets/silhouettes/star.csv")
    report = sddt.validate(sketch)            # the dict of `sddt validate --json`
    model, summary = sddt.fit(sketch, seed=0)  # the GIL is released while it runs
    policy = sddt.Policy(model)
    v = policy.velocity(points)               # (N, 3) -> (N, 3)
    t, x = sddt.rollout(model, starts, duration=20.0, dt=0.05)

Errors are ValueErrors with the C++ message: sddt.InputError for bad input, naming the argument,
file or field; sddt.InadmissibleSketch (an InputError) with .report for a sketch that is not a
simple closed curve; sddt.Error (the base of both) for the rest. Arrays are float64 numpy arrays,
points as rows.
"""
from ._sddt import (  # noqa: F401  (the public API)
    Error,
    InadmissibleSketch,
    InputError,
    Model,
    Policy,
    PoorFitWarning,
    Sketch,
    bench_columns,
    bench_run,
    bench_shapes,
    bench_write,
    extract,
    fit,
    get_threads,
    project,
    read_sketch,
    rollout,
    set_threads,
    solvers,
    validate,
)

__version__ = "@PROJECT_VERSION@"

__all__ = [
    "Error", "InadmissibleSketch", "InputError", "Model", "Policy", "PoorFitWarning", "Sketch",
    "bench_columns", "bench_run", "bench_shapes", "bench_write", "extract", "fit", "get_threads",
    "project", "read_sketch", "rollout", "set_threads", "solvers", "validate",
]
