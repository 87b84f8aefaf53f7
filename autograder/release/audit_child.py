"""The behaviour audit's child (behaviour_audit.py): runs in a fresh interpreter on a bundle's
own tree, reads {"lab", "project", "samples", "min_agreements"} as JSON on stdin and prints the
functions that reproduce a contract function as a JSON list."""
import ast
import contextlib
import importlib
import inspect
import io
import json
import math
import signal
import sys
from pathlib import Path

CALL_SECONDS = 2.0


class _Slow(Exception):
    pass


def _alarm(signum, frame):
    raise _Slow()


def _unwrap(value):
    """An array or a tuple as its list of items: the audit compares numbers, not containers."""
    if isinstance(value, dict) and len(value) == 1 and ("__ndarray__" in value or "__tuple__" in value):
        return next(iter(value.values()))
    return value


def same(a, b):
    """Plain values equal up to float rounding (1e-5 relative or absolute: closer than any lab grades)."""
    a, b = _unwrap(a), _unwrap(b)
    if isinstance(a, dict) and isinstance(b, dict):
        return a.keys() == b.keys() and all(same(a[k], b[k]) for k in a)
    if isinstance(a, list) and isinstance(b, list):
        return len(a) == len(b) and all(same(x, y) for x, y in zip(a, b))
    numbers = (int, float)
    if isinstance(a, numbers) and isinstance(b, numbers) and not isinstance(a, bool) and not isinstance(b, bool):
        if math.isnan(a) or math.isnan(b):
            return math.isnan(a) and math.isnan(b)
        return math.isclose(a, b, rel_tol=1e-5, abs_tol=1e-5)
    return type(a) is type(b) and not isinstance(a, (list, dict)) and a == b


def _engine_imports(path):
    """The autograder modules a lab or simulator file imports by name."""
    names = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            if node.module.startswith("autograder"):
                names.add(node.module)
                names.update(f"{node.module}.{a.name}" for a in node.names)
        elif isinstance(node, ast.Import):
            names.update(a.name for a in node.names if a.name.startswith("autograder"))
    return names


def shipped_modules(lab, project):
    """The modules whose functions a student could call for an answer: every module of the
    lab's folder, the simulator, and the engine modules these import (the scenario API, the
    plots). The rest of the engine moves files and processes and computes nothing of a lab."""
    files = sorted(lab.folder.glob("*.py")) + sorted((project / "sim").glob("*.py"))
    names = set()
    for path in files:
        names |= _engine_imports(path)
    modules = [lab.import_module(path.stem) for path in sorted(lab.folder.glob("*.py"))]
    modules += [importlib.import_module(f"sim.{p.stem}") for p in sorted((project / "sim").glob("*.py"))
                if p.stem != "__init__"]
    for name in sorted(names):
        if name.split(".")[:2] in (["autograder", "sandbox"], ["autograder", "worker"]):
            continue   # the sandbox's process machinery: nothing of a lab, and die_with_parent exits
        try:
            modules.append(importlib.import_module(name))
        except ImportError:   # a name imported from a module, not a module
            continue
    for module in modules:
        file = getattr(module, "__file__", None)
        if file and Path(file).resolve().is_relative_to(project):
            yield module


def agreements(function, samples, plain):
    to_plain, from_plain = plain
    agreed = 0
    signature = inspect.signature(function)
    for sample in samples:
        # as the scenario called it, else every parameter of the contract in order
        for args, kwargs in ((sample["args"], sample["kwargs"]), (sample["all_args"], {})):
            args, kwargs = from_plain(args), from_plain(kwargs)
            try:
                signature.bind(*args, **kwargs)
                break
            except TypeError:
                continue
        else:
            return 0
        signal.setitimer(signal.ITIMER_REAL, CALL_SECONDS)
        try:
            with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(io.StringIO()):
                answer = to_plain(function(*args, **kwargs))
        except _Slow:
            continue
        except BaseException:   # an input it refuses: neither for nor against
            continue
        finally:
            signal.setitimer(signal.ITIMER_REAL, 0)
        if not same(answer, sample["result"]):
            return 0
        agreed += 1
    return agreed


def main():
    request = json.loads(sys.stdin.read())
    project = Path(request["project"]).resolve()
    signal.signal(signal.SIGALRM, _alarm)
    import autograder
    if not Path(autograder.__file__).resolve().is_relative_to(project):
        raise SystemExit(f"the audit imported {autograder.__file__}, not the bundle's engine")
    from autograder.lab.discovery import load_lab
    from autograder.worker.protocol import from_plain, to_plain
    lab = load_lab(request["lab"])
    found = []
    for module in {m.__name__: m for m in shipped_modules(lab, project)}.values():
        for name, value in sorted(vars(module).items()):
            if not inspect.isfunction(value) or value.__module__ != module.__name__:
                continue
            for contract, samples in sorted(request["samples"].items()):
                needed = min(request["min_agreements"], len(samples))
                # named first: a function that ends the process is then named in the refusal
                print(f"calling {module.__name__}.{name}", file=sys.stderr, flush=True)
                agreed = agreements(value, samples, (to_plain, from_plain))
                if agreed >= needed:
                    found.append({"module": module.__name__, "function": name, "reproduces": contract,
                                  "agreed": agreed})
    print(json.dumps(found))


if __name__ == "__main__":
    main()
