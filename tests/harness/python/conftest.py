"""Shared fixtures of the Python tests (run by CTest: tests/harness/python/CMakeLists.txt sets
PYTHONPATH to build/python and names the CLI, the build and the source folders)."""
import os
import subprocess

import pytest

import eqbench

CLI = os.environ.get("EQBENCH_CLI", "eqbench")
SOURCE_DIR = os.environ.get("EQBENCH_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", "..", ".."))
BUILD_DIR = os.environ.get("EQBENCH_BUILD_DIR", os.path.join(SOURCE_DIR, "build"))


def run_cli(*args, check=True):
    """eqbench's CLI with `args`; its completed process (stdout and stderr as text)."""
    result = subprocess.run([CLI, *map(str, args)], capture_output=True, text=True)
    if check and result.returncode != 0:
        raise AssertionError(f"eqbench {' '.join(map(str, args))} exited {result.returncode}: {result.stderr}")
    return result


@pytest.fixture(scope="session")
def tiny(tmp_path_factory):
    """Two generated units of 30,000 samples (three windows each)."""
    return eqbench.generate(tmp_path_factory.mktemp("data") / "tiny", units=2, samples_per_unit=30000, seed=3)


@pytest.fixture(scope="session")
def eight_units(tmp_path_factory):
    """Eight generated units of 30,000 samples: the preset's nominal and held-out units, small."""
    return eqbench.generate(tmp_path_factory.mktemp("data") / "eight", units=8, samples_per_unit=30000, seed=1)
