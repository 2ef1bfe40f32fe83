"""A warm Gmsh: PyPI's Gmsh kept loaded in a child process that meshes .geo files one
after another (GmshServer), so that a run of the facet re-mesh costs its meshing and not
the 0.2-0.4 s of starting Python and loading libgmsh (the re-mesh runs Gmsh in two or
three passes, the later ones on a few facets).

Each file is meshed in a Gmsh session of its own (initialize, open, mesh 2D, write,
clear, finalize: one thread, the default seed), which writes the same file byte for byte
as a cold run of gmsh_process.  The child is started like a cold one (a process group of
its own, killed when the thread that started it ends), is one of gmsh_process's children
while it meshes (end_children ends it), and leaves by itself when its stdin closes or
after IDLE_SECONDS without work.  Anything unexpected (a crash, an error, no file) only
retires the server: the caller then runs Gmsh cold, which retries and names the reason.
"""
import os
import select
import subprocess
import time

from ..core.errors import AirbagFoldError
from . import gmsh_process

IDLE_SECONDS = 120.0        # an unused server leaves after this long

# the child: one request line per file ("geo<TAB>msh"), one reply line each on its fd
_SERVE = r"""
import os, select, sys
import gmsh
reply, idle = int(sys.argv[1]), float(sys.argv[2])
while select.select([sys.stdin], [], [], idle)[0]:
    line = sys.stdin.readline()
    if not line:
        break
    geo, msh = line.rstrip("\n").split("\t")
    try:
        gmsh.initialize(["gmsh", "-nt", "1"])
        gmsh.open(geo)
        gmsh.model.mesh.generate(2)
        gmsh.write(msh)
        gmsh.clear()
        gmsh.finalize()
    except Exception:
        os.write(reply, b"error\n")
        break
    os.write(reply, b"ok\n")
"""


def can_serve(command):
    """Whether a GmshCommand can run warm: PyPI's Gmsh (a Python with the gmsh module)."""
    return command.name == "pypi"


class GmshServer:
    """One warm PyPI Gmsh child: mesh(geo, msh) while alive."""

    def __init__(self, command):
        self.command = command
        read, write = os.pipe()
        try:
            self.child = subprocess.Popen(
                (command.argv[0], "-c", _SERVE, str(write), repr(IDLE_SECONDS)),
                env=command.environment(), stdin=subprocess.PIPE,
                stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, pass_fds=(write,),
                start_new_session=True, preexec_fn=gmsh_process.die_with_parent)
        except OSError:
            os.close(read)
            self.child = None
        else:
            self.reply = read
        finally:
            os.close(write)

    @property
    def alive(self):
        return self.child is not None and self.child.poll() is None

    def mesh(self, geo, msh, timeout=gmsh_process.DEFAULT_TIMEOUT):
        """Mesh geo into msh: True if the file was written, False if the server could not
        (it is then closed); past `timeout` s the child is ended and the run refused,
        as a cold run is."""
        if gmsh_process.stopping():
            raise AirbagFoldError("Gmsh run stopped: the run was interrupted")
        if not self.alive:
            return False
        if os.path.exists(msh):
            os.remove(msh)
        with gmsh_process.tracked(self.child):
            try:
                self.child.stdin.write(f"{geo}\t{msh}\n".encode())
                self.child.stdin.flush()
            except OSError:
                self.close()
                return False
            answer = self._answer(timeout)
        if answer is None:
            gmsh_process.end_child(self.child)
            self.close()
            raise AirbagFoldError(f"Gmsh ({self.command.name}) did not finish within its "
                                  f"time limit of {timeout:g} s; it was stopped")
        if answer != b"ok" or not os.path.exists(msh) or os.path.getsize(msh) == 0:
            self.close()
            return False
        return True

    def _answer(self, timeout):
        """The child's reply line (b'' if it died), or None past the timeout."""
        end, got = time.monotonic() + timeout, b""
        while not got.endswith(b"\n"):
            left = end - time.monotonic()
            if left <= 0 or not select.select([self.reply], [], [], left)[0]:
                return None
            chunk = os.read(self.reply, 64)
            if not chunk:
                return b""
            got += chunk
        return got.strip()

    def close(self):
        """Let the child go (its stdin closes: it leaves; subprocess reaps it) and free
        the pipe."""
        if self.child is None:
            return
        child, self.child = self.child, None
        try:
            child.stdin.close()
        except OSError:
            pass
        os.close(self.reply)

    def __del__(self):
        try:
            self.close()
        except Exception:       # interpreter shutdown: the child leaves with its stdin
            pass
