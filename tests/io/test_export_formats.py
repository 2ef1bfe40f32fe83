"""Every solver format written and read back by a reader that is not the writer (dynakw,
meshio, and column readers written from the PAM-CRASH and Radioss card descriptions):
ids, coordinates, connectivity, parts and reference geometry against the mesh."""
import os
import sys

import numpy as np
import pytest

sys.path.append(os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "core"))

from freecad.airbagfold.core.bag_assembly import assemble_bag
from freecad.airbagfold.core.errors import AirbagFoldError
from freecad.airbagfold.core.layered_mesh import PART_NAMES
from freecad.airbagfold.io import formats
from freecad.airbagfold.io.abaqus import elset_name
from meshes import two_panels
from solver_readers import READERS

FORMATS = list(formats.FORMATS)
HAS_REFERENCE = {"k", "pc", "rad", "inp", "vtu"}        # Nastran has no reference geometry


def folded(mesh):
    """The flat bag moved somewhere else and bent, as a fold would leave it: positions and
    reference positions differ everywhere."""
    p = mesh.positions
    angle = p[:, 0] / 40.0
    mesh.positions = np.stack([1000.0 + 25.0 * np.sin(angle), -2000.5 + p[:, 1],
                               3.25 + p[:, 2] + 25.0 * (1.0 - np.cos(angle))], axis=1)
    return mesh


@pytest.fixture(params=["quad", "tria"])
def mesh(request):
    pos, el = two_panels(4, 3, 40.0, 30.0, 0.4)
    return folded(assemble_bag(pos, el, gap=0.4, size=10.0,
                               triangles_only=request.param == "tria"))


def expected_polygon(mesh, j, node_offset):
    row = mesh.elements[j]
    row = row[:3] if row[3] < 0 else row
    return (row + 1 + node_offset).tolist()


@pytest.mark.parametrize("fmt", FORMATS)
def test_round_trip(fmt, mesh, tmp_path):
    offsets = {"node_offset": 1000, "element_offset": 5000, "part_offset": 10}
    path = formats.write(mesh, str(tmp_path / f"bag.{fmt}"), title="round trip", **offsets)
    deck = READERS[fmt](path)
    n, m = mesh.n_nodes, mesh.n_elements

    assert sorted(deck.nodes) == list(range(1001, 1001 + n))
    got = np.array([deck.nodes[1001 + i] for i in range(n)])
    assert np.allclose(got, mesh.positions, rtol=1e-8, atol=1e-6)

    assert sorted(deck.elements) == list(range(5001, 5001 + m))
    names = {code + 10: PART_NAMES[code] for code in PART_NAMES}
    for j in range(m):
        part, polygon = deck.elements[5001 + j]
        assert polygon == expected_polygon(mesh, j, 1000), (fmt, j)
        code = int(mesh.part[j])
        assert part == (elset_name(PART_NAMES[code]) if fmt == "inp" else code + 10)

    if fmt == "inp":
        assert deck.parts == {elset_name(v): elset_name(v) for v in PART_NAMES.values()}
    elif fmt in ("k", "pc", "rad"):
        assert deck.parts == names

    if fmt in HAS_REFERENCE:
        assert sorted(deck.reference) == list(range(1001, 1001 + n))
        ref = np.array([deck.reference[1001 + i] for i in range(n)])
        assert np.allclose(ref, mesh.reference, rtol=1e-8, atol=1e-6)
        assert not np.allclose(ref, got)


@pytest.mark.parametrize("fmt", FORMATS)
def test_same_document_same_bytes(fmt, mesh, tmp_path):
    a = formats.write(mesh, str(tmp_path / f"a.{fmt}"), title="twice")
    b = formats.write(mesh.copy(), str(tmp_path / f"b.{fmt}"), title="twice")
    assert open(a, "rb").read() == open(b, "rb").read()


@pytest.mark.parametrize("fmt", FORMATS)
def test_unit_system_scales_lengths(fmt, mesh, tmp_path):
    path = formats.write(mesh, str(tmp_path / f"m.{fmt}"), units=("m", "kg", "s"))
    deck = READERS[fmt](path)
    got = np.array([deck.nodes[i + 1] for i in range(mesh.n_nodes)])
    assert np.allclose(got, mesh.positions * 1e-3, rtol=1e-8, atol=1e-12)
    if fmt in HAS_REFERENCE:
        ref = np.array([deck.reference[i + 1] for i in range(mesh.n_nodes)])
        assert np.allclose(ref, mesh.reference * 1e-3, rtol=1e-8, atol=1e-12)


