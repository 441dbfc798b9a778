"""Engine.forward_batch: per query the same answer as forward(), broadcasting, bad input, and
the GIL released while it solves."""

import threading

import numpy as np
import pytest

import elbow


@pytest.fixture(scope="module")
def engine(paper_table_path):
    return elbow.Engine(elbow.Table.open(paper_table_path))


def queries(n):
    # The spread of the C++ batch benchmark (tests/bench/bench_equilibrium.cpp).
    i = np.arange(n)
    return 0.05 + 0.9 * (i % 37) / 36.0, 0.1 + 0.8 * (i % 11) / 10.0, 10.0 + (i % 7) * 8.0


def flat(batch, i):
    """Query i of a batch as the dict forward() gives (NumPy scalars as Python values)."""
    nested = ("lever_arms_mm", "muscle_moments_Nmm")
    row = {k: v.flat[i].item() for k, v in batch.items() if k not in nested}
    for key in nested:
        row[key] = {k: v.flat[i].item() for k, v in batch[key].items()}
    return row


def test_each_query_is_forward(engine):
    ab, at, f = queries(60)
    for method in ("newton", "secant"):
        batch = engine.forward_batch(ab, at, f, method=method)
        for i in range(len(ab)):
            one = engine.forward(ab[i], at[i], f[i], method=method).to_dict()
            row = flat(batch, i)
            assert row.keys() == one.keys()
            del row["wall_s"], one["wall_s"]
            assert row == one, i


def test_continuum_moment_batch_equals_single_queries(engine):
    # The paper's tables hold no hinge moments: continuum mode is bad input there.
    with pytest.raises(ValueError):
        engine.forward_batch(0.8858, 0.29, 44.0, moment="continuum")
    default = elbow.Engine(elbow.Table.default(), live_fallback=False)
    ab, at, f = np.array([0.8858, 0.65]), np.array([0.29, 0.29]), np.array([44.0, 44.0])
    batch = default.forward_batch(ab, at, f, moment="continuum", allow_untrusted=True)
    assert list(batch["moment"]) == ["continuum", "continuum"]
    for i in range(len(ab)):
        one = default.forward(ab[i], at[i], f[i], moment="continuum", allow_untrusted=True).to_dict()
        row = flat(batch, i)
        del row["wall_s"], one["wall_s"]
        assert row == one, i
        assert one["moment"] == "continuum"
        lever = default.forward(ab[i], at[i], f[i], allow_untrusted=True)
        assert lever.moment == "lever-arm" and lever.theta_deg != one["theta_deg"]


def test_broadcasting(engine):
    ab = np.linspace(0.2, 1.0, 5)[:, None]
    at = np.array([0.1, 0.29, 0.5])[None, :]
    batch = engine.forward_batch(ab, at, 44.0)
    for k, v in batch.items():
        if k not in ("lever_arms_mm", "muscle_moments_Nmm"):
            assert v.shape == (5, 3), k
    assert batch["lever_arms_mm"]["force"].shape == (5, 3)
    assert batch["muscle_moments_Nmm"]["triceps"].shape == (5, 3)
    assert batch["theta_deg"][4, 1] == engine.forward(1.0, 0.29, 44.0).theta_deg
    np.testing.assert_array_equal(batch["alpha_t"], np.broadcast_to(at, (5, 3)))
    scalar = engine.forward_batch(0.8858, 0.29, 44)
    assert scalar["theta_deg"].shape == () and scalar["source"] == "table"
    assert scalar["iterations"].dtype == np.int32 and scalar["converged"].dtype == np.bool_
    listed = engine.forward_batch([0.8858, 0.5], 0.29, [44, 44])  # lists and integer arrays are real numbers
    assert listed["theta_deg"][0] == scalar["theta_deg"]
    strided = np.repeat(np.array([0.8858, 0.5]), 2)[::2]  # a non-contiguous view
    np.testing.assert_array_equal(engine.forward_batch(strided, 0.29, 44.0)["theta_deg"], listed["theta_deg"])
    empty = engine.forward_batch(np.zeros(0), 0.29, 44.0)
    assert empty["theta_deg"].shape == (0,) and empty["source"].shape == (0,)


def test_bad_shapes_dtypes_and_values(engine):
    with pytest.raises(ValueError, match="do not broadcast"):
        engine.forward_batch(np.zeros(3), np.zeros(4), 44.0)
    with pytest.raises(TypeError, match="dtype"):
        engine.forward_batch(np.array(["0.5"]), 0.29, 44.0)
    with pytest.raises(TypeError, match="dtype"):
        engine.forward_batch(np.array([0.5], dtype=complex), 0.29, 44.0)
    with pytest.raises(TypeError, match="dtype"):
        engine.forward_batch(np.array([None, 0.5]), 0.29, 44.0)
    with pytest.raises(ValueError, match="2 of 4 forward_batch queries had bad input.*index 1"):
        engine.forward_batch([0.5, np.nan, 0.5, 1.5], 0.29, 44.0)
    with pytest.raises(ValueError, match="history"):
        engine.forward_batch(0.5, 0.29, 44.0, history=True)
    with pytest.raises(TypeError):
        engine.forward_batch(0.5, 0.29, 44.0, bogus=True)


def test_failed_queries_raise_with_the_arrays(engine):
    with pytest.raises(elbow.NotConverged, match="1 of 3") as e:
        engine.forward_batch([0.8858, 0.8858, 0.8858], 0.29, [44.0, 1e5, 30.0])
    out = e.value.result
    assert list(out["converged"]) == [True, False, True]
    assert out["theta_deg"][0] == engine.forward(0.8858, 0.29, 44.0).theta_deg


def test_two_threads_run_batches_in_parallel(engine):
    big = queries(400_000)
    small = queries(2_000)
    expected_small = engine.forward_batch(*small)["theta_deg"]
    out = {}

    def long_batch():
        out["big"] = engine.forward_batch(*big)

    t = threading.Thread(target=long_batch)
    t.start()
    # If the long batch held the GIL, this thread could not run Python until it had finished.
    threading.Event().wait(0.05)
    second = engine.forward_batch(*small)
    big_still_running = t.is_alive()
    t.join()
    assert big_still_running, "the second batch had to wait for the first: the GIL was not released"
    np.testing.assert_array_equal(second["theta_deg"], expected_small)
    np.testing.assert_array_equal(out["big"]["theta_deg"][: len(expected_small)], expected_small)
