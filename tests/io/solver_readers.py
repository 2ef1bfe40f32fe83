"""Readers for the exported decks, written from the formats' descriptions and apart from the
writers: PAM-CRASH and Radioss by their columns, LS-DYNA through dynakw (a published
keyword parser) plus the cards it keeps raw, Abaqus, Nastran and VTK through meshio.

Every reader returns a Deck: nodes {id: xyz}, elements {id: (part id, [node ids])} with
3 node ids for a triangle, parts {id: name}, reference {id: xyz}, and `extra` (per-format
values such as thickness or material)."""
import re
from dataclasses import dataclass, field

import numpy as np


@dataclass
class Deck:
    nodes: dict = field(default_factory=dict)
    elements: dict = field(default_factory=dict)
    parts: dict = field(default_factory=dict)
    reference: dict = field(default_factory=dict)
    extra: dict = field(default_factory=dict)


def _polygon(ids):
    """A shell's node ids; a repeated last node (n3 == n4) or a 0 means a triangle."""
    ids = [int(v) for v in ids]
    if len(ids) == 4 and (ids[3] == ids[2] or ids[3] == 0):
        return ids[:3]
    return ids


# ---------------------------------------------------------------- LS-DYNA (dynakw)

def read_lsdyna(path):
    from dynakw import DynaKeywordReader, KeywordType
    deck = Deck()
    raw = {}
    with DynaKeywordReader(path) as reader:
        for kw in reader.find_keywords(KeywordType.NODE):
            c = kw.cards["Card 1"]
            for nid, x, y, z in zip(c["NID"], c["X"], c["Y"], c["Z"]):
                deck.nodes[int(nid)] = (float(x), float(y), float(z))
        for kw in reader.find_keywords(KeywordType.ELEMENT_SHELL):
            c = kw.cards["Card 1"]
            for row in zip(c["EID"], c["PID"], c["N1"], c["N2"], c["N3"], c["N4"]):
                deck.elements[int(row[0])] = (int(row[1]), _polygon(row[2:]))
        for kw in reader.find_keywords(KeywordType.PART):
            heading, card2 = kw.cards["Card 1"], kw.cards["Card 2"]
            for pid, title in zip(heading["PID"], heading["HEADING"]):
                deck.parts[int(pid)] = str(title).strip()
            deck.extra["part_section_material"] = {
                int(p): (int(s), int(m))
                for p, s, m in zip(card2["PID"], card2["SECID"], card2["MID"])}
        for kw in reader.find_keywords(KeywordType.SECTION_SHELL):
            c1, c2 = kw.cards["Card 1"], kw.cards["Card 2"]
            deck.extra["section"] = {"secid": int(c1["SECID"][0]),
                                     "elform": int(c1["ELFORM"][0]),
                                     "thickness": [float(c2[f"T{k}"][0]) for k in range(1, 5)]}
        for kw in reader.find_keywords(KeywordType.CONTROL_TERMINATION):
            deck.extra["end_time"] = float(kw.cards["Card 1"]["ENDTIM"][0])
        for kw in reader.find_keywords(KeywordType.DEFINE_CURVE):
            c1, c2 = kw.cards["Card 1"], kw.cards["Card 2"]
            deck.extra.setdefault("curves", {})[int(c1["LCID"][0])] = (
                np.array(c2["A1"], dtype=float), np.array(c2["O1"], dtype=float))
        for kw in reader.find_keywords(KeywordType.UNKNOWN):
            raw[kw.full_keyword.strip().upper().lstrip("*")] = kw.raw_data
    deck.extra["raw"] = raw
    deck.reference = _raw_cards(path, "AIRBAG_REFERENCE_GEOMETRY", _dyna_node)
    deck.extra["keywords"] = _keyword_names(path)
    return deck


def _dyna_node(line):
    return int(line[0:8]), tuple(float(line[8 + 16 * k:24 + 16 * k]) for k in range(3))


def _keyword_names(path):
    with open(path) as handle:
        return [line.strip().upper() for line in handle if line.startswith("*")]


