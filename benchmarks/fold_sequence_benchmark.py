"""Benchmark: a Roll and a Zigzag on the paper's bag at about 40k and 160k elements.

Run: tools/freecad-python benchmarks/fold_sequence_benchmark.py [--sizes 4.4 2.2]
         [--meshes DIR] [--variants]
Meshes come from real Gmsh through FreeCAD (fold_benchmark.py's child; not timed); each
size then runs in its own process.  Times the issue's roll (five turns from x = 260, where
five simple folds 60 mm apart were refused at the fourth) and a zigzag of four pleats 65 mm
apart from x = -260, each on the flat bag (core/fold_sequence, the penetration check on),
and prints the time per simple fold, the total, the lines placed, the layers, the area
change, the largest edge stretch and compression (signed edge strain, every kind), the rim's
largest stretch and the share of fabric with an edge strained over 1 %.  The roll is run
with the default margin (0.5 mm) and with none and 2 mm, the defaults before (at 10 mm: rim
4.0 % and 11.6 %, over 1 % 15.9 % and 15.1 %; 0.5 mm meets both of issue 17's 10 % and 15 %).
Each row also prints the largest stretch of the rim part's edges as the deck's readers
count it (tests/independent_fidelity.py: every edge of a rim element, the ones it shares
with the panels too).  --variants adds rows of other parameters: roll margins, the
zigzag's bend widths and chords, its fourth line moved, its later bends widened.
"""
import json
import os
import sys
import time

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path[:0] = [REPO, os.path.join(REPO, "benchmarks")]

from fold_benchmark import rows_by_size, size_arguments  # noqa: E402

Y = (0.0, 1.0)
VARIANTS = "--variants"         # stripped from the command line, passed to the children


def roll_row(margin):
    from freecad.airbagfold.core.fold import FoldSpec
    from freecad.airbagfold.core.fold_sequence import RollSpec, roll
    return lambda mesh, progress: roll(
        mesh, RollSpec(FoldSpec((260.0, 0.0), Y, 4.0, "right", "clockwise"), turns=5,
                       margin=margin), progress)


def zigzag_row(width=4.0, bend_resolution=4):
    from freecad.airbagfold.core.fold import FoldSpec
    from freecad.airbagfold.core.fold_sequence import ZigzagSpec, zigzag
    return lambda mesh, progress: zigzag(
        mesh, ZigzagSpec(FoldSpec((-260.0, 0.0), Y, width, "left", "anticlockwise",
                                  bend_resolution), pitch=65.0, count=4), progress)


def folds_row(xs, widths):
    """The zigzag's four folds by hand: lines at `xs`, bend widths `widths`."""
    from freecad.airbagfold.core.fold import SENSES, FoldSpec
    from freecad.airbagfold.core.fold_sequence import SequenceResult
    from freecad.airbagfold.core.fold_sequence.sequence import turn

    def run(mesh, progress):
        specs = [FoldSpec((x, 0.0), Y, w, "left", SENSES[k % 2])
                 for k, (x, w) in enumerate(zip(xs, widths))]
        for k, spec in enumerate(specs):
            progress(k, len(specs), spec)
            mesh = turn(mesh, spec, k + 1)
        return SequenceResult(mesh, specs)
    return run


def variants():
    """name -> run: the parameters tried against the roll's and the zigzag's targets."""
    rows = {f"roll, margin {m:g}": roll_row(m) for m in (0.25, 0.75, 1.0, 1.5)}
    rows.update({f"zigzag, bends {w:g} mm": zigzag_row(w) for w in (3.0, 5.0, 6.0)})
    rows.update({f"zigzag, {n} chords a half turn": zigzag_row(4.0, n) for n in (2, 6, 8)})
    rows.update({f"zigzag, fourth line at x = {x:g}": folds_row((-260, -195, -130, x), (4,) * 4)
                 for x in (-68, -66, -64, -62, -60)})
    rows.update({f"zigzag, bends {'/'.join(map(str, ws))} mm":
                 folds_row((-260, -195, -130, -65), ws)
                 for ws in ((4, 4, 5, 6), (4, 5, 6, 7), (4, 4, 6, 8))})
    return rows


def rim_part_stretch(mesh, edges):
    """Largest stretch (%) of the edges of rim-part elements (the deck's readers' rim)."""
    import numpy as np
    from freecad.airbagfold.core.layered_mesh import PART_RIM
    rim = np.zeros(len(edges.a), dtype=bool)
    np.logical_or.at(rim, edges.inverse, mesh.part[edges.owner] == PART_RIM)
    return 100 * float(edges.strain[rim].max())


