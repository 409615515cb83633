"""meshio (Debian's python3-meshio) reads the .vtu, .msh, .mesh and .exo of the nested spheres
with the right materials (the user guide's snippet) and facet tags."""
import os

import meshio
import numpy as np

from fem_testing import make_meshes, run_snippet
from voxeltet_testing import check, finish, work_dir

folder = work_dir("fem-meshio")
counts = make_meshes(folder, ["vtu", "msh", "mesh", "exo"])
ns = run_snippet("meshio-materials", {}, folder)
for name, materials in ns["materials"].items():
    check({int(k): int(v) for k, v in materials.items()} == counts["tets"],
          "meshio %s: tets per label %s" % (name, counts["tets"]))

expected = {2: counts["boundary"], 100002: counts["interface"]}
for name, key in (("mesh.msh", "gmsh:physical"), ("mesh.mesh", "medit:ref")):
    m = meshio.read(os.path.join(folder, name))
    tags = np.concatenate([data for block, data in zip(m.cells, m.cell_data[key])
                           if block.type == "triangle"]).astype(int)
    found = dict(zip(*[a.tolist() for a in np.unique(tags, return_counts=True)]))
    check(found == expected, "meshio %s: triangle tags %s" % (name, expected))
msh = meshio.read(os.path.join(folder, "mesh.msh"))
check({k: v.tolist() for k, v in msh.field_data.items()} ==
      {"material_1": [1, 3], "material_2": [2, 3], "boundary_2": [2, 2],
       "interface_1_2": [100002, 2]},
      "meshio mesh.msh: the physical names (%s)" % msh.field_data)

exo = meshio.read(os.path.join(folder, "mesh.exo"))
check(sorted(exo.point_sets) == ["boundary_2", "interface_1_2"],
      "meshio mesh.exo: node sets boundary_2, interface_1_2 (%s)" % sorted(exo.point_sets))
boundary = exo.points[exo.point_sets["boundary_2"]]
interface = exo.points[exo.point_sets["interface_1_2"]]
check(np.linalg.norm(boundary, axis=1).min() > np.linalg.norm(interface, axis=1).max(),
      "meshio mesh.exo: the boundary_2 nodes lie outside the interface_1_2 nodes")

vtu = meshio.read(os.path.join(folder, "mesh.vtu"))
kinds = bytes(vtu.field_data["FlipKinds"].astype(np.uint8)).decode().split("\n")
check(kinds[:2] == ["2-3", "3-2"], "meshio mesh.vtu: FlipKinds decodes (%s)" % kinds)
finish(folder)
