"""What can go wrong on the student's side of the pipe, each with a one-line reason.

`outcome` is the submission-level status it implies: "failed" (the code answered wrongly or
raised) or "timeout". Scenario code may catch StudentRaised to test for expected exceptions;
everything else usually propagates, and the pipeline turns it into zero points and its reason.
"""


class StudentCodeError(Exception):
    outcome = "failed"

    def __init__(self, reason, details=""):
        reason = " ".join(str(reason).split())  # one line, whatever the message held
        super().__init__(reason)
        self.reason = reason
        self.details = details


class ImportFailed(StudentCodeError):
    """The module could not be imported: missing file, syntax error, exception at import."""


class MissingFunction(StudentCodeError):
    """The module imported but lacks the function a scenario calls."""


class StudentRaised(StudentCodeError):
    """The student's function raised; exc_type and mro name the exception class."""

    def __init__(self, function, info):
        self.function = function
        self.exc_type = info.get("type", "Exception")
        self.mro = list(info.get("mro", [self.exc_type]))
        self.message = info.get("message", "")
        where = f" ({info['file']}, line {info['line']})" if info.get("line") else ""
        if self.exc_type == "NotImplementedError":
            reason = f"{function}() is not implemented yet (raises NotImplementedError){where}"
        else:
            reason = f"{function}() raised {self.exc_type}: {self.message}{where}"
        super().__init__(reason[:300], info.get("traceback", ""))

    def is_a(self, class_name):
        """True when the raised exception is class_name or a subclass of it."""
        return class_name in self.mro


class BadReturnValue(StudentCodeError):
    """The function returned something of the wrong kind, shape or value (NaN, inf, ...)."""


class StudentTimeout(StudentCodeError):
    outcome = "timeout"


class StudentCrashed(StudentCodeError):
    """The worker process died: os._exit, a segfault, a resource limit, a kill."""
