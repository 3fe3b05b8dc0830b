"""The two errors navbench raises on purpose: bad input, and a worker that died.

The command line turns either into one line on stderr and exit code 2, never a traceback.
"""

from __future__ import annotations


class InputError(ValueError):
    """Bad user input. The message names the input and says what is wrong with it."""


class WorkerCrashedError(RuntimeError):
    """A worker process of a run died, killed from outside or crashed in native code; what
    the run had finished is kept in its journal, and ``--resume`` continues it."""
