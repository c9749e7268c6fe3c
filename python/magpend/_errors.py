"""The exceptions of magpend: every refusal or failure of the library is one of these, with the
library's one-line message (the CLI prints the same line after ``Error:``)."""


class Error(Exception):
    """Any error of magpend."""


class ArgumentError(Error, ValueError):
    """A value or combination refused before anything is computed: a bad argument, a run that
    costs more than ``max_steps`` or the memory, a folder that cannot be claimed. The message
    names the value and what was expected."""


class RunError(Error, RuntimeError):
    """The computation or writing its outputs failed (an engine error, an unreadable file)."""


for _cls in (Error, ArgumentError, RunError):
    _cls.__module__ = "magpend"
