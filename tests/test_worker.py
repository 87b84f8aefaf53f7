"""The worker: a real subprocess, real pipes, real limits."""
import importlib.machinery
import json
import py_compile
import subprocess
import sys
import zipfile
from pathlib import Path

import numpy as np
import pytest

from autograder.worker import protocol
from autograder.sandbox.errors import (BadReturnValue, ImportFailed, MissingFunction, StudentCrashed,
                                      StudentRaised, StudentTimeout)
from autograder.sandbox.student_process import Limits, StudentProcess

ROOT = Path(__file__).resolve().parent.parent
FAST = Limits(call_seconds=1.0, scenario_seconds=3.0, import_seconds=5.0, output_bytes=1000)


def start(write_submission, text, limits=FAST):
    return StudentProcess("lab", write_submission({"lab.py": text}), limits)


def test_round_trip_of_plain_data_and_arrays(write_submission):
    with start(write_submission, "import numpy as np\ndef echo(*a, **k):\n    return [a, k, np.arange(3.0)]") as p:
        args, kwargs, array = p.call("echo", np.array([[1.0, 2.0]]), (1, "x"), key=float("nan"))
    assert isinstance(array, np.ndarray) and array.tolist() == [0.0, 1.0, 2.0]
    assert args[0].tolist() == [[1.0, 2.0]] and args[1] == (1, "x")
    assert np.isnan(kwargs["key"])


def test_exception_carries_type_mro_and_student_frames_only(write_submission):
    text = "class Mine(ValueError):\n    pass\ndef f():\n    g()\ndef g():\n    raise Mine('bad input')\n"
    with start(write_submission, text) as p:
        with pytest.raises(StudentRaised) as info:
            p.call("f")
    error = info.value
    assert error.exc_type == "Mine" and error.is_a("ValueError")
    assert "lab.py, line 6" in error.reason and "bad input" in error.reason
    assert 'File "lab.py", line 4, in f' in error.details
    assert "child.py" not in error.details and "protocol" not in error.details


def test_timeout_kills_the_worker(write_submission):
    with start(write_submission, "def spin():\n    while True:\n        pass\n") as p:
        with pytest.raises(StudentTimeout, match="did not return within 1 s"):
            p.call("spin")
        assert p.exit_code() is not None


STALL = """
import fcntl
import os
import stat


def stop_reading():
    # The request pipe kept open under another number, a pipe nobody writes read instead.
    for fd in range(3, 64):
        try:
            if stat.S_ISFIFO(os.fstat(fd).st_mode) and fcntl.fcntl(fd, fcntl.F_GETFL) & os.O_ACCMODE == os.O_RDONLY:
                os.dup(fd)
                never, _ = os.pipe()
                os.dup2(never, fd)
        except OSError:
            pass


def length(x):
    return len(x)
"""


def test_a_worker_that_stops_reading_cannot_hold_the_grader(write_submission):
    """A request larger than the pipe holds (a lab's grid is hundreds of kB) is written within
    the call's time limit, or the call times out: the grader never blocks on the worker."""
    with start(write_submission, STALL) as p:
        p.call("stop_reading")
        with pytest.raises(StudentTimeout, match="did not return within 1 s"):
            p.call("length", "x" * 1_000_000)
    with start(write_submission, STALL) as p:
        assert p.call("length", "x" * 1_000_000) == 1_000_000   # a reading worker gets it all


def test_scenario_budget_is_shared_by_all_calls(write_submission):
    limits = Limits(call_seconds=1.0, scenario_seconds=1.5)
    with start(write_submission, "import time\ndef nap():\n    time.sleep(0.6)\n", limits) as p:
        p.call("nap")
        p.call("nap")
        with pytest.raises(StudentTimeout):
            p.call("nap")


def test_crash_is_reported_with_the_signal(write_submission):
    with start(write_submission, "import os, signal\ndef die():\n    os.kill(os.getpid(), signal.SIGSEGV)\n") as p:
        with pytest.raises(StudentCrashed, match="SIGSEGV"):
            p.call("die")


