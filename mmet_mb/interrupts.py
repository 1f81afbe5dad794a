"""Stop requests from SIGINT and SIGTERM: a flag that the run loop reads, never an exception in a callback.

Exudyn runs Python pre-step functions from its C++ step loop; an exception raised there (Python's
default SIGINT handler raises KeyboardInterrupt) becomes a solver failure, which looks like a divergence.
:func:`stop_on_signals` installs handlers that only record which signal came; the simulation's pre-step
function sees the record and ends the solve at the next sample boundary (see ``chunks.Recorder``).
"""

from __future__ import annotations

import signal
import threading
from contextlib import contextmanager

SIGNALS = (signal.SIGINT, signal.SIGTERM)


class StopRequest:
    """Which signal asked the run to stop (``None``: none yet)."""

    def __init__(self):
        self.signal_name: str | None = None

    @property
    def requested(self) -> bool:
        return self.signal_name is not None

    def handler(self, signum, frame) -> None:
        if self.signal_name is None:                 # the first signal names the stop
            self.signal_name = signal.Signals(signum).name


def exit_code(signal_name: str | None) -> int:
    """The shell's convention for a process ended by a signal: 128 + its number (130 SIGINT, 143 SIGTERM)."""
    return 128 + int(signal.Signals[signal_name]) if signal_name else 130


@contextmanager
def stop_on_signals():
    """For the duration of the block, SIGINT and SIGTERM set a :class:`StopRequest` (yielded) instead of
    raising or ending the process; the previous handlers come back afterwards.

    A signal that is ignored (e.g. SIGINT in a job a shell started in the background) stays ignored, and
    outside the main thread (where Python cannot install handlers) nothing is installed.
    """
    request = StopRequest()
    previous = {}
    if threading.current_thread() is threading.main_thread():
        for signum in SIGNALS:
            old = signal.getsignal(signum)
            if old is signal.SIG_IGN:
                continue
            previous[signum] = old
            signal.signal(signum, request.handler)
    try:
        yield request
    finally:
        for signum, old in previous.items():
            signal.signal(signum, old if old is not None else signal.SIG_DFL)


class Terminated(KeyboardInterrupt):
    """SIGTERM outside a run's integration (see :func:`terminate_raises`)."""


def _raise_terminated(signum, frame):
    raise Terminated


@contextmanager
def terminate_raises():
    """For the duration of the block, SIGTERM raises :class:`Terminated` (as SIGINT raises KeyboardInterrupt),
    so that a command can say so in one line; :func:`stop_on_signals` takes over during integration."""
    installed = threading.current_thread() is threading.main_thread() and \
        signal.getsignal(signal.SIGTERM) is signal.SIG_DFL
    if installed:
        signal.signal(signal.SIGTERM, _raise_terminated)
    try:
        yield
    finally:
        if installed:
            signal.signal(signal.SIGTERM, signal.SIG_DFL)
