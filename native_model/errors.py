"""Errors a user can act on: one line naming the file, the key and the fix."""


class SceneError(ValueError):
    """A scene that cannot be run as written.

    ``str(err)`` is one line: ``FILE: KEY: what is wrong; fix``.
    """

    def __init__(self, source, key, problem, fix=""):
        self.source = str(source)
        self.key = key
        self.problem = problem
        self.fix = fix
        msg = f"{self.source}: {key}: {problem}"
        if fix:
            msg += f"; {fix}"
        super().__init__(_printable(msg))


def _printable(text):
    """One line whatever the scene held: control characters (newlines, NEL, NUL) escaped."""
    return "".join(c if c.isprintable() else repr(c)[1:-1] for c in text)


class UnstableRun(RuntimeError):
    """The integration went unstable (NaN/inf or runaway energy) at run time."""
