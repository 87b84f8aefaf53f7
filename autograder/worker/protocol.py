"""Length-prefixed JSON frames and the plain-data encoding shared by grader and worker.

A frame is a 4-byte big-endian length followed by that many bytes of UTF-8 JSON. Values are
plain data only: None, bool, 64-bit int, float (NaN and inf allowed), str, lists, str-keyed
dicts, tuples, which travel as {"__tuple__": [...]}, and numeric numpy arrays, which travel as
{"__ndarray__": nested lists} (an empty one with its "__shape__" and "__kind__", which its lists
cannot show): a list, a tuple and an array each arrive as what was sent, ints as ints. Never
pickle: unpickling bytes chosen by student code would run code in the grader.

The reader trusts nothing of a frame (the worker's end is the student's): read_frame returns
only such values, with every string encodable (a lone surrogate becomes its escape), or raises
ProtocolError naming what was wrong. What a frame may cost the reader is bounded before any of
it is built: MAX_FRAME_BYTES of text, MAX_VALUES values (each item counts, and each list and
dict once more), MAX_DEPTH levels.

This module must import with the standard library alone (numpy optional): the worker loads it
by path inside the sandbox.
"""
import json
import os
import re
import select
import struct
import time

try:  # the grader always has numpy; a worker for a numpy-free lab might not
    import numpy as np
except ImportError:  # pragma: no cover
    np = None

HEADER = struct.Struct(">I")
MAX_FRAME_BYTES = 16 * 1024 * 1024
MAX_VALUES = 500_000                # a lab's largest answer (a 180 x 180 grid) is 32,400
MAX_DEPTH = 64                      # of a value, as to_plain counts it
INT_MIN, INT_MAX = -(1 << 63), (1 << 63) - 1
ARRAY_KEY = "__ndarray__"
TUPLE_KEY = "__tuple__"
SHAPE_KEY, KIND_KEY = "__shape__", "__kind__"   # of an empty array only
EMPTY_DTYPES = {"b": "bool", "i": "int64", "u": "uint64", "f": "float64"}
# A lone surrogate reaches a JSON text only as an escape (strict UTF-8 refuses it raw).
SURROGATE_ESCAPE = re.compile(rb"\\u[dD][89a-fA-F]")


class ProtocolError(Exception):
    """The other side sent something that is not a valid frame."""


class NotPlainData(TypeError):
    """A value that cannot cross the pipe (an object, a function, a complex number...)."""


def to_plain(value, _depth=0):
    """Convert value to JSON-ready plain data, or raise NotPlainData naming the bad part."""
    if _depth > MAX_DEPTH:
        raise NotPlainData(f"nested more than {MAX_DEPTH} levels deep")
    if isinstance(value, int) and not isinstance(value, bool) and not INT_MIN <= value <= INT_MAX:
        raise NotPlainData("an integer beyond 64 bits")
    if value is None or isinstance(value, (bool, int, float, str)):
        return value
    if np is not None:
        if isinstance(value, np.ndarray):
            if value.dtype.kind not in "biuf":
                raise NotPlainData(f"a numpy array of dtype {value.dtype}")
            if value.dtype.kind == "u" and value.size and value.max() > INT_MAX:
                raise NotPlainData("an integer beyond 64 bits")
            if value.size == 0:
                return {ARRAY_KEY: [], SHAPE_KEY: list(value.shape), KIND_KEY: value.dtype.kind}
            return {ARRAY_KEY: value.tolist()}
        if isinstance(value, np.generic):
            if value.dtype.kind not in "biuf":
                raise NotPlainData(f"a numpy scalar of dtype {value.dtype}")
            return to_plain(value.item(), _depth)
    # a float is plain as it is: not a call per element of a list of numbers (most messages)
    if isinstance(value, tuple):
        return {TUPLE_KEY: [v if type(v) is float else to_plain(v, _depth + 1) for v in value]}
    if isinstance(value, list):
        return [v if type(v) is float else to_plain(v, _depth + 1) for v in value]
    if isinstance(value, dict):
        out = {}
        for k, v in value.items():
            if not isinstance(k, str):
                raise NotPlainData(f"a dict key of type {type(k).__name__}")
            out[k] = to_plain(v, _depth + 1)
        return out
    raise NotPlainData(f"an object of type {type(value).__name__}")


