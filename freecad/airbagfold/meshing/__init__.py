"""Gmsh outside the core: running it as a child process (gmsh_process)."""
