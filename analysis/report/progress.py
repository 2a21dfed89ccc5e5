"""Progress of a report run on stderr: one tqdm bar over the stages, its postfix naming the step
under way, redrawn every `HEARTBEAT_S` seconds by a daemon thread so that a long step (a multibody
run, a slow ramp) still shows its elapsed time: no stretch of more than a few seconds without output."""
from __future__ import annotations

import threading

from tqdm import tqdm

HEARTBEAT_S = 2.0


class ReportProgress:
    """`stage(name)` starts a stage, `say(text)` names the step inside it; `close()` at the end."""

    def __init__(self, stages: list[str], enabled: bool = True):
        self.bar = tqdm(total=len(stages), desc="shimmy report", unit="stage", disable=not enabled,
                        bar_format="{desc}: {n_fmt}/{total_fmt} stages [{elapsed}] {postfix}")
        self._stage = ""
        self._lock = threading.Lock()
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._beat, daemon=True)
        if enabled:
            self._thread.start()

    def _beat(self) -> None:
        while not self._stop.wait(HEARTBEAT_S):
            with self._lock:
                self.bar.refresh()

    def stage(self, name: str) -> None:
        with self._lock:
            if self._stage:
                self.bar.update(1)
            self._stage = name
            self.bar.set_postfix_str(name)

    def say(self, text: str) -> None:
        with self._lock:
            self.bar.set_postfix_str(f"{self._stage}: {text}" if self._stage else text)

    def close(self) -> None:
        self._stop.set()
        with self._lock:
            if self._stage:
                self.bar.update(1)
                self._stage = ""
            self.bar.set_postfix_str("done")
            self.bar.close()
