"""One driver per store: a lock file beside each ``<study>.zarr``.

``<out>/<study>.zarr.lock`` is a small JSON file (host, pid, process start time, lock time,
command, a random token), created with ``O_CREAT | O_EXCL`` so exactly one process can make it.
``railsweep run`` (and ``railsweep verify repair=true``) takes the lock of every store it writes
before touching it and removes it in a ``finally`` block, so a crash inside Python releases it
too; only a hard kill (``kill -9``, node failure) leaves it behind.

A lock that is already there is judged as follows:

* **same host, process alive** (same pid and the same process start time): refused, naming the
  holder;
* **same host, process gone** (or its pid now belongs to a younger process): stale; taken over
  with a note on stderr;
* **other host**: we cannot see its processes; refused unless ``force_unlock=true``;
* **unreadable** (empty or torn; a creator killed between create and write): refused unless
  ``force_unlock=true``.

Takeover renames the old lock to a unique name first and checks it is still the file it judged,
so two drivers taking over the same stale lock at once cannot both win. Caveats on shared file
systems (``O_EXCL`` on NFSv2/v3 clients, host names behind containers) are in ``docs/sweep.md``.
"""

from __future__ import annotations

import datetime as _dt
import json
import os
import socket
import sys
import uuid
from pathlib import Path
from typing import Any

from sweep.config import ConfigError


class LockError(ConfigError):
    """The store is locked by another driver (one line naming the holder)."""


def lock_path(store: str | Path) -> Path:
    """The lock file of a store: ``<study>.zarr.lock`` beside ``<study>.zarr``."""
    p = Path(store)
    return p.with_name(p.name + ".lock")


def _proc_start(pid: int) -> float | None:
    """Start time of a local process [s since the epoch] (Linux /proc), None if unknown."""
    try:
        stat = Path(f"/proc/{pid}/stat").read_text()
        ticks = int(stat.rsplit(")", 1)[1].split()[19])  # field 22: starttime [clock ticks]
        btime = next(int(line.split()[1]) for line in Path("/proc/stat").read_text().splitlines()
                     if line.startswith("btime "))
        return btime + ticks / os.sysconf("SC_CLK_TCK")
    except (OSError, ValueError, IndexError, StopIteration):
        return None


def _alive(pid: int, start: float | None) -> bool:
    """Whether local process ``pid`` is the one that started at ``start`` [s] (±2 s)."""
    if pid <= 0:
        return False
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # exists, another user's
        pass
    if start is None:
        return True
    now_start = _proc_start(pid)
    return now_start is None or abs(now_start - start) < 2.0


def _holder_text(info: dict) -> str:
    return (f"pid {info.get('pid')} on {info.get('host')} since {info.get('started')} "
            f"({info.get('command', '?')})")


def read_lock(path: Path) -> dict | None:
    """The JSON content of a lock file, None if missing or unreadable."""
    try:
        info = json.loads(path.read_text())
    except (OSError, ValueError):
        return None
    return info if isinstance(info, dict) else None


class StoreLock:
    """The driver lock of one store (a context manager).

    Parameters
    ----------
    store : str or Path
        The ``.zarr`` directory (it need not exist yet).
    force : bool
        Take over a lock held on another host or unreadable (``force_unlock=true``).
    command : str, optional
        Shown to a refused second driver; default the process's command line.
    """

    def __init__(self, store: str | Path, force: bool = False, command: str | None = None):
        self.path = lock_path(store)
        self.force = bool(force)
        if command is None:
            command = " ".join([Path(sys.argv[0]).name, *sys.argv[1:]]) if sys.argv else "?"
        self.command = command
        self.token = uuid.uuid4().hex
        self.held = False

    def _info(self) -> dict[str, Any]:
        pid = os.getpid()
        return {"host": socket.gethostname(), "pid": pid, "pid_start": _proc_start(pid),
                "started": _dt.datetime.now(_dt.UTC).isoformat(timespec="seconds"),
                "command": self.command, "token": self.token}

    def _create(self) -> bool:
        """Create the lock file atomically; False if it exists."""
        try:
            fd = os.open(self.path, os.O_CREAT | os.O_EXCL | os.O_WRONLY, 0o644)
        except FileExistsError:
            return False
        try:
            os.write(fd, (json.dumps(self._info()) + "\n").encode())
            os.fsync(fd)
        finally:
            os.close(fd)
        return True

    def _judge(self, info: dict | None) -> tuple[bool, str]:
        """(may take over, why) for an existing lock."""
        if info is None:
            return self.force, f"{self.path} exists but is unreadable"
        holder = _holder_text(info)
        if info.get("host") != socket.gethostname():
            return self.force, f"{self.path.name[:-5]} is locked by {holder}"
        if _alive(int(info.get("pid", -1)), info.get("pid_start")):
            return self.force, f"{self.path.name[:-5]} is in use by running {holder}"
        return True, f"stale lock of {holder}: that process is gone"

    def _take_over(self, seen: bytes) -> bool:
        """Move the judged lock aside; False if it changed in between (another driver won)."""
        aside = self.path.with_name(f"{self.path.name}.{self.token}.old")
        try:
            os.rename(self.path, aside)
        except FileNotFoundError:
            return True  # gone already: just try to create
        try:
            if aside.read_bytes() == seen:
                return True
            # a fresh lock of a faster driver: put it back unless yet another appeared
            try:
                os.link(aside, self.path)
            except FileExistsError:
                pass
            return False
        finally:
            aside.unlink(missing_ok=True)

    def acquire(self) -> StoreLock:
        """Take the lock, taking over a stale one; raise :class:`LockError` if held."""
        self.path.parent.mkdir(parents=True, exist_ok=True)
        for _ in range(5):
            if self._create():
                self.held = True
                return self
            try:
                seen = self.path.read_bytes()
            except FileNotFoundError:
                continue
            info = read_lock(self.path) if seen else None
            ok, why = self._judge(info)
            if not ok:
                hint = ("wait for it to finish, or pass force_unlock=true if that run is dead"
                        if info is None or info.get("host") != socket.gethostname()
                        else "wait for it to finish or stop it")
                raise LockError(f"{why}; {hint}")
            what = "stale" if "stale" in why else "forced"
            print(f"railsweep: taking over {what} lock {self.path} ({why})", file=sys.stderr)
            if not self._take_over(seen):
                continue
        if self._create():
            self.held = True
            return self
        raise LockError(f"{self.path}: could not take the lock (other drivers keep taking it)")

    def release(self) -> None:
        """Remove the lock if it is still ours (a forced takeover may have replaced it)."""
        if not self.held:
            return
        self.held = False
        info = read_lock(self.path)
        if info is not None and info.get("token") == self.token:
            self.path.unlink(missing_ok=True)

    def __enter__(self) -> StoreLock:
        return self.acquire()

    def __exit__(self, *exc: object) -> None:
        self.release()
