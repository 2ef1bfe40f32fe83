"""Fixed-width card fields, formatted a whole table at a time.

A table of n rows is formatted with one printf-style format repeated n times and applied
to the flattened values: the loop runs in C, which keeps 200k-element decks fast.  Widths
are checked before formatting, so no field ever spills into its neighbour.
"""
import numpy as np

from ..core.errors import AirbagFoldError

# Real formats that always fit their width and always carry a decimal point (a field
# without one may be read as an integer, or with implied decimals by Fortran readers).
REAL = {16: "%#16.9g", 20: "%#20.13g"}
NASTRAN_REAL16 = "%16.8E"   # Nastran large field: always d.ddddddddE+xx


def check_ids(values, width, what, solver):
    """Raise if any id does not fit `width` characters (or is not positive)."""
    values = np.asarray(values)
    if values.size == 0:
        return
    top, bottom = int(values.max()), int(values.min())
    if bottom < 1:
        raise AirbagFoldError(f"{what} id {bottom} is not positive ({solver} ids start at 1)")
    if top >= 10 ** width:
        raise AirbagFoldError(
            f"{what} id {top} does not fit the {width}-character {solver} field "
            f"(largest {10 ** width - 1}); lower the id offset")


def check_finite(values, what):
    values = np.asarray(values, dtype=np.float64)
    if values.size and not np.all(np.isfinite(values)):
        raise AirbagFoldError(f"{what} has a value that is not a finite number "
                              f"({values[~np.isfinite(values)][0]!r})")


def real(value, width=10):
    """One real, right-aligned in a `width`-character field, with as many significant
    digits as fit (always with a decimal point)."""
    check_finite([value], f"value {value!r}")
    value = float(value)
    for digits in range(17, 0, -1):
        text = f"{value:.{digits}g}"
        if "." not in text:
            mantissa, e, exponent = text.partition("e")
            text = mantissa + "." + e + exponent
        if len(text) <= width:
            return text.rjust(width)
    raise AirbagFoldError(f"value {value!r} does not fit a {width}-character field")


def card10(*values):
    """A card of 10-character fields (LS-DYNA's standard format): ints as I10, floats
    fitted, None blank."""
    out = []
    for v in values:
        if v is None:
            out.append(" " * 10)
        elif isinstance(v, int):
            out.append(f"{v:10d}")
        else:
            out.append(real(v, 10))
    return "".join(out)


def table(row_format, columns):
    """Lines of a table: `row_format` (printf style, no newline) applied to each row of the
    given columns (equal-length 1-D arrays, or 2-D arrays counting as several columns)."""
    columns = [np.asarray(col) for col in columns]
    if not columns or len(columns[0]) == 0:
        return []
    parts = [col.reshape(len(col), -1) for col in columns]
    objects = np.concatenate([p.astype(object) for p in parts], axis=1)
    n = len(objects)
    text = ((row_format + "\n") * n) % tuple(objects.ravel().tolist())
    return text[:-1].split("\n")


def ints(values):
    """Python ints of an integer array (printf %d wants ints, not numpy scalars)."""
    return np.asarray(values, dtype=np.int64)


def floats(values):
    return np.asarray(values, dtype=np.float64)