def from_plain(value):
    """Inverse of to_plain, for data the caller made itself: {"__ndarray__": ...} becomes a
    float/int numpy array. What came over a pipe goes through decode() instead."""
    if isinstance(value, list):
        return [v if type(v) is float else from_plain(v) for v in value]
    if isinstance(value, dict):
        if ARRAY_KEY in value and len(value) == 3 and np is not None and _empty_array(value) is not None:
            return _empty_array(value)
        if len(value) == 1 and ARRAY_KEY in value and np is not None:
            try:
                return np.asarray(value[ARRAY_KEY])
            except ValueError:  # ragged nesting: keep it as lists, the checker rejects it
                return value[ARRAY_KEY]
        if len(value) == 1 and isinstance(value.get(TUPLE_KEY), list):
            return tuple(from_plain(v) for v in value[TUPLE_KEY])
        return {k: from_plain(v) for k, v in value.items()}
    return value


_JSON = json.JSONEncoder(allow_nan=True, separators=(",", ":"))   # one encoder, not one per frame


def encode(message):
    body = _JSON.encode(to_plain(message)).encode()
    if len(body) > MAX_FRAME_BYTES:
        raise NotPlainData(f"a value of {len(body)} bytes (the limit is {MAX_FRAME_BYTES})")
    if _values(body) > MAX_VALUES:
        raise NotPlainData(f"a value of more than {MAX_VALUES} numbers, lists and strings")
    return HEADER.pack(len(body)) + body


def _values(body):
    """An upper bound on the values a JSON text holds (a comma in a string counts as well)."""
    return body.count(b",") + body.count(b"[") + body.count(b"{")


def write_frame(fd, message, deadline=None):
    """Write one message; deadline is a time.monotonic() value or None to block. Raises
    TimeoutError past the deadline: a reader that stopped reading (the grader's request to a
    worker whose code no longer reads its pipe) never holds the writer. A deadline needs a
    non-blocking fd (os.set_blocking), which writes what the pipe has room for."""
    data = encode(message)
    view = memoryview(data)
    while view:
        if deadline is not None and not select.select([], [fd], [], max(0.0, deadline - time.monotonic()))[1]:
            raise TimeoutError
        try:
            written = os.write(fd, view)
        except BlockingIOError:   # a non-blocking fd, full: wait for room
            if deadline is None:
                select.select([], [fd], [])
            continue
        view = view[written:]


def _read_exactly(fd, n, deadline):
    """n bytes, read into one buffer (the frame's only copy until it is parsed)."""
    data, got = bytearray(n), 0
    view = memoryview(data)
    while got < n:
        if deadline is not None:
            # Past the deadline, still take what is already waiting in the pipe: a worker
            # started ahead of time may have answered long before the grader asks.
            wait = max(0.0, deadline - time.monotonic())
            ready, _, _ = select.select([fd], [], [], wait)
            if not ready:
                raise TimeoutError
        read = _read_into(fd, view[got:])
        if not read:
            raise EOFError
        got += read
    return data


def _read_into(fd, view):
    """Read into view (at most its length); the number of bytes read, 0 at the end."""
    if hasattr(os, "readv"):
        return os.readv(fd, [view])
    chunk = os.read(fd, len(view))      # Windows has no readv: one copy more
    view[:len(chunk)] = chunk
    return len(chunk)


def read_frame(fd, deadline=None):
    """Read one message; deadline is a time.monotonic() value or None to block.

    Raises TimeoutError past the deadline, EOFError when the other side closed the pipe and
    ProtocolError for an oversized, malformed or out-of-range frame (decode). A deadline waits
    in select(), which takes pipes on POSIX only: process mode's grader waits for frames in a
    thread instead (sandbox/processes.py FrameReader).
    """
    (length,) = HEADER.unpack(_read_exactly(fd, HEADER.size, deadline))
    if length > MAX_FRAME_BYTES:
        raise ProtocolError(f"frame of {length} bytes exceeds the {MAX_FRAME_BYTES} byte limit")
    return decode(_read_exactly(fd, length, deadline))


