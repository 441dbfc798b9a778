"""elbow: the elbow simulator's force tables, equilibrium engine and live FE from Python.

    import elbow
    table = elbow.Table.open("paper.h5")          # or elbow.Table.default()
    engine = elbow.Engine(table)
    r = engine.forward(0.8858, 0.29, 44.0)        # r.theta_deg, r.moment_Nmm, ...
    batch = engine.forward_batch(alpha_b, alpha_t, force_N)   # dict of NumPy arrays

Every result's attributes are the keys of the command line's JSON (``elbow solve ...
--json``); units are in the names (``theta_deg``, ``force_N``, ``moment_Nmm``). Bad input
raises ValueError (or TypeError for a wrong type), a failed or untrusted solve
elbow.NotConverged with the partial result. docs/python.md has the reference.
"""

from ._result import NotConverged, Result
from ._elbow import Engine, Table, muscle_force

__all__ = ["Engine", "NotConverged", "Result", "Table", "muscle_force"]
