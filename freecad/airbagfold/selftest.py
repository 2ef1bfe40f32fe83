"""FreeCAD unit test (registered in Init.py): `freecadcmd -t freecad.airbagfold.selftest`.

A quick end-to-end run in the real application: sketch, bag, Gmsh mesh, report, deck;
and a bag mesh imported from a deck, folded and written with its ids kept.
"""
import os
import tempfile
import unittest

import FreeCAD

from . import api


class TestAirbagFoldEndToEnd(unittest.TestCase):
    def setUp(self):
        self.doc = FreeCAD.newDocument("AirbagFoldSelfTest")

    def tearDown(self):
        FreeCAD.closeDocument(self.doc.Name)

    def test_disc_bag_mesh_is_closed_and_exports(self):
        outline = api.disc_outline(200, doc=self.doc)
        mesh = api.add_bag_mesh(api.add_bag(outline, gap=0.4), size=10)
        self.doc.recompute()
        report = api.report(mesh)
        self.assertTrue(report["closed"])
        self.assertTrue(report["outward"])
        self.assertEqual(report["duplicate_nodes"], 0)
        with tempfile.TemporaryDirectory() as folder:
            path = os.path.join(folder, "bag.k")
            api.export_lsdyna(mesh, path)
            with open(path) as handle:
                text = handle.read()
        self.assertIn("*AIRBAG_REFERENCE_GEOMETRY", text)
        self.assertEqual(text.count("\n*ELEMENT_SHELL"), 1)

    def test_an_imported_deck_folds_and_keeps_its_ids(self):
        # a 160 mm square bag as a pre-processor writes one: two panels sharing the seam
        n, ids, lines = 8, {}, ["*KEYWORD", "*NODE"]

        def node(i, j, panel):
            key = (i, j, 0 if i in (0, n) or j in (0, n) else panel)
            if key not in ids:
                ids[key] = 7001 + len(ids)
                lines.append(f"{ids[key]},{20.0 * i - 80.0},{20.0 * j - 80.0},0.0")
            return ids[key]

        shells = []
        for panel in (1, 2):
            for i in range(n):
                for j in range(n):
                    ring = [node(i, j, panel), node(i + 1, j, panel),
                            node(i + 1, j + 1, panel), node(i, j + 1, panel)]
                    shells.append((20 + panel, ring if panel == 1 else ring[::-1]))
        lines.append("*ELEMENT_SHELL")
        lines += [f"{9001 + k},{pid}," + ",".join(map(str, ring))
                  for k, (pid, ring) in enumerate(shells)]
        with tempfile.TemporaryDirectory() as folder:
            source = os.path.join(folder, "square.k")
            with open(source, "w") as handle:
                handle.write("\n".join(lines + ["*END"]) + "\n")
            bag = api.add_imported_bag(source, doc=self.doc)
            fold = api.add_fold(bag, (40, 0), (0, 1), width=4, side="right",
                                sense="clockwise")
            self.doc.recompute()
            self.assertEqual(bag.Layout, "shared seam")
            self.assertTrue(api.report(fold)["closed"])
            path = os.path.join(folder, "folded.k")
            api.export(fold, path)
            with open(path) as handle:
                text = handle.read()
        self.assertIn("\n    7001", text)          # an imported node id, kept
        self.assertIn("\n    9001      21", text)  # an imported element id, in its part
