"""The mesher the core's facet re-mesh takes (core.facet_remesh.remesh_facets): each .geo
script written to a temporary folder and meshed by Gmsh, as many at once as there are
processors, and each mesh read back from its .msh (format 2.2) as arrays.  PyPI's Gmsh
runs warm (gmsh_server: started when the mesher is made, so that it loads while the
re-mesh writes its first scripts, and kept for the passes after); a script no warm Gmsh
takes is meshed by a Gmsh run of its own (gmsh_process: child process, time limit,
retries).  Both write the same mesh.
"""
import os
import queue
import tempfile
from concurrent.futures import ThreadPoolExecutor

import numpy as np

from ..core.errors import AirbagFoldError
from ..core.facet_remesh import PlanarMesh
from . import gmsh_process
from .gmsh_process import GmshCommand, GmshRun, gmsh_command, run
from .gmsh_server import GmshServer, can_serve


def script_mesher(gmsh=None, warm=True):
    """mesh_scripts for the facet re-mesh: scripts -> a PlanarMesh each, through the Gmsh
    `gmsh` names (a GmshCommand, or a choice for gmsh_process.gmsh_command: 'pypi',
    'system', a path, or None for the default), looked up when there is a script to
    mesh; with `warm`, PyPI's Gmsh starts loading at once (one child per processor)."""
    return ScriptMesher(gmsh, warm)


class ScriptMesher:
    """mesh_scripts with warm Gmsh children kept between calls (script_mesher)."""

    def __init__(self, gmsh=None, warm=True):
        self.gmsh = gmsh
        self.workers = os.cpu_count() or 2
        self.warm = warm
        self._idle = queue.SimpleQueue()     # warm servers not meshing
        self._top_up()

    def _command(self):
        return self.gmsh if isinstance(self.gmsh, GmshCommand) else gmsh_command(self.gmsh)

    def _top_up(self):
        """As many warm servers as workers, started from this thread (a child dies with
        the thread that started it)."""
        if not self.warm or gmsh_process.stopping():
            return                      # (a run being interrupted starts nothing)
        try:
            command = self._command()
        except AirbagFoldError:
            return                      # named when there is a script to mesh
        if not can_serve(command):
            return
        servers = []
        while not self._idle.empty():
            server = self._idle.get()
            if server.alive and server.command == command:
                servers.append(server)
            else:
                server.close()
        while len(servers) < self.workers:
            servers.append(GmshServer(command))
        for server in servers:
            self._idle.put(server)

    def __call__(self, scripts):
        """Gmsh on each script, as many at once as there are processors (the longest
        scripts first); each script's mesh."""
        command = self._command()
        self._top_up()
        with tempfile.TemporaryDirectory(prefix="airbagfold-remesh-") as folder:
            jobs = []
            for k, script in enumerate(scripts):
                geo, msh = (os.path.join(folder, f"facets{k}.{ext}") for ext in ("geo", "msh"))
                with open(geo, "w") as handle:
                    handle.write(script)
                jobs.append(GmshRun((geo, "-2", "-nt", "1", "-o", msh), msh))

            def mesh_one(k):
                self._mesh(command, jobs[k])
                return _read_msh22(jobs[k].output)

            order = sorted(range(len(scripts)), key=lambda k: -len(scripts[k]))
            results = [None] * len(scripts)
            with ThreadPoolExecutor(max_workers=self.workers) as pool:
                for k, result in zip(order, pool.map(mesh_one, order)):
                    results[k] = result
        self._top_up()                  # warm for the next pass
        return results

    def _mesh(self, command, job):
        """One job on a warm server if one is idle and takes it, else a cold run."""
        try:
            server = self._idle.get_nowait()
        except queue.Empty:
            server = None
        if server is not None:
            try:
                done = server.command == command and server.mesh(job.args[0], job.output,
                                                                   job.timeout)
            finally:
                self._idle.put(server)
            if done:
                return
        run(command, job)

    def close(self):
        """Let the warm children go."""
        while not self._idle.empty():
            self._idle.get().close()


def _read_msh22(path):
    """The PlanarMesh of a Gmsh 2.2 file: its nodes' xy and its surface elements."""
    with open(path) as handle:
        text = handle.read().split("$")
    ids, xy, rows, surface = [], [], [], []
    for block in text:
        if block.startswith("Nodes"):
            for row in block.split("\n")[2:]:
                parts = row.split()
                if len(parts) == 4:
                    ids.append(int(parts[0]))
                    xy.append((float(parts[1]), float(parts[2])))
        elif block.startswith("Elements"):
            for row in block.split("\n")[2:]:
                parts = row.split()
                if len(parts) < 3 or parts[1] not in ("2", "3"):
                    continue
                ntags = int(parts[2])
                surface.append(int(parts[3 + ntags - 1]))
                nodes = [int(p) for p in parts[3 + ntags:]]
                rows.append(nodes + [-1] * (4 - len(nodes)))
    return PlanarMesh(np.array(ids, dtype=np.int64), np.array(xy, dtype=float).reshape(-1, 2),
                      np.array(rows, dtype=np.int64).reshape(-1, 4),
                      np.array(surface, dtype=np.int64))
