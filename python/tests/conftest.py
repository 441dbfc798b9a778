"""Fixtures of the elbow package's tests: the CLI binary, the paper's tables imported by it,
and the coarse test model. CTest sets the paths (python/tests/CMakeLists.txt)."""

import json
import os
import subprocess

import pytest

ELBOW_BIN = os.environ["ELBOW_BIN"]
SOURCE_DIR = os.environ["ELBOW_SOURCE_DIR"]
PAPER_CSV = os.path.join(SOURCE_DIR, "tests", "data", "paper_force_tables.csv")
TABLE5_CSV = os.path.join(SOURCE_DIR, "data", "table5_series.csv")


def run_cli(*args):
    """Runs build/apps/elbow; returns (exit code, stdout, stderr)."""
    p = subprocess.run([ELBOW_BIN, *map(str, args)], capture_output=True, text=True, timeout=300)
    return p.returncode, p.stdout, p.stderr


def cli_json(*args):
    code, out, err = run_cli(*args, "--json")
    assert code == 0, err
    return json.loads(out)


def cli_json_lines(*args):
    code, out, err = run_cli(*args, "--json")
    assert code == 0, err
    return [json.loads(line) for line in out.splitlines() if line.strip()]


def without(d, *keys):
    """The dict without keys that differ from run to run (wall times), recursively."""
    if isinstance(d, dict):
        return {k: without(v, *keys) for k, v in d.items() if k not in keys}
    if isinstance(d, list):
        return [without(v, *keys) for v in d]
    return d


@pytest.fixture(scope="session")
def paper_table_path(tmp_path_factory):
    path = tmp_path_factory.mktemp("tables") / "paper.h5"
    code, _, err = run_cli("import-table", "--csv", PAPER_CSV, "--out", path)
    assert code == 0, err
    return str(path)


@pytest.fixture(scope="session")
def coarse_model_path(tmp_path_factory):
    path = tmp_path_factory.mktemp("model") / "coarse.toml"
    subprocess.run([os.environ["ELBOW_WRITE_COARSE_MODEL"], str(path)], check=True, timeout=60)
    return str(path)
