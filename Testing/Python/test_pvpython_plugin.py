"""pvpython (and pvbatch, the same script): LoadPlugin, the whole chain through
paraview.simple, the output checked (clusters, tets only, MaterialId, CheckTetMesh validity,
and the VoxelTet Mesher giving the same mesh)."""
import os

from voxeltet_testing import (STAGES, check, check_mesh_with_cli, finish,
                              make_volume, plugin_namespace, plugin_path, work_dir)
from voxeltet_chain import check_clustering, check_mesh, proxies_in, run_chain

from paraview import servermanager, simple

folder = work_dir("pvpython")
volume = make_volume("two-materials", 24, os.path.join(folder, "two-materials-24.vti"))

ns = plugin_namespace()
simple.LoadPlugin(plugin_path(), remote=False, ns=ns)
# The plugin must offer a proxy for each of the four stage classes.
proxies = proxies_in(ns)
check(len(proxies) == len(STAGES), "one proxy per stage class: %s" % proxies)

N = 300
last, clustering, made = run_chain(ns, simple, volume, N)
check_clustering(simple, clustering, N)
r = clustering.GetProperty("NumberOfClusters").SMProperty.GetDomain("range")
check(r is not None and r.GetMinimum(0) == 1, "NumberOfClusters has a range domain from 1")

grid = servermanager.Fetch(last)
tets = check_mesh(grid, [1, 2])
from vtkmodules.vtkIOXML import vtkXMLUnstructuredGridWriter
path = os.path.join(folder, "mesh.vtu")
writer = vtkXMLUnstructuredGridWriter()
writer.SetInputData(grid)
writer.SetFileName(path)
check(writer.Write() == 1, "the fetched mesh is written to %s" % path)
print(check_mesh_with_cli(path))
print("chain %s: %d tets" % (" -> ".join(p.GetXMLName() for p in made), tets))
# The one-click compound filter gives the same mesh as the four filters one by one.
from voxeltet_chain import function_name
check(function_name("VoxelTetMesher") in ns, "the plugin defines the VoxelTet Mesher")
reader = simple.XMLImageDataReader(FileName=[volume])
mesher = ns[function_name("VoxelTetMesher")](Input=reader)
mesher.NumberOfVertices = N
mesher.Seed = 3
mesher.UpdatePipeline()
one_click = servermanager.Fetch(mesher)
check(one_click.GetNumberOfCells() == tets and one_click.GetNumberOfPoints() ==
      grid.GetNumberOfPoints(), "VoxelTetMesher gives the chain's mesh (%d tets)"
      % one_click.GetNumberOfCells())
finish(folder)
