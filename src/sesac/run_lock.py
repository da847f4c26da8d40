"""One writer per folder: ``FOLDER/.lock``, held by a training run or an evaluation while it writes.

The lock file is JSON: the holder's ``pid``, ``host``, ``since`` (UTC, ISO 8601) and a random
``token``. It is made complete or not at all: written to a temporary file of its own, then
hard-linked to ``.lock``, which fails if the name exists, so two writers starting at once cannot
both win. A second writer gets :class:`RunLockedError`, whose one line names the holder.

A lock whose holder is dead (a ``kill -9``, a machine that lost power: its PID runs no process on
this host) is stale: the next writer takes it over and says so. A lock of another host is never
taken over, since its PID cannot be checked from here; the message says how to remove it.

Released on every way out of the ``with`` block (a return, an exception, Ctrl-C), and only if it
is still this holder's (its token), so a writer never removes another's lock.
"""

from __future__ import annotations

import json
import os
import secrets
import socket
import sys
from datetime import datetime, timezone
from pathlib import Path
from typing import Any

LOCK_FILE = ".lock"


class RunLockedError(RuntimeError):
    """Another process holds the folder's lock (the message names it), or the lock is unreadable."""


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # a process of another user
        return True
    return True


def read_lock(folder: str | Path) -> dict[str, Any] | None:
    """The holder recorded in ``folder/.lock`` (None when there is none); :class:`RunLockedError`
    if the file is not a lock's."""
    path = Path(folder) / LOCK_FILE
    try:
        holder = json.loads(path.read_text())
    except FileNotFoundError:
        return None
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as e:
        raise RunLockedError(f"{path} is not a lock file ({type(e).__name__}); remove it if no run uses {folder}") from e
    if not isinstance(holder, dict) or not {"pid", "host", "since", "token"} <= set(holder):
        raise RunLockedError(f"{path} is not a lock file (it lacks pid, host, since or token); "
                             f"remove it if no run uses {folder}")
    return holder


def describe(holder: dict[str, Any]) -> str:
    """``PID 123 on host1 since 2026-12-22T04:00:00+00:00``."""
    return f"PID {holder['pid']} on {holder['host']} since {holder['since']}"


class RunLock:
    """``with RunLock(folder, what="run"):`` holds ``folder/.lock`` for the block.

    ``what`` names the folder in the messages ("run folder", "evaluation folder"); ``log`` gets
    the one line said when a stale lock is taken over (default: stderr)."""

    def __init__(self, folder: str | Path, what: str = "run folder", log=None) -> None:
        self.folder = Path(folder)
        self.path = self.folder / LOCK_FILE
        self.what = what
        self.log = log or (lambda line: print(line, file=sys.stderr))
        self.holder: dict[str, Any] | None = None
        self._made_folder = False

    def acquire(self) -> None:
        """Take the lock, or raise :class:`RunLockedError` naming its holder."""
        if not self.folder.is_dir():
            self.folder.mkdir(parents=True)
            self._made_folder = True
        me = {"pid": os.getpid(), "host": socket.gethostname(),
              "since": datetime.now(timezone.utc).isoformat(timespec="seconds"), "token": secrets.token_hex(8)}
        tmp = self.folder / f"{LOCK_FILE}.{me['pid']}.{me['token']}.tmp"
        tmp.write_text(json.dumps(me) + "\n")
        try:
            for _ in range(3):  # a stale lock removed, then the race for the name run again
                try:
                    os.link(tmp, self.path)
                except FileExistsError:
                    holder = read_lock(self.folder)
                    if holder is None:  # released in between
                        continue
                    if holder["host"] != me["host"] or _alive(int(holder["pid"])):
                        raise RunLockedError(
                            f"{self.folder} is in use: another process writes this {self.what} ({describe(holder)}); "
                            f"wait for it to end, or use another folder"
                            + ("" if holder["host"] == me["host"] else
                               f" (if it is not running on {holder['host']} any more, remove {self.path})")
                        ) from None
                    self._remove_if(holder["token"])
                    self.log(f"taking over the stale lock of {self.folder} (the process that held it, "
                             f"{describe(holder)}, is gone)")
                    continue
                self.holder = me
                return
            raise RunLockedError(f"{self.folder}: could not take the lock {self.path}; try again")
        except BaseException:
            tmp.unlink(missing_ok=True)
            self.release()
            raise
        finally:
            tmp.unlink(missing_ok=True)

    def _remove_if(self, token: str) -> None:
        try:
            holder = read_lock(self.folder)
        except RunLockedError:
            return
        if holder is not None and holder["token"] == token:
            self.path.unlink(missing_ok=True)

    def release(self) -> None:
        """Remove the lock if it is still this holder's, and the folder if the lock made it and
        nothing was written into it (a run that failed before writing leaves no trace)."""
        if self.holder is not None:
            self._remove_if(self.holder["token"])
            self.holder = None
        if self._made_folder:
            self._made_folder = False
            try:
                self.folder.rmdir()  # only if empty
            except OSError:
                pass

    def __enter__(self) -> "RunLock":
        self.acquire()
        return self

    def __exit__(self, *exc) -> None:
        self.release()
