"""Progress bar of a run (rich): simulated time, dt, steps/s and ETA; silent off a terminal."""

from __future__ import annotations

import sys
import time

from rich.console import Console
from rich.progress import BarColumn, Progress, ProgressColumn, TextColumn, TimeRemainingColumn
from rich.text import Text


class _Rate(ProgressColumn):
    def render(self, task) -> Text:
        rate = task.fields.get("rate", 0.0)
        return Text(f"{rate:7.1f} steps/s")


class RunProgress:
    """Context manager: ``update(t, dt, steps)``; enabled on a TTY unless ``quiet``."""

    def __init__(self, t_end: float, enabled: bool | None = None, quiet: bool = False) -> None:
        if enabled is None:
            enabled = sys.stderr.isatty()
        self.enabled = bool(enabled) and not quiet
        self.t_end = t_end
        self._progress = None
        self._task = None
        self._t0 = time.perf_counter()
        self._steps0 = 0

    def __enter__(self) -> RunProgress:
        if self.enabled:
            self._progress = Progress(
                TextColumn("t = {task.fields[t]:.4g} / {task.total:.4g}"),
                BarColumn(),
                TextColumn("dt = {task.fields[dt]:.3e}"),
                TextColumn("step {task.fields[steps]}"),
                _Rate(),
                TextColumn("ETA"),
                TimeRemainingColumn(),
                console=Console(stderr=True),
                transient=False,
            )
            self._progress.__enter__()
            self._task = self._progress.add_task(
                "run", total=self.t_end, t=0.0, dt=0.0, steps=0, rate=0.0
            )
        return self

    def update(self, t: float, dt: float, steps: int) -> None:
        if self._progress is None:
            return
        el = time.perf_counter() - self._t0
        rate = steps / el if el > 0 else 0.0
        self._progress.update(self._task, completed=t, t=t, dt=dt, steps=steps, rate=rate)

    def __exit__(self, *exc) -> None:
        if self._progress is not None:
            self._progress.__exit__(*exc)
