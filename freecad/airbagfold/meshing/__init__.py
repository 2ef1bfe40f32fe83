"""Gmsh outside the core: running it as a child process (gmsh_process) and meshing the
facet re-mesh's scripts with it (script_mesher).  The core writes Gmsh's input and takes
meshes as arrays; it runs no process.  FEM's side of the BagMesh is gmsh_mesher."""
