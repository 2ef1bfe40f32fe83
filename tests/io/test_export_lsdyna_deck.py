"""The LS-DYNA deck beyond the mesh: fabric, part set and, on request, the inflation set-up
(read back through dynakw, and the cards dynakw keeps raw by their 10-column fields)."""
import os
import sys

import numpy as np
import pytest

sys.path.append(os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "core"))

from freecad.airbagfold.core.bag_assembly import assemble_bag  # noqa: E402
from freecad.airbagfold.io import formats  # noqa: E402
from meshes import two_panels  # noqa: E402
from solver_readers import dyna_card_lines, dyna_fields, read_lsdyna  # noqa: E402

INFLATION_KEYWORDS = ["*CONTROL_TERMINATION", "*CONTROL_TIMESTEP", "*DATABASE_BINARY_D3PLOT",
                      "*DEFINE_CURVE", "*AIRBAG_SIMPLE_AIRBAG_MODEL",
                      "*CONTACT_AIRBAG_SINGLE_SURFACE"]


@pytest.fixture
def mesh():
    pos, el = two_panels(4, 3, 40.0, 30.0, 0.4)
    return assemble_bag(pos, el, gap=0.4, size=10.0)


def test_mesh_include_has_no_inflation_set_up(mesh, tmp_path):
    deck = read_lsdyna(formats.write(mesh, str(tmp_path / "bag.k"), part_offset=20))
    names = deck.extra["keywords"]
    assert names[0] == "*KEYWORD" and names[-1] == "*END"
    for keyword in ("*PART", "*SECTION_SHELL", "*MAT_FABRIC", "*SET_PART", "*NODE",
                    "*ELEMENT_SHELL", "*AIRBAG_REFERENCE_GEOMETRY"):
        assert keyword in names
    assert not set(INFLATION_KEYWORDS) & set(names)
    # One part set, id part_offset + 1, holding every part of the bag.
    card1, *pids = [dyna_fields(line) for line in
                    dyna_card_lines(str(tmp_path / "bag.k"), "SET_PART")]
    assert card1[0] == 21
    assert sorted(p for row in pids for p in row if p) == [21, 22, 23]
    assert set(deck.extra["part_section_material"].values()) == {(21, 21)}


def test_inflation_deck(mesh, tmp_path):
    path = formats.write(mesh, str(tmp_path / "bag.k"), inflation=True, end_time=0.06,
                         inflator_mass=2.0e-6, inflator_time=0.025, gas_temperature=700.0)
    deck = read_lsdyna(path)
    names = deck.extra["keywords"]
    for keyword in INFLATION_KEYWORDS:
        assert names.count(keyword) == 1, keyword
    assert deck.extra["end_time"] == pytest.approx(0.06)
    # The inflator curve delivers the gas mass asked for, by the end of inflator_time.
    (lcid, (t, rate)), = deck.extra["curves"].items()
    assert np.trapz(rate, t) == pytest.approx(2.0e-6, rel=1e-9)
    assert rate[t > 0.025 + 1e-12].max() == 0 and t.max() >= 0.06
    bag = [dyna_fields(line) for line in dyna_card_lines(path, "AIRBAG_SIMPLE_AIRBAG_MODEL")]
    sid, sidtyp = bag[0][:2]
    assert (sid, sidtyp) == (1, 1)                    # the bag's part set
    cv, cp, temperature, curve = bag[1][:4]
    assert (temperature, curve) == (700.0, lcid) and cp > cv > 0
    contact = [dyna_fields(line) for line in dyna_card_lines(path,
                                                             "CONTACT_AIRBAG_SINGLE_SURFACE")]
    ssid, _msid, sstyp = contact[0][:3]
    assert (ssid, sstyp) == (1, 2) and len(contact) == 3   # part set, three cards


def test_inflation_deck_in_other_units(mesh, tmp_path):
    """mm, kg, ms: times in ms, the flow rate in kg/ms."""
    deck = read_lsdyna(formats.write(mesh, str(tmp_path / "bag.k"), inflation=True,
                                     units=("mm", "kg", "ms")))
    assert deck.extra["end_time"] == pytest.approx(50.0)
    (_, (t, rate)), = deck.extra["curves"].items()
    assert np.trapz(rate, t) == pytest.approx(1.5e-3)     # 1.5 g in kg
