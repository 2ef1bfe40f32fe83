"""Abaqus (.inp) input of a layered mesh, for Abaqus/Explicit airbag runs.

Fabric as membrane elements (M3D4R quads, M3D3 triangles) with a *MEMBRANE SECTION per
part and one *MATERIAL; the reference (unfolded) geometry as the initial metric,
*INITIAL CONDITIONS, TYPE=NODE REF COORDINATE (node number, X, Y, Z).  Free format:
comma-separated, at most 16 values a data line.
"""
from .atomic import write_text
from .fields import floats, ints, table
from .numbering import number

SOLVER = "Abaqus"
QUAD_TYPE, TRIANGLE_TYPE = "M3D4R", "M3D3"
REAL = "%.15g"
NODE_ROW = "%d, " + ", ".join([REAL] * 3)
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
    # Abaqus labels have at most 9 digits; parts and the material go by name.
    numbered.check_ids(9, SOLVER, parts=None, material=False)
    out = ["*HEADING", o.title[:80], "** " + numbered.summary("elements"),
           "*NODE, NSET=BAG_NODES"]
    out += table(NODE_ROW, [ints(numbered.node_ids), floats(numbered.positions)])
    for pid, corners, element_ids, connectivity in numbered.shell_groups():
        kind = QUAD_TYPE if corners == 4 else TRIANGLE_TYPE
        out.append(f"*ELEMENT, TYPE={kind}, ELSET=P{pid}_{kind}")
        out += table(", ".join(["%d"] * (corners + 1)), [ints(element_ids), ints(connectivity)])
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
    out += table(NODE_ROW, [ints(numbered.node_ids), floats(numbered.reference)])
    return "\n".join(out) + "\n"


def write(mesh, path, options):
    return write_text(path, deck_text(number(mesh, options)))

