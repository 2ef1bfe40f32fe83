"""Running Gmsh: the one adapter the bag mesher (gmsh_mesher) and the facet re-mesh
(script_mesher) share.

Gmsh runs as a child process, never in-process: a Gmsh crash must not take FreeCAD with
it. Each child gets a process group of its own (a terminal's Ctrl-C does not reach it;
the run that started it ends it), a timeout, one thread (Gmsh meshes surfaces side by
side on threads, which changes the mesh from run to run; its random seed is fixed by
default), so the same input gives the same mesh. A child alive when the run is interrupted is ended by
`end_children()` (the plan runner calls it on SIGTERM and Ctrl-C).

Two Gmshes are known: PyPI's wheel (`gmsh`, libgmsh with its Python API, run through a
Python interpreter) and the system's (Debian's `gmsh` 4.8.4 executable). A path names
any other executable.
"""
import ctypes
import ctypes.util
import glob
import importlib.util
import os
import shutil
import signal
import subprocess
import sys
import threading
import time
from contextlib import contextmanager
from dataclasses import dataclass, field

from ..core.errors import AirbagFoldError

CHOICES = ("pypi", "system")
DEFAULT_CHOICE = "pypi"     # benchmarks/gmsh_benchmark.py: no crash and one mesh in 200 runs
DEFAULT_TIMEOUT = 600.0     # s, one Gmsh run; a bag the size limits allow meshes in seconds
DEFAULT_ATTEMPTS = 3        # a run that crashes or writes nothing is tried this often
_LAUNCH = "import sys, gmsh; gmsh.initialize(sys.argv, run=True); gmsh.finalize()"

_children = set()
_children_lock = threading.Lock()
_stopping = threading.Event()     # set by end_children(): no new run, no retry


@dataclass(frozen=True)
class GmshCommand:
    """How to start one Gmsh: the command before Gmsh's own arguments, extra environment."""
    argv: tuple
    name: str
    env: tuple = field(default=())

    def environment(self):
        return {**os.environ, **dict(self.env)}


def pypi_gmsh():
    """PyPI's Gmsh, from the `gmsh` module on this interpreter's path (set-up installs it
    into FreeCAD's AdditionalPythonPackages), run by the same Python in a child process."""
    spec = importlib.util.find_spec("gmsh")
    if spec is None or not spec.origin:
        raise AirbagFoldError("PyPI's Gmsh (the 'gmsh' Python package) is not installed: run "
                              "tools/setup.sh, or choose the system Gmsh")
    folder = os.path.dirname(spec.origin)
    # gmsh.py looks for its libgmsh beside it and one or two folders up, else takes any
    # libgmsh the system has (Debian's 4.8, which crashes under 4.15's API)
    near = [os.path.join(up, sub) for up in (folder, os.path.dirname(folder),
                                             os.path.dirname(os.path.dirname(folder)))
            for sub in ("", "lib")]
    if not any(glob.glob(os.path.join(d, "libgmsh.so.*")) for d in near):
        raise AirbagFoldError(f"PyPI's Gmsh in {folder} has no libgmsh beside it (pip's "
                              "--target drops it): run tools/setup.sh")
    path = os.pathsep.join([folder] + [p for p in os.environ.get("PYTHONPATH", "").split(
        os.pathsep) if p])
    return GmshCommand((_python(), "-c", _LAUNCH), "pypi", (("PYTHONPATH", path),))


def system_gmsh():
    """The `gmsh` executable on PATH (Debian's package)."""
    path = shutil.which("gmsh")
    if path is None:
        raise AirbagFoldError("no 'gmsh' executable on PATH: install Debian's gmsh, or "
                              "choose PyPI's Gmsh")
    return GmshCommand((path,), "system")


def gmsh_command(choice=None):
    """The Gmsh a choice names: 'pypi', 'system', or the path of an executable; None takes
    $AIRBAGFOLD_GMSH, else DEFAULT_CHOICE."""
    choice = choice or os.environ.get("AIRBAGFOLD_GMSH") or DEFAULT_CHOICE
    if choice == "pypi":
        return pypi_gmsh()
    if choice == "system":
        return system_gmsh()
    if os.sep in choice:
        return GmshCommand((choice,), choice)
    raise AirbagFoldError(f"unknown Gmsh {choice!r}: choose one of {', '.join(CHOICES)} or "
                          "the path of a Gmsh executable")