def sequences():
    """name -> (run(mesh, progress) -> SequenceResult)."""
    from freecad.airbagfold.core.fold import FoldSpec
    from freecad.airbagfold.core.fold_sequence import RollSpec, ZigzagSpec, roll, zigzag
    return {
        "roll, 5 turns from x = 260": lambda mesh, progress: roll(
            mesh, RollSpec(FoldSpec((260.0, 0.0), Y, 4.0, "right", "clockwise"), turns=5),
            progress),
        "roll, 5 turns from x = 260, margin 0": lambda mesh, progress: roll(
            mesh, RollSpec(FoldSpec((260.0, 0.0), Y, 4.0, "right", "clockwise"), turns=5,
                           margin=0.0), progress),
        "roll, 5 turns from x = 260, margin 2": lambda mesh, progress: roll(
            mesh, RollSpec(FoldSpec((260.0, 0.0), Y, 4.0, "right", "clockwise"), turns=5,
                           margin=2.0), progress),
        "zigzag, 4 pleats 65 mm apart from x = -260": lambda mesh, progress: zigzag(
            mesh, ZigzagSpec(FoldSpec((-260.0, 0.0), Y, 4.0, "left", "anticlockwise"),
                             pitch=65.0, count=4), progress)}


def run_sequences(path, with_variants=False):
    from freecad.airbagfold.core.fidelity import fidelity_figures, signed_edge_strain
    from freecad.airbagfold.core.geometry import element_areas
    from freecad.airbagfold.core.layered_mesh import LayeredMesh
    from freecad.airbagfold.core.report import layer_count
    flat = LayeredMesh.load(path)
    rows = {}
    runs = {**sequences(), **(variants() if with_variants else {})}
    for name, make in runs.items():
        marks = []
        started = time.perf_counter()
        result = make(flat, lambda k, n, spec: marks.append(time.perf_counter()))
        total = time.perf_counter() - started
        marks.append(started + total)
        mesh = result.mesh
        area = element_areas(mesh.positions, mesh.elements).sum()
        ref = element_areas(mesh.reference, mesh.elements).sum()
        edges = signed_edge_strain(mesh)
        strain = edges.strain
        figures = fidelity_figures(mesh, edges)
        rows[name] = {
            "fold_seconds": [b - a for a, b in zip(marks, marks[1:])],
            "total_seconds": total, "lines": [s.point[0] for s in result.folds],
            "layers": layer_count(mesh), "area_change_percent": 100 * (area / ref - 1),
            "stretch_max_percent": 100 * float(strain.max()),
            "compression_max_percent": -100 * float(strain.min()),
            "rim_stretch_max_percent": figures["by_kind"]["rim"]["stretch_max_percent"],
            "rim_part_stretch_max_percent": rim_part_stretch(mesh, edges),
            "share_over_1_percent": figures["fabric_area_share_percent"]["over_1_percent"],
            "elements_after": mesh.n_elements}
    return {"elements": flat.n_elements, "sequences": rows}


def main():
    if VARIANTS in sys.argv:
        sys.argv.remove(VARIANTS)
        os.environ["FOLD_SEQUENCE_VARIANTS"] = "1"
    args = size_arguments(__doc__.splitlines()[0])
    if args.child:
        print(json.dumps(run_sequences(args.child,
                                       os.environ.get("FOLD_SEQUENCE_VARIANTS") == "1")))
        return
    for size, row in rows_by_size(__file__, args.sizes, args.meshes):
        for name, seq in row["sequences"].items():
            print(f"size {size:4.1f} mm, {row['elements']:7d} elements, {name}: "
                  f"{seq['total_seconds']:.2f} s ("
                  + " ".join(f"{t:.2f}" for t in seq["fold_seconds"])
                  + "); lines x = " + ", ".join(f"{x:.1f}" for x in seq["lines"])
                  + f"; {seq['layers']} layers, area change "
                  f"{seq['area_change_percent']:+.4f} %, largest edge stretch "
                  f"{seq['stretch_max_percent']:.1f} %, compression "
                  f"{seq['compression_max_percent']:.1f} %, rim stretch "
                  f"{seq['rim_stretch_max_percent']:.1f} % (rim part "
                  f"{seq['rim_part_stretch_max_percent']:.1f} %), fabric over 1 % "
                  f"{seq['share_over_1_percent']:.2f} %",
                  flush=True)


if __name__ == "__main__":
    main()
