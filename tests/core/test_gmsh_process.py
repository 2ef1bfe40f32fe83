"""The one Gmsh adapter, with the real Gmshes: choice, time limit, retries, children."""
import os
import time

import numpy as np
import pytest

from freecad.airbagfold.meshing import gmsh_process
from freecad.airbagfold.core.errors import AirbagFoldError

# A disc meshed finely enough to keep any Gmsh busy for minutes.
BUSY = """SetFactory("OpenCASCADE");
Disk(1) = {0, 0, 0, 640, 640};
Mesh.CharacteristicLengthMax = 0.05;
"""


def gmshes():
    found = []
    for choice in gmsh_process.CHOICES:
        try:
            found.append(gmsh_process.gmsh_command(choice))
        except AirbagFoldError:
            continue
    return found


def test_both_gmshes_are_installed_and_pypi_is_the_default():
    assert [c.name for c in gmshes()] == ["pypi", "system"]
    assert gmsh_process.DEFAULT_CHOICE == "pypi"


@pytest.mark.parametrize("command", gmshes(), ids=lambda c: c.name)
def test_a_run_past_its_time_limit_is_stopped_and_named(tmp_path, command):
    geo, msh = tmp_path / "busy.geo", tmp_path / "busy.msh"
    geo.write_text(BUSY)
    job = gmsh_process.GmshRun((str(geo), "-2", "-nt", "1", "-o", str(msh)), str(msh),
                               timeout=2.0)
    started = time.monotonic()
    with pytest.raises(AirbagFoldError, match=rf"Gmsh \({command.name}\) did not finish "
                                              r"within its time limit of 2 s; it was stopped"):
        gmsh_process.run(command, job)
    assert time.monotonic() - started < 15
    assert not gmsh_process.running_children()                # nothing left running or registered
    assert not msh.exists()


@pytest.mark.parametrize("command", gmshes(), ids=lambda c: c.name)
def test_the_same_script_gives_the_same_mesh(tmp_path, command):
    geo = tmp_path / "disc.geo"
    geo.write_text('SetFactory("OpenCASCADE");\nDisk(1) = {0, 0, 0, 100, 60};\n'
                   "Mesh.CharacteristicLengthMax = 4;\nMesh.RecombineAll = 1;\n")
    meshes = []
    for k in range(3):
        msh = tmp_path / f"disc{k}.msh"
        gmsh_process.run(command, gmsh_process.GmshRun(
            (str(geo), "-2", "-nt", "1", "-format", "msh22", "-o", str(msh)), str(msh)))
        meshes.append(msh.read_bytes().split(b"$Nodes", 1)[1])
    assert meshes[0] == meshes[1] == meshes[2]


def test_a_crashing_gmsh_is_tried_again_then_named(tmp_path):
    runs = tmp_path / "runs"
    crashing = tmp_path / "gmsh"
    crashing.write_text(f"#!/bin/sh\necho run >> {runs}\nkill -SEGV $$\n")
    crashing.chmod(0o755)
    heard = []
    job = gmsh_process.GmshRun(("x.geo",), str(tmp_path / "x.msh"), attempts=3)
    with pytest.raises(AirbagFoldError, match=r"made no mesh in 3 runs: killed by signal 11"):
        gmsh_process.run(gmsh_process.gmsh_command(str(crashing)), job,
                         on_retry=lambda k, why: heard.append(k))
    assert runs.read_text().count("run") == 3 and heard == [1, 2]


def test_an_unknown_choice_is_named():
    with pytest.raises(AirbagFoldError, match="unknown Gmsh 'newest': choose one of pypi, "
                                              "system or the path"):
        gmsh_process.gmsh_command("newest")


RECTANGLE = ("Point(1) = {0, 0, 0, 3};\nPoint(2) = {40, 0, 0, 3};\nPoint(3) = {40, 25, 0, 3};\n"
             "Point(4) = {0, 25, 0, 3};\nLine(1) = {1, 2};\nLine(2) = {2, 3};\n"
             "Line(3) = {3, 4};\nLine(4) = {4, 1};\nCurve Loop(1) = {1, 2, 3, 4};\n"
             "Plane Surface(1) = {1};\nMesh.RecombineAll = 1;\nMesh.MshFileVersion = 2.2;\n")


def test_a_warm_gmsh_writes_what_a_cold_run_writes(tmp_path):
    """The warm PyPI Gmsh (gmsh_server) meshes file after file, each the same bytes as a
    Gmsh run of its own, and is not a running child between files."""
    from freecad.airbagfold.meshing.gmsh_server import GmshServer
    command = gmsh_process.gmsh_command("pypi")
    geo = tmp_path / "rect.geo"
    geo.write_text(RECTANGLE)
    cold = tmp_path / "cold.msh"
    gmsh_process.run(command, gmsh_process.GmshRun((str(geo), "-2", "-nt", "1", "-o",
                                                    str(cold)), str(cold)))
    server = GmshServer(command)
    try:
        for k in range(3):
            warm = tmp_path / f"warm{k}.msh"
            assert server.mesh(str(geo), str(warm))
            assert warm.read_bytes() == cold.read_bytes()
            assert not gmsh_process.running_children()
    finally:
        server.close()
    assert not server.alive and not server.mesh(str(geo), str(tmp_path / "after.msh"))


def test_a_script_whose_warm_gmsh_died_is_meshed_cold_and_the_gmsh_replaced(tmp_path):
    """A warm child that is gone (killed, or left after its idle time) costs nothing but
    its speed: the script it was given is meshed by a Gmsh run of its own, and the next
    call of the mesher starts another warm child."""
    from freecad.airbagfold.meshing.gmsh_process import GmshRun
    from freecad.airbagfold.meshing.script_mesher import _read_msh22, script_mesher
    mesher = script_mesher("pypi")
    try:
        first = mesher([RECTANGLE])[0]
        for server in _idle_servers(mesher):
            server.child.kill()
            server.child.wait()
        geo, msh = tmp_path / "rect.geo", tmp_path / "rect.msh"
        geo.write_text(RECTANGLE)
        mesher._mesh(mesher._command(), GmshRun((str(geo), "-2", "-nt", "1", "-o", str(msh)),
                                                str(msh)))
        cold = _read_msh22(str(msh))
        assert np.array_equal(first.elements, cold.elements)
        assert np.array_equal(first.xy, cold.xy)
        assert not any(s.alive for s in _idle_servers(mesher))
        again = mesher([RECTANGLE])[0]
        assert np.array_equal(first.elements, again.elements)
        assert all(s.alive for s in _idle_servers(mesher))
    finally:
        mesher.close()


def _idle_servers(mesher):
    servers = []
    while not mesher._idle.empty():
        servers.append(mesher._idle.get())
    for server in servers:
        mesher._idle.put(server)
    return servers
