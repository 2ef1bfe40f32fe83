"""The parameters a user sets, feature by feature (outline, bag, mesh, fold, roll, zigzag,
tuck, coarsen, check),
and those of an export and of the inflated-volume measure: each with its name, default,
unit, rule and a one-line description, in one place.

The console API, plans and the features take their defaults from here and check values by
these rules, so a bad value is refused with the same words wherever it is given: the API
names its keyword (`width must be greater than 0 mm, got 0`), a plan its key and a feature
its property (`plan.folds[0].width: must be greater than 0 mm, got 0`,
`Fold001.Width: must be ...`).
"""
import math
import numbers
from dataclasses import dataclass

from .coarsen import DEFAULT_BEND_ROWS, DEFAULT_TOLERANCE
from .errors import AirbagFoldError
from .fold import DEFAULT_BEND_RESOLUTION, DEFAULT_CLEARANCE, SENSES, SIDES
from .fold_sequence import DEFAULT_COUNT, DEFAULT_MARGIN, DEFAULT_TURNS, MAX_TURNS
from .inflation import InflationSpec
from .limits import DEFAULT_ELEMENT_LIMIT, ELEMENTS_PER_SQUARE
from .quality import FABRIC_E, FABRIC_NU, FABRIC_RHO
from .tuck import DEFAULT_RAMP, DEFAULT_TUCK_RESOLUTION, DEFAULT_TUCK_WIDTH


def _is_number(value):
    return isinstance(value, numbers.Real) and not isinstance(value, bool)


def _with_unit(number, unit):
    return f"{number:g} {unit}" if unit else f"{number:g}"


@dataclass(frozen=True)
class Number:
    """A finite number greater than `above`, or from `at_least`; below `below` if given."""
    above: float = None
    at_least: float = None
    below: float = None

    def problem(self, value, unit):
        if not _is_number(value):
            return "must be a number"
        if not math.isfinite(value):
            return "must be a finite number"
        if self.below is not None and self.at_least is not None and not (
                self.at_least <= value < self.below):
            return (f"must be from {_with_unit(self.at_least, unit)} to below "
                    f"{_with_unit(self.below, unit)}")
        if self.above is not None and not value > self.above:
            return f"must be greater than {_with_unit(self.above, unit)}"
        if self.at_least is not None and not value >= self.at_least:
            return f"must be {_with_unit(self.at_least, unit)} or more"
        return None

    def normalised(self, value):
        return float(value)


@dataclass(frozen=True)
class Whole:
    """A whole number from `low`, to `high` if given (a bool is not one)."""
    low: int
    high: int = None

    def problem(self, value, unit):
        fits = (isinstance(value, numbers.Integral) and not isinstance(value, bool)
                and self.low <= value and (self.high is None or value <= self.high))
        if fits:
            return None
        if self.high is None:
            return f"must be a whole number >= {self.low}"
        return f"must be a whole number from {self.low} to {self.high}"

    def normalised(self, value):
        return int(value)


@dataclass(frozen=True)
class OneOf:
    """One of the `choices` (strings)."""
    choices: tuple

    def problem(self, value, unit):
        if isinstance(value, str) and value in self.choices:
            return None
        return f"must be one of {', '.join(self.choices)}"

    def normalised(self, value):
        return value


@dataclass(frozen=True)
class Switch:
    """True or False (not 1 or 'yes')."""

    def problem(self, value, unit):
        return None if isinstance(value, bool) else "must be true or false"

    def normalised(self, value):
        return value


@dataclass(frozen=True)
class Pair:
    """Two finite numbers, a point (x, y) or, `non_zero`, a direction (dx, dy)."""
    non_zero: bool = False

    def problem(self, value, unit):
        if (isinstance(value, (str, bytes)) or not hasattr(value, "__len__")
                or len(value) != 2 or not all(_is_number(v) and math.isfinite(v)
                                              for v in value)):
            return "must be two finite numbers"
        if self.non_zero and value[0] == 0 and value[1] == 0:
            return "must be two numbers, not both 0"
        return None

    def normalised(self, value):
        return [float(v) for v in value]


