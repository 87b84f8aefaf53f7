"""Draw a check's pictures beside its grading: each in a process forked from the grader.

A student's `robograde check` spends most of its CPU on the report's pictures (matplotlib's
import, then every figure drawn and encoded), while the grader mostly waits on the student's
worker. DrawingAside draws each scenario's pictures in a child forked from the grader as soon
as the scenario ends, so they are drawn on the machine's other core while the next scenarios
run; the grader collects the bytes when every scenario is done.

A fork copies the figure function and everything it draws from, so nothing is serialized
and the picture is the one the grader would have drawn itself. matplotlib is imported (and
its fonts loaded) once, in the grader, by a thread started with the aside: it overlaps the
worker's start, and every child then inherits it (pictures started before it is done are
forked with the next scenario's, never waited for). A fork happens only while the grader runs
no other thread (the output drains of a finished worker are waited for, briefly); otherwise,
and whenever a child fails for any reason, the grader draws that picture itself, as without
an aside, so that a figure that raises is reported exactly as before (pipeline.score_entry).

At most as many children run at once as the grader has cores (two at least): each holds
the pages it copied, and more would only queue for the cores; further pictures wait in the
queue until a child has ended. Children run with the cores
the grader had when the aside was made, so a forkserver's pin
(cores.py) never keeps them on the grader's core. Linux (os.fork) only: elsewhere
DrawingAside.available() is False and the grader draws as usual.
"""
import os
import signal
import tempfile
import threading
import time

from autograder.lab import plots

THREADS_SECONDS = 0.2   # the longest the grader waits for a finished worker's drains to end


def _warm_matplotlib():
    """Import what figure_png draws with and load the default font, by drawing a tiny figure."""
    figure = plots.blank_figure(1, 1)
    figure.text(0.5, 0.5, "0")
    plots.figure_png(figure)


class _Child:
    """One forked drawing: its pid and the unlinked file it writes the picture's bytes to."""

    def __init__(self, pid, file):
        self.pid, self.file, self.status = pid, file, None

    def wait(self, block=True):
        """Reap it: its exit status, 0 when it drew the picture (None: running, not block)."""
        if self.status is None:
            try:
                pid, status = os.waitpid(self.pid, 0 if block else os.WNOHANG)
                self.status = status if pid else None
            except ChildProcessError:
                self.status = -1
        return self.status

    def result(self):
        """The bytes it drew, or None if it failed (any exit but 0)."""
        try:
            if self.wait() != 0:
                return None
            self.file.seek(0)
            return self.file.read()
        finally:
            self.file.close()