def decode(body):
    """The plain data of one frame's body, checked as to_plain would have made it: UTF-8 JSON,
    at most MAX_VALUES values (counted before anything is built), 64-bit integers, at most
    MAX_DEPTH levels (a tuple or an array counts one), arrays of numbers of one shape, strings
    made encodable. ProtocolError otherwise."""
    if _values(body) > MAX_VALUES:
        raise ProtocolError(f"more than {MAX_VALUES} values in one frame")
    try:
        value = json.loads(body.decode("utf-8"), parse_int=_parse_int)
    except (ValueError, RecursionError) as exc:   # UnicodeDecodeError and JSONDecodeError too
        raise ProtocolError(f"malformed frame: {exc}") from None
    return _checked(value, 0, bool(SURROGATE_ESCAPE.search(body)))


def _parse_int(text):
    number = int(text) if len(text) <= 20 else None
    if number is None or not INT_MIN <= number <= INT_MAX:
        raise ProtocolError("an integer beyond 64 bits")
    return number


def _checked(value, depth, fix_text):
    """value, decoded in place: lists stay the parser's (no copy of what may be large)."""
    if depth > MAX_DEPTH:
        raise ProtocolError(f"nested more than {MAX_DEPTH} levels deep")
    kind = type(value)
    if kind is list:
        for i, item in enumerate(value):
            if type(item) is not float:
                value[i] = _checked(item, depth + 1, fix_text)
        return value
    if kind is dict:
        if len(value) == 1 and ARRAY_KEY in value:
            return _array(value[ARRAY_KEY])
        if len(value) == 3 and ARRAY_KEY in value and np is not None:
            empty = _empty_array(value)
            if empty is None:
                raise ProtocolError("an empty array whose shape or kind is not one")
            return empty
        if len(value) == 1 and type(value.get(TUPLE_KEY)) is list:
            return tuple(_checked(value[TUPLE_KEY], depth, fix_text))
        if fix_text:
            return {_encodable(k): _checked(v, depth + 1, fix_text) for k, v in value.items()}
        for key, item in value.items():
            value[key] = _checked(item, depth + 1, fix_text)
        return value
    if kind is str and fix_text:
        return _encodable(value)
    return value


def _encodable(text):
    try:
        text.encode("utf-8")
        return text
    except UnicodeEncodeError:
        return text.encode("utf-8", "backslashreplace").decode("utf-8")


def _empty_array(value):
    """The empty array {ARRAY_KEY: [], SHAPE_KEY: [...], KIND_KEY: k} describes, or None."""
    shape, kind = value.get(SHAPE_KEY), value.get(KIND_KEY)
    if value.get(ARRAY_KEY) != [] or kind not in EMPTY_DTYPES or type(shape) is not list or \
            len(shape) > MAX_DEPTH or not all(type(n) is int and 0 <= n <= MAX_VALUES for n in shape) or \
            0 not in shape:
        return None
    return np.zeros(shape, dtype=EMPTY_DTYPES[kind])


def _array(payload):
    if np is None:
        return payload
    try:
        array = np.asarray(payload)
    except (ValueError, TypeError):
        array = None
    if array is None or array.dtype.kind not in "biuf":
        raise ProtocolError("an array that is not numbers of one shape")
    return array


# -- the forkserver's control socket: the same frames, with file descriptors attached ---------
def send_message(sock, message, fds=()):
    """One frame of a small JSON message on a Unix stream socket; fds travel with its bytes."""
    import socket
    data = json.dumps(message).encode()
    socket.send_fds(sock, [HEADER.pack(len(data)) + data], list(fds))


def receive_message(sock, max_fds=0):
    """(message, fds) of the next frame, or (None, []) when the other side has closed."""
    import socket
    header, fds, _, _ = socket.recv_fds(sock, HEADER.size, max_fds) if max_fds else (sock.recv(HEADER.size), [], 0, 0)
    header += _receive_exactly(sock, HEADER.size - len(header)) if header else b""
    if len(header) < HEADER.size:
        return None, fds
    (size,) = HEADER.unpack(header)
    if size > MAX_FRAME_BYTES:
        raise ProtocolError(f"a {size}-byte control message")
    body = _receive_exactly(sock, size)
    if len(body) < size:
        return None, fds
    return json.loads(body), fds


def _receive_exactly(sock, n):
    data = b""
    while len(data) < n:
        chunk = sock.recv(n - len(data))
        if not chunk:
            break
        data += chunk
    return data

