"""elbow.Engine: the paper's scenarios on the paper's tables give the CLI's JSON, key for key;
the exception mapping of bad input, failed and untrusted solves."""

import csv

import numpy as np
import pytest

import elbow
from conftest import TABLE5_CSV, cli_json, cli_json_lines, run_cli, without

REF = dict(theta_deg=70.0, alpha_b=0.8858, alpha_t=0.29)  # docs/model.md §8, the paper's reference state


@pytest.fixture(scope="module")
def engine(paper_table_path):
    return elbow.Engine(elbow.Table.open(paper_table_path))


@pytest.fixture(scope="module")
def ref_force(engine):
    return engine.state(**REF).force_N


def same(result, cli):
    """Equal to the CLI's JSON in every key and value but the wall time."""
    assert isinstance(result, elbow.Result)
    assert without(result.to_dict(), "wall_s") == without(cli, "wall_s")
    assert sorted(dir(result)) == sorted(cli)


def test_reference_state(engine, paper_table_path):
    r = engine.state(**REF, history=True)
    same(r, cli_json("solve", "state", "--table", paper_table_path, "--theta", 70, "--alpha-b", 0.8858,
                     "--alpha-t", 0.29, "--history"))
    assert r.scenario == "state" and r.converged and r.trusted and r.source == "table"


@pytest.mark.parametrize("muscle, other, alpha1", [("triceps", 0.8858, 0.20), ("biceps", 0.29, 0.56)])  # Tables 2, 3
def test_inverse_tables_2_and_3(engine, paper_table_path, ref_force, muscle, other, alpha1):
    r = engine.inverse(muscle, 70.0, ref_force, other, method="secant", alpha1=alpha1, history=True)
    other_flag = "--alpha-b" if muscle == "triceps" else "--alpha-t"
    same(r, cli_json("solve", "inverse", "--table", paper_table_path, "--muscle", muscle, "--theta", 70,
                     other_flag, other, "--force", repr(ref_force), "--alpha1", alpha1, "--method", "secant",
                     "--history"))
    assert r.muscle == muscle and len(r.history) == r.iterations


def test_forward_table_4(engine, paper_table_path, ref_force):
    r = engine.forward(0.8858, 0.29, ref_force, method="secant", theta0=60, theta1=61, history=True)
    same(r, cli_json("solve", "forward", "--table", paper_table_path, "--alpha-b", 0.8858, "--alpha-t", 0.29,
                     "--force", repr(ref_force), "--method", "secant", "--theta0", 60, "--theta1", 61, "--history"))


@pytest.mark.parametrize("method", ["newton", "secant", "brent", "praxis", "interp"])
def test_forward_each_method(engine, paper_table_path, method):
    r = engine.forward(0.8858, 0.29, 44.0, method=method, history=True)
    same(r, cli_json("solve", "forward", "--table", paper_table_path, "--alpha-b", 0.8858, "--alpha-t", 0.29,
                     "--force", 44, "--method", method, "--history"))
    assert abs(r.moment_Nmm) <= 1e-5


def table5_rows():
    with open(TABLE5_CSV) as f:
        return [{k: float(v) for k, v in row.items()} for row in csv.DictReader(f)]


def test_series_table_5(engine, paper_table_path):
    rows = table5_rows()
    results = engine.series(rows, method="secant", history=True)
    cli = cli_json_lines("solve", "series", "--table", paper_table_path, "--input", TABLE5_CSV, "--method", "secant",
                         "--history")
    assert len(results) == len(cli) == len(rows)
    for r, c in zip(results, cli):
        same(r, c)
    # The same steps as a [n, 4] array (t, alpha_b, alpha_t, force_N) and as tuples.
    array = np.array([[r["t"], r["alpha_b"], r["alpha_t"], r["force_N"]] for r in rows])
    assert engine.series(array, method="secant", history=True)[2].theta_deg == results[2].theta_deg
    assert engine.series([tuple(a) for a in array], method="secant")[1].theta_deg == results[1].theta_deg


