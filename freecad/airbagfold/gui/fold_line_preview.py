"""Coin nodes drawn in the 3D view while a fold is edited: the fold line across the bag, an
arrow along its direction and the moving side as a translucent sheet (red when the fold
fails); for a roll or a zigzag, the lines of its later folds too."""
import math

from pivy import coin

LINE_COLOUR = (0.90, 0.10, 0.10)
MOVING_COLOUR = (1.00, 0.55, 0.10)
ERROR_COLOUR = (0.85, 0.00, 0.00)
MARGIN = 0.08  # share of the bag's size the line sticks out beyond it


def clip_half_plane(polygon, point, normal):
    """The part of a convex XY polygon where (X - point).normal >= 0 (Sutherland-Hodgman)."""
    def side(p):
        return (p[0] - point[0]) * normal[0] + (p[1] - point[1]) * normal[1]

    out = []
    for i, a in enumerate(polygon):
        b = polygon[(i + 1) % len(polygon)]
        sa, sb = side(a), side(b)
        if sa >= 0:
            out.append(a)
        if (sa >= 0) != (sb >= 0):
            t = sa / (sa - sb)
            out.append((a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])))
    return out


def preview_geometry(box, point, direction, side):
    """(line end points, arrow points, moving-side polygon) in XY for a bag bounding box
    box = (xmin, ymin, xmax, ymax); side 'left' moves (X - P).N > 0, N = Z x D."""
    xmin, ymin, xmax, ymax = box
    length = math.hypot(direction[0], direction[1]) or 1.0
    d = (direction[0] / length, direction[1] / length)
    n = (-d[1], d[0])
    size = math.hypot(xmax - xmin, ymax - ymin)
    margin = MARGIN * size
    rect = [(xmin - margin, ymin - margin), (xmax + margin, ymin - margin),
            (xmax + margin, ymax + margin), (xmin - margin, ymax + margin)]
    # the line spans the (margin-widened) box: project its corners on the direction
    ts = [(c[0] - point[0]) * d[0] + (c[1] - point[1]) * d[1] for c in rect]
    a = (point[0] + min(ts) * d[0], point[1] + min(ts) * d[1])
    b = (point[0] + max(ts) * d[0], point[1] + max(ts) * d[1])
    head, wing = 0.06 * size, 0.025 * size
    arrow = [(b[0] - head * d[0] + wing * n[0], b[1] - head * d[1] + wing * n[1]), b,
             (b[0] - head * d[0] - wing * n[0], b[1] - head * d[1] - wing * n[1])]
    sign = 1.0 if side == "left" else -1.0
    moving = clip_half_plane(rect, point, (sign * n[0], sign * n[1]))
    return (a, b), arrow, moving


class FoldLinePreview:
    """The fold line and moving side in one view's scene graph; update() redraws them."""

    def __init__(self, view):
        self.view = view
        self.root = coin.SoSeparator()
        self.root.setName("AirbagFoldLinePreview")
        style = coin.SoDrawStyle()
        style.lineWidth = 4
        self.line_colour = coin.SoBaseColor()
        self.line_coords = coin.SoCoordinate3()
        self.lines = coin.SoLineSet()
        line_group = coin.SoSeparator()
        for node in (style, self.line_colour, self.line_coords, self.lines):
            line_group.addChild(node)
        self.sheet_material = coin.SoMaterial()
        self.sheet_material.transparency = 0.7
        self.sheet_coords = coin.SoCoordinate3()
        self.sheet = coin.SoFaceSet()
        sheet_group = coin.SoSeparator()
        hints = coin.SoShapeHints()  # visible from below too
        hints.vertexOrdering = coin.SoShapeHints.UNKNOWN_ORDERING
        for node in (hints, self.sheet_material, self.sheet_coords, self.sheet):
            sheet_group.addChild(node)
        self.root.addChild(sheet_group)
        self.root.addChild(line_group)
        self.view.getSceneGraph().addChild(self.root)

    def update(self, box3, point, direction, side, failed=False, later=()):
        """Redraw for the bag's 3D bounding box (xmin, ymin, zmin, xmax, ymax, zmax);
        `later`: a point (x, y) of each later fold line of a sequence, parallel to the
        first."""
        xmin, ymin, zmin, xmax, ymax, zmax = box3
        box = (xmin, ymin, xmax, ymax)
        (a, b), arrow, moving = preview_geometry(box, point, direction, side)
        z = zmax + 0.02 * max(xmax - xmin, ymax - ymin)  # just above the stack
        self.line_colour.rgb = ERROR_COLOUR if failed else LINE_COLOUR
        line_points = [a, b] + arrow
        for other in later:
            line_points += list(preview_geometry(box, other, direction, side)[0])
        counts = [2, 3] + [2] * len(later)
        self.line_coords.point.setValues(0, len(line_points),
                                         [(x, y, z) for x, y in line_points])
        self.line_coords.point.setNum(len(line_points))
        self.lines.numVertices.setValues(0, len(counts), counts)
        self.lines.numVertices.setNum(len(counts))
        self.sheet_material.diffuseColor = ERROR_COLOUR if failed else MOVING_COLOUR
        self.sheet_coords.point.setValues(0, len(moving), [(x, y, z) for x, y in moving])
        self.sheet_coords.point.setNum(len(moving))
        self.sheet.numVertices.setValues(0, 1, [len(moving)])
        self.sheet.numVertices.setNum(1 if moving else 0)

    def remove(self):
        if self.root is not None:
            self.view.getSceneGraph().removeChild(self.root)
            self.root = None