def _raw_cards(path, keyword, parse):
    """Data cards of every block `*keyword` of a keyword file (dynakw keeps them raw)."""
    out, inside = {}, False
    with open(path) as handle:
        for line in handle:
            if line.startswith("*"):
                inside = line.strip().upper() == "*" + keyword
                continue
            if inside and not line.startswith("$") and line.strip():
                key, value = parse(line)
                out[key] = value
    return out


def dyna_card_lines(path, keyword):
    """The data lines (comments dropped, blank lines kept) of the first *keyword block."""
    lines, inside = [], False
    with open(path) as handle:
        for line in handle:
            if line.startswith("*"):
                if inside:
                    break
                inside = line.strip().upper() == "*" + keyword
                continue
            if inside and not line.startswith("$"):
                lines.append(line.rstrip("\n"))
    return lines


def dyna_fields(line, width=10):
    """The fields of a fixed-width card line; blank fields are None."""
    line = line.ljust(8 * width)
    out = []
    for k in range(0, len(line), width):
        text = line[k:k + width].strip()
        out.append(float(text) if text else None)
    return out


# ---------------------------------------------------------------- PAM-CRASH (columns)

def read_pamcrash(path):
    """PAM-CRASH cards: 8-character keyword, then NODE I8 3F16, SHELL I8 x 6, PART blocks
    ending in END_PART, METRIC lines as NODE lines."""
    deck = Deck()
    with open(path) as handle:
        lines = [line.rstrip("\n") for line in handle]
    part_info = {}
    k = 0
    while k < len(lines):
        line = lines[k]
        k += 1
        if line.startswith(("$", "#")) or not line.strip():
            continue
        key = line[:8]
        if key in ("NODE  / ", "METRIC/ "):
            target = deck.nodes if key == "NODE  / " else deck.reference
            target[int(line[8:16])] = tuple(float(line[16 + 16 * j:32 + 16 * j])
                                            for j in range(3))
        elif key == "SHELL / ":
            values = [int(line[8 + 8 * j:16 + 8 * j]) for j in range(6)]
            deck.elements[values[0]] = (values[1], _polygon(values[2:]))
        elif key == "PART  / ":
            pid = int(line[8:16])
            atype = line[16:24].strip()
            idmat = int(line[24:32])
            block = []
            while not lines[k].startswith("END_PART"):
                if not lines[k].startswith(("$", "#")):
                    block.append(lines[k])
                k += 1
            k += 1
            name = block[0]
            assert name.startswith("NAME "), name
            # After NAME: DTELIM line, TCONT line, then the SHELL line H(F10) NINT(I5).
            shell_line = block[3].ljust(15)
            deck.parts[pid] = name[5:].strip()
            part_info[pid] = {"type": atype, "material": idmat,
                              "thickness": float(shell_line[0:10]),
                              "integration_points": int(shell_line[10:15])}
        else:
            raise ValueError(f"unknown PAM-CRASH card in line {k}: {line!r}")
    deck.extra["parts"] = part_info
    return deck


# ---------------------------------------------------------------- Radioss (columns)

def _radioss_blocks(path):
    """(keyword line, data lines) of each /KEYWORD block; '#' lines are comments."""
    blocks, current = [], None
    with open(path) as handle:
        for line in handle:
            line = line.rstrip("\n")
            if line.startswith("#"):
                continue
            if line.startswith("/"):
                current = (line.strip(), [])
                blocks.append(current)
            elif current is not None:
                current[1].append(line)
    return blocks


def _cols(line, widths):
    out, pos = [], 0
    line = line.ljust(sum(widths))
    for w in widths:
        out.append(line[pos:pos + w].strip())
        pos += w
    return out


