import numpy as np
import pytest

from freecad.airbagfold.core.outline import self_intersections, signed_area


def test_signed_area_orientation():
    square = [[0, 0], [2, 0], [2, 2], [0, 2]]
    assert signed_area(square) == 4.0
    assert signed_area(square[::-1]) == -4.0


@pytest.mark.parametrize("points, crossing", [
    ([[0, 0], [4, 0], [4, 4], [0, 4]], False),
    ([[0, 0], [4, 4], [4, 0], [0, 4]], True),                       # bow tie
    ([[0, 0], [4, 0], [4, 4], [2, 0], [0, 4]], True),               # vertex touches an edge
    ([[0, 0], [4, 0], [4, 4], [2, 1], [0, 4]], False),              # concave, fine
])
def test_self_intersections(points, crossing):
    assert bool(self_intersections(points)) == crossing


def test_fine_circle_is_simple():
    t = np.linspace(0, 2 * np.pi, 3000, endpoint=False)
    assert self_intersections(np.c_[320 * np.cos(t), 320 * np.sin(t)]) == []
