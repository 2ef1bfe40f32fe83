"""Layered mesh <-> FreeCAD FEM mesh (Fem.FemMesh). Ids are 1-based in array order."""
import numpy as np
import Fem


def femmesh_faces(fem_mesh):
    """Node positions (n, 3), shell elements (m, 4; -1 for triangles) and the node ids, of a
    first-order FemMesh's faces."""
    node_ids = np.array(sorted(fem_mesh.Nodes), dtype=np.int64)
    nodes = fem_mesh.Nodes
    positions = np.array([tuple(nodes[i]) for i in node_ids], dtype=np.float64).reshape(-1, 3)
    index = np.full(int(node_ids.max()) + 1 if len(node_ids) else 1, -1, dtype=np.int64)
    index[node_ids] = np.arange(len(node_ids))
    rows = []
    for face in fem_mesh.Faces:
        nodes_of_face = fem_mesh.getElementNodes(face)
        if len(nodes_of_face) not in (3, 4):
            raise ValueError(f"face {face} has {len(nodes_of_face)} nodes; a first-order "
                             "shell mesh (3 or 4 nodes) is needed")
        rows.append(tuple(nodes_of_face) + ((0,) if len(nodes_of_face) == 3 else ()))
    conn = np.array(rows, dtype=np.int64).reshape(-1, 4)
    elements = index[conn]
    elements[conn[:, 3] == 0, 3] = -1
    return positions, elements, node_ids


def to_femmesh(mesh):
    """A Fem.FemMesh of the layered mesh's current positions."""
    fem = Fem.FemMesh()
    for i, (x, y, z) in enumerate(mesh.positions.tolist(), start=1):
        fem.addNode(x, y, z, i)
    conn = (mesh.elements + 1).tolist()
    for eid, (a, b, c, d) in enumerate(conn, start=1):
        fem.addFace([a, b, c] if d == 0 else [a, b, c, d], eid)
    return fem
