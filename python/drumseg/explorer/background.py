"""A computation of the page in a background thread (the map, the transient): start, cancel, join.

The subclass's ``_run`` does the work and checks ``self._cancel`` where it can stop; the page
polls ``finished``. Threads are daemons: a page closed mid-run does not keep the server alive.
"""

from __future__ import annotations

import threading
from typing import Optional

__all__ = ["BackgroundJob"]


class BackgroundJob:
    """A job run once in its own thread; ``_run`` is the subclass's work, ``THREAD_NAME`` its thread's name."""

    THREAD_NAME = "drumseg-explore-job"

    def __init__(self):
        self.error = ""
        self._cancel = threading.Event()
        self._thread: Optional[threading.Thread] = None

    @property
    def finished(self) -> bool:
        """The thread has ended (done, failed or cancelled)."""
        return self._thread is not None and not self._thread.is_alive()

    def start(self):
        self._thread = threading.Thread(target=self._run, name=self.THREAD_NAME, daemon=True)
        self._thread.start()
        return self

    def cancel(self) -> None:
        self._cancel.set()

    def join(self, timeout: Optional[float] = None) -> None:
        if self._thread is not None:
            self._thread.join(timeout)

    def _run(self) -> None:
        raise NotImplementedError