def test_exit_inside_a_call_is_an_answer_not_a_crash(write_submission):
    with start(write_submission, "import sys\ndef leave():\n    sys.exit(3)\ndef ok():\n    return 1\n") as p:
        with pytest.raises(StudentRaised, match="SystemExit"):
            p.call("leave")
        assert p.call("ok") == 1


def test_huge_output_is_bounded_and_does_not_block(write_submission):
    text = "def shout():\n    for _ in range(20000):\n        print('x' * 100)\n    return 7\n"
    with start(write_submission, text) as p:
        assert p.call("shout") == 7
        output = p.output()
    assert len(output) < 1200 and "more bytes of output not shown" in output


def test_long_output_keeps_its_first_and_its_last_lines(write_submission):
    text = ("def talk():\n    print('FIRST')\n    for i in range(20000):\n        print('x' * 100)\n"
            "    print('LAST')\n    return 1\n")
    with start(write_submission, text) as p:
        assert p.call("talk") == 1
        output = p.output()
    assert output.startswith("FIRST") and output.rstrip().endswith("LAST"), output[:80] + output[-80:]
    assert "more bytes of output not shown" in output


def test_missing_function_and_non_plain_return(write_submission):
    with start(write_submission, "def f():\n    return object()\n") as p:
        with pytest.raises(MissingFunction, match="no function g"):
            p.call("g")
        with pytest.raises(BadReturnValue, match="not plain data"):
            p.call("f")


def test_syntax_error_names_file_and_line(write_submission):
    with start(write_submission, "def f(:\n    pass\n") as p:
        with pytest.raises(ImportFailed, match=r"syntax error in lab.py, line 1"):
            p.call("f")


def test_sleep_at_import_times_out(write_submission):
    limits = Limits(import_seconds=1.0)
    with start(write_submission, "import time\ntime.sleep(30)\n", limits) as p:
        with pytest.raises(StudentTimeout, match="importing lab.py took longer"):
            p.wait_ready()


def test_memory_limit_stops_a_memory_hog(write_submission):
    limits = Limits(memory_mb=600)
    with start(write_submission, "def hog():\n    return len(bytearray(2 * 1024 ** 3))\n", limits) as p:
        with pytest.raises(StudentRaised, match="MemoryError"):
            p.call("hog")


def test_student_process_group_is_killed_on_close(write_submission):
    text = "import subprocess\ndef spawn():\n    return subprocess.Popen(['sleep', '60']).pid\n"
    p = start(write_submission, text)
    try:
        child = p.call("spawn")
    except StudentRaised as refused:  # the jail's seccomp filter refuses new processes outright
        p.close()
        assert refused.is_a("PermissionError")
        return
    p.close()
    import os, time
    for _ in range(50):
        try:
            os.kill(child, 0)
        except ProcessLookupError:
            break
        time.sleep(0.05)
    else:
        pytest.fail("the student's child process outlived the worker")


def test_frames_are_length_checked():
    with pytest.raises(protocol.NotPlainData):
        protocol.to_plain({"f": lambda: 0})
    assert protocol.from_plain(protocol.to_plain({"a": np.float32(1.5)})) == {"a": 1.5}


def test_every_kind_of_value_inside_lists_of_numbers_arrives_as_sent():
    import json
    sent = [1.5, (2.0, [3.0, (4,)]), np.array([5.0, 6.0]), True, 7, np.float64(8.5), None, "nine", {"ten": 10.0}]
    received = protocol.from_plain(json.loads(protocol.encode(sent)[protocol.HEADER.size:]))
    assert [type(v) for v in received] == [float, tuple, np.ndarray, bool, int, float, type(None), str, dict]
    assert received[1] == (2.0, [3.0, (4,)]) and received[2].tolist() == [5.0, 6.0] and received[5] == 8.5
    for hidden in ([1.0, 2.0, object()], (1.0, [2.0, 1j]), [1.0, np.array(["a"])]):
        with pytest.raises(protocol.NotPlainData):
            protocol.encode(hidden)


def test_lists_tuples_and_arrays_arrive_as_sent(write_submission):
    text = "def kinds(*values):\n    return [type(v).__name__ for v in values]\n"
    with start(write_submission, text) as p:
        assert p.call("kinds", [1.0, 2.0], (1.0, 2.0), np.array([1.0, 2.0])) == ["list", "tuple", "ndarray"]


