"""LS-DYNA keyword deck reader for a bag mesh: *NODE, *ELEMENT_SHELL (and its _THICKNESS,
_BETA, _MCID, _OFFSET forms), *PART (titles), *INCLUDE followed (a relative name from the
including file's folder); every other keyword is skipped.  Cards in standard fixed width
(*NODE I8, 3E16; *ELEMENT_SHELL I8 fields; *PART I10) or free format (comma-separated).
"""

from .deck_cards import (Line, enter_file, imported_mesh, included_file, integer,
                         new_collected, read_lines, real, shell_nodes)

SHELL_EXTRA_CARDS = {"THICKNESS": 1, "BETA": 1, "MCID": 1, "OFFSET": 1}
# *PART forms with extra cards after the part id card: the first part's title is read
PART_FORMS = ("PART_CONTACT", "PART_INERTIA", "PART_PRINT", "PART_AVERAGED")


def _fields(line, widths):
    """A card's fields: comma-separated if it has a comma, else fixed `widths`."""
    if "," in line.text:
        return line.text.split(",")
    out, at = [], 0
    for width in widths:
        out.append(line.text[at:at + width])
        at += width
    return out


def _node(line, found, wide):
    f = _fields(line, (10 if wide else 8, 16, 16, 16))
    found.node_ids.append(integer(line, f[0], "a node id"))
    found.xyz.append([real(line, f[k] if k < len(f) else "", "a coordinate")
                      for k in (1, 2, 3)])


def _shell(line, found, wide):
    f = _fields(line, ((10 if wide else 8),) * 10)
    ids = [integer(line, v, "an id") for v in f[:10]]
    if ids[0] <= 0:
        line.fail("an element id must be positive")
    if any(v != 0 for v in ids[6:]):
        line.fail("an 8-node shell is not a bag fabric element")
    found.element_ids.append(ids[0])
    found.element_parts.append(ids[1])
    found.element_nodes.append(shell_nodes(line, ids[2:6]))


def _shell_extra(keyword, line):
    """Extra cards per element of an *ELEMENT_SHELL_... keyword."""
    options = keyword.split("_")[2:]
    unknown = [o for o in options if o not in SHELL_EXTRA_CARDS]
    if unknown:
        line.fail(f"*ELEMENT_SHELL option {unknown[0]} is not read")
    return sum(SHELL_EXTRA_CARDS[o] for o in options)


class _Keyword:
    """The keyword being read: its name, its format and where its cards stand."""

    def __init__(self, line, deck_wide):
        words = line.text[1:].split()
        self.name = words[0].upper() if words else ""
        flags = line.text[1 + len(self.name):].strip()
        if self.name == "KEYWORD" and "LONG=Y" in flags.upper().replace(" ", ""):
            line.fail("long format (LONG=Y) is not read; write the deck in standard format")
        if self.name != "INCLUDE" and flags.startswith("+"):
            line.fail("long format (20-character fields) is not read; write the deck in "
                      "standard format")
        if self.name.startswith("INCLUDE_"):
            line.fail(f"*{self.name} is not followed (only *INCLUDE is): the mesh it brings "
                      "would be missing")
        self.wide = deck_wide or flags.startswith("%")
        self.extra = (_shell_extra(self.name, line)
                      if self.name.startswith("ELEMENT_SHELL") else 0)
        self.skip = 0
        self.title = None
        self.parts_left = None if self.name == "PART" else 1 if self.name in PART_FORMS else 0


class _Reader:
    def __init__(self, found):
        self.found = found
        self.seen = []

    def read(self, path, depth=0):
        path = enter_file(self.seen, path, depth)
        keyword, wide = None, False
        for number, text in enumerate(read_lines(path), start=1):
            if text.startswith("$") or not text.strip():
                continue
            line = Line(text, path, number)
            if text.startswith("*"):
                keyword = _Keyword(line, wide)
                if keyword.name == "END":
                    break
                if keyword.name == "KEYWORD" and "I10=Y" in text.upper().replace(" ", ""):
                    wide = True
                continue
            if keyword is None:
                line.fail("a card before the first keyword")
            self.card(keyword, line, depth)
        self.seen.pop()

    def card(self, keyword, line, depth):
        name = keyword.name
        if name == "NODE":
            _node(line, self.found, keyword.wide)
        elif name.startswith("ELEMENT_SHELL"):
            if keyword.skip:
                keyword.skip -= 1
            else:
                _shell(line, self.found, keyword.wide)
                keyword.skip = keyword.extra
        elif keyword.parts_left is None or keyword.parts_left > 0:
            # *PART: a title card, then the card that starts with the part id
            if keyword.title is None:
                keyword.title = line.text.strip()
            else:
                pid = integer(line, _fields(line, (10,))[0], "a part id")
                self.found.part_names[pid] = keyword.title
                keyword.title = None
                if keyword.parts_left is not None:
                    keyword.parts_left -= 1
        elif name == "INCLUDE":
            self.read(included_file(line, line.text.strip().strip('"')), depth + 1)


def read_keyword(path):
    """The ImportedMesh of an LS-DYNA keyword deck (and the files it includes)."""
    found = new_collected(path)
    _Reader(found).read(path)
    return imported_mesh(found)
