"""User-facing errors: one class tree so the CLI can print them on one line and exit 2."""


class GlidermissionError(Exception):
    """Bad input that the user can fix; the message says what is wrong and what to do."""


class InputFileError(GlidermissionError):
    """A data or mission file that cannot be read or lacks what is needed."""


class OptionError(GlidermissionError):
    """A command-line option or mission-file key with a bad value."""


class PlanningError(GlidermissionError):
    """The request is well-formed but no mission can be planned (land, currents, depth)."""


class OutputError(GlidermissionError):
    """An output folder or file that cannot be written (a file in the way, read-only, no space)."""


class Infeasible(PlanningError):
    """The request is sound but the mission cannot be done (currents too strong on every way); exit status 1."""

    exit_code = 1
