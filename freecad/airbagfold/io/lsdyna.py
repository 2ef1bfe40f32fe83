"""LS-DYNA keyword deck of a layered mesh: nodes, shells, parts, fabric, reference geometry.

Standard (not long) fixed-width fields: *NODE and *AIRBAG_REFERENCE_GEOMETRY as I8, 3E16,
2F8; *ELEMENT_SHELL as I8 x 6 (a triangle repeats n3 as n4); *PART, *SECTION_SHELL,
*MAT_FABRIC and *SET_PART in 10-character fields.  Every part of the bag shares one
section (membrane, ELFORM 9), one *MAT_FABRIC and one part set, the set the inflation deck
(lsdyna_inflation.py) inflates.  An id too large for its field is an error.
"""
from .atomic import write_text
from .fields import REAL, card10, floats, ints, table
from .lsdyna_inflation import inflation_keywords
from .numbering import number
from .options import ExportOptions

SOLVER = "LS-DYNA"
MEMBRANE_ELFORM = 9      # Belytschko-Wong-Chiang membrane, the usual airbag fabric shell


def ids(options):
    """Section, material and part-set ids of the deck (one each)."""
    base = options.part_offset + 1
    return {"section": base, "material": base, "part_set": base}


def _parts(numbered):
    o = numbered.options
    n = ids(o)
    out = []
    for pid, name in numbered.parts:
        out += ["*PART", "$# title", name[:70],
                "$#     pid     secid       mid     eosid      hgid      grav    adpopt      tmid",
                card10(pid, n["section"], n["material"], 0, 0, 0, 0, 0)]
    t = o.length(o.thickness)
    out += ["*SECTION_SHELL",
            "$#   secid    elform      shrf       nip     propt   qr/irid     icomp     setyp",
            card10(n["section"], MEMBRANE_ELFORM, 1.0, 1, 1.0, 0, 0, 1),
            "$#      t1        t2        t3        t4      nloc     marea      idof    edgset",
            card10(t, t, t, t)]
    e, rho = o.stress(o.young), o.mass_density(o.density)
    g = e / (2.0 * (1.0 + o.poisson))
    out += ["*MAT_FABRIC",
            "$#     mid        ro        ea        eb        ec      prba      prca      prcb",
            card10(n["material"], rho, e, e, None, o.poisson, None, None),
            "$#     gab       gbc       gca       cse        el       prl    lratio      damp",
            card10(g, None, None, 0.0, None, None, None, None),
            "$#    aopt       flc       fac       ela      lnrc      form     fvopt    tsrfac",
            card10(0.0, None, None, None, None, 0, None, None),
            "$#  rgbrth     a0ref        a1        a2        a3        x0        x1",
            "",
            "$#      v1        v2        v3        d1        d2        d3      beta    isrefg",
            ""]
    pids = [pid for pid, _ in numbered.parts]
    out += ["*SET_PART", "$#     sid       da1       da2       da3       da4    solver",
            card10(n["part_set"], 0.0, 0.0, 0.0, 0.0)]
    for k in range(0, len(pids), 8):
        out.append(card10(*pids[k:k + 8]))
    return out


def _node_table(node_ids, xyz, with_constraints=True):
    fmt = "%8d" + REAL[16] * 3 + ("       0       0" if with_constraints else "")
    return table(fmt, [ints(node_ids), floats(xyz)])


def mesh_keywords(numbered):
    """The keywords of the mesh include, without *KEYWORD / *END."""
    numbered.check_ids(8, SOLVER, material=False)
    out = ["$ " + numbered.summary()]
    out += _parts(numbered)
    out += ["*NODE", "$#   nid               x               y               z      tc      rc"]
    out += _node_table(numbered.node_ids, numbered.positions)
    out += ["*ELEMENT_SHELL", "$#   eid     pid      n1      n2      n3      n4"]
    out += table("%8d" * 6, [ints(numbered.element_ids), ints(numbered.part_ids),
                             ints(numbered.connectivity)])
    out += ["*AIRBAG_REFERENCE_GEOMETRY",
            "$#   nid               x               y               z"]
    out += _node_table(numbered.node_ids, numbered.reference, with_constraints=False)
    return out


def deck_text(numbered):
    """The whole deck: the mesh include, with the inflation set-up when asked for."""
    o = numbered.options
    out = ["*KEYWORD", "*TITLE", o.title[:80]]
    if o.inflation:
        out += inflation_keywords(numbered, ids(o))
    out += mesh_keywords(numbered)
    out += ["*END"]
    return "\n".join(out) + "\n"


def write(mesh, path, options):
    """Write the deck of `mesh` to `path` atomically (no half-written file on failure)."""
    return write_text(path, deck_text(number(mesh, options)))