def test_int_inputs_arrive_as_ints_and_empty_arrays_keep_shape_and_kind(write_submission):
    text = ("import numpy as np\n"
            "def kinds(*values):\n"
            "    return [[type(v).__name__, np.asarray(v).dtype.kind, list(np.shape(v))] for v in values]\n")
    sent = [[0, 1, 2], (3, 4), np.array([5, 6], dtype=np.int32), np.zeros((0, 2), dtype=int),
            np.zeros((3, 0), dtype=bool), np.zeros(0)]
    with start(write_submission, text) as p:
        assert p.call("kinds", *sent) == [["list", "i", [3]], ["tuple", "i", [2]], ["ndarray", "i", [2]],
                                          ["ndarray", "i", [0, 2]], ["ndarray", "b", [3, 0]], ["ndarray", "f", [0]]]
    for forged in (b'[{"__ndarray__": [], "__shape__": [2], "__kind__": "i"}]',
                   b'[{"__ndarray__": [], "__shape__": [0], "__kind__": "O"}]',
                   b'[{"__ndarray__": [1], "__shape__": [0], "__kind__": "i"}]'):
        with pytest.raises(protocol.ProtocolError):
            protocol.decode(forged)


def test_reasons_are_one_line(write_submission):
    with start(write_submission, "def f():\n    raise ValueError('first\\nsecond')\n") as p:
        with pytest.raises(StudentRaised) as info:
            p.call("f")
    assert "\n" not in info.value.reason and "first second" in info.value.reason


def test_a_worker_that_imported_long_ago_is_ready_even_past_the_import_deadline(write_submission):
    import time
    with start(write_submission, "def f():\n    return 2\n", Limits(import_seconds=0.5)) as p:
        time.sleep(1.0)   # the grader is busy simulating while this worker waits, imported
        assert p.call("f") == 2


# --- what the worker imports: the submission's top-level .py sources, nothing else ----------
HELPERS = {
    "lab.py": "import helper as h\nfrom helper import twice\nimport numpy as np\n"
              "def compute(x):\n    return [h.twice(x), twice(x), h.square(x), float(np.sqrt(x))]\n"
              "def fail():\n    h.boom()\n"
              "def where():\n    return [h.__file__, h.deep.__name__]\n",
    "helper.py": "import deep\nfrom deep import square\n\ndef twice(x):\n    return 2 * x\n\n"
                 "def boom():\n    raise ValueError('from a helper')\n",
    "deep.py": "def square(x):\n    return x * x\n",
}


def test_helpers_import_helpers_in_every_spelling(write_submission):
    folder = write_submission(HELPERS)
    with StudentProcess("lab", folder, FAST) as p:
        assert p.call("compute", 4.0) == [8.0, 8.0, 16.0, 2.0]
        path, deep = p.call("where")
        with pytest.raises(StudentRaised) as info:
            p.call("fail")
    assert path.endswith("/helper.py") and deep == "deep"     # __file__ still names the source
    assert "helper.py, line 8" in info.value.reason and 'File "helper.py", line 8, in boom' in info.value.details


ATTEMPTS = '''
import importlib, os, sys
HERE = os.path.dirname(os.path.abspath(__file__))
def attempt(name, folder=None):
    """Import `name` with `folder` (relative to the submission) first on sys.path."""
    if folder is not None:
        sys.path.insert(0, os.path.join(HERE, folder))
    try:
        module = importlib.import_module(name)
    except ImportError as exc:
        return type(exc).__name__
    return getattr(module, "ANSWER", "imported")
def path_entries_inside():
    return [p for p in sys.path if os.path.realpath(p or ".").startswith(HERE)]
def own_answer():
    return ANSWER
ANSWER = "source"
'''