def test_result_is_the_json_keys_read_only(engine):
    r = engine.forward(0.8858, 0.29, 44.0)
    d = r.to_dict()
    assert list(d) == r.keys() and r.theta_deg == d["theta_deg"] and r.lever_arms_mm == d["lever_arms_mm"]
    d["lever_arms_mm"]["biceps"] = 0.0  # a copy: the result keeps its value
    assert r.lever_arms_mm["biceps"] != 0.0
    with pytest.raises(AttributeError):
        r.theta_deg = 1.0
    with pytest.raises(AttributeError, match="no key"):
        r.alpha  # a forward answer has no inverse key


def test_bad_input_is_value_error_as_the_cli_exits_2(engine, paper_table_path):
    code, _, err = run_cli("solve", "forward", "--table", paper_table_path, "--alpha-b", "nan", "--alpha-t", 0.29,
                           "--force", 44)
    assert code == 2
    with pytest.raises(ValueError) as e:
        engine.forward(float("nan"), 0.29, 44.0)
    assert str(e.value) in err
    for call in (lambda: engine.forward(1.5, 0.29, 44.0),
                 lambda: engine.forward(0.5, 0.29, 44.0, method="bogus"),
                 lambda: engine.forward(0.5, 0.29, 44.0, tol=-1.0),
                 lambda: engine.forward(0.5, 0.29, 44.0, theta0=float("inf")),
                 lambda: engine.inverse("deltoid", 70.0, 22.0, 0.5),
                 lambda: engine.state(5.0, 0.5, 0.5),
                 lambda: engine.series([{"t": 1, "alpha_b": 0.5, "alpha_t": 0.3}]),
                 lambda: engine.series([(1, 1.5, 0.3, 44)]),
                 lambda: elbow.Engine(engine.table, beyond_grid=True),
                 lambda: elbow.Engine(engine.table, live=True, live_fallback=False)):
        with pytest.raises(ValueError):
            call()


def test_wrong_types_are_type_error(engine):
    for call in (lambda: engine.forward("half", 0.29, 44.0),
                 lambda: engine.forward(np.zeros(3), 0.29, 44.0),
                 lambda: engine.forward(0.5, 0.29, 44.0, method=2),
                 lambda: engine.forward(0.5, 0.29, 44.0, no_such_option=1),
                 lambda: engine.series(["t,alpha_b"]),
                 lambda: elbow.Engine("paper.h5")):
        with pytest.raises(TypeError):
            call()


def test_not_converged_carries_the_partial_result(engine, paper_table_path):
    code, _, err = run_cli("solve", "forward", "--table", paper_table_path, "--alpha-b", 0.8858, "--alpha-t", 0.29,
                           "--force", 44, "--max-iterations", 1)
    assert code == 3
    with pytest.raises(elbow.NotConverged) as e:
        engine.forward(0.8858, 0.29, 44.0, max_iterations=1)
    assert str(e.value) in err
    assert isinstance(e.value, RuntimeError)
    r = e.value.result
    assert isinstance(r, elbow.Result) and not r.converged and r.iterations == 1


def test_series_stops_at_the_failed_step(engine):
    rows = table5_rows()
    rows[1]["force_N"] = 1e5  # no equilibrium in the table's range
    with pytest.raises(elbow.NotConverged, match="t = 2") as e:
        engine.series(rows)
    partial = e.value.result
    assert len(partial) == 2 and partial[0].converged and not partial[1].converged


def test_untrusted_answer(paper_table_path, tmp_path):
    other = tmp_path / "other_model.csv"  # not the table's model: every answer untrusted, no live model
    other.write_text("muscle,alpha,theta_deg,force_N\n")
    untrusted = elbow.Engine(elbow.Table.open(paper_table_path), model=other)
    assert untrusted.model_path == str(other)
    code, _, _ = run_cli("solve", "forward", "--table", paper_table_path, "--model", other, "--alpha-b", 0.8858,
                         "--alpha-t", 0.29, "--force", 44)
    assert code == 3
    with pytest.raises(elbow.NotConverged, match="untrusted") as e:
        untrusted.forward(0.8858, 0.29, 44.0)
    assert e.value.result.converged and not e.value.result.trusted
    r = untrusted.forward(0.8858, 0.29, 44.0, allow_untrusted=True)
    same(r, cli_json("solve", "forward", "--table", paper_table_path, "--model", other, "--alpha-b", 0.8858,
                     "--alpha-t", 0.29, "--force", 44, "--allow-untrusted"))
    assert not r.trusted
