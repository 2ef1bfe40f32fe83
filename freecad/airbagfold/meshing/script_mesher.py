"""The mesher the core's facet re-mesh takes (core.facet_remesh.remesh_facets): each .geo
script written to a temporary folder and meshed by a Gmsh run of its own (gmsh_process:
child process, time limit, retries), as many at once as there are processors, and each
mesh read back from its .msh (format 2.2) as arrays.
"""
import os
import tempfile
from concurrent.futures import ThreadPoolExecutor
from functools import partial

import numpy as np

from ..core.facet_remesh import PlanarMesh
from .gmsh_process import GmshCommand, GmshRun, gmsh_command, run


def script_mesher(gmsh=None):
    """mesh_scripts for the facet re-mesh: scripts -> a PlanarMesh each, through the Gmsh
    `gmsh` names (a GmshCommand, or a choice for gmsh_process.gmsh_command: 'pypi',
    'system', a path, or None for the default), looked up when there is a script to
    mesh."""
    return partial(_mesh_scripts, gmsh=gmsh)


def _mesh_scripts(scripts, gmsh):
    """Gmsh on each script, as many at once as there are processors (the longest
    scripts first); each script's mesh."""
    command = gmsh if isinstance(gmsh, GmshCommand) else gmsh_command(gmsh)
    with tempfile.TemporaryDirectory(prefix="airbagfold-remesh-") as folder:
        jobs = []
        for k, script in enumerate(scripts):
            geo, msh = (os.path.join(folder, f"facets{k}.{ext}") for ext in ("geo", "msh"))
            with open(geo, "w") as handle:
                handle.write(script)
            jobs.append(GmshRun((geo, "-2", "-nt", "1", "-o", msh), msh))

        def mesh_one(k):
            run(command, jobs[k])
            return _read_msh22(jobs[k].output)

        order = sorted(range(len(scripts)), key=lambda k: -len(scripts[k]))
        results = [None] * len(scripts)
        with ThreadPoolExecutor(max_workers=os.cpu_count() or 2) as pool:
            for k, result in zip(order, pool.map(mesh_one, order)):
                results[k] = result
        return results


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