@dataclass(frozen=True)
class Parameter:
    name: str                   # the API's keyword and the plan's key
    default: object             # None: the caller must give it
    unit: str
    rule: object                # Number, Whole, OneOf, Switch or Pair
    description: str            # the feature property's tooltip
    feature_property: str = ""  # the property that holds it on the feature

    def check(self, value, where=None, show=repr, error=AirbagFoldError):
        """The value, normalised (a float for a number, an int for a whole number, a list
        for a pair), or `error` naming the place and the value shown by `show`.

        where: the place the value comes from, a plan key ('plan.folds[0].width') or a
        feature property ('Fold001.Width'), then 'WHERE: must ...'; None: the API keyword,
        'width must ...'."""
        problem = self.rule.problem(value, self.unit)
        if problem:
            place = f"{where}:" if where else self.name
            raise error(f"{place} {problem}, got {show(value)}")
        return self.rule.normalised(value)


def checked(group, **values):
    """{name: normalised value} of the given values of a group's parameters (API style
    messages)."""
    return {name: group[name].check(value) for name, value in values.items()}


def _group(*parameters):
    return {parameter.name: parameter for parameter in parameters}


POSITIVE = Number(above=0.0)
NON_NEGATIVE = Number(at_least=0.0)
ROWS_PER_HALF_TURN = Whole(1, 64)   # a bend's element rows, made by a fold, kept by a coarsening

OUTLINE = _group(
    Parameter("diameter", None, "mm", POSITIVE, "Diameter of a disc outline"),
    Parameter("width", None, "mm", POSITIVE, "Width (along X) of a rectangle outline"),
    Parameter("height", None, "mm", POSITIVE, "Height (along Y) of a rectangle outline"),
    Parameter("point", None, "mm", Pair(), "A corner (x, y) of a polygon outline"))

BAG = _group(
    Parameter("gap", 0.4, "mm", POSITIVE,
              "Distance between the bottom panel (z = 0) and the top panel", "Gap"))

# a flat bag mesh read from a file (features/imported_bag.py); its file and format are
# checked by io/mesh_import.py
IMPORT = _group(
    Parameter("gap", BAG["gap"].default, "mm", POSITIVE,
              "Distance the two panels of a shared-seam bag are set apart (a bag with a rim "
              "strip keeps its own)", "Gap"))

MESH = _group(
    Parameter("size", 10.0, "mm", POSITIVE, "Target element size of the panels",
              "ElementSize"),
    Parameter("elements", "quad", "", OneOf(tuple(ELEMENTS_PER_SQUARE)),
              "quad: quad-dominant shells; tria: triangles only", "ElementType"),
    Parameter("max_elements", DEFAULT_ELEMENT_LIMIT, "", Whole(0),
              "Largest element count to mesh (the count is estimated from the bag's area "
              "before Gmsh runs); 0: no limit", "ElementLimit"))

FOLD = _group(
    Parameter("point", None, "mm", Pair(), "A point of the fold line (its Z is ignored)",
              "Point"),
    Parameter("direction", None, "", Pair(non_zero=True),
              "Direction of the fold line in XY", "Direction"),
    Parameter("width", 4.0, "mm", POSITIVE,
              "Distance between the two innermost layers that face each other after the "
              "fold", "Width"),
    Parameter("side", "right", "", OneOf(SIDES),
              "The part that moves: left (X-P).N > 0 or right, N = Z x Direction", "Side"),
    Parameter("sense", "clockwise", "", OneOf(SENSES),
              "anticlockwise: +180 deg about Direction (right-hand rule); clockwise: -180 "
              "deg. left+anticlockwise and right+clockwise fold over the top", "Sense"),
    Parameter("bend_resolution", DEFAULT_BEND_RESOLUTION, "", ROWS_PER_HALF_TURN,
              "Element rows across a half turn of the bend", "BendResolution"),
    Parameter("clearance", DEFAULT_CLEARANCE, "mm", POSITIVE,
              "Least distance kept between layers that do not touch on the fabric",
              "Clearance"),
    Parameter("relax", False, "", Switch(),
              "Relax the strained fabric (transient patches) on its layers by least "
              "squares: less strain on coarse meshes, two to three times the fold time on "
              "fine ones", "Relax"))