def test_nothing_but_the_top_level_sources_can_be_imported(write_submission, tmp_path):
    solution = tmp_path / "solution.py"
    solution.write_text("ANSWER = 'shadow'\n")
    # Unchecked: the standard loader would take it for lab.py whatever lab.py holds.
    pyc = open(py_compile.compile(str(solution), cfile=str(tmp_path / "solution.pyc"), doraise=True,
                                  invalidation_mode=py_compile.PycInvalidationMode.UNCHECKED_HASH), "rb").read()
    extension = importlib.machinery.EXTENSION_SUFFIXES[0]
    folder = write_submission({
        "lab.py": ATTEMPTS,
        "lab/__init__.py": "ANSWER = 'package'\n",             # a package named like the module
        f"__pycache__/lab.{sys.implementation.cache_tag}.pyc": pyc,
        f"lab{extension}": pyc,
        "compiled.pyc": pyc,                                    # a helper that is only bytecode
        "sub/inner.py": "ANSWER = 'subfolder'\n",
        "pkg/__init__.py": "ANSWER = 'package'\n",
        "namespace/mod.py": "ANSWER = 'namespace'\n",
        "lib.pth": "sub\n",
    })
    with zipfile.ZipFile(folder / "lib.zip", "w") as archive:
        archive.writestr("zipped.py", "ANSWER = 'zip'\n")
    with StudentProcess("lab", folder, FAST) as p:
        assert p.call("own_answer") == "source"
        assert p.call("path_entries_inside") == []
        assert p.call("attempt", "lab") == "source"
        for name, where in [("compiled", None), ("pkg", None), ("namespace.mod", None),
                            ("inner", None), ("inner", "sub"), ("compiled", "."), ("pkg", ""),
                            ("zipped", "lib.zip"), ("namespace.mod", ".")]:
            assert p.call("attempt", name, where) == "ModuleNotFoundError", (name, where)


def test_sources_are_read_when_the_worker_starts(write_submission):
    folder = write_submission({"lab.py": ATTEMPTS, "helper.py": "ANSWER = 'as staged'\n"})
    with StudentProcess("lab", folder, FAST) as p:
        p.wait_ready()
        # Written into the folder the worker sees (its private copy under a root grader) after
        # it read its sources: by the grader here, as the student's code may not write.
        seen = p.server.cell.host_cwd
        (seen / "helper.py").write_text("ANSWER = 'changed'\n")
        (seen / "late.py").write_text("ANSWER = 'late'\n")
        assert p.call("attempt", "helper") == "as staged"
        assert p.call("attempt", "late") == p.call("attempt", "late", ".") == "ModuleNotFoundError"


# --- whose fault: only what the student cannot write says "the grader's" --------------------
RAW = '''
import fcntl, json, os, stat, struct


def reply_pipes():
    """Every pipe this process may write but its stdout and stderr: the reply pipe among them."""
    return [fd for fd in range(3, 64) if _writable_pipe(fd)]


def _writable_pipe(fd):
    try:
        return stat.S_ISFIFO(os.fstat(fd).st_mode) and fcntl.fcntl(fd, fcntl.F_GETFL) & os.O_ACCMODE == os.O_WRONLY
    except OSError:
        return False


def send(body, leave=True):
    """body (text, or bytes as they are) as one frame on the reply pipe, as the grader's own."""
    data = body if isinstance(body, bytes) else body.encode("utf-8", "surrogatepass")
    for fd in reply_pipes():
        try:     # first take back what the grader has not read yet, where /proc lets it
            with open(f"/proc/self/fd/{fd}", "rb", buffering=0) as back:
                os.set_blocking(back.fileno(), False)
                back.read(1 << 16)
        except (OSError, TypeError):
            pass
        os.write(fd, struct.pack(">I", len(data)) + data)
    if leave:
        os._exit(0)
'''
FORGED = json.dumps({"sandbox_error": "RuntimeError: the worker could not seal its jail"})


def test_the_graders_own_words_from_the_worker_are_the_students_failure(write_submission):
    with start(write_submission, RAW + f"send({FORGED!r})\n") as p:
        with pytest.raises(ImportFailed, match="unexpected message while importing lab.py"):
            p.wait_ready()
    with start(write_submission, RAW + f"def f():\n    send({FORGED!r})\n") as p:
        with pytest.raises(BadReturnValue, match="without a result"):
            p.call("f")


