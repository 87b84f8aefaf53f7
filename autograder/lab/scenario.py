"""The scenario interface: everything a lab's scenarios.py needs, and nothing more.

A scenario is a function of one argument, decorated with its points:

    from autograder.lab.scenario import scenario, Tally

    @scenario(points=10)
    def forward_kinematics_matches_pybullet(ctx):
        '''Forward kinematics agrees with pybullet's link pose.'''   # the title
        tally = Tally()
        for q in ...:
            with tally.case(f"q={q}") as case:
                p = expect_vector(ctx.student.forward_kinematics(q, lengths), 2, "forward_kinematics")
                case.check(error < 1e-6, f"off by {error:.2g} m")
        return tally.verdict("poses match pybullet within 1e-6 m", figures=[partial(fk_figure, drawn)])

Scenarios in a lab's scenarios.py are public (students run them with `robograde check`);
those in hidden.py run only when a TA grades, with seeds mixed from the course secret.
The context gives the student's functions (ctx.student.NAME(...) runs in the sandboxed
worker), a seeded numpy Generator (ctx.rng), a pybullet world reset for this scenario
(ctx.world) and, in the instructor's tree only, the reference module (ctx.reference or None).
"""
from collections import OrderedDict
from contextlib import contextmanager
from dataclasses import dataclass, field
from typing import Callable, Optional

import numpy as np

from autograder.sandbox.errors import (BadReturnValue, ImportFailed, MissingFunction,  # noqa: F401
                            StudentCodeError, StudentCrashed, StudentRaised, StudentTimeout)
from autograder.worker.protocol import to_plain

SCENARIO_ATTRIBUTE = "__robograde_scenario__"


@dataclass(frozen=True)
class ScenarioSpec:
    name: str
    title: str
    points: float
    function: Callable
    hidden: bool = False
    student_seconds: Optional[float] = None   # overrides the lab's per-scenario budget


def scenario(points, *, title=None, student_seconds=None):
    """Mark a function of `ctx` as a scenario worth `points`; its docstring's first line is the title."""
    def mark(function):
        doc_title = (function.__doc__ or "").strip().splitlines()[0:1]
        setattr(function, SCENARIO_ATTRIBUTE, dict(
            points=float(points), title=title or (doc_title[0] if doc_title else function.__name__),
            student_seconds=student_seconds))
        return function
    return mark


@dataclass
class Verdict:
    """What a scenario measured: score is the fraction of its points earned, in [0, 1]."""
    score: float
    reason: str
    metrics: dict = field(default_factory=dict)
    # matplotlib Figures for the report, or functions of no argument that draw one: a function
    # runs only when the report shows its picture (a hidden scenario at full marks shows none)
    figures: list = field(default_factory=list)
    animations: list = field(default_factory=list)  # GIF bytes (e.g. a replay of a failed run)


class Student:
    """The student's module, seen from the grader: ctx.student.f(*args) calls f in the worker."""

    def __init__(self, process, call_log=None):
        self._process, self._call_log = process, call_log

    def has(self, name):
        return self._process.has(name)

    def __getattr__(self, name):
        if name.startswith("_"):
            raise AttributeError(name)

        def call(*args, **kwargs):
            if self._call_log is not None:   # plain copies: what crossed the pipe, as it was then
                self._call_log.append((name, to_plain(list(args)), to_plain(kwargs)))
            return self._process.call(name, *args, **kwargs)
        return call


@dataclass
class Context:
    student: Student
    rng: np.random.Generator
    seed: int
    lab: "object"
    world_factory: Callable = None
    reference: object = None
    _world: object = None

    @property
    def world(self):
        """The process's pybullet world, reset for this scenario on first use."""
        if self._world is None:
            self._world = self.world_factory()
        return self._world


class Case:
    def __init__(self, label):
        self.label, self.ok, self.why = label, True, ""

    def check(self, condition, why_not):
        """Record a failed condition (the first failure's explanation is kept)."""
        if not condition and self.ok:
            self.ok, self.why = False, why_not
        return bool(condition)


