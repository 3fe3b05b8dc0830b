"""Ctrl-C that is never lost.

CPython raises KeyboardInterrupt wherever the main thread happens to be; when that is inside a
finaliser run by the garbage collector, the exception is printed as "ignored" and dropped, and
a long run would carry on. So the CLI's handler also sets :data:`REQUESTED`, and long loops
(the evaluation runner, between scenarios) check it and stop there.
"""

from __future__ import annotations

import signal
import threading
from typing import Any

REQUESTED = threading.Event()


def _handler(signum: int, frame: Any) -> None:
    REQUESTED.set()
    raise KeyboardInterrupt


def install() -> None:
    """Route SIGINT through :func:`_handler`, unless SIGINT is ignored (a background job)."""
    REQUESTED.clear()
    if signal.getsignal(signal.SIGINT) is signal.default_int_handler:
        signal.signal(signal.SIGINT, _handler)


def check() -> None:
    """Raise KeyboardInterrupt if Ctrl-C was pressed (and perhaps swallowed) since the start."""
    if REQUESTED.is_set():
        raise KeyboardInterrupt
