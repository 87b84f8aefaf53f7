"""The result of grading one submission: a SubmissionResult holding a ScenarioResult per
scenario, the same whether a student checks locally, a TA grades a batch, or a Dask worker
grades remotely.

One constructor per outcome: SubmissionResult.graded (every scenario ran to an entry),
.failed (the submission could not be staged: every scenario 0, one reason), .grader_error
(the grader's own fault: graded again on the next run) and .skipped (a batch entry that is
not graded, a link). to_json() is grading.json's form, from_json() reads it back:

    {"lab", "title", "name", "score", "max_score", "status", "execution_time", "sha256",
     "notes", "scenarios": [{"name", "title", "points", "score", "hidden", "outcome", "reason",
                             "metrics", "seed", "seconds", "student_output", "details", "plots"}],
     "problem"?, "import_output"?, "fingerprints"?, "key"?, "folder"?}

problem is the one reason no scenario could run, when there is one (the module is missing or
does not import, the submission cannot be read): each of those scenarios' reason is that
text, which the pages and the terminal say once, at the top. A scenario's student_output is
what its calls printed; import_output what the module printed while it imported (the same
for every scenario: shown once).

Scores are points (a scenario's score in [0, points]) at full float precision, as the JSON
keeps them (people read two decimals: report.page.score_text); times are seconds. A scenario's outcome
is one of OUTCOMES: "ok" (the code ran and its answers were judged, right or wrong),
"failed" (the student's code raised, crashed, could not be imported or is missing a function,
even in only some of the scenario's cases: pipeline.measure), "timeout", "error" (the
grader's own fault). A submission's status is one of STATUSES, what a TA reads in grades.csv:

    graded   every scenario ran the code to a verdict; the score says how good it is
    failed   in at least one scenario the code raised, crashed, was missing or could not be
             imported (an untouched template: every function raises NotImplementedError);
             the score counts what did run
    timeout  at least one scenario ran out of time (and none is "error")
    error    the grader's own fault in at least one scenario: graded again on the next run
    skipped  not graded (a link)

the worst outcome of its scenarios, in that order of severity (error, timeout, failed).
"""
import math
from dataclasses import dataclass, field, fields, replace
from typing import Optional

OUTCOMES = ("ok", "failed", "timeout", "error")
STATUSES = ("graded", "failed", "timeout", "error", "skipped")
FORMER_STATUSES = {"success": "graded"}   # what an older grading.json wrote


@dataclass(frozen=True)
class ScenarioResult:
    """One scenario's entry. plots: data URIs (PNG figures, GIF animations), empty in what
    grading.json keeps; metrics: {name: int, float, str, bool or None}."""
    name: str
    title: str
    points: float
    score: float
    hidden: bool
    outcome: str
    reason: str
    metrics: dict = field(default_factory=dict)
    seed: Optional[int] = None
    seconds: float = 0.0
    student_output: str = ""
    details: str = ""
    plots: tuple = ()

    @classmethod
    def failed(cls, spec, reason):
        """A scenario that never ran, for `reason` (its submission could not be staged)."""
        return cls(spec.name, spec.title, spec.points, 0.0, spec.hidden, "failed", reason)

    @property
    def full_marks(self):
        return self.score >= self.points - 1e-9

    def to_json(self, plots=True):
        """The entry as grading.json holds it; plots=False leaves the key "plots" out."""
        data = {f.name: getattr(self, f.name) for f in fields(self)}
        data["metrics"], data["plots"] = dict(self.metrics), list(self.plots)
        if not plots:
            del data["plots"]
        return data

    @classmethod
    def from_json(cls, data):
        return cls(**{**{f.name: data[f.name] for f in fields(cls) if f.name in data},
                      "metrics": dict(data.get("metrics") or {}), "plots": tuple(data.get("plots") or ())})


def total_score(scores):
    """The sum of scores, correctly rounded (math.fsum), whatever their order: Gradescope adds
    results.json's tests' scores up itself, and a sum in another order (or compensated, as
    Ruby's Array#sum is) then agrees with grading.json's total to float precision.

    >>> total_score([0.1, 0.2, 0.3]), sum([0.1, 0.2, 0.3])
    (0.6, 0.6000000000000001)
    """
    return math.fsum(scores)


