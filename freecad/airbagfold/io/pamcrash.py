"""PAM-CRASH (.pc) include of a layered mesh: nodes, shells, parts and reference metric.

Cards in PAM-CRASH's fixed columns, the 8-character keyword first:
  NODE  / IDNOD(I8) X Y Z (3 x F16)
  SHELL / IDEL(I8) IDPRT(I8) IDNOD1..4 (4 x I8); a triangle repeats IDNOD3 as IDNOD4
  PART  / IDPRT(I8) ATYPE(A8, "SHELL" right-aligned) IDMAT(I8) IDVAMAT IDTHMAT IDPMAT,
          then NAME, the two time-step / contact lines (defaults), the SHELL line with
          the thickness H(F10) and NINT(I5), the orthotropy line (defaults), END_PART
  METRIC/ IDNOD(I8) X Y Z (3 x F16), the reference (unfolded) position of each node
The material card (IDMAT, a fabric law) is not written: it is the vehicle model's.
"""
from .atomic import write_text
from .fields import REAL, floats, ints, real, table
from .numbering import number

SOLVER = "PAM-CRASH"
INTEGRATION_POINTS = 1   # membrane-like fabric: one point through the thickness


def _part_cards(numbered):
    o = numbered.options
    out = []
    for pid, name in numbered.parts:
        out += ["$#         IDPRT   ATYPE   IDMAT IDVAMAT IDTHMAT  IDPMAT",
                f"PART  / {pid:8d}{'SHELL':>8s}{numbered.material_id:8d}{0:8d}{0:8d}{0:8d}",
                f"NAME {name[:76]}",
                "$#  DTELIM    TSCALF   DTRATIO", "",
                "$#   TCONT    EPSINI  COULFRIC", "",
                "$#       H NINT    OFFSETNTDOF",
                f"{real(o.length(o.thickness), 10)}{INTEGRATION_POINTS:5d}",
                "$#ORT          XDIR      YDIR      ZDIR      AOFF", "",
                "END_PART"]
    return out


def deck_text(numbered):
    numbered.check_ids(8, SOLVER)
    out = [f"$ {numbered.options.title[:78]}", "$ " + numbered.summary()]
    out += _part_cards(numbered)
    out += ["$#         IDNOD               X               Y               Z"]
    out += table("NODE  / %8d" + REAL[16] * 3, [ints(numbered.node_ids),
                                                  floats(numbered.positions)])
    out += ["$#          IDEL   IDPRT  IDNOD1  IDNOD2  IDNOD3  IDNOD4"]
    out += table("SHELL / " + "%8d" * 6, [ints(numbered.element_ids), ints(numbered.part_ids),
                                          ints(numbered.connectivity)])
    out += ["$ Reference metric: unfolded position of every node",
            "$#         IDNOD               X               Y               Z"]
    out += table("METRIC/ %8d" + REAL[16] * 3, [ints(numbered.node_ids),
                                                  floats(numbered.reference)])
    return "\n".join(out) + "\n"


def write(mesh, path, options):
    return write_text(path, deck_text(number(mesh, options)))
