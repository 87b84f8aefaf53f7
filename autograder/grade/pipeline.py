"""Grade one submission: load, isolate, run, measure, score. Each step is one function.

The result is a SubmissionResult (result.py) holding a ScenarioResult per scenario, the same
whether a student checks locally, a TA grades a batch, or a Dask worker grades remotely.
"""
import contextlib
import math
import random
import sys
import time
import traceback
from pathlib import Path

import numpy as np

from autograder.lab import plots
from autograder.grade import seeds
from autograder.grade.result import ScenarioResult, SubmissionResult
from autograder.lab.scenario import Context, Student, Verdict, counting_raised_calls
from autograder.grade.staging import missing_module_reason, stage
from autograder.sandbox.errors import ImportFailed, StudentCodeError, StudentTimeout
from autograder.sandbox.student_process import StudentProcess, start_forkserver

def scenario_seed(lab, spec, code, secret):
    """code: seeds.code_key of the graded files (hidden cases follow the code, not the name)."""
    if spec.hidden:
        return seeds.hidden_seed(secret, lab.name, spec.name, code)
    return seeds.public_seed(lab.name, spec.name)


class Workers:
    """Fresh workers for one submission, forked from one forkserver (started on first use,
    restarted if it dies): a fork a worker instead of an interpreter and numpy each."""

    def __init__(self, lab, staged):
        self.lab, self.staged, self._server = lab, staged, None

    def start(self):
        if self._server is None or self._server.error is not None:
            if self._server is not None:
                self._server.close()
            self._server = start_forkserver(self.staged.folder, self.lab.limits, ahead=True)
        return StudentProcess(self.lab.module, self.staged.folder, self.lab.limits, forkserver=self._server)

    def close(self):
        if self._server is not None:
            self._server.close()
            self._server = None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


def measure(spec, ctx):
    """Run the scenario function; every failure becomes a Verdict and an outcome.

    The outcome is "failed" when the student's code raised, crashed or was missing a function,
    whether that ended the scenario or only failed some of its cases (Tally.case): a scenario
    that lost points while a call raised, other than one a passing case expected to raise,
    failed (and its reason names the first exception: raised_verdict). It stays "ok" when the
    code ran and its answers were merely wrong."""
    try:
        with counting_raised_calls() as raised:
            verdict = spec.function(ctx)
        if not isinstance(verdict, Verdict):
            raise TypeError(f"scenario {spec.name} returned {type(verdict).__name__}, not a Verdict")
        if not math.isfinite(verdict.score):
            raise ValueError(f"scenario {spec.name} scored {verdict.score}")
        if raised.reasons and verdict.score < 1 - 1e-9:
            return raised_verdict(verdict, raised.reasons), "failed", verdict.details
        return verdict, "ok", verdict.details
    except StudentCodeError as exc:
        return Verdict(0.0, exc.reason), exc.outcome, exc.details
    except Exception as exc:  # the grader's bug, never the student's fault: say so
        # The traceback holds scenario (even hidden.py) source lines: the grader's log gets it,
        # the student's report only the one-line reason.
        traceback.print_exc(file=sys.stderr)
        return Verdict(0.0, f"grader error in {spec.name}: {type(exc).__name__}"), "error", ""


def raised_verdict(verdict, reasons):
    """The verdict of a scenario whose code raised: its reason says so when it does not already
    name the first exception ("3/5 right; first failure, ...: off by 0.2 m; the code raised in
    1 call: f() raised ZeroDivisionError: division by zero")."""
    if reasons[0] in verdict.reason:
        return verdict
    calls = "1 call" if len(reasons) == 1 else f"{len(reasons)} calls"
    return verdict.overruled(verdict.score, f"{verdict.reason}; the code raised in {calls}: {reasons[0]}")


def report_pictures(spec, verdict, score, every_picture=False, aside=None):
    """Data URIs of the verdict's figures (PNG) and animations (GIF) for the report.

    A hidden scenario at full marks shows none unless every_picture (a replay): its reason and
    metrics say that it passed, and its pictures, which cost drawing time,
    would show the hidden cases for nothing. Every public scenario, and every hidden one that
    lost points, shows all of its pictures. A figure or animation given as a function is made
    only here, so the pictures nobody sees cost nothing (and one drawn before with the same
    arguments costs nothing either: plots.picture_png). aside: a DrawingAside holding the
    pictures its children drew (drawing.py), else they are drawn here."""
    figures, animations = shown_pictures(spec, verdict, score, every_picture)
    png = plots.picture_png if aside is None else aside.png
    gif = plots.animation_gif if aside is None else aside.gif
    return ([plots.png_data_uri(png(f)) for f in figures]
            + [plots.gif_data_uri(gif(g)) for g in animations])