class Tally:
    """Partial credit by cases: score = cases passed / cases run.

    A case fails when a check fails, when the student's function raises, or when it returns
    a malformed value. Missing functions, failed imports, timeouts and crashes end the whole
    scenario (they propagate), since no later case could run either.
    """

    def __init__(self):
        self.cases = []

    @contextmanager
    def case(self, label):
        case = Case(label)
        try:
            yield case
        except (StudentRaised, BadReturnValue) as exc:
            case.ok, case.why = False, exc.reason
        self.cases.append(case)

    @property
    def passed(self):
        return sum(c.ok for c in self.cases)

    @property
    def failures(self):
        return [c for c in self.cases if not c.ok]

    def verdict(self, what, metrics=None, figures=(), animations=(), weight=1.0):
        """'k/n WHAT', with the first failure spelled out."""
        n = len(self.cases)
        score = self.passed / n if n else 0.0
        reason = f"{self.passed}/{n} {what}"
        if self.failures:
            first = self.failures[0]
            reason += f"; first failure, {first.label}: {first.why}"
        return Verdict(score * weight, reason, dict(metrics or {}), list(figures), list(animations))


def linear_credit(measured, full_at, zero_at):
    """1 at or better than full_at, 0 at or worse than zero_at, linear in between.

    Works for either direction (smaller-is-better when full_at < zero_at).
    >>> linear_credit(0.015, full_at=0.01, zero_at=0.02)
    0.5
    """
    if not np.isfinite(measured):
        return 0.0
    t = (measured - zero_at) / (full_at - zero_at)
    return float(np.clip(t, 0.0, 1.0))


def expect_vector(value, length, what):
    """The student's value as a finite float array of the given length, or BadReturnValue."""
    try:
        array = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise BadReturnValue(f"{what} returned {type(value).__name__}, expected {length} numbers") from None
    if array.shape != (length,):
        raise BadReturnValue(f"{what} returned shape {array.shape}, expected ({length},)")
    if not np.all(np.isfinite(array)):
        raise BadReturnValue(f"{what} returned non-finite values {array.tolist()}")
    return array


def expect_array(value, shape, what, dtype=float):
    """A finite array of exactly `shape` (use None for any size along an axis)."""
    try:
        array = np.asarray(value, dtype=dtype)
    except (TypeError, ValueError):
        raise BadReturnValue(f"{what} returned {type(value).__name__}, expected an array") from None
    if array.ndim != len(shape) or any(s is not None and s != a for s, a in zip(shape, array.shape)):
        wanted = "(" + ", ".join("n" if s is None else str(s) for s in shape) + ")"
        raise BadReturnValue(f"{what} returned shape {array.shape}, expected {wanted}")
    if array.dtype.kind == "f" and not np.all(np.isfinite(array)):
        raise BadReturnValue(f"{what} returned non-finite values")
    return array


def expect_scalar(value, what):
    """A finite float, or BadReturnValue."""
    try:
        number = float(np.asarray(value, dtype=float).reshape(()))
    except (TypeError, ValueError):
        raise BadReturnValue(f"{what} returned {type(value).__name__}, expected a number") from None
    if not np.isfinite(number):
        raise BadReturnValue(f"{what} returned {number}")
    return number


def angle_gap(a, b):
    """How far apart two headings are: |a - b| around the circle, in [0, pi] (radians; arrays
    elementwise). Unsigned, so that it answers no lab's contract function.

    >>> round(angle_gap(3.0, -3.0), 6)
    0.283185
    """
    difference = np.mod(np.asarray(a, dtype=float) - np.asarray(b, dtype=float), 2 * np.pi)
    gap = np.minimum(difference, 2 * np.pi - difference)
    return float(gap) if np.ndim(gap) == 0 else gap


class Memo:
    """Grader-side answers that depend only on their key, kept for the grading process: the
    `size` most recently used. Public scenarios draw the same cases for every submission, so
    their screening, searches and scripted simulations are computed once per process.

    Example: `_GRIDS = Memo(16)`, then `grid = _GRIDS.get(key, lambda: expensive(...))`. The
    key must name every input; callers that hand out arrays they may mutate return copies."""

    def __init__(self, size):
        self.size, self._answers = size, OrderedDict()

    def get(self, key, compute):
        if key not in self._answers:
            self._answers[key] = compute()
            while len(self._answers) > self.size:
                self._answers.popitem(last=False)
        self._answers.move_to_end(key)
        return self._answers[key]