class DrawingAside:
    """start(pictures) forks a child per picture (a Figure, or a figure or animation function
    as Verdict.figures and Verdict.animations hold them); png(picture) and gif(animation) then
    give its bytes, as plots.picture_png and plots.animation_gif would, drawing in the grader
    what no child drew. Pictures the picture cache already holds are never forked.
    close() ends the children still running."""

    @staticmethod
    def available():
        return hasattr(os, "fork") and hasattr(os, "sched_getaffinity")

    def __init__(self):
        self._children = {}            # id(picture) -> (picture, _Child)
        self._running = []             # children not reaped yet, oldest first
        self._queued = []              # (picture, kind) started before matplotlib was imported
        self._cores = os.sched_getaffinity(0)
        self._warming = threading.Thread(target=self._warm, daemon=True, name="robograde-warm-matplotlib")
        self._warm_failed = False
        self._warming.start()

    def _warm(self):
        try:
            _warm_matplotlib()
        except Exception:  # noqa: BLE001  (the grader's own drawing will say what is wrong)
            self._warm_failed = True

    def _single_threaded(self):
        """Wait for matplotlib's import, then briefly for other threads (a finished worker's
        output drains): True when the grader's main thread is its only thread."""
        self._warming.join()
        deadline = time.monotonic() + THREADS_SECONDS
        for thread in threading.enumerate():
            if thread is not threading.current_thread():
                thread.join(max(0.0, deadline - time.monotonic()))
        return threading.active_count() == 1

    def start(self, figures=(), animations=()):
        """Fork a child for each picture not cached yet, once matplotlib is imported: until
        then they wait in a queue (the grader never waits for the import here); nothing forks
        when that is unsafe."""
        jobs = [(f, "png") for f in figures] + [(a, "gif") for a in animations]
        waiting = {id(p) for p, _ in self._queued}
        self._queued += [(p, kind) for p, kind in jobs
                         if id(p) not in self._children and id(p) not in waiting and not self._cached(kind, p)]
        if not self._warming.is_alive():
            self._fork_queued()

    def _fork_queued(self, block=False):
        """Fork the queued pictures, as many as there are free places (all of them when
        block: waiting for the oldest child to make room)."""
        if not self._queued:
            return
        if not self._single_threaded() or self._warm_failed:
            self._queued = []   # drawn in the grader when taken
            return
        while self._queued:
            self._running = [child for child in self._running if child.wait(block=False) is None]
            if len(self._running) >= max(2, len(self._cores)):   # each holds its own copied pages
                if not block:
                    return
                self._running.pop(0).wait()
                continue
            picture, kind = self._queued.pop(0)
            child = self._fork(picture, kind)
            if child is not None:
                self._children[id(picture)] = (picture, child)
                self._running.append(child)

    @staticmethod
    def _cached(kind, picture):
        if kind == "gif" and not callable(picture):
            return True   # already bytes
        key = plots.PictureCache.key(kind, picture) if callable(picture) else None
        return key is not None and plots.PICTURES.has(key)

    def _fork(self, picture, kind):
        try:
            file = tempfile.TemporaryFile()
        except OSError:
            return None
        grader, pid = os.getpid(), None
        try:
            pid = os.fork()
            if pid == 0:
                self._draw_and_exit(picture, kind, file)
        except OSError:
            file.close()
            return None
        finally:
            if os.getpid() != grader:   # a child never returns into the grader's code, even
                os._exit(1)             # when a Ctrl-C lands before _draw_and_exit's own guard
        return _Child(pid, file)

    def _draw_and_exit(self, picture, kind, file):
        """In the child: draw, write the bytes to `file`, exit (0 only when all went well)
        without running any of the grader's exit code."""
        code = 1
        try:
            try:
                os.sched_setaffinity(0, self._cores)
            except OSError:
                pass
            data = plots.picture_png(picture) if kind == "png" else plots.animation_gif(picture)
            view = memoryview(data)
            while view:
                view = view[os.write(file.fileno(), view):]
            code = 0
        except BaseException:  # noqa: BLE001  (the grader draws it again and reports it)
            pass
        finally:
            os._exit(code)

    def _take(self, picture):
        if self._queued:   # all of them now, drawn side by side while the first is waited for
            self._fork_queued(block=True)
        entry = self._children.pop(id(picture), None)
        return None if entry is None else entry[1].result()

    def png(self, picture):
        """PNG bytes of the picture: its child's, else drawn here (plots.picture_png)."""
        data = self._take(picture)
        if data is None:
            return plots.picture_png(picture)
        if callable(picture):
            plots.PICTURES.put(plots.PictureCache.key("png", picture), data)
        return data

    def gif(self, animation):
        """GIF bytes of the animation: its child's, else made here (plots.animation_gif)."""
        data = self._take(animation)
        if data is None:
            return plots.animation_gif(animation)
        plots.PICTURES.put(plots.PictureCache.key("gif", animation), data)
        return data

    def close(self):
        """End and reap the children whose pictures nobody took, and wait for matplotlib's
        import: a daemon thread still drawing when the interpreter exits crashes it."""
        self._warming.join()
        for _, child in self._children.values():
            if child.status is None:
                try:
                    os.kill(child.pid, signal.SIGKILL)
                except ProcessLookupError:
                    pass
            child.result()
        self._children.clear()
        self._running.clear()
        self._queued.clear()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