@pytest.mark.parametrize("body, error, said", [
    ("[1]", BadReturnValue, "without a result"),
    ("5", BadReturnValue, "without a result"),
    ('{"error": 5}', StudentRaised, r"f\(\) raised Exception:$"),
    ('{"error": {"type": [1], "mro": 7, "line": "x", "message": {"a": 1}}}', StudentRaised, "raised Exception"),
    ('{"error": {"type": "T", "mro": ["T", 3], "message": "m", "line": 4, "file": null}}', StudentRaised,
     r"raised T: m \(\?, line 4\)"),
    ('{"result": 1' + "0" * 400 + "}", BadReturnValue, "beyond 64 bits"),
    ('{"result": -9223372036854775809}', BadReturnValue, "beyond 64 bits"),
    ('{"result": {"__ndarray__": ["a", 1]}}', BadReturnValue, "not numbers of one shape"),
    ('{"result": {"__ndarray__": [[1.0], [2.0, 3.0]]}}', BadReturnValue, "not numbers of one shape"),
    ('{"result": {"__ndarray__": [{"a": 1}]}}', BadReturnValue, "not numbers of one shape"),
    ('{"result": ' + "[" * 100 + "]" * 100 + "}", BadReturnValue, "nested more than 64"),
    (b'{"result": "\xed\xa0\x80"}', BadReturnValue, "malformed frame"),
    (b'{"result": "\xff"}', BadReturnValue, "malformed frame"),
])
def test_every_reply_is_checked_before_the_grader_uses_it(write_submission, body, error, said):
    with start(write_submission, RAW + f"def f():\n    send({body!r})\n") as p:
        with pytest.raises(error, match=said) as info:
            p.call("f")
    info.value.reason.encode("utf-8")


def test_text_that_cannot_be_encoded_arrives_encodable(write_submission):
    text = RAW + ("def echo():\n    return {'\\udcff key': ['\\ud800', ('\\udfff',)]}\n"
                  "def raw():\n    send(r'{\"result\": [\"\\\\ud800x\", {\"\\\\udc80\": 1}]}')\n"
                  "def odd():\n    raise KeyError('message \\ud83d and more')\n")
    with start(write_submission, text) as p:
        assert p.call("echo") == {"\\udcff key": ["\\ud800", ("\\udfff",)]}
        with pytest.raises(StudentRaised) as info:
            p.call("odd")
        assert p.call("raw") == ["\\ud800x", {"\\udc80": 1}]
    assert "message \\ud83d and more" in info.value.reason
    info.value.reason.encode("utf-8")
    with start(write_submission, "raise ValueError('at import \\udcff')\n") as p:
        with pytest.raises(ImportFailed, match=r"raised ValueError: at import \\udcff") as info:
            p.wait_ready()
    info.value.reason.encode("utf-8")


def test_integers_beyond_64_bits_are_refused_as_the_students(write_submission):
    text = "import numpy as np\ndef big():\n    return [10 ** 400, 1.0]\ndef unsigned():\n" \
           "    return np.array([2 ** 64 - 1], dtype=np.uint64)\ndef fine():\n    return [2 ** 63 - 1, -2 ** 63]\n"
    with start(write_submission, text) as p:
        for name in ("big", "unsigned"):
            with pytest.raises(BadReturnValue, match="an integer beyond 64 bits"):
                p.call(name)
        assert p.call("fine") == [2 ** 63 - 1, -2 ** 63]


def test_a_forged_ready_message_is_an_import_failure(write_submission):
    body = json.dumps({"ready": {"functions": [1, [2]]}})
    with start(write_submission, RAW + f"send({body!r})\n") as p:
        with pytest.raises(ImportFailed, match="unexpected message while importing"):
            p.wait_ready()