def shown_pictures(spec, verdict, score, every_picture=False):
    """(figures, animations) of the verdict that the report shows (report_pictures says which)."""
    if spec.hidden and score >= spec.points and not every_picture:
        return (), ()
    return tuple(verdict.figures), tuple(verdict.animations)


def entry_score(spec, verdict):
    """The scenario's points from its verdict: the verdict's score, clipped to [0, 1], times
    the scenario's points."""
    return float(np.clip(verdict.score, 0.0, 1.0)) * spec.points


def score_entry(spec, seed, verdict, outcome, details, seconds, output, every_picture=False,
                pictures=True, aside=None):
    """One scenario's entry. pictures=False draws nothing and leaves "plots" empty; the other
    fields are what drawing would give, unless the drawing itself breaks (outcome "error").
    aside: a DrawingAside (drawing.py) that started this verdict's pictures, else None."""
    score = entry_score(spec, verdict)
    reason = verdict.reason
    try:
        drawn_by = {} if aside is None else {"aside": aside}
        pictures = report_pictures(spec, verdict, score, every_picture, **drawn_by) if pictures else []
    except Exception as exc:  # the grader's drawing broke: the score stands, the run is an error
        traceback.print_exc(file=sys.stderr)
        pictures, outcome = [], "error"
        reason = f"{reason} (grader error drawing its picture: {type(exc).__name__})"
    return ScenarioResult(spec.name, spec.title, spec.points, score, spec.hidden, outcome,
                          reason, _plain_metrics(verdict.metrics), seed, round(seconds, 3), output,
                          details, tuple(pictures))


def _plain_metrics(metrics):
    plain = {}
    for key, value in metrics.items():
        if isinstance(value, (np.generic,)):
            value = value.item()
        if isinstance(value, float) and not math.isfinite(value):
            value = str(value)
        plain[str(key)] = value if isinstance(value, (int, float, str, bool, type(None))) else str(value)
    return plain


class Run:
    """What run_scenarios finds beside the entries: problem, the reason no scenario could run
    (the module missing or failing to import), and import_output, what the module printed
    while the first worker imported it."""

    def __init__(self):
        self.problem, self.import_output = "", ""


def run_scenarios(lab, staged, specs, secret, reference, world_factory, seeds_override=None,
                  every_picture=False, call_log=None, pictures=True, progress=None, run=None, shuffle=True,
                  aside=None, workers=None):
    """Each scenario gets a fresh worker (module state lasts one scenario), forked when the
    scenario starts, once the previous one is gone (its threads cannot crowd the next fork).

    The scenarios run in an order drawn afresh for each submission, from the system's entropy:
    what a worker can count at import (its pid, the forkserver's requests, the time since the
    server started) then tells its place in that order, never which scenario it serves, so no
    module can answer a hidden scenario differently from the public ones before it is called.
    shuffle=False (a student's check: public scenarios alone) runs them in the lab's order. Entries and the call log come back in the order of `specs`;
    progress(entry, problem), if given, gets each entry as soon as it is made (and the
    problem so far); `run` (a Run) gets the
    problem and the import output. aside: a DrawingAside (drawing.py) drawing each scenario's
    pictures while the next ones run; the entries are the same with it or without. workers:
    the Workers of this staged submission to fork from, kept open by the caller (a notebook's
    checks, one scenario a cell); by default one made and closed here."""
    run = run if run is not None else Run()
    entries = [None] * len(specs)
    logs = [None if call_log is None else [] for _ in specs]
    code = seeds.folder_code_key(staged.folder)
    missing = missing_module_reason(staged.folder, lab.module)
    shared_failure = ImportFailed(missing) if missing else None
    run.problem = missing or ""
    order = list(range(len(specs)))
    if shuffle:
        random.SystemRandom().shuffle(order)
    imported = False
    drawn_aside = []
    with contextlib.nullcontext(workers) if workers is not None else Workers(lab, staged) as workers:
        for index in order:
            spec = specs[index]
            seed = (seeds_override or {}).get(spec.name) or scenario_seed(lab, spec, code, secret)
            started = time.monotonic()
            if shared_failure is not None:
                entries[index] = score_entry(spec, seed, Verdict(0.0, shared_failure.reason),
                                             shared_failure.outcome, shared_failure.details, 0.0, "")
                if progress is not None:
                    progress(entries[index], run.problem)
                continue
            process = workers.start()
            ctx = Context(student=Student(process, logs[index]), rng=np.random.default_rng(seed), seed=seed,
                          lab=lab, world_factory=world_factory, reference=reference)
            try:
                verdict, outcome, details = measure(spec, ctx)
            finally:
                process.close()
            # Read the output after the kill: the pipe then ends at once, while a live worker kept
            # output() waiting out its grace period on every scenario.
            output = process.output()
            if not imported and (process.functions is not None or process.import_error is not None):
                imported, run.import_output = True, process.import_output()
            if isinstance(process.import_error, (ImportFailed, StudentTimeout)):
                shared_failure = process.import_error  # every later import would fail the same way
                run.problem = shared_failure.reason
            seconds = time.monotonic() - started
            entries[index] = score_entry(spec, seed, verdict, outcome, details, seconds, output,
                                         every_picture, pictures=False)
            if progress is not None:   # before the pictures, which cost more than most scenarios
                progress(entries[index], run.problem)
            if pictures and aside is not None:   # drawn beside the next scenarios, taken below
                aside.start(*shown_pictures(spec, verdict, entry_score(spec, verdict), every_picture))
                drawn_aside.append((index, (spec, seed, verdict, outcome, details, seconds, output)))
            elif pictures:
                entries[index] = score_entry(spec, seed, verdict, outcome, details, seconds, output,
                                             every_picture)
    for index, fields in drawn_aside:
        entries[index] = score_entry(*fields, every_picture, aside=aside)
    for log in logs if call_log is not None else ():
        call_log.extend(log)
    return entries