# a roll's and a zigzag's simple folds share the fold's parameters (the first line, width,
# side, sense, resolution, clearance, relax); each adds its own
SEQUENCE_FOLD = ("point", "direction", "width", "side", "sense", "bend_resolution",
                 "clearance", "relax")
FOLD_COUNT = Whole(1, MAX_TURNS)
FIRST_WIDTH = Parameter("first_width", 0.0, "mm", NON_NEGATIVE,
                        "Place the first line this far inside the edge of the moving side "
                        "(mm); 0: the first line is Point, Direction", "FirstWidth")

ROLL = _group(
    *(FOLD[name] for name in SEQUENCE_FOLD),
    Parameter("turns", DEFAULT_TURNS, "", FOLD_COUNT,
              "Turns of the roll (simple folds), when RollLength is 0", "Turns"),
    Parameter("length", 0.0, "mm", NON_NEGATIVE,
              "Length to roll (mm): as many turns as keep every line this near the edge; "
              "0: Turns decides", "RollLength"),
    FIRST_WIDTH,
    Parameter("margin", DEFAULT_MARGIN, "mm", NON_NEGATIVE,
              "Flat fabric left between the fabric a turn's bend takes and the package of "
              "the turns before (mm)", "Margin"))

ZIGZAG = _group(
    *(FOLD[name] for name in SEQUENCE_FOLD),
    Parameter("pitch", 60.0, "mm", POSITIVE, "Distance between the zigzag's lines (mm)",
              "Pitch"),
    Parameter("count", DEFAULT_COUNT, "", FOLD_COUNT,
              "Folds of the zigzag; their senses alternate from Sense", "Count"),
    FIRST_WIDTH)

# a tuck shares the fold's line, side and clearance; its width, bend resolution, the depth
# and ramp of the parting and whether it tucks only the inner layers are its own
TUCK = _group(
    FOLD["point"], FOLD["direction"],
    Parameter("width", DEFAULT_TUCK_WIDTH, "mm", POSITIVE,
              "Distance each bend of the tuck keeps between its two layers: the tucked "
              "flats lie this far inside the parted stationary layers", "Width"),
    FOLD["side"],
    Parameter("depth", 0.0, "mm", NON_NEGATIVE,
              "How far beyond the line the fabric goes in (mm): the stationary layers part "
              "this deep; 0: as deep as the part beyond the line reaches", "Depth"),
    Parameter("ramp", DEFAULT_RAMP, "mm", POSITIVE,
              "Length over which the parted layers come together again, beyond the depth "
              "and toward the ends of the line (mm)", "Ramp"),
    Parameter("bend_resolution", DEFAULT_TUCK_RESOLUTION, "", ROWS_PER_HALF_TURN,
              "Element rows across a half turn of each bend (1: a wall the width high, "
              "like the rim strip)", "BendResolution"),
    FOLD["clearance"],
    Parameter("inner", False, "", Switch(),
              "Tuck only the layers inside the outer two, the flap of an earlier tuck (a "
              "tuck into a tuck): the outer layers stay, lifted over the bends", "Inner"))

COARSEN = _group(
    Parameter("target_size", 0.0, "mm", NON_NEGATIVE,
              "Target element size (mm); 0 takes the BagMesh's element size", "TargetSize"),
    Parameter("bend_rows", DEFAULT_BEND_ROWS, "", ROWS_PER_HALF_TURN,
              "Least element rows per half turn of a bend: elements meeting at a node may "
              "turn at most 180 deg / BendRows against each other", "BendRows"),
    Parameter("tolerance", DEFAULT_TOLERANCE, "mm", POSITIVE,
              "Geometric tolerance: how far the coarse surface may lie from the input (mm)",
              "Tolerance"),
    Parameter("remesh", True, "", Switch(),
              "First mesh the refined planar facets anew through Gmsh (same surface, "
              "target-size elements, bend rows as rows of quads)", "Remesh"))

