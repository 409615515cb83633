"""The example script of the user guide (Documentation/Examples/mesh_volume.py) runs in pvpython on a
synthetic volume and writes a mesh that the project's validity checker accepts."""
import os
import shutil
import subprocess

from voxeltet_testing import check, check_mesh_with_cli, finish, make_volume, work_dir

folder = work_dir("example")
volume = make_volume("two-materials", 24, os.path.join(folder, "volume.vti"))
example = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "Documentation",
                       "Examples", "mesh_volume.py")
mesh = os.path.join(folder, "mesh.vtu")
pvpython = shutil.which("pvpython")
check(pvpython is not None, "pvpython is installed")
result = subprocess.run([pvpython, example, volume, mesh, "400"], capture_output=True,
                        text=True, timeout=300)
check(result.returncode == 0 and os.path.isfile(mesh), "the example wrote %s" % mesh,
      result.stdout + result.stderr)
print(result.stdout)
check("400 vertices" in result.stdout, "the mesh has the 400 requested vertices")
check_mesh_with_cli(mesh)
finish(folder)
