"""Graceful stops: SIGINT / SIGTERM end a run at the end of the current step, after a checkpoint.

The first signal only sets a flag (the run checks it once per step, writes a checkpoint and
raises :class:`lucy.errors.Interrupted`, exit 130 / 143); a second one raises
:class:`HardInterrupt` at once. Every file lucy writes is written atomically, so stopping at any
point leaves no half-written file behind.
"""

from __future__ import annotations

import signal
import threading

SIGNAL_NAMES = {signal.SIGINT: "SIGINT", signal.SIGTERM: "SIGTERM"}


class HardInterrupt(KeyboardInterrupt):
    """A second SIGINT/SIGTERM: stop now (exit code 128 + signal number)."""

    def __init__(self, signum: int) -> None:
        super().__init__(SIGNAL_NAMES.get(signum, str(signum)))
        self.signum = signum
        self.exit_code = 128 + int(signum)


class SignalGuard:
    """Context manager: while active, SIGINT/SIGTERM set ``signum`` instead of stopping.

    Only installs handlers in the main thread (elsewhere it is inert); restores the previous
    handlers on exit.
    """

    def __init__(self) -> None:
        self.signum: int | None = None
        self._old: dict[int, object] = {}

    @property
    def name(self) -> str:
        return SIGNAL_NAMES.get(self.signum, str(self.signum))

    @property
    def exit_code(self) -> int:
        return 128 + int(self.signum or 0)

    def _handle(self, signum, frame) -> None:
        if self.signum is not None:
            raise HardInterrupt(signum)
        self.signum = signum

    def __enter__(self) -> SignalGuard:
        if threading.current_thread() is threading.main_thread():
            for s in SIGNAL_NAMES:
                try:
                    self._old[s] = signal.signal(s, self._handle)
                except (ValueError, OSError):  # pragma: no cover - exotic embedding
                    pass
        return self

    def __exit__(self, *exc) -> None:
        for s, old in self._old.items():
            signal.signal(s, old if old is not None else signal.SIG_DFL)
        self._old.clear()