def _python():
    """This interpreter's executable (inside FreeCAD's GUI sys.executable is FreeCAD)."""
    version = f"python{sys.version_info.major}.{sys.version_info.minor}"
    if os.path.basename(sys.executable).startswith("python"):
        return sys.executable
    return shutil.which(version) or shutil.which("python3") or sys.executable


@dataclass(frozen=True)
class GmshRun:
    """One Gmsh job: arguments after the command, the file it must write, its limits."""
    args: tuple
    output: str
    timeout: float = DEFAULT_TIMEOUT
    attempts: int = DEFAULT_ATTEMPTS
    cwd: str = None


def run(command, job, on_retry=None):
    """Run a Gmsh job until it writes its output file; returns Gmsh's printed text.

    A crash or a run that writes nothing is tried again (on_retry(attempt, reason) hears of
    it); a run past the timeout is ended and not retried."""
    reason = "no message"
    for attempt in range(1, job.attempts + 1):
        if _stopping.is_set():
            raise AirbagFoldError("Gmsh run stopped: the run was interrupted")
        if os.path.exists(job.output):
            os.remove(job.output)
        code, text = _run_once(command, job)
        if code == 0 and os.path.exists(job.output) and os.path.getsize(job.output) > 0:
            return text
        last = (text.strip().splitlines() or ["no message"])[-1]
        reason = (f"killed by signal {-code} ({last})" if code < 0 else
                  f"exit code {code} ({last})" if code else f"no mesh written ({last})")
        if on_retry is not None and attempt < job.attempts:
            on_retry(attempt, reason)
    raise AirbagFoldError(f"Gmsh ({command.name}) made no mesh in {job.attempts} runs: {reason}")


def _run_once(command, job):
    try:
        child = subprocess.Popen(command.argv + tuple(job.args), cwd=job.cwd,
                                 env=command.environment(), stdout=subprocess.PIPE,
                                 stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL,
                                 start_new_session=True, preexec_fn=die_with_parent)
    except OSError as exc:
        raise AirbagFoldError(f"cannot run Gmsh ({command.name}) as {command.argv[0]!r}: "
                              f"{exc.strerror}") from exc
    with tracked(child):
        try:
            output, _ = child.communicate(timeout=job.timeout)
        except subprocess.TimeoutExpired:
            end_child(child)
            raise AirbagFoldError(f"Gmsh ({command.name}) did not finish within its time "
                                  f"limit of {job.timeout:g} s; it was stopped") from None
        except BaseException:
            end_child(child)
            raise
    return child.returncode, output.decode("utf-8", "replace")


def _load_prctl():
    try:
        return ctypes.CDLL(ctypes.util.find_library("c") or "libc.so.6", use_errno=True).prctl
    except (OSError, AttributeError):
        return None


_PRCTL = _load_prctl() if sys.platform.startswith("linux") else None
_PR_SET_PDEATHSIG = 1


def die_with_parent():
    """In the child before exec: the kernel sends it SIGKILL when the process that started
    it dies (a run killed by SIGKILL has no chance to end its children)."""
    if _PRCTL is not None:
        _PRCTL(_PR_SET_PDEATHSIG, signal.SIGKILL, 0, 0, 0)


def end_child(child):
    """End a child and its process group: SIGTERM, then SIGKILL after a moment."""
    for sig, wait in ((signal.SIGTERM, 2.0), (signal.SIGKILL, 5.0)):
        try:
            os.killpg(child.pid, sig)
        except (ProcessLookupError, PermissionError):
            pass
        try:
            child.wait(timeout=wait)
            return
        except subprocess.TimeoutExpired:
            continue


@contextmanager
def tracked(child):
    """Within it, `child` (a Gmsh process at work) is one that end_children() ends."""
    with _children_lock:
        _children.add(child)
    try:
        yield child
    finally:
        with _children_lock:
            _children.discard(child)


def running_children():
    """How many Gmsh children are at work now (end_children() would end them)."""
    with _children_lock:
        return len(_children)


def stopping():
    """Whether end_children() was called: no Gmsh run may start."""
    return _stopping.is_set()


def end_children():
    """End every Gmsh child still running and start no other (an interrupted run: the
    process is about to exit); returns how many were ended."""
    _stopping.set()
    with _children_lock:
        alive = list(_children)
    for child in alive:
        end_child(child)
    return len(alive)


def elapsed(command, job):
    """(seconds, exit code, printed text) of one run, retries off: for benchmarks."""
    started = time.perf_counter()
    code, text = _run_once(command, GmshRun(job.args, job.output, job.timeout, 1, job.cwd))
    return time.perf_counter() - started, code, text