def read_radioss(path):
    """Radioss block format 11+: I10 ids, F20 reals."""
    deck = Deck()
    extra = {"xref": {}, "materials": {}, "properties": {}, "part_links": {}}
    for keyword, data in _radioss_blocks(path):
        parts = keyword.strip("/").split("/")
        head = parts[0]
        if head == "BEGIN":
            extra["run_name"] = data[0].strip()
            extra["version"] = int(_cols(data[1], [10])[0])
            extra["units"] = [_cols(data[2], [20, 20, 20]), _cols(data[3], [20, 20, 20])]
        elif head == "NODE":
            for line in data:
                c = _cols(line, [10, 20, 20, 20])
                deck.nodes[int(c[0])] = tuple(float(v) for v in c[1:])
        elif head == "PART":
            pid = int(parts[1])
            deck.parts[pid] = data[0].strip()
            prop, mat, _subset = (int(v or 0) for v in _cols(data[1], [10, 10, 10]))
            extra["part_links"][pid] = (prop, mat)
        elif head in ("SHELL", "SH3N"):
            pid = int(parts[1])
            n = 4 if head == "SHELL" else 3
            for line in data:
                c = [int(v) for v in _cols(line, [10] * (n + 1))]
                assert c[0] not in deck.elements, f"element id {c[0]} given twice"
                deck.elements[c[0]] = (pid, c[1:])
            extra.setdefault("element_cards", {})[pid] = extra.get(
                "element_cards", {}).get(pid, []) + [head]
        elif head == "MAT" and parts[1] == "LAW19":
            mid = int(parts[2])
            rho = float(_cols(data[1], [20])[0])
            e11, e22, nu = (float(v) for v in _cols(data[2], [20, 20, 20]))
            re_, _dead, zero_stress = _cols(data[4], [20, 20, 20])
            extra["materials"][mid] = {"law": 19, "rho": rho, "e11": e11, "e22": e22,
                                       "nu12": nu, "zero_stress": float(zero_stress)}
        elif head == "PROP" and parts[1] == "TYPE9":
            pid = int(parts[2])
            ishell, ismstr, ish3n = (int(v) for v in _cols(data[1], [10, 10, 10]))
            n, istrain, thick = _cols(data[3], [10, 10, 20])
            extra["properties"][pid] = {"ishell": ishell, "ismstr": ismstr,
                                        "istrain": int(istrain), "thickness": float(thick)}
        elif head == "XREF":
            pid = int(parts[1])
            nitrs = int(_cols(data[1], [10])[0])
            coords = {}
            for line in data[2:]:
                c = _cols(line, [10, 20, 20, 20])
                coords[int(c[0])] = tuple(float(v) for v in c[1:])
            extra["xref"][pid] = {"steps": nitrs, "nodes": coords}
            for nid, xyz in coords.items():
                assert deck.reference.setdefault(nid, xyz) == xyz, nid
        elif head == "END":
            extra["ended"] = True
        else:
            raise ValueError(f"unknown Radioss keyword {keyword!r}")
    deck.extra = extra
    return deck


# ---------------------------------------------------------------- meshio formats

def _meshio():
    import meshio
    import meshio.abaqus._abaqus as abaqus
    # meshio's Abaqus table lists shells, not membranes; they have the same node layout.
    abaqus.abaqus_to_meshio_type.setdefault("M3D4R", "quad")
    abaqus.abaqus_to_meshio_type.setdefault("M3D3", "triangle")
    return meshio


def read_abaqus(path):
    """Nodes and elements through meshio (which numbers them in file order); the ids come
    from the element sets meshio maps, and from the first field of the node lines."""
    meshio = _meshio()
    mesh = meshio.read(path, file_format="abaqus")
    deck = Deck()
    text = open(path).read()
    node_ids = [int(line.split(",")[0]) for line in
                _abaqus_block(text, "*NODE")]
    assert len(node_ids) == len(mesh.points)
    index_to_id = dict(enumerate(node_ids))
    for nid, xyz in zip(node_ids, mesh.points):
        deck.nodes[nid] = tuple(float(v) for v in xyz)
    blocks = _abaqus_element_blocks(text)
    assert len(blocks) == len(mesh.cells)
    for (etype, ids), cells in zip(blocks, mesh.cells):
        for eid, conn in zip(ids, cells.data):
            deck.elements[eid] = (None, [index_to_id[int(i)] for i in conn])
        deck.extra.setdefault("types", set()).add(etype)
    # Parts: meshio's cell sets of the part element sets (names without a '_M3D' tail).
    for name, per_block in mesh.cell_sets.items():
        if "_M3D" in name:
            continue
        for (etype, ids), members in zip(blocks, per_block):
            for index in members:
                eid = ids[int(index)]
                deck.elements[eid] = (name, deck.elements[eid][1])
        deck.parts[name] = name
    deck.reference = {int(line.split(",")[0]): tuple(float(v) for v in line.split(",")[1:4])
                      for line in _abaqus_block(text, "*INITIAL CONDITIONS")}
    deck.extra["meshio"] = mesh
    return deck