# --- stalling: a stopped worker would cost the grader its timeout, not the student a crash ---
STOPS = '''
import ctypes, os, signal, threading


class SigEvent(ctypes.Structure):
    _fields_ = [("value", ctypes.c_void_p), ("signo", ctypes.c_int), ("notify", ctypes.c_int),
                ("pad", ctypes.c_int * 12)]


def stop(how):
    if how == "kill":
        os.kill(os.getpid(), signal.SIGSTOP)
    elif how == "raise":
        signal.raise_signal(signal.SIGTSTP)
    elif how == "thread":
        signal.pthread_kill(threading.main_thread().ident, signal.SIGTTIN)
    elif how == "timer":     # a timer that would stop us: created, never armed
        libc = ctypes.CDLL(None, use_errno=True)
        timer = ctypes.c_void_p()
        if libc.timer_create(1, ctypes.byref(SigEvent(None, signal.SIGSTOP, 0)), ctypes.byref(timer)) != 0:
            raise OSError(ctypes.get_errno(), os.strerror(ctypes.get_errno()))
        libc.timer_delete(timer)
    return "still running"
'''


@pytest.mark.parametrize("how", ["kill", "raise", "thread", "timer"])
def test_a_worker_cannot_stop_itself(write_submission, how):
    with start(write_submission, STOPS) as p:
        with pytest.raises(StudentRaised, match="refused by the grader's sandbox") as info:
            p.call("stop", how)
        assert info.value.is_a("PermissionError")


# --- what a frame may cost the grader: bounded while it is decoded -----------------------------
FLOODS = RAW + '''
MAX_BYTES, MAX_VALUES = 16 * 1024 * 1024, 500_000
UNDER = MAX_VALUES - 10


def ok():
    return 1


def flood(kind):
    result = {
        "empty lists": lambda: b"[" + b"[]," * (MAX_BYTES // 3 - 10) + b"[]]",
        "nesting": lambda: b"[" * (MAX_BYTES - 20),
        "lists, just fewer than the limit": lambda: b"[" + b"[]," * (UNDER // 2) + b"[]]",   # 2 each
        "dicts, just fewer than the limit": lambda: b"[" + b"{}," * (UNDER // 2) + b"{}]",
        "strings": lambda: b"[" + b'"abcdefghijk",' * UNDER + b'""]',
        "keys": lambda: b"{" + b",".join(b'"k%07d":0' % i for i in range(UNDER // 2)) + b"}",
        "one long string": lambda: b'"' + b"x" * (MAX_BYTES - 100) + b'"',
        "an array": lambda: b'{"__ndarray__": [' + b"0.5," * UNDER + b"0.5]}",
    }[kind]()
    send(b'{"result": ' + result + b"}")
'''
GRADER = '''
import json, sys
sys.path.insert(0, sys.argv[1])
from autograder.sandbox.errors import StudentCodeError
from autograder.sandbox.student_process import Limits, StudentProcess, start_forkserver


def status_mb(field):
    return next(int(line.split()[1]) for line in open("/proc/self/status") if line.startswith(field)) / 1024


folder, floods = sys.argv[2], json.loads(sys.argv[3])
limits = Limits(call_seconds=120, scenario_seconds=600, import_seconds=60)
outcomes = {}
with start_forkserver(folder, limits) as server:
    with StudentProcess("lab", folder, limits, forkserver=server) as p:
        p.call("ok")
    baseline = status_mb("VmRSS:")
    for kind in floods:
        with StudentProcess("lab", folder, limits, forkserver=server) as p:
            try:
                outcomes[kind] = type(p.call("flood", kind)).__name__
            except StudentCodeError as exc:
                outcomes[kind] = exc.reason
# VmHWM, not ru_maxrss: after subprocess's vfork + exec, ru_maxrss starts from the parent's peak.
print(json.dumps({"grown": status_mb("VmHWM:") - baseline,
                  "outcomes": outcomes}))
'''


def test_the_grader_stays_small_whatever_the_worker_sends(write_submission):
    """The grading process's peak RSS, measured in a process of its own, against replies built
    to cost the most memory per byte that crosses the pipe."""
    folder = write_submission({"lab.py": FLOODS})
    expected = {"empty lists": "more than 500000 values", "nesting": "more than 500000 values",
                "lists, just fewer than the limit": "list", "dicts, just fewer than the limit": "list",
                "strings": "list", "keys": "dict", "one long string": "str", "an array": "ndarray"}
    run = subprocess.run([sys.executable, "-c", GRADER, str(ROOT), str(folder), json.dumps(list(expected))],
                         capture_output=True, text=True, timeout=600)
    assert run.returncode == 0, run.stderr[-3000:]
    measured = json.loads(run.stdout)
    assert {k: v for k, v in measured["outcomes"].items() if expected[k] not in v} == {}
    assert measured["grown"] < 300, measured