def test_fabric_values_reach_every_deck(mesh, tmp_path):
    values = {"thickness": 0.45, "density": 1.1e-9, "young": 420.0, "poisson": 0.25}
    read = {f: READERS[f](formats.write(mesh, str(tmp_path / f"f.{f}"), **values))
            for f in ("k", "pc", "rad")}
    section = read["k"].extra["section"]
    assert section["thickness"] == [0.45] * 4 and section["elform"] == 9
    assert set(read["k"].extra["part_section_material"].values()) == {(1, 1)}
    from solver_readers import dyna_card_lines, dyna_fields
    fabric = [dyna_fields(line) for line in
              dyna_card_lines(str(tmp_path / "f.k"), "MAT_FABRIC")]
    mid, ro, ea, eb, _ec, prba = fabric[0][:6]
    assert (mid, ro, ea, eb, prba) == (1, 1.1e-9, 420.0, 420.0, 0.25)
    assert fabric[1][0] == pytest.approx(420.0 / 2.5)                    # GAB
    assert {p["thickness"] for p in read["pc"].extra["parts"].values()} == {0.45}
    assert {p["material"] for p in read["pc"].extra["parts"].values()} == {1}
    rad = read["rad"].extra
    assert rad["properties"][1]["thickness"] == 0.45 and rad["properties"][1]["istrain"] == 1
    assert rad["materials"][1] == {"law": 19, "rho": 1.1e-9, "e11": 420.0, "e22": 420.0,
                                   "nu12": 0.25, "zero_stress": 1.0}
    assert set(rad["part_links"].values()) == {(1, 1)}
    text = open(formats.write(mesh, str(tmp_path / "f.inp"), **values)).read()
    assert "*MEMBRANE SECTION, ELSET=RIM, MATERIAL=FABRIC\n0.45,\n" in text
    assert "*DENSITY\n1.1e-09,\n*ELASTIC\n420, 0.25\n" in text


def test_fabric_values_in_other_units(mesh, tmp_path):
    """mm, kg, ms: density in kg/mm^3, modulus in GPa (kg / (mm ms^2))."""
    path = formats.write(mesh, str(tmp_path / "u.k"), units=("mm", "kg", "ms"))
    from solver_readers import dyna_card_lines, dyna_fields
    mid, ro, ea = dyna_fields(dyna_card_lines(path, "MAT_FABRIC")[0])[:3]
    assert ro == pytest.approx(9.0e-7) and ea == pytest.approx(0.3)


def test_radioss_blocks(mesh, tmp_path):
    deck = READERS["rad"](formats.write(mesh, str(tmp_path / "r.rad"), title="Driver bag 1"))
    extra = deck.extra
    assert extra["run_name"] == "Driver_bag_1" and extra["version"] == 2022
    assert extra["units"] == [["Mg", "mm", "s"]] * 2 and extra["ended"]
    for pid in np.unique(mesh.part):               # quads in /SHELL, triangles in /SH3N
        tri = mesh.is_triangle[mesh.part == pid]
        expected = ["SHELL"] * bool((~tri).any()) + ["SH3N"] * bool(tri.any())
        assert extra["element_cards"][pid] == expected
    for pid, xref in extra["xref"].items():       # each part's /XREF lists its own nodes
        el = mesh.elements[mesh.part == pid]
        used = np.unique(el[el >= 0]) + 1
        assert sorted(xref["nodes"]) == used.tolist() and xref["steps"] == 100


def test_vtu_carries_kinds(mesh, tmp_path):
    deck = READERS["vtu"](formats.write(mesh, str(tmp_path / "v.vtu")))
    kinds = deck.extra["kind"]
    assert [kinds[j + 1] for j in range(mesh.n_elements)] == mesh.kind.tolist()


def test_format_from_extension_and_by_name(mesh, tmp_path):
    for ext, fmt in ((".k", "k"), (".key", "k"), (".KEY", "k"), (".pc", "pc"),
                     (".rad", "rad"), (".inp", "inp"), (".bdf", "bdf"), (".nas", "bdf"),
                     (".vtu", "vtu")):
        assert formats.format_of("a/b" + ext) == fmt
    path = formats.write(mesh, str(tmp_path / "deck.txt"), format="pc")
    assert READERS["pc"](path).nodes
    with pytest.raises(AirbagFoldError, match=r"cannot tell the solver format from 'bag.stl'"):
        formats.write(mesh, str(tmp_path / "bag.stl"))
    with pytest.raises(AirbagFoldError, match=r"format 'ansys' is not one of k, pc, rad"):
        formats.write(mesh, str(tmp_path / "bag.k"), format="ansys")
    with pytest.raises(AirbagFoldError, match=r"unknown export option 'thickness_mm'"):
        formats.write(mesh, str(tmp_path / "bag.k"), thickness_mm=1)
    with pytest.raises(AirbagFoldError, match=r"inflation decks are written for LS-DYNA"):
        formats.write(mesh, str(tmp_path / "bag.rad"), inflation=True)
    assert sorted(os.listdir(tmp_path)) == ["deck.txt"]


