"""Public answers as data. A lab's public scenarios never compute a graded function's answer:
they compare the student's values with answers recorded at release time, so the students'
bundle holds the cases and their answers but no code that could produce them.

    assignments/LAB/oracle.py      grader-side, never shipped: the formulas, and
                                   expected() -> {name: JSON-ready data} (the public cases, their
                                   answers and the values of the wrong variants the hints name)
    assignments/LAB/expected.json  what expected() returned, written by `robograde release LAB`
                                   and shipped in the bundle beside scenarios.py

    from autograder.lab.recorded import expected
    for case in expected(__file__)["numerical_gradient"]:      # in scenarios.py
        ...

Hidden scenarios (hidden.py) import oracle.py directly and compute answers for their own cases.
"""
import json
import math
from functools import lru_cache
from pathlib import Path

import numpy as np

EXPECTED_FILE = "expected.json"
ORACLE_MODULE = "oracle"
SIGNIFICANT_DIGITS = 12   # what a stale expected.json differs in; numpy builds differ in the last bits
# Modules of a lab folder that only the grader runs: `release --bundle` refuses to pack them,
# and refuses public scenarios that import them.
GRADER_ONLY_MODULES = ("hidden", ORACLE_MODULE)


class ExpectedMissing(RuntimeError):
    """A public scenario asked for recorded answers that are not there."""


def expected_text(data):
    """The committed form: sorted keys, one level per line, floats as repr (exact round trip)."""
    return json.dumps(data, indent=1, sort_keys=True, allow_nan=False) + "\n"


@lru_cache(maxsize=None)
def _load(path):
    try:
        return json.loads(Path(path).read_text())
    except FileNotFoundError:
        lab = Path(path).parent.name
        raise ExpectedMissing(f"{path} is missing: run `robograde release {lab}`") from None


def expected(scenarios_file):
    """The recorded answers beside a lab's scenarios.py (pass its __file__)."""
    return _load(str(Path(scenarios_file).resolve().parent / EXPECTED_FILE))


def json_ready(value):
    """Arrays and tuples as lists, numpy scalars as Python numbers, dict keys as text: what
    expected() may return, in the form expected.json holds.

    >>> json_ready({"q": np.array([1.0, 2.0]), "n": np.int64(3), "pair": (True, np.bool_(False))})
    {'q': [1.0, 2.0], 'n': 3, 'pair': [True, False]}
    """
    if isinstance(value, dict):
        return {str(k): json_ready(v) for k, v in value.items()}
    if isinstance(value, (list, tuple, np.ndarray)):
        return [json_ready(v) for v in value]
    if isinstance(value, np.generic):
        return value.item()
    return value


def compute_expected(lab):
    """oracle.expected() of the lab, JSON-ready, or None for a lab without oracle.py."""
    if not (lab.folder / f"{ORACLE_MODULE}.py").is_file():
        return None
    return json_ready(lab.import_module(ORACLE_MODULE).expected())


def same_recorded(recorded, computed, digits=SIGNIFICANT_DIGITS):
    """Whether two JSON-ready values are the same answers: equal structure, keys, strings, bools
    and ints, and floats equal to `digits` significant digits (relative 10**-digits; within
    10**-digits of each other near zero), so that another numpy build's last bits do not count.

    >>> same_recorded({"g": [-0.052607000000000015]}, {"g": [-0.05260699999999996]})
    True
    >>> same_recorded({"g": [-0.052607]}, {"g": [-0.0526071]}), same_recorded([1, 2], [1, 2, 3])
    (False, False)
    """
    if isinstance(recorded, float) or isinstance(computed, float):
        numbers = all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in (recorded, computed))
        return numbers and math.isclose(recorded, computed, rel_tol=10.0 ** -digits, abs_tol=10.0 ** -digits)
    if type(recorded) is not type(computed):
        return False
    if isinstance(recorded, dict):
        return recorded.keys() == computed.keys() and all(
            same_recorded(recorded[k], computed[k], digits) for k in recorded)
    if isinstance(recorded, list):
        return len(recorded) == len(computed) and all(
            same_recorded(a, b, digits) for a, b in zip(recorded, computed))
    return recorded == computed


def stale_expected(lab):
    """[path] when expected.json's answers differ from what oracle.py computes now (same_recorded:
    to SIGNIFICANT_DIGITS), else []."""
    data = compute_expected(lab)
    path = lab.folder / EXPECTED_FILE
    if data is None:
        return []
    if not path.is_file() or not same_recorded(json.loads(path.read_text()), data):
        return [str(path)]
    return []


def write_expected(lab):
    """Write expected.json from oracle.py; returns its path, or None for a lab without one."""
    data = compute_expected(lab)
    if data is None:
        return None
    path = lab.folder / EXPECTED_FILE
    path.write_text(expected_text(data))
    _load.cache_clear()
    return path
