"""Nastran bulk data (.bdf) of a layered mesh: GRID, CQUAD4 / CTRIA3, PSHELL, MAT1.

GRID in large-field format (GRID* with a '*' continuation line: 16-character fields,
coordinates as d.ddddddddE+xx) for full coordinate precision; elements, properties and
material in small-field format (8-character fields).  Each part is a PSHELL of membrane
type (MID1 only) on one MAT1.  Nastran has no reference geometry: it is not written.
Ids have at most 8 digits in Nastran.
"""
from .atomic import write_text
from .fields import NASTRAN_REAL16, floats, ints, real, table
from .numbering import number

SOLVER = "Nastran"


def _real8(value):
    return real(value, 8).upper()


def deck_text(numbered):
    o = numbered.options
    material_id = numbered.material_id
    # each part is a PSHELL property
    numbered.check_ids(8, SOLVER, parts="property")
    e = o.stress(o.young)
    g = e / (2.0 * (1.0 + o.poisson))
    out = [f"$ {o.title[:78]}", "$ " + numbered.summary(), "BEGIN BULK"]
    for pid, name in numbered.parts:
        out += [f"$ property {pid}: {name}",
                f"PSHELL  {pid:<8d}{material_id:<8d}{_real8(o.length(o.thickness))}"]
    out.append(f"MAT1    {material_id:<8d}{_real8(e)}{_real8(g)}{_real8(o.poisson)}"
               f"{_real8(o.mass_density(o.density))}")
    xyz = floats(numbered.positions)
    out += table("GRID*   %-16d%16s" + NASTRAN_REAL16 * 2 + "\n*       " + NASTRAN_REAL16,
                 [ints(numbered.node_ids), [""] * numbered.n_nodes, xyz[:, :2], xyz[:, 2]])
    tri = numbered.is_triangle
    quad = ~tri
    out += table("CQUAD4  " + "%-8d" * 6, [ints(numbered.element_ids[quad]),
                                           ints(numbered.part_ids[quad]),
                                           ints(numbered.connectivity[quad])])
    out += table("CTRIA3  " + "%-8d" * 5, [ints(numbered.element_ids[tri]),
                                           ints(numbered.part_ids[tri]),
                                           ints(numbered.connectivity[tri, :3])])
    out.append("ENDDATA")
    return "\n".join(line.rstrip() for line in out) + "\n"


def write(mesh, path, options):
    return write_text(path, deck_text(number(mesh, options)))
