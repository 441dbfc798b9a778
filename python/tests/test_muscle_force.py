"""elbow.muscle_force on the coarse test model: the CLI's JSON, the fibre stretch field, and
bad input."""

import math
import tomllib

import numpy as np
import pytest

import elbow
from conftest import cli_json, without


def n_elements(model_path, muscle):
    with open(model_path, "rb") as f:
        return math.prod(tomllib.load(f)[muscle]["geometry"]["cells"])


@pytest.mark.parametrize("contact", [True, False])
def test_biceps_state_is_the_cli_answer(coarse_model_path, contact):
    r = elbow.muscle_force("biceps", 70.0, 0.5, contact=contact, model=coarse_model_path)
    args = ["muscle-force", "--muscle", "biceps", "--theta", 70, "--alpha", 0.5, "--model", coarse_model_path]
    cli = cli_json(*args, *([] if contact else ["--no-contact"]))
    d = r.to_dict()
    stretch = d.pop("fibre_stretch")
    assert without(d, "wall_s") == without(cli, "wall_s")
    assert r.converged and r.contact == contact and r.force_N > 0.0
    assert stretch.shape == (n_elements(coarse_model_path, "biceps"), 27) and stretch.dtype == np.float32
    assert np.all(np.isfinite(stretch)) and np.all(stretch > 0.0)
    # The field's plain mean lies within its extremes, as the volume-weighted mean must.
    assert stretch.min() <= r.mean_fibre_stretch_all_points <= stretch.max()
    if not contact:
        assert r.contact_force_N == 0.0


def test_bad_input(coarse_model_path, tmp_path):
    for call in (lambda: elbow.muscle_force("biceps", 5.0, 0.5, model=coarse_model_path),
                 lambda: elbow.muscle_force("biceps", 70.0, float("nan"), model=coarse_model_path),
                 lambda: elbow.muscle_force("biceps", 70.0, 1.5, model=coarse_model_path),
                 lambda: elbow.muscle_force("deltoid", 70.0, 0.5, model=coarse_model_path),
                 lambda: elbow.muscle_force("biceps", 70.0, 0.5, model=tmp_path / "missing.toml")):
        with pytest.raises(ValueError):
            call()
    with pytest.raises(TypeError):
        elbow.muscle_force("biceps", "70", 0.5)
