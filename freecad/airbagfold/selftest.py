"""FreeCAD unit test (registered in Init.py): `freecadcmd -t freecad.airbagfold.selftest`.

A quick end-to-end run in the real application: sketch, bag, Gmsh mesh, report, deck.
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