def submission_status(scenarios):
    """The worst outcome of the scenarios: "error", "timeout", "failed", else "graded"."""
    outcomes = {s.outcome for s in scenarios}
    for status in ("error", "timeout", "failed"):
        if status in outcomes:
            return status
    return "graded"


@dataclass(frozen=True)
class SubmissionResult:
    """A submission's result. problem and import_output (see the module's docstring) are left
    out of the JSON when empty; fingerprints (similarity's, batches only), key (grading.json's
    resume key) and folder (its folder under OUT, in a batch's results) when None."""
    lab: str
    title: str
    name: str
    score: float
    max_score: float
    status: str
    execution_time: float
    sha256: str
    notes: tuple
    scenarios: tuple
    fingerprints: Optional[tuple] = None
    key: Optional[str] = None
    folder: Optional[str] = None
    problem: str = ""
    import_output: str = ""

    @classmethod
    def graded(cls, lab, name, scenarios, execution_time, sha256="", notes=(), problem="",
               import_output=""):
        """The result of scenarios that each ran to an entry: the total is their sum
        (total_score)."""
        scenarios = tuple(scenarios)
        return cls(lab.name, lab.title, name, total_score(s.score for s in scenarios),
                   sum(s.points for s in scenarios), submission_status(scenarios),
                   round(execution_time, 3), sha256, tuple(notes), scenarios,
                   problem=problem, import_output=import_output)

    @classmethod
    def failed(cls, lab, name, reason, include_hidden=True, sha256="", status="failed"):
        """A submission that could not even be staged: every scenario 0, one reason."""
        scenarios = tuple(ScenarioResult.failed(s, reason) for s in lab.scenarios(include_hidden))
        return cls(lab.name, lab.title, name, 0.0, sum(s.points for s in scenarios), status,
                   0.0, sha256, (reason,), scenarios, problem=reason)

    @classmethod
    def grader_error(cls, lab, name, what, where="", trace=None):
        """The grader failed on this submission (never the student's fault): every scenario 0
        with reason "grader error[ WHERE]: WHAT", status "error" (a batch grades it again),
        and the grader's traceback, if given, as a second note."""
        result = cls.failed(lab, name, f"grader error{' ' + where if where else ''}: {what}", status="error")
        return result if trace is None else replace(result, notes=(*result.notes, trace))

    @classmethod
    def skipped(cls, lab, name, reason):
        """A batch entry that is not graded (a link): every scenario 0, status "skipped"."""
        return cls.failed(lab, name, reason, status="skipped")

    def without_plots(self):
        return replace(self, scenarios=tuple(replace(s, plots=()) for s in self.scenarios))

    def not_run(self, entry):
        """Whether the scenario's reason is the submission's problem (it never ran)."""
        return bool(self.problem) and entry.reason == self.problem

    def to_json(self, plots=True):
        """grading.json's form (plots=False: no scenario has the key "plots")."""
        data = {f.name: getattr(self, f.name) for f in fields(self)}
        data["notes"] = list(self.notes)
        data["scenarios"] = [s.to_json(plots) for s in self.scenarios]
        for extra in ("fingerprints", "key", "folder"):
            if data[extra] is None:
                del data[extra]
        for extra in ("problem", "import_output"):
            if not data[extra]:
                del data[extra]
        if self.fingerprints is not None:
            data["fingerprints"] = list(self.fingerprints)
        return data

    @classmethod
    def from_json(cls, data):
        """The result in `data` (to_json's form, e.g. a grading.json); KeyError, TypeError or
        ValueError when it is not one. An older file without a title uses the lab's name, and
        its status words are today's (FORMER_STATUSES)."""
        if not isinstance(data, dict):
            raise TypeError(f"a result is a JSON object, not {type(data).__name__}")
        fingerprints = data.get("fingerprints")
        return cls(data["lab"], data.get("title", data["lab"]), data["name"], data["score"],
                   data["max_score"], FORMER_STATUSES.get(data["status"], data["status"]), data["execution_time"], data.get("sha256", ""),
                   tuple(data.get("notes") or ()),
                   tuple(ScenarioResult.from_json(s) for s in data["scenarios"]),
                   None if fingerprints is None else tuple(fingerprints),
                   data.get("key"), data.get("folder"), str(data.get("problem") or ""),
                   str(data.get("import_output") or ""))
