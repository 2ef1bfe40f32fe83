"""A plan run's output folder: one run at a time, writable before any work, results as a set.

- Lock: the run holds an exclusive flock on the folder itself (the kernel drops it when
  the process dies, even by SIGKILL); a second run into the folder fails at once, naming
  the first one's process.
- Staging: results are written into `.NAME.staging/` inside the folder. When all are
  there, a manifest (`COMMIT`, written atomically) lists them; then the plan's earlier
  results that the new set does not have (old step pictures, decks of formats no longer
  exported) are removed and the new ones moved in, and the staging folder goes.
- A dead run's staging folder (found by the next run, under its lock) is finished if it
  holds a manifest (roll forward: the set was complete) and removed if not, so the folder
  never keeps a mix of two runs' results past the next run.
"""
import fcntl
import json
import os
import re
import shutil
import signal
import threading

from ..core.errors import AirbagFoldError
from ..io.atomic import atomic_write

STAGING_SUFFIX = ".staging"
MANIFEST = "COMMIT"
RUN_FILE = "RUN"              # in a staging folder: the process id of its run


class OutputFolder:
    """Context manager: `with OutputFolder(path, name, result_pattern) as out:` locks the
    folder (creating it), then out.staging is where results go and out.commit(files)
    publishes them."""

    def __init__(self, path, name, owns):
        self.path = os.path.abspath(path)
        self.name = name
        self.owns = owns          # file name -> True for the plan's own result files
        self.staging = os.path.join(self.path, f".{name}{STAGING_SUFFIX}")
        self._lock = None

    def __enter__(self):
        if os.path.exists(self.path) and not os.path.isdir(self.path):
            raise AirbagFoldError(f"output folder {self.path!r} is a file")
        try:
            os.makedirs(self.path, exist_ok=True)
            fd = os.open(self.path, os.O_RDONLY | os.O_DIRECTORY)
        except OSError as exc:
            raise AirbagFoldError(f"cannot create or open output folder {self.path!r}: "
                                  f"{exc.strerror}") from None
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            os.close(fd)
            raise AirbagFoldError(f"output folder {self.path!r} is in use by another "
                                  f"airbagfold run ({_holders(self.path)}); wait for it or "
                                  "choose another folder") from None
        self._lock = fd
        try:
            self._writable()
            finish_dead_runs(self.path)
            os.makedirs(self.staging)
            with open(os.path.join(self.staging, RUN_FILE), "w", encoding="utf-8") as handle:
                handle.write(f"{os.getpid()}\n")
        except BaseException:
            self._unlock()
            raise
        return self

    def _writable(self):
        probe = os.path.join(self.path, f".{self.name}.probe-{os.getpid()}")
        try:
            with open(probe, "w", encoding="utf-8") as handle:
                handle.write("probe\n")
            os.remove(probe)
        except OSError as exc:
            raise AirbagFoldError(f"output folder {self.path!r} is not writable: "
                                  f"{exc.strerror}") from None

    def commit(self, files):
        """Publish the staged files (names in self.staging) as the plan's result set."""
        with atomic_write(os.path.join(self.staging, MANIFEST), encoding="utf-8") as handle:
            json.dump({"files": list(files), "owned": sorted(
                f for f in os.listdir(self.path) if self.owns(f) and f not in files)}, handle)
        # the set is complete: a signal now waits until it is in place
        stops = {signal.SIGTERM, signal.SIGINT, signal.SIGHUP}
        main = threading.current_thread() is threading.main_thread()
        old = signal.pthread_sigmask(signal.SIG_BLOCK, stops) if main else None
        try:
            _roll_forward(self.path, self.staging)
        finally:
            if main:
                signal.pthread_sigmask(signal.SIG_SETMASK, old)

    def __exit__(self, *exc):
        shutil.rmtree(self.staging, ignore_errors=True)
        self._unlock()
        return False

    def _unlock(self):
        if self._lock is not None:
            os.close(self._lock)          # closing the last descriptor drops the lock
            self._lock = None


def _roll_forward(folder, staging):
    """Finish a committed staging folder: stale results out, new ones in, staging gone."""
    with open(os.path.join(staging, MANIFEST), encoding="utf-8") as handle:
        manifest = json.load(handle)
    for item in manifest["owned"]:
        try:
            os.remove(os.path.join(folder, item))
        except FileNotFoundError:
            pass
    for item in manifest["files"]:
        source = os.path.join(staging, item)
        if os.path.exists(source):          # moved already by a run that died after it
            os.replace(source, os.path.join(folder, item))
    shutil.rmtree(staging, ignore_errors=True)


def _holders(folder):
    pids = []
    for item in sorted(os.listdir(folder)):
        try:
            with open(os.path.join(folder, item, RUN_FILE), encoding="utf-8") as handle:
                pids.append(handle.read().strip())
        except OSError:
            continue
    return "process " + ", ".join(pids) if pids else "starting"


def finish_dead_runs(folder):
    """Staging folders of runs that died (call under the folder's lock): a committed one
    is finished, any other removed; returns their names."""
    found = []
    for item in sorted(os.listdir(folder)):
        path = os.path.join(folder, item)
        if not (item.startswith(".") and item.endswith(STAGING_SUFFIX) and os.path.isdir(path)):
            continue
        found.append(item)
        if os.path.isfile(os.path.join(path, MANIFEST)):
            _roll_forward(folder, path)
        else:
            shutil.rmtree(path, ignore_errors=True)
    return found


def plan_results(name, formats):
    """Predicate: is a file name one of plan `name`'s results (its document, a deck of one
    of `formats`, a step picture, the report)?"""
    pattern = re.compile(re.escape(name) + r"(\.FCStd|_step\d+(_strain)?\.png|\.(" +
                         "|".join(re.escape(f) for f in formats) + r"))|report\.json")
    return lambda item: pattern.fullmatch(item) is not None
