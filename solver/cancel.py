"""`Cancelled`: a long computation stopped because its caller asked it to (should_stop() returned True).

One class for the whole program: solver.sweep raises it, the dashboard's jobs raise it when a newer request
supersedes theirs, and the dashboard's worker process reports it as "cancelled" rather than as a crash.
"""


class Cancelled(Exception):
    """Raised when should_stop() returned True; the partial result is dropped."""