def grade_staged(lab, staged, include_hidden=True, secret=None, reference=None, world_factory=None,
                 only=None, seeds_override=None, every_picture=False, call_log=None, pictures=True,
                 progress=None, aside=None, workers=None):
    """only: scenario names to run (default all); seeds_override: {scenario: seed} to replay
    a report's seed exactly; every_picture: also the pictures of hidden scenarios at full
    marks (report_pictures); call_log: a list that gets (function, args, kwargs) of every call
    of a student function, as plain data (the bundle's audit samples the contract with it);
    pictures=False: draw no figure or animation (every "plots" empty), for callers that read
    only scores, reasons and metrics, which are the same either way; progress(entry, problem): called
    with each scenario's entry as it finishes (run_scenarios). Without hidden scenarios
    (include_hidden=False) they run in the lab's order, so a check's rows come in it;
    aside: a DrawingAside to draw the pictures in, workers: Workers(lab, staged) kept by the
    caller (run_scenarios)."""
    if world_factory is None:
        from sim.world import shared_world
        world_factory = shared_world
    specs = [s for s in lab.scenarios(include_hidden) if only is None or s.name in only]
    needs_secret = any(s.hidden and s.name not in (seeds_override or {}) for s in specs)
    if needs_secret and secret is None:
        secret = seeds.course_secret()
    started = time.monotonic()
    run = Run()
    entries = run_scenarios(lab, staged, specs, secret, reference, world_factory, seeds_override,
                            every_picture, call_log, pictures, progress, run, shuffle=include_hidden,
                            aside=aside, workers=workers)
    notes = staged.notes
    if is_the_template(lab, staged.folder):
        notes = (*notes, UNCHANGED_TEMPLATE.format(module=lab.module))
    return SubmissionResult.graded(lab, staged.name, entries, time.monotonic() - started,
                                   staged.sha256, notes, run.problem, run.import_output)


UNCHANGED_TEMPLATE = "{module}.py is the lab's template, unchanged: nothing is implemented yet"


def is_the_template(lab, folder):
    """True when folder's LAB.py is the lab's student template, line for line (trailing spaces
    and line endings aside)."""
    template, graded = lab.template_dir / f"{lab.module}.py", Path(folder) / f"{lab.module}.py"
    if not (template.is_file() and graded.is_file()):
        return False
    lines = lambda path: [line.rstrip() for line in path.read_text(encoding="utf-8", errors="replace").strip().splitlines()]
    return lines(template) == lines(graded)


def grade_submission(lab, source, name=None, **options):
    """Stage the folder or zip at `source` (a notebook one too) and grade it; the staged copy
    is removed after."""
    staged = stage(source, name, lab.module)
    try:
        return grade_staged(lab, staged, **options)
    finally:
        staged.cleanup()

