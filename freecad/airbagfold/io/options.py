"""What a crash engineer sets on an export, shared by every solver writer.

The mesh is held in mm; the deck is written in the chosen unit system, and the material
and inflation values are given in mm, t, s and converted with it.
"""
from dataclasses import dataclass, fields, replace

from ..core.errors import AirbagFoldError
from ..core.parameters import EXPORT

# Unit systems: factor from mm, t, s to the system's length, mass and time units.
UNIT_SYSTEMS = {
    ("mm", "t", "s"): (1.0, 1.0, 1.0),
    ("mm", "kg", "ms"): (1.0, 1e3, 1e3),
    ("mm", "g", "ms"): (1.0, 1e6, 1e3),
    ("m", "kg", "s"): (1e-3, 1e3, 1.0),
}


@dataclass(frozen=True)
class ExportOptions:
    """Options of one export; values in mm, t, s whatever `units` the deck is written in.
    Defaults and rules of all but the title and the units: core/parameters.py EXPORT."""
    title: str = "Airbag Fold bag"
    node_offset: int = EXPORT["node_offset"].default
    element_offset: int = EXPORT["element_offset"].default
    part_offset: int = EXPORT["part_offset"].default
    units: tuple = ("mm", "t", "s")
    frame: str = EXPORT["frame"].default
    thickness: float = EXPORT["thickness"].default
    density: float = EXPORT["density"].default
    young: float = EXPORT["young"].default
    poisson: float = EXPORT["poisson"].default
    inflation: bool = EXPORT["inflation"].default
    end_time: float = EXPORT["end_time"].default
    inflator_mass: float = EXPORT["inflator_mass"].default
    inflator_time: float = EXPORT["inflator_time"].default
    gas_temperature: float = EXPORT["gas_temperature"].default

    def __post_init__(self):
        for parameter in EXPORT.values():
            # checked, not normalised: a deck writes the value as given
            parameter.check(getattr(self, parameter.name))
        units = tuple(self.units)
        if units not in UNIT_SYSTEMS:
            allowed = "; ".join(", ".join(u) for u in UNIT_SYSTEMS)
            raise AirbagFoldError(f"units {self.units!r} is not one of: {allowed}")
        object.__setattr__(self, "units", units)
        if not isinstance(self.title, str) or not self.title.strip():
            raise AirbagFoldError(f"title must be a non-empty string, got {self.title!r}")
        if not self.title.isprintable() or not self.title.isascii():
            raise AirbagFoldError(f"title must be printable ASCII, got {self.title!r}")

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
