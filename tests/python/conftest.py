"""Shared fixtures of the Python tests: the sddt program, the source tree, a fitted model."""
import os
import subprocess

import pytest

SOURCE_DIR = os.environ.get("SDDT_SOURCE_DIR",
                            os.path.dirname(os.path.dirname(os.path.dirname(__file__))))
CLI = os.environ.get("SDDT_CLI", os.path.join(SOURCE_DIR, "build", "sddt"))


def data(*parts):
    return os.path.join(SOURCE_DIR, "datasets", *parts)


def run_cli(*args, check=True):
    result = subprocess.run([CLI, *args], capture_output=True, text=True)
    if check and result.returncode != 0:
        raise AssertionError(f"sddt {' '.join(args)} exited {result.returncode}:\n{result.stderr}")
    return result


@pytest.fixture(scope="session")
def pentagon_cli_model(tmp_path_factory):
    """The CLI's fit of the pentagon, seed 3 (a few seconds)."""
    path = tmp_path_factory.mktemp("cli") / "pentagon.json"
    run_cli("fit", data("silhouettes", "pentagon.csv"), "--seed", "3", "-q", "-o", str(path))
    return path
