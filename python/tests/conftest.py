"""Shared fixtures of the kdes Python tests (run by ctest: python_bindings).

Paths come from the environment ctest sets (KDES_SOURCE_DIR, KDES_BINARY_DIR,
KDES_SHARED_DIR, KDES_PY_REFERENCE); a missing tool or data set is a failure, not a skip.
"""
import json
import os
import pathlib
import subprocess

import pytest


def _env(name):
    value = os.environ.get(name)
    assert value, f"{name} is not set (run the tests through ctest -R python_bindings)"
    return pathlib.Path(value)


SOURCE = _env("KDES_SOURCE_DIR")
BINARY = _env("KDES_BINARY_DIR")
SHARED = _env("KDES_SHARED_DIR")
SYNTHETIC = SOURCE / "data" / "synthetic"


def app(name):
    path = BINARY / "apps" / name
    assert path.exists(), f"app not built: {path}"
    return str(path)


def run(*args):
    r = subprocess.run([str(a) for a in args], capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, f"{args} failed ({r.returncode}):\n{r.stdout}\n{r.stderr}"
    return r.stdout


@pytest.fixture(scope="session")
def trained(tmp_path_factory):
    """A store (depth-gradient, size; box_1 and mug_2 of data/synthetic), its model, and
    kdes_train --json's metrics of instance-lso, made by the command-line tools."""
    out = tmp_path_factory.mktemp("feats")
    config = out / "config.json"
    config.write_text(json.dumps({"codebook": {"words": 16, "max_frames": 12}}))
    run(app("kdes_extract"), SYNTHETIC, "-o", out, "--descriptors", "depth-gradient,size", "--config", config,
        "--instance", "box_1,mug_2", "--subsample", "2", "--threads", "2")
    run(app("kdes_train"), out, "--save-model", out / "model.h5")
    run(app("kdes_train"), out, "--protocol", "instance-lso", "--json", out / "metrics.json")
    return out