def test_a_worker_ended_for_an_unreadable_reply_says_why_on_the_next_call(write_submission):
    with start(write_submission, RAW + "def f():\n    send('[1')\n") as p:
        with pytest.raises(BadReturnValue, match="malformed frame"):
            p.call("f")
        with pytest.raises(StudentCrashed, match=r"ended after f\(\) sent an unreadable reply: malformed"):
            p.call("f")


def test_a_syntax_error_gives_pythons_reason_line_and_caret(write_submission):
    with start(write_submission, "import math\n\ndef f(x)\n    return x\n") as p:
        with pytest.raises(ImportFailed) as info:
            p.call("f", 1)
    assert "syntax error in lab.py, line 3: expected ':'" in info.value.reason
    assert info.value.details.splitlines() == ['  File "lab.py", line 3', "    def f(x)", "            ^",
                                               "SyntaxError: expected ':'"]


def test_tracebacks_and_warnings_name_the_students_files_not_the_sandbox(write_submission):
    folder = write_submission({
        "lab.py": "import traceback, warnings\nimport helper\n\ndef f(x):\n    return helper.g(x)\n\n"
                  "def told():\n    warnings.warn('slow down')\n    try:\n        helper.g(0)\n"
                  "    except ZeroDivisionError:\n        traceback.print_exc()\n"
                  "    print('reading', __file__)\n    return 1\n\n"
                  "def opens():\n    import os\n    open(os.path.join(os.path.dirname(__file__), 'data.csv'))\n",
        "helper.py": "def g(x):\n    return 1 / x\n"})
    with StudentProcess("lab", folder, Limits()) as p:
        with pytest.raises(StudentRaised) as info:
            p.call("f", 0)
        assert p.call("told") == 1
        with pytest.raises(StudentRaised) as missing:
            p.call("opens")
        printed = p.output()
    assert "No such file or directory: 'data.csv'" in missing.value.reason and "reading lab.py" in printed
    assert info.value.details.splitlines() == [
        '  File "lab.py", line 5, in f', "    return helper.g(x)",
        '  File "helper.py", line 2, in g', "    return 1 / x", "ZeroDivisionError: division by zero"]
    assert "helper.py, line 2" in info.value.reason
    assert "lab.py:8: UserWarning: slow down" in printed and 'File "helper.py", line 2, in g' in printed
    assert str(folder) not in printed and "/submission" not in printed and "robograde-" not in printed


def test_what_the_module_prints_at_import_is_kept_apart_from_what_calls_print(write_submission):
    text = "print('IMPORTING')\n\ndef f():\n    print('CALLED')\n    return 1\n"
    with start(write_submission, text) as p:
        assert p.call("f") == 1
        p.close()
        assert p.import_output() == "IMPORTING\n" and p.output() == "CALLED\n"


def test_a_killed_workers_last_prints_are_read_to_the_end(write_submission):
    text = ("def talk_then_hang():\n    for i in range(5000):\n        print('x' * 100)\n"
            "    print('LAST WORDS', flush=True)\n    while True:\n        pass\n")
    with start(write_submission, text) as p:
        with pytest.raises(StudentTimeout):
            p.call("talk_then_hang")
    output = p.output()
    assert output.rstrip().endswith("LAST WORDS") and "more bytes of output not shown" in output


def test_code_failing_at_import_is_told_where_it_belongs(write_submission):
    with start(write_submission, "def f():\n    return 1\n\nopen('plot.png', 'wb')\n") as p:
        with pytest.raises(ImportFailed) as at_top:
            p.call("f")
    with start(write_submission, "import not_a_module_anywhere\n") as p:
        with pytest.raises(ImportFailed) as missing:
            p.call("f")
    assert at_top.value.reason.endswith('(lab.py, line 4); code that runs when the file is imported (tests, '
                                        'prints, saved plots) belongs under `if __name__ == "__main__":`')
    assert "PermissionError" in at_top.value.reason and "__main__" not in missing.value.reason
