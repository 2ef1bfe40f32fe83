"""Radioss starter deck (.rad, the block format OpenRadioss reads) of a layered mesh.

Fields of 10 characters for ids and 20 for reals (the format from Radioss 11 on):
  #RADIOSS STARTER, /BEGIN (run name, input version, input and work units)
  /NODE            node_ID X Y Z
  /PART/part_ID    title; prop_ID mat_ID
  /SHELL/part_ID   shell_ID node_ID1..4          (quads)
  /SH3N/part_ID    sh3n_ID node_ID1..3           (triangles)
  /MAT/LAW19       fabric: RHO_I; E11 E22 NU12; G12 G23 G31; R_E . ZeroStress
  /PROP/TYPE9      orthotropic shell: large strain, Istrain = 1 (needed by /XREF), Thick
  /XREF/part_ID    title; Nitrs; node_ID X Y Z of the part's nodes, reference positions
  /END
Element ids are shared by /SHELL and /SH3N: each element keeps the one id of every format.
"""
import re

from .atomic import write_text
from .fields import REAL, floats, ints, real, table
from .numbering import number

SOLVER = "Radioss"
INPUT_VERSION = 2022
UNIT_NAMES = {"t": "Mg", "kg": "kg", "g": "g", "mm": "mm", "m": "m", "s": "s", "ms": "ms"}
REFERENCE_STEPS = 100          # Nitrs: steps from the reference to the initial state
COMPRESSION_REDUCTION = 0.005  # R_E of LAW19, within the range advised for airbags
SHELL_FORMULATION = 24         # Ishell: QEPH
LARGE_STRAIN = 4               # Ismstr
TRIANGLE_FORMULATION = 2       # Ish3n
ELEMENT_REFERENCE_DIRECTION = 2  # Ip: from each element's first two nodes
NODE_ROW = "%10d" + REAL[20] * 3


def _f(*values):
    return "".join(real(v, 20) for v in values)


def _i(*values):
    return "".join(f"{int(v):10d}" for v in values)


def run_name(title):
    """A run name from the deck title: letters, digits and '_' only."""
    return re.sub(r"[^A-Za-z0-9_]+", "_", title).strip("_")[:80] or "airbag"


def _material_and_property(numbered):
    o = numbered.options
    mid = pid = numbered.material_id
    e, nu = o.stress(o.young), o.poisson
    g = e / (2.0 * (1.0 + nu))
    return [f"/MAT/LAW19/{mid}", "Airbag Fold fabric",
            "#              RHO_I", _f(o.mass_density(o.density)),
            "#                E11                 E22                NU12", _f(e, e, nu),
            "#                G12                 G23                 G31", _f(g, g, g),
            "#                R_E                              ZEROSTRESS          FSCALE_POR"
            "   SENS_ID",
            _f(COMPRESSION_REDUCTION) + " " * 20 + _f(1.0, 0.0) + _i(0),
            f"/PROP/TYPE9/{pid}", "Airbag Fold fabric",
            "#   Ishell    Ismstr     Ish3n    Idrill                            P_Thick_Fail",
            _i(SHELL_FORMULATION, LARGE_STRAIN, TRIANGLE_FORMULATION, 0) + " " * 20 + _f(0.0),
            "#                 Hm                  Hf                  Hr                  Dm"
            "                  Dn",
            _f(0.0, 0.0, 0.0, 0.0, 0.0),
            "#        N   Istrain               Thick              Ashear     Iskew    Ithick"
            "     Iplas",
            _i(1, 1) + _f(o.length(o.thickness), 0.0) + _i(0, 0, 0),
            "#                 Vx                  Vy                  Vz                 Phi"
            "                  Ip",
            _f(0.0, 0.0, 0.0, 0.0) + " " * 10 + _i(ELEMENT_REFERENCE_DIRECTION)]


def deck_text(numbered):
    o = numbered.options
    numbered.check_ids(10, SOLVER)
    mass, length, time = (UNIT_NAMES[o.units[1]], UNIT_NAMES[o.units[0]],
                          UNIT_NAMES[o.units[2]])
    units = "".join(f"{u:>20s}" for u in (mass, length, time))
    out = ["#RADIOSS STARTER",
           f"# {o.title[:98]}",
           "# Airbag Fold mesh: %d nodes, %d shells" % (numbered.n_nodes, numbered.n_elements),
           "/BEGIN", run_name(o.title), _i(INPUT_VERSION, 0), units, units,
           "/NODE", "#  node_ID                  Xc                  Yc                  Zc"]
    out += table(NODE_ROW, [ints(numbered.node_ids), floats(numbered.positions)])
    material = numbered.material_id
    for pid, name in numbered.parts:
        out += [f"/PART/{pid}", name[:100],
                "#  prop_ID    mat_ID subset_ID", _i(material, material, 0)]
    for pid, corners, element_ids, connectivity in numbered.shell_groups():
        if corners == 4:
            out += [f"/SHELL/{pid}", "# shell_ID  node_ID1  node_ID2  node_ID3  node_ID4"]
        else:
            out += [f"/SH3N/{pid}", "#  sh3n_ID  node_ID1  node_ID2  node_ID3"]
        out += table("%10d" * (corners + 1), [ints(element_ids), ints(connectivity)])
    out += _material_and_property(numbered)
    for pid, name in numbered.parts:
        nodes = numbered.nodes_of_part(pid)
        out += [f"/XREF/{pid}", f"reference geometry of {name}"[:100],
                "#    Nitrs", _i(REFERENCE_STEPS),
                "#  node_ID                   X                   Y                   Z"]
        out += table(NODE_ROW, [ints(numbered.node_ids[nodes]),
                                floats(numbered.reference[nodes])])
    out += ["/END"]
    return "\n".join(out) + "\n"


def write(mesh, path, options):
    return write_text(path, deck_text(number(mesh, options)))
