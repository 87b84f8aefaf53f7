"""The bundle's behaviour audit: no function the students receive reproduces a contract function.

A copied line can be renamed and respelt; what a function computes cannot. Before a bundle is
written, the reference is graded on the public scenarios with every call of a student function
recorded (what the contract's arguments look like: lists, tuples, arrays), each call is also
perturbed at random, and the reference's answers are computed for all of them. Then a fresh
interpreter imports the bundle's own tree (audit_child.py) and calls every function of every
module the lab's public side loads (its scenarios and helpers, the simulator, the engine modules
they import) on those arguments. A function that answers like a contract function on every
sample it accepts, and on at least MIN_AGREEMENTS of them, computes a graded answer: the bundle
is refused.
"""
import inspect
import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

from autograder.worker.protocol import NotPlainData, from_plain, to_plain

SAMPLES_PER_FUNCTION = 6
MIN_AGREEMENTS = 3
CHILD = Path(__file__).with_name("audit_child.py")
CHILD_SECONDS = 600


def _perturbed(value, rng):
    """The same shape with other numbers: floats scaled and shifted, everything else kept."""
    if isinstance(value, float):
        return value * rng.uniform(0.5, 1.5) + rng.normal(0.0, 0.1)
    if isinstance(value, list):
        return [_perturbed(v, rng) for v in value]
    if isinstance(value, dict):
        return {k: _perturbed(v, rng) if k in ("__ndarray__", "__tuple__") else
                (_perturbed(v, rng) if not isinstance(v, (bool, str)) else v) for k, v in value.items()}
    return value


def _float_arrays(value):
    """Integer arrays from a perturbed sample become float arrays (their numbers are floats now)."""
    if isinstance(value, list):
        return [_float_arrays(v) for v in value]
    if isinstance(value, dict):
        if "__ndarray__" in value:
            return {"__ndarray__": value["__ndarray__"]}
        return {k: _float_arrays(v) for k, v in value.items()}
    return value


def contract_samples(lab, grade_reference, seed=0):
    """{contract function: [{"args", "kwargs", "result"}]}, plain data.

    grade_reference(call_log) grades the reference on the public scenarios, appending
    (function, args, kwargs) to call_log."""
    calls = []
    grade_reference(calls)
    reference = lab.load_reference()
    rng = np.random.default_rng(seed)
    chosen = {}
    for name, args, kwargs in calls:
        if name in lab.functions and len(chosen.setdefault(name, [])) < SAMPLES_PER_FUNCTION:
            if (args, kwargs) not in chosen[name]:
                chosen[name].append((args, kwargs))
    samples = {}
    for name, recorded in chosen.items():
        function = getattr(reference, name)
        for args, kwargs in recorded + [(_float_arrays(_perturbed(a, rng)), k) for a, k in recorded]:
            try:
                result = to_plain(function(*from_plain(args), **from_plain(kwargs)))
                bound = inspect.signature(function).bind(*from_plain(args), **from_plain(kwargs))
            except (Exception, NotPlainData):   # an input the reference refuses proves nothing
                continue
            bound.apply_defaults()   # every parameter spelt out: a helper may have no defaults
            samples.setdefault(name, []).append({"args": args, "kwargs": kwargs, "result": result,
                                                 "all_args": to_plain(list(bound.arguments.values()))})
    return samples


def reproductions(lab, entries, samples):
    """["MODULE.FUNCTION computes CONTRACT"] for the bundle's entries ({name in zip: bytes})."""
    if not samples:
        return []
    with tempfile.TemporaryDirectory(prefix="robograde-audit-") as folder:
        for name, data in entries.items():
            path = Path(folder, name)
            path.parent.mkdir(parents=True, exist_ok=True)
            path.write_bytes(data)
        project = Path(folder, lab.name, "robograde")
        env = {**os.environ, "PYTHONPATH": str(project), "PYTHONDONTWRITEBYTECODE": "1",
               "ROBOGRADE_ASSIGNMENTS": str(project / "assignments"), "MPLBACKEND": "Agg"}
        request = json.dumps({"lab": lab.name, "project": str(project), "samples": samples,
                              "min_agreements": MIN_AGREEMENTS})
        run = subprocess.run([sys.executable, "-P", str(CHILD)], input=request, capture_output=True,
                             text=True, env=env, cwd=folder, timeout=CHILD_SECONDS)
    if run.returncode != 0:
        raise RuntimeError(f"the behaviour audit failed: {run.stderr.strip()[-500:]}")
    return [f"{m['module']}.{m['function']} computes {m['reproduces']} ({m['agreed']} answers agree)"
            for m in json.loads(run.stdout)]
