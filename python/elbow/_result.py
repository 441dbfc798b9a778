"""Result objects and the not-converged exception of the elbow module.

A Result holds one answer under exactly the keys of the command line's JSON
(``elbow solve ... --json``, ``elbow muscle-force --json``), readable as attributes.
"""

import copy


class Result:
    """One answer: its attributes are exactly the keys of the CLI's JSON.

    Nested JSON objects (``lever_arms_mm``, ``prediction``) stay dicts, arrays
    (``history``, ``roots``) lists of dicts. ``to_dict()`` gives an independent copy.
    """

    __slots__ = ("_fields",)

    def __init__(self, fields):
        object.__setattr__(self, "_fields", dict(fields))

    def __getattr__(self, key):
        if key == "_fields":
            raise AttributeError(key)
        try:
            return self._fields[key]
        except KeyError:
            raise AttributeError(f"this result has no key {key!r}; its keys: {', '.join(self._fields)}") from None

    def __setattr__(self, key, value):
        raise AttributeError("a Result is read-only; use to_dict() for a mutable copy")

    def __dir__(self):
        return list(self._fields)

    def __eq__(self, other):
        return isinstance(other, Result) and _equal(self._fields, other._fields)

    __hash__ = None

    def keys(self):
        """The JSON keys, in the CLI's order."""
        return list(self._fields)

    def to_dict(self):
        """A deep copy of the answer as a dict, with the CLI's JSON keys."""
        return copy.deepcopy(self._fields)

    def __repr__(self):
        shown = ", ".join(f"{k}={_short(v)}" for k, v in self._fields.items())
        return f"Result({shown})"


class NotConverged(RuntimeError):
    """A solve that did not converge, or an answer that rests on untrusted data.

    ``result`` carries the partial answer (a Result; for ``Engine.series`` the list
    of the steps solved, the failed one last; for ``Engine.forward_batch`` the
    dict of arrays, failed queries marked ``converged == False``), or None when the
    solve produced none.
    """

    def __init__(self, message, result=None):
        super().__init__(message)
        self.result = result


def _equal(a, b):
    if hasattr(a, "shape") or hasattr(b, "shape"):
        import numpy

        return numpy.array_equal(a, b)
    if isinstance(a, dict) and isinstance(b, dict):
        return a.keys() == b.keys() and all(_equal(a[k], b[k]) for k in a)
    if isinstance(a, list) and isinstance(b, list):
        return len(a) == len(b) and all(_equal(x, y) for x, y in zip(a, b))
    return a == b


def _short(value):
    if hasattr(value, "shape"):
        return f"<array {value.shape} {value.dtype}>"
    if isinstance(value, list):
        return f"[{len(value)} rows]"
    return repr(value)
