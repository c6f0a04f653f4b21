"""bench/dask_bench.py on a LocalCluster of two worker processes writes the rows `sddt bench`
writes, on a plain folder of outline files (no manifest)."""
import csv
import os
import shutil
import subprocess
import sys

from conftest import CLI, SOURCE_DIR, data, run_cli

SHAPES = ("pentagon", "big-egg", "water-drop", "potato")
# Wall times differ run to run; every other cell is the same computation.
TIMING = {"time", "eval_time"}


def read_rows(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def test_dask_bench_writes_the_rows_of_sddt_bench(tmp_path):
    folder = tmp_path / "outlines"
    folder.mkdir()
    for name in SHAPES:
        shutil.copy(data("silhouettes", name + ".csv"), folder / (name + ".csv"))
    run_cli("bench", str(folder), "--solvers", "default", "--jobs", "2", "--no-contact", "-q",
            "-o", str(tmp_path / "cli.csv"))
    env = dict(os.environ)
    result = subprocess.run(
        [sys.executable, os.path.join(SOURCE_DIR, "bench", "dask_bench.py"), str(folder),
         "--solvers", "default", "--workers", "2", "--no-contact", "-o", str(tmp_path / "dask.csv")],
        capture_output=True, text=True, env=env, timeout=600)
    assert result.returncode == 0, result.stderr
    assert "[4/4]" in result.stderr
    cli, dask = read_rows(tmp_path / "cli.csv"), read_rows(tmp_path / "dask.csv")
    assert [r["shape"] for r in cli] == sorted(SHAPES)  # names from the file names
    assert len(dask) == len(cli)
    for a, b in zip(cli, dask):
        assert a.keys() == b.keys()
        for column in a:
            if column not in TIMING:
                assert a[column] == b[column], (a["shape"], column, a[column], b[column])
        assert a["status"] in ("CONVERGENCE", "NO_CONVERGENCE") and a["verdict"] == "good"
    # The summary is written beside the CSV, as sddt bench does.
    assert (tmp_path / "dask.md").read_text().startswith("# sddt bench outlines")


def test_dask_bench_refuses_bad_input(tmp_path):
    script = os.path.join(SOURCE_DIR, "bench", "dask_bench.py")
    r = subprocess.run([sys.executable, script, str(tmp_path / "nowhere"), "-o",
                        str(tmp_path / "x.csv")], capture_output=True, text=True)
    assert r.returncode == 1 and "no such dataset directory" in r.stderr, r.stderr
    r = subprocess.run([sys.executable, script, str(tmp_path), "--solvers", "simplex", "-o",
                        str(tmp_path / "x.csv")], capture_output=True, text=True)
    assert r.returncode == 2 and "simplex" in r.stderr, r.stderr
    assert not (tmp_path / "x.csv").exists()