def _abaqus_block(text, keyword):
    """Data lines of the first block whose keyword line starts with `keyword`."""
    out, inside = [], False
    for line in text.splitlines():
        if line.startswith("*"):
            if inside:
                break
            inside = line.upper().startswith(keyword)
            continue
        if inside and line.strip() and not line.startswith("**"):
            out.append(line)
    return out


def _abaqus_element_blocks(text):
    blocks = []
    current = None
    for line in text.splitlines():
        if line.startswith("*"):
            current = None
            if line.upper().startswith("*ELEMENT,"):
                etype = re.search(r"TYPE=(\w+)", line.upper()).group(1)
                current = (etype, [])
                blocks.append(current)
            continue
        if current is not None and line.strip() and not line.startswith("**"):
            current[1].append(int(line.split(",")[0]))
    return blocks


def read_nastran(path):
    meshio = _meshio()
    mesh = meshio.read(path, file_format="nastran")
    deck = Deck()
    for nid, xyz in zip(mesh.points_id, mesh.points):
        deck.nodes[int(nid)] = tuple(float(v) for v in xyz)
    refs = mesh.cell_data.get("nastran:ref")
    for k, (cells, ids) in enumerate(zip(mesh.cells, mesh.cells_id)):
        for j, (eid, conn) in enumerate(zip(ids, cells.data)):
            deck.elements[int(eid)] = (int(refs[k][j]),
                                       [int(mesh.points_id[i]) for i in conn])
    deck.extra["meshio"] = mesh
    return deck


def read_vtu(path):
    meshio = _meshio()
    mesh = meshio.read(path, file_format="vtu")
    deck = Deck()
    node_ids = np.ravel(mesh.point_data["node_id"])
    for nid, xyz, ref in zip(node_ids, mesh.points, mesh.point_data["reference"]):
        deck.nodes[int(nid)] = tuple(float(v) for v in xyz)
        deck.reference[int(nid)] = tuple(float(v) for v in ref)
    for k, cells in enumerate(mesh.cells):
        eids = np.ravel(mesh.cell_data["element_id"][k])
        pids = np.ravel(mesh.cell_data["part_id"][k])
        kinds = np.ravel(mesh.cell_data["kind"][k])
        for eid, pid, kind, conn in zip(eids, pids, kinds, cells.data):
            deck.elements[int(eid)] = (int(pid), [int(node_ids[i]) for i in conn])
            deck.extra.setdefault("kind", {})[int(eid)] = int(kind)
    deck.extra["meshio"] = mesh
    return deck


READERS = {"k": read_lsdyna, "pc": read_pamcrash, "rad": read_radioss, "inp": read_abaqus,
           "bdf": read_nastran, "vtu": read_vtu}


# ---------------------------------------------------------------- numeric file comparison

NUMBER = re.compile(r"[-+]?(?:\d+\.\d*|\.\d+|\d+)(?:[eE][-+]?\d+)?")


def numeric_differences(text_a, text_b, rtol=1e-9, atol=1e-9):
    """Lines where two files differ beyond number formatting: the same words in the same
    places, numbers equal within tolerance (as FreeCAD's FEM tests compare input decks)."""
    a, b = text_a.splitlines(), text_b.splitlines()
    if len(a) != len(b):
        return [f"{len(a)} lines against {len(b)}"]
    out = []
    for k, (la, lb) in enumerate(zip(a, b)):
        if NUMBER.sub("#", la).split() != NUMBER.sub("#", lb).split():
            out.append(f"line {k + 1}: {la!r} != {lb!r}")
            continue
        na = [float(v) for v in NUMBER.findall(la)]
        nb = [float(v) for v in NUMBER.findall(lb)]
        if len(na) != len(nb) or not np.allclose(na, nb, rtol=rtol, atol=atol):
            out.append(f"line {k + 1}: {la!r} != {lb!r}")
    return out
