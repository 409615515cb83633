"""Gmsh's own Python API (Debian's python3-gmsh) opens the .msh of the nested spheres: the
named physical groups, their tags and element counts."""
import os

import gmsh

from fem_testing import make_meshes
from voxeltet_testing import check, finish, work_dir

folder = work_dir("fem-gmsh")
counts = make_meshes(folder, ["msh"])
gmsh.initialize()
gmsh.option.setNumber("General.Terminal", 0)
gmsh.open(os.path.join(folder, "mesh.msh"))
groups = {(d, t): gmsh.model.getPhysicalName(d, t) for d, t in gmsh.model.getPhysicalGroups()}
check(groups == {(3, 1): "material_1", (3, 2): "material_2", (2, 2): "boundary_2",
                 (2, 100002): "interface_1_2"}, "gmsh: the physical groups (%s)" % groups)
elements = {}
for (d, t) in groups:
    n = 0
    for entity in gmsh.model.getEntitiesForPhysicalGroup(d, t):
        types, tags, _ = gmsh.model.mesh.getElements(d, entity)
        n += sum(len(x) for x in tags)
    elements[(d, t)] = n
gmsh.finalize()
check(elements == {(3, 1): counts["tets"][1], (3, 2): counts["tets"][2],
                   (2, 2): counts["boundary"], (2, 100002): counts["interface"]},
      "gmsh: elements per physical group match the report (%s)" % elements)
finish(folder)
