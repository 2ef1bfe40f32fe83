"""What a crash engineer sets on an export, shared by every solver writer.

The mesh is held in mm; the deck is written in the chosen unit system, and the material
and inflation values are given in mm, t, s and converted with it.
"""
import math
from dataclasses import dataclass, fields, replace

from ..core.errors import AirbagFoldError

# Unit systems: factor from mm, t, s to the system's length, mass and time units.
UNIT_SYSTEMS = {
    ("mm", "t", "s"): (1.0, 1.0, 1.0),
    ("mm", "kg", "ms"): (1.0, 1e3, 1e3),
    ("mm", "g", "ms"): (1.0, 1e6, 1e3),
    ("m", "kg", "s"): (1e-3, 1e3, 1.0),
}


@dataclass(frozen=True)
class ExportOptions:
    """Options of one export; values in mm, t, s whatever `units` the deck is written in."""
    title: str = "Airbag Fold bag"
    node_offset: int = 0          # node id = mesh index + 1 + node_offset
    element_offset: int = 0       # element id = mesh index + 1 + element_offset
    part_offset: int = 0          # part id = part code + part_offset; also material,
                                  # section and set ids start at part_offset + 1
    units: tuple = ("mm", "t", "s")
    thickness: float = 0.3        # fabric thickness, mm
    density: float = 9.0e-10      # t/mm^3 (900 kg/m^3)
    young: float = 300.0          # MPa (0.3 GPa)
    poisson: float = 0.3
    inflation: bool = False       # LS-DYNA only: a complete inflation deck around the mesh
    end_time: float = 0.05        # s, inflation deck termination time
    inflator_mass: float = 1.5e-6  # t (1.5 g) of gas, delivered over inflator_time
    inflator_time: float = 0.03   # s
    gas_temperature: float = 800.0  # K

    def __post_init__(self):
        for name in ("node_offset", "element_offset", "part_offset"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int) or value < 0:
                raise AirbagFoldError(f"{name} must be a whole number >= 0, got {value!r}")
        units = tuple(self.units)
        if units not in UNIT_SYSTEMS:
            allowed = "; ".join(", ".join(u) for u in UNIT_SYSTEMS)
            raise AirbagFoldError(f"units {self.units!r} is not one of: {allowed}")
        object.__setattr__(self, "units", units)
        if not isinstance(self.title, str) or not self.title.strip():
            raise AirbagFoldError(f"title must be a non-empty string, got {self.title!r}")
        if not self.title.isprintable() or not self.title.isascii():
            raise AirbagFoldError(f"title must be printable ASCII, got {self.title!r}")
        for name in ("thickness", "density", "young", "end_time", "inflator_mass",
                     "inflator_time", "gas_temperature"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, float)) \
                    or not math.isfinite(value) or value <= 0:
                raise AirbagFoldError(f"{name} must be a number greater than 0, got {value!r}")
        if not (isinstance(self.poisson, (int, float)) and 0 <= self.poisson < 0.5):
            raise AirbagFoldError(f"poisson must be from 0 to below 0.5, got {self.poisson!r}")

    @classmethod
    def of(cls, options=None, **values):
        """Options from an ExportOptions (or None) with some values replaced; unknown
        names are errors."""
        known = {f.name for f in fields(cls)}
        unknown = sorted(set(values) - known)
        if unknown:
            raise AirbagFoldError(f"unknown export option {unknown[0]!r} "
                                  f"(known: {', '.join(sorted(known))})")
        values = {k: v for k, v in values.items() if v is not None}
        return replace(options, **values) if options is not None else cls(**values)

    # Conversions from mm, t, s to the deck's units.
    @property
    def length_factor(self):
        return UNIT_SYSTEMS[self.units][0]

    @property
    def mass_factor(self):
        return UNIT_SYSTEMS[self.units][1]

    @property
    def time_factor(self):
        return UNIT_SYSTEMS[self.units][2]

    def length(self, value):
        return value * self.length_factor

    def time(self, value):
        return value * self.time_factor

    def mass(self, value):
        return value * self.mass_factor

    def stress(self, value):
        """Pressure or modulus (mass / (length time^2))."""
        return value * self.mass_factor / (self.length_factor * self.time_factor ** 2)

    def mass_density(self, value):
        return value * self.mass_factor / self.length_factor ** 3

    def specific_heat(self, value):
        """Energy per mass and kelvin (length^2 / time^2 / K)."""
        return value * self.length_factor ** 2 / self.time_factor ** 2
