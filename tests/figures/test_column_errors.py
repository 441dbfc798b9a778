"""docs/model.md §8 column errors against a case computed by hand."""
import math

import numpy as np
import pytest

import figures


def paper_case():
    theta = np.array([10.0, 20.0, 30.0])
    alpha = np.array([0.0, 0.5, 1.0])
    force = np.array([[10.0, 50.0, 100.0], [20.0, 100.0, 200.0], [40.0, 200.0, 400.0]])
    return theta, alpha, force


def test_offsets_give_the_hand_computed_errors():
    theta, alpha, paper = paper_case()
    model = paper + np.array([[2.0, 3.0, 0.0], [-2.0, 3.0, 0.0], [2.0, 3.0, 6.0]])
    e = figures.column_errors(theta, alpha, model, theta, alpha, paper)
    # alpha 0: RMS(2, -2, 2) = 2 over max 40; alpha 0.5: 3 / 200; alpha 1: sqrt(36 / 3) / 400.
    assert e["columns"][0.0] == pytest.approx(2 / 40)
    assert e["columns"][0.5] == pytest.approx(3 / 200)
    assert e["columns"][1.0] == pytest.approx(math.sqrt(12) / 400)
    assert e["passive"] == pytest.approx(2 / 40)
    assert e["mean_ge_0.5"] == pytest.approx((3 / 200 + math.sqrt(12) / 400) / 2)
    # active column: differences (-2, 2, 4), RMS sqrt(8), over the paper's active maximum 360.
    assert e["active"] == pytest.approx(math.sqrt(8) / 360)


def test_coarser_model_is_interpolated_and_nearby_alpha_matched():
    theta, _, paper = paper_case()
    paper_alpha = np.array([0.0, 0.198, 1.0])  # the paper's triceps axis has 0.198 for 0.2
    model_theta = np.array([10.0, 30.0])
    model_alpha = np.array([0.0, 0.2, 1.0])
    model = np.array([[10.0, 50.0, 100.0], [40.0, 200.0, 400.0]])
    e = figures.column_errors(model_theta, model_alpha, model, theta, paper_alpha, paper)
    # at 20 deg the model interpolates to 25, 125, 250 against 20, 100, 200.
    assert e["columns"][0.0] == pytest.approx(math.sqrt(25 / 3) / 40)
    assert e["columns"][0.198] == pytest.approx(math.sqrt(625 / 3) / 200)
    assert e["columns"][1.0] == pytest.approx(math.sqrt(2500 / 3) / 400)


def test_unconverged_model_nodes_are_not_data():
    theta, alpha, paper = paper_case()
    model = paper.copy()
    model[1, 0] = np.nan  # interpolated over instead: 25 against 20
    e = figures.column_errors(theta, alpha, model, theta, alpha, paper)
    assert e["columns"][0.0] == pytest.approx(math.sqrt(25 / 3) / 40)
    assert e["columns"][1.0] == pytest.approx(0.0)


def test_missing_column_is_none():
    theta, alpha, paper = paper_case()
    e = figures.column_errors(theta, np.array([0.0, 0.5]), paper[:, :2], theta, alpha, paper)
    assert e["columns"][1.0] is None
    assert e["active"] is None
