"""voxeltet writes every output format, and each is read back: .vtu (VTK), .msh (Gmsh 2.2),
.mesh (Medit), .exo (Exodus II, VTK's reader). The mesh is a two-material tet grid built here
(4x4x4 cubes split into tets, label 1 for x < 2, 2 beyond), so the expected counts, volumes and
interface areas are known exactly; with the tetrahedralizer in the build the chain's own mesh
of a volume goes through the same checks."""
import os

from voxeltet_testing import check, finish, make_volume, run_cli, work_dir
from voxeltet_formats import read_gmsh, read_medit, signed_volume, triangle_area

from vtkmodules.vtkCommonCore import vtkIntArray
from vtkmodules.vtkCommonDataModel import vtkImageData
from vtkmodules.vtkFiltersGeneral import vtkDataSetTriangleFilter
from vtkmodules.vtkIOExodus import vtkExodusIIReader
from vtkmodules.vtkIOXML import vtkXMLUnstructuredGridReader, vtkXMLUnstructuredGridWriter

folder = work_dir("cli-outputs")


def make_grid_mesh(path):
    image = vtkImageData()
    image.SetDimensions(5, 5, 5)
    image.SetSpacing(0.5, 0.5, 0.5)
    material = vtkIntArray()
    material.SetName("MaterialId")
    for c in range(64):
        material.InsertNextValue(1 if c % 4 < 2 else 2)
    image.GetCellData().AddArray(material)
    tets = vtkDataSetTriangleFilter()
    tets.SetInputData(image)
    tets.TetrahedraOnlyOn()
    writer = vtkXMLUnstructuredGridWriter()
    writer.SetInputConnection(tets.GetOutputPort())
    writer.SetFileName(path)
    writer.Write()
    return tets.GetOutput().GetNumberOfCells()


def check_outputs(base, tets, expected):
    """base.{vtu,msh,mesh,exo} against the tet count and expected volumes / areas."""
    grid_reader = vtkXMLUnstructuredGridReader()
    grid_reader.SetFileName(base + ".vtu")
    grid_reader.Update()
    grid = grid_reader.GetOutput()
    check(grid.GetNumberOfCells() == tets, ".vtu has the %d tets" % tets)
    check(grid.GetCellData().GetArray("MaterialId") is not None, ".vtu has MaterialId")

    nodes, triangles, gtets, names = read_gmsh(base + ".msh")
    check(len(nodes) == grid.GetNumberOfPoints(), ".msh has the %d nodes" % len(nodes))
    check(len(gtets) == tets, ".msh has the %d tets" % len(gtets))
    volumes = {}
    for tag, ids in gtets:
        volumes[tag] = volumes.get(tag, 0.0) + signed_volume(*(nodes[i] for i in ids))
    check(all(signed_volume(*(nodes[i] for i in ids)) > 0 for _, ids in gtets),
          ".msh tets are positively oriented")
    check({names[(3, t)] for t in volumes} == {"material_1", "material_2"},
          ".msh physical volumes are material_1, material_2 (%s)" % names)
    for tag, v in volumes.items():
        label = int(names[(3, tag)].split("_")[1])
        check(abs(v - expected["volume"][label]) < 1e-6 * max(1, v),
              ".msh material %d volume %g == %g" % (label, v, expected["volume"][label]))
    areas = {}
    for tag, ids in triangles:
        areas[names[(2, tag)]] = areas.get(names[(2, tag)], 0.0) + triangle_area(
            *(nodes[i] for i in ids))
    for name, area in expected["area"].items():
        check(abs(areas.get(name, 0.0) - area) < 1e-6 * max(1, area),
              ".msh surface %s area %g == %g" % (name, areas.get(name, 0.0), area))

    vertices, mtris, mtets, comments = read_medit(base + ".mesh")
    check(len(vertices) == len(nodes) and len(mtets) == tets and len(mtris) == len(triangles),
          ".mesh has the same vertices, tets and triangles as .msh")
    mvol = sum(signed_volume(*(vertices[i - 1] for i in ids)) for _, ids in mtets)
    check(abs(mvol - sum(volumes.values())) < 1e-6 * mvol, ".mesh total volume %g" % mvol)
    check(all(signed_volume(*(vertices[i - 1] for i in ids)) > 0 for _, ids in mtets),
          ".mesh tets are positively oriented")
    check({ref for ref, _ in mtets} == set(volumes), ".mesh tet references are the labels")

    exo = vtkExodusIIReader()
    exo.SetFileName(base + ".exo")
    exo.UpdateInformation()
    blocks = exo.GetNumberOfObjects(vtkExodusIIReader.ELEM_BLOCK)
    check(blocks == 2, ".exo has one element block per material (%d)" % blocks)
    ids = sorted(exo.GetObjectId(vtkExodusIIReader.ELEM_BLOCK, b) for b in range(blocks))
    check(ids == sorted(volumes), ".exo block ids are the labels (%s)" % ids)
    for b in range(blocks):
        exo.SetObjectStatus(vtkExodusIIReader.ELEM_BLOCK, b, 1)
    exo.Update()
    iterator = exo.GetOutput().NewIterator()
    iterator.InitTraversal()
    cells = 0
    while not iterator.IsDoneWithTraversal():
        block = iterator.GetCurrentDataObject()
        cells += sum(1 for c in range(block.GetNumberOfCells()) if block.GetCellType(c) == 10)
        iterator.GoToNextItem()
    check(cells == tets, ".exo has the %d tets" % cells)


