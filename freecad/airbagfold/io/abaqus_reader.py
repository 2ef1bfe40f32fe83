"""Abaqus input (.inp) reader for a bag mesh: *NODE, *ELEMENT of 3- and 4-node shells and
membranes (S3, S4, S4R, M3D3, M3D4R, ...), *ELSET (explicit or GENERATE) as parts,
*INCLUDE, INPUT= followed; other keywords and elements (beams, solids) are skipped.

Abaqus parts are element sets by name.  An element's part is the set named P<id>_...
on its *ELEMENT line (as Airbag Fold writes them: the id kept), else the first *ELSET that
lists it, else its *ELEMENT line's set, else part 1; a named set without an id gets the
next free id, in the order the sets appear.
"""
import re

from .deck_cards import (Line, enter_file, imported_mesh, included_file, integer,
                         new_collected, read_lines, real, shell_nodes)

SHELL_TYPE = re.compile(r"^(S3|S3R|S3RS|STRI3|S4|S4R|S4RS|S4RSW|S4R5|M3D3|M3D4|M3D4R|"
                        r"R3D3|R3D4|SFM3D3|SFM3D4|SFM3D4R|CPS3|CPS4|CPS4R)$")
PART_SET = re.compile(r"^P(\d+)(_|$)", re.IGNORECASE)


def _options(text):
    """{NAME: value} of a keyword line's options ('*ELEMENT, TYPE=S4R, ELSET=A')."""
    out = {}
    for item in text.split(",")[1:]:
        key, _, value = item.partition("=")
        out[key.strip().upper()] = value.strip()
    return out


class _Reader:
    def __init__(self, found):
        self.found = found
        self.element_set = []          # per element: its *ELEMENT line's set name
        self.sets = {}                 # *ELSET name -> element ids, in order of appearance
        self.seen = []

    def read(self, path, depth=0):
        path = enter_file(self.seen, path, depth)
        mode, options = None, {}
        for number, text in enumerate(read_lines(path, "Abaqus input"), start=1):
            if text.startswith("**") or not text.strip():
                continue
            line = Line(text, path, number)
            if text.startswith("*"):
                mode = text[1:].split(",")[0].strip().upper()
                options = _options(text)
                if mode == "INSTANCE":
                    line.fail("part and assembly input (*INSTANCE) is not read; write the "
                              "input flat (without parts and instances)")
                if mode == "INCLUDE":
                    self.read(included_file(line, options.get("INPUT", "").strip('"')),
                              depth + 1)
                if mode == "ELEMENT" and not SHELL_TYPE.match(options.get("TYPE", "").upper()):
                    mode = "SKIPPED ELEMENT"
                if mode == "ELSET":
                    self.sets.setdefault(options.get("ELSET", ""), [])
                continue
            fields = [f for f in text.split(",")]
            if mode == "NODE":
                if len(fields) < 3:
                    line.fail("a node needs an id and at least two coordinates")
                self.found.node_ids.append(integer(line, fields[0], "a node id"))
                xyz = [real(line, f, "a coordinate") for f in fields[1:4]]
                self.found.xyz.append(xyz + [0.0] * (3 - len(xyz)))
            elif mode == "ELEMENT":
                ids = [integer(line, f, "an id") for f in fields if f.strip()]
                self.found.element_ids.append(ids[0])
                self.found.element_nodes.append(shell_nodes(line, ids[1:]))
                self.element_set.append(options.get("ELSET", ""))
            elif mode == "ELSET":
                self._set_line(line, fields, options)
        self.seen.pop()

    def _set_line(self, line, fields, options):
        members = self.sets[options.get("ELSET", "")]
        values = [f.strip() for f in fields if f.strip()]
        if "GENERATE" in options:
            start, stop, step = ([integer(line, v, "a set bound") for v in values]
                                 + [1])[:3]
            members.extend(range(start, stop + 1, max(step, 1)))
        else:
            # a set may name other sets: those names are not parts of their own here
            members.extend(integer(line, v, "an element id") for v in values
                           if not v[0].isalpha())

    def parts(self):
        """Part id of each element and {part id: name}, by the module's rule."""
        first_set = {}
        for name, members in self.sets.items():
            for eid in members:
                first_set.setdefault(eid, name)
        chosen = []
        for eid, own in zip(self.found.element_ids, self.element_set):
            if PART_SET.match(own):
                chosen.append(own)
            else:
                chosen.append(first_set.get(eid) or own or "")
        ids, names = {}, {}
        for name in dict.fromkeys(chosen):
            match = PART_SET.match(name)
            if match:
                ids[name] = int(match.group(1))
        top = max(ids.values(), default=0)
        for name in dict.fromkeys(chosen):
            if name not in ids:
                top += 1
                ids[name] = top
        for name, pid in ids.items():
            names.setdefault(pid, name or "part")
        # a part named P<id>_TYPE by its *ELEMENT line takes the name of the set listing it
        for eid, name in zip(self.found.element_ids, chosen):
            if PART_SET.match(name) and eid in first_set:
                names[ids[name]] = first_set[eid]
        return [ids[name] for name in chosen], names


def read_abaqus(path):
    """The ImportedMesh of an Abaqus input file (and the files it includes)."""
    found = new_collected(path)
    reader = _Reader(found)
    reader.read(path)
    found.element_parts, found.part_names = reader.parts()
    return imported_mesh(found)