# Id widths: LS-DYNA, PAM-CRASH and Nastran 8 digits, Abaqus 9, Radioss 10.
WIDTH = {"k": 8, "pc": 8, "bdf": 8, "rad": 10, "inp": 9}


@pytest.mark.parametrize("fmt", sorted(WIDTH))
@pytest.mark.parametrize("what", ["node", "element"])
def test_too_large_id_is_an_error_and_keeps_the_old_file(fmt, what, mesh, tmp_path):
    target = tmp_path / f"bag.{fmt}"
    target.write_text("good old deck\n")
    n = mesh.n_nodes if what == "node" else mesh.n_elements
    offset = 10 ** WIDTH[fmt] - n                # the last id is 10**width: one digit too many
    with pytest.raises(AirbagFoldError, match=rf"{what} id {10 ** WIDTH[fmt]} does not fit "
                                              rf"the {WIDTH[fmt]}-character"):
        formats.write(mesh, str(target), **{f"{what}_offset": offset})
    assert target.read_text() == "good old deck\n"
    assert os.listdir(tmp_path) == [f"bag.{fmt}"]
    # One less fits, and is written in full.
    formats.write(mesh, str(target), **{f"{what}_offset": offset - 1})
    deck = READERS[fmt](str(target))
    ids = deck.nodes if what == "node" else deck.elements
    assert max(ids) == 10 ** WIDTH[fmt] - 1


def test_part_id_too_large(mesh, tmp_path):
    with pytest.raises(AirbagFoldError, match=r"part id 100000002 does not fit the 8-character"):
        formats.write(mesh, str(tmp_path / "bag.pc"), part_offset=10 ** 8 - 1)
    assert os.listdir(tmp_path) == []


def test_bad_values_name_themselves(mesh, tmp_path):
    cases = [({"node_offset": -1}, r"node_offset must be a whole number >= 0, got -1"),
             ({"element_offset": 1.5}, r"element_offset must be a whole number >= 0, got 1.5"),
             ({"thickness": 0}, r"thickness must be greater than 0 mm, got 0"),
             ({"young": float("nan")}, r"young must be a finite number, got nan"),
             ({"poisson": 0.5}, r"poisson must be from 0 to below 0.5, got 0.5"),
             ({"units": ("in", "lbf", "s")}, r"units \('in', 'lbf', 's'\) is not one of"),
             ({"title": ""}, r"title must be a non-empty string")]
    for values, message in cases:
        with pytest.raises(AirbagFoldError, match=message):
            formats.write(mesh, str(tmp_path / "bag.k"), **values)
    bad = mesh.copy()
    bad.positions[3, 1] = np.inf
    with pytest.raises(AirbagFoldError, match="not a finite number"):
        formats.write(bad, str(tmp_path / "bag.k"))
    assert os.listdir(tmp_path) == []


def test_bad_paths_leave_nothing(mesh, tmp_path):
    with pytest.raises(AirbagFoldError, match=r"folder '.*/missing' for 'bag.k' does not exist"):
        formats.write(mesh, str(tmp_path / "missing" / "bag.k"))
    (tmp_path / "folder.k").mkdir()
    with pytest.raises(AirbagFoldError, match=r"folder.k' is a folder, not a file"):
        formats.write(mesh, str(tmp_path / "folder.k"))
    with pytest.raises(AirbagFoldError, match="path must be a file name"):
        formats.write(mesh, "")
    assert os.listdir(tmp_path) == ["folder.k"]
    assert os.listdir(tmp_path / "folder.k") == []
    # A folder nobody may write into, even root: the kernel's read-only /proc.
    with pytest.raises(AirbagFoldError, match=r"(not writable|cannot write)"):
        formats.write(mesh, "/proc/airbagfold_bag.k")
    assert not os.path.exists("/proc/airbagfold_bag.k")


def test_failure_while_writing_leaves_no_half_file(mesh, tmp_path):
    """A value that fails half way through the deck (a reference position, written after
    the nodes and shells) leaves neither a file nor a temporary one."""
    bad = mesh.copy()
    bad.reference[-1, 2] = np.nan
    target = tmp_path / "bag.k"
    target.write_text("good old deck\n")
    with pytest.raises(AirbagFoldError, match="reference position"):
        formats.write(bad, str(target))
    assert os.listdir(tmp_path) == ["bag.k"] and target.read_text() == "good old deck\n"