def run_all_formats(source, base, extra):
    outputs = []
    for ext in ("vtu", "msh", "mesh", "exo"):
        outputs += ["-o", base + "." + ext]
    code, out, err = run_cli([source, "-q"] + extra + outputs)
    check(code == 0, "voxeltet wrote .vtu .msh .mesh .exo from %s" % source, out + err)
    for needle in ("Q1 min dihedral angle", "Q4 mean ratio", "below 6 / 12 / 18 deg",
                   "label      1:", "label      2:", "validity: valid"):
        check(needle in out, "the report shows '%s'" % needle, out)
    return out


# 1. The exact grid mesh: 4x4x4 cubes of side 0.5, materials split at x = 1.
grid_path = os.path.join(folder, "grid.vtu")
tets = make_grid_mesh(grid_path)
check(tets > 0, "vtkDataSetTriangleFilter made %d tets" % tets)
expected = {"volume": {1: 1.0 * 2.0 * 2.0, 2: 1.0 * 2.0 * 2.0},
            "area": {"interface_1_2": 4.0, "boundary_1": 2 * 4.0 / 2 * 2 + 4.0,
                     "boundary_2": 2 * 4.0 / 2 * 2 + 4.0}}
run_all_formats(grid_path, os.path.join(folder, "grid-out"), ["--stage", "dual"])
check_outputs(os.path.join(folder, "grid-out"), tets, expected)

# 2. The chain's mesh of a volume.
vti = make_volume("two-materials", 20, os.path.join(folder, "volume.vti"))
out = run_all_formats(vti, os.path.join(folder, "chain-out"), ["-n", "200"])
reader = vtkXMLUnstructuredGridReader()
reader.SetFileName(os.path.join(folder, "chain-out.vtu"))
reader.Update()
n = reader.GetOutput().GetNumberOfCells()
base = os.path.join(folder, "chain-out")
nodes, triangles, gtets, names = read_gmsh(base + ".msh")
check(len(gtets) == n and all(signed_volume(*(nodes[i] for i in ids)) > 0 for _, ids in gtets),
      "the chain's .msh has the %d tets, all positive" % n)
check(any(v.startswith("interface_1_2") for v in names.values()), "it has interface_1_2")

# Same input and seed: the same file, whatever the thread count.
one_thread = os.path.join(folder, "one-thread.msh")
code, out2, err = run_cli([vti, "-n", "200", "-q", "--number-of-threads", "1", "-o",
                           one_thread])
check(code == 0, "the run with one thread succeeds", out2 + err)
check(open(one_thread).read() == open(base + ".msh").read(),
      "one thread and all threads write the same .msh")

# The intermediate stages write images.
for stage, array in (("density", "Density"), ("clustering", "ClusterId")):
    image_path = os.path.join(folder, stage + ".vti")
    code, out3, err = run_cli([vti, "-n", "200", "-q", "--stage", stage, "-o", image_path])
    check(code == 0, "--stage %s writes %s" % (stage, image_path), out3 + err)
    from voxeltet_formats import read_vti
    check(read_vti(image_path).GetPointData().GetArray(array) is not None,
          "the %s image has %s" % (stage, array))
code, out4, err = run_cli([vti, "-n", "200", "-q", "--stage", "dual", "-o",
                           os.path.join(folder, "dual.vtu")])
check(code == 0 and "optimizer:" not in out4 and "validity: valid" in out4,
      "--stage dual stops before the optimizer with a valid mesh", out4 + err)
finish(folder)
