"""Abaqus (.inp) input of a layered mesh, for Abaqus/Explicit airbag runs.

Fabric as membrane elements (M3D4R quads, M3D3 triangles) with a *MEMBRANE SECTION per
part and one *MATERIAL; the reference (unfolded) geometry as the initial metric,
*INITIAL CONDITIONS, TYPE=NODE REF COORDINATE (node number, X, Y, Z).  Free format:
comma-separated, at most 16 values a data line.
"""
from .atomic import atomic_write
from .fields import check_ids, floats, ints, table
from .numbering import number

SOLVER = "Abaqus"
QUAD_TYPE, TRIANGLE_TYPE = "M3D4R", "M3D3"
REAL = "%.15g"
MATERIAL = "FABRIC"


def elset_name(name):
    """Abaqus set name of a part: upper case, '_' for anything but letters and digits."""
    return "".join(c if c.isalnum() else "_" for c in name.upper())


def _id_lines(values):
    values = ints(values)
    rows = [values[k:k + 16] for k in range(0, len(values), 16)]
    return [", ".join(str(v) for v in row.tolist()) for row in rows]


def deck_text(numbered):
    o = numbered.options
    # Abaqus labels have at most 9 digits.
    check_ids(numbered.node_ids, 9, "node", SOLVER)
    check_ids(numbered.element_ids, 9, "element", SOLVER)
    out = ["*HEADING", o.title[:80],
           "** Airbag Fold mesh: %d nodes, %d elements; units %s" % (
               numbered.n_nodes, numbered.n_elements, ", ".join(o.units)),
           "*NODE, NSET=BAG_NODES"]
    out += table("%d, " + ", ".join([REAL] * 3), [ints(numbered.node_ids),
                                                    floats(numbered.positions)])
    tri = numbered.is_triangle
    for pid, name in numbered.parts:
        mine = numbered.part_ids == pid
        for kind, sel, width in ((QUAD_TYPE, mine & ~tri, 4), (TRIANGLE_TYPE, mine & tri, 3)):
            if sel.any():
                out.append(f"*ELEMENT, TYPE={kind}, ELSET=P{pid}_{kind}")
                out += table(", ".join(["%d"] * (width + 1)),
                             [ints(numbered.element_ids[sel]),
                              ints(numbered.connectivity[sel, :width])])
    for pid, name in numbered.parts:
        out.append(f"*ELSET, ELSET={elset_name(name)}")
        out += _id_lines(numbered.element_ids[numbered.part_ids == pid])
    thickness = REAL % o.length(o.thickness)
    for pid, name in numbered.parts:
        out += [f"*MEMBRANE SECTION, ELSET={elset_name(name)}, MATERIAL={MATERIAL}",
                f"{thickness},"]
    out += [f"*MATERIAL, NAME={MATERIAL}", "*DENSITY", f"{REAL % o.mass_density(o.density)},",
            "*ELASTIC", f"{REAL % o.stress(o.young)}, {REAL % o.poisson}",
            "** Reference (unfolded) geometry: the initial metric of the membranes",
            "*INITIAL CONDITIONS, TYPE=NODE REF COORDINATE"]
    out += table("%d, " + ", ".join([REAL] * 3), [ints(numbered.node_ids),
                                                    floats(numbered.reference)])
    return "\n".join(out) + "\n"


def write(mesh, path, options):
    text = deck_text(number(mesh, options))
    with atomic_write(path) as handle:
        handle.write(text)
    return path