# A Coarsen after an imported bag (an ImportedBag upstream), as plans and the GUI add it,
# does not re-mesh the flat panels: they are the analyst's mesh, and re-meshing them
# replaces most of its node and element ids (docs/import.md: 91 % of the node ids kept
# without, 15 % with); the console API's add_coarsen keeps its one default
REMESH_AFTER_IMPORT = False

CHECK = _group(
    Parameter("E", FABRIC_E, "MPa", POSITIVE, "Young's modulus E of the fabric (MPa)",
              "YoungsModulus"),
    Parameter("rho", FABRIC_RHO, "t/mm^3", POSITIVE, "Density rho of the fabric (t/mm^3)",
              "Density"),
    Parameter("nu", FABRIC_NU, "", Number(at_least=0.0, below=0.5),
              "Poisson's ratio nu of the fabric", "PoissonRatio"),
    Parameter("clearance_separation", 0.0, "mm", NON_NEGATIVE,
              "Nodes count for the clearance when their reference positions are farther "
              "apart than this (mm); 0: three element sizes", "ClearanceSeparation"))

# the solver decks' numbers and material (io/options.py ExportOptions; title and units are
# checked there); values in mm, t, s whatever units the deck is written in
EXPORT = _group(
    Parameter("node_offset", 0, "", Whole(0), "Node id = mesh index + 1 + node_offset"),
    Parameter("element_offset", 0, "", Whole(0),
              "Element id = mesh index + 1 + element_offset"),
    Parameter("part_offset", 0, "", Whole(0),
              "Part id = part code + part_offset; material, section and set ids start at "
              "part_offset + 1"),
    Parameter("thickness", 0.3, "mm", POSITIVE, "Fabric thickness"),
    Parameter("density", FABRIC_RHO, "t/mm^3", POSITIVE, "Fabric density"),
    Parameter("young", FABRIC_E, "MPa", POSITIVE, "Fabric Young's modulus"),
    Parameter("poisson", FABRIC_NU, "", CHECK["nu"].rule, "Fabric Poisson's ratio"),
    Parameter("frame", "deck", "", OneOf(("deck", "folding")),
              "An imported bag's deck: in the frame of the deck it came from (deck), or in "
              "the folding frame (panels parallel to XY, the bottom panel at z = 0)"),
    Parameter("inflation", False, "", Switch(),
              "LS-DYNA only: a complete inflation deck around the mesh"),
    Parameter("end_time", 0.05, "s", POSITIVE, "Termination time of the inflation deck"),
    Parameter("inflator_mass", 1.5e-6, "t", POSITIVE,
              "Gas the inflator delivers over inflator_time (1.5 g)"),
    Parameter("inflator_time", 0.03, "s", POSITIVE, "Time the inflator delivers its gas in"),
    Parameter("gas_temperature", 800.0, "K", POSITIVE, "Temperature of the inflator gas"))

# the paper's inflated-volume measure of a mesh (api.inflated_volume, the Check, plans)
INFLATION = _group(
    Parameter("measure_inflation", False, "", Switch(),
              "Also compute the paper's inflated-volume measure (the bag inflated with rest "
              "lengths from the reference and from the mesh; tens of seconds at 10k elements)",
              "MeasureInflation"),
    Parameter("pressure", InflationSpec.pressure, "MPa", POSITIVE,
              "Pressure the bag is inflated by, against tension-only edge springs",
              "InflationPressure"))

GROUPS = {"outline": OUTLINE, "bag": BAG, "import": IMPORT, "mesh": MESH, "fold": FOLD,
          "roll": ROLL, "zigzag": ZIGZAG, "tuck": TUCK, "coarsen": COARSEN, "check": CHECK,
          "export": EXPORT, "inflation": INFLATION}
