"""The real model (``models.simulate.simulate``) that SIGKILLs its own process at one case.

A deterministic driver crash for the kill-and-resume test: with ``cluster=sync`` the cases run
in the driver, in batch order, so killing at case ``RAILSWEEP_TEST_KILL_AT`` (1-based; unset or
0: never) leaves exactly the batches finished before it in the store, however fast the machine.
"""

from __future__ import annotations

import os
import signal

from models.simulate import simulate as _simulate
from models.simulate import warmup  # noqa: F401  (sweep.engine.worker.warmup calls it)

_calls = 0


def simulate(*args, **kwargs):
    """:func:`models.simulate.simulate`, but kill this process (SIGKILL) at the chosen call."""
    global _calls
    _calls += 1
    if _calls == int(os.environ.get("RAILSWEEP_TEST_KILL_AT", "0") or 0):
        os.kill(os.getpid(), signal.SIGKILL)
    return _simulate(*args, **kwargs)
