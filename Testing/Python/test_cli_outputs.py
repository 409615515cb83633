"""voxeltet writes every output format, and each is read back: .vtu (VTK), .msh (Gmsh 2.2),
.mesh (Medit), .xdmf + .h5 (VTK's XDMF 3 reader, as ParaView), .exo (Exodus II, VTK's reader:
blocks, side sets, node sets) and the --surfaces .vtp. The mesh is a two-material tet grid
built here (4x4x4 cubes split into tets, label 1 for x < 2, 2 beyond), so the expected counts,
volumes and interface areas are known exactly; with the tetrahedralizer in the build the
chain's own mesh of a volume goes through the same checks. Then: the facet tag rule (the same
tags for one and two materials), --scale, and the output errors found before the meshing
(exit 2). The FEM codes' own readers are in Testing/FEM."""
import os

from voxeltet_testing import check, finish, make_volume, run_cli, work_dir
from voxeltet_formats import read_gmsh, read_medit, signed_volume, triangle_area

from vtkmodules.vtkCommonCore import vtkIntArray
from vtkmodules.vtkCommonDataModel import vtkImageData
from vtkmodules.vtkFiltersGeneral import vtkDataSetTriangleFilter
from vtkmodules.vtkIOExodus import vtkExodusIIReader
from vtkmodules.vtkIOXdmf3 import vtkXdmf3Reader
from vtkmodules.vtkIOXML import (vtkXMLPolyDataReader, vtkXMLUnstructuredGridReader,
                                 vtkXMLUnstructuredGridWriter)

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


def expected_tag(name):
    """The documented rule: boundary_L -> L, interface_A_B -> 100000 * A + B."""
    parts = name.split("_")
    if parts[0] == "boundary":
        return int(parts[1])
    check(parts[0] == "interface" and int(parts[1]) < int(parts[2]), "surface name " + name)
    return 100000 * int(parts[1]) + int(parts[2])


def cell_areas(dataset):
    """Total area of the triangles of a VTK dataset."""
    points = dataset.GetPoints()
    total = 0.0
    for c in range(dataset.GetNumberOfCells()):
        ids = dataset.GetCell(c).GetPointIds()
        if ids.GetNumberOfIds() == 3:
            total += triangle_area(*(points.GetPoint(ids.GetId(k)) for k in range(3)))
    return total


def blocks_of(composite):
    """The leaves of a VTK composite data set, with their names."""
    iterator = composite.NewIterator()
    iterator.InitTraversal()
    while not iterator.IsDoneWithTraversal():
        yield iterator.GetCurrentMetaData().Get(composite.NAME()), iterator.GetCurrentDataObject()
        iterator.GoToNextItem()


def check_outputs(base, tets, expected):
    """base.{vtu,msh,mesh,xdmf,exo} and base-surfaces.vtp against the tet count and expected
    volumes / areas, and the facet tags against the documented rule."""
    grid_reader = vtkXMLUnstructuredGridReader()
    grid_reader.SetFileName(base + ".vtu")
    grid_reader.Update()
    grid = grid_reader.GetOutput()
    check(grid.GetNumberOfCells() == tets, ".vtu has the %d tets" % tets)
    check(grid.GetCellData().GetArray("MaterialId") is not None, ".vtu has MaterialId")
    check(not any(grid.GetFieldData().GetAbstractArray(i).GetDataTypeAsString() == "string"
                  for i in range(grid.GetFieldData().GetNumberOfArrays())),
          ".vtu has no string field arrays (meshio cannot read them)")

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

    for (dim, tag), name in names.items():
        if dim == 2:
            check(tag == expected_tag(name), ".msh %s has tag %d" % (name, tag))
    tris_per_tag = {}
    for tag, _ in triangles:
        tris_per_tag[tag] = tris_per_tag.get(tag, 0) + 1

    vertices, mtris, mtets, comments = read_medit(base + ".mesh")
    check(sorted(ref for ref, _ in mtris) == sorted(tag for tag, _ in triangles),
          ".mesh triangle references are the .msh facet tags")
    for name in (v for (d, _), v in names.items() if d == 2):
        check("%d %s" % (expected_tag(name), name) in comments,
              ".mesh names reference %d %s in a comment" % (expected_tag(name), name))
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
    block_names = sorted(exo.GetObjectName(vtkExodusIIReader.ELEM_BLOCK, b) for b in range(blocks))
    check(block_names == ["material_%d" % t for t in sorted(volumes)],
          ".exo block names are material_<label> (%s)" % block_names)
    for kind, what in ((vtkExodusIIReader.SIDE_SET, "side"), (vtkExodusIIReader.NODE_SET, "node")):
        sets = {exo.GetObjectId(kind, i): exo.GetObjectName(kind, i)
                for i in range(exo.GetNumberOfObjects(kind))}
        check(sets == {t: n for (d, t), n in names.items() if d == 2},
              ".exo %s sets are the .msh surfaces with their tags and names (%s)" % (what, sets))
    # The side sets' own faces (element, Exodus side) give the .msh surface areas back.
    side_reader = vtkExodusIIReader()
    side_reader.SetFileName(base + ".exo")
    side_reader.UpdateInformation()
    for b in range(blocks):
        side_reader.SetObjectStatus(vtkExodusIIReader.ELEM_BLOCK, b, 0)
    for i in range(side_reader.GetNumberOfObjects(vtkExodusIIReader.SIDE_SET)):
        side_reader.SetObjectStatus(vtkExodusIIReader.SIDE_SET, i, 1)
    side_reader.Update()
    for name, block in blocks_of(side_reader.GetOutput()):
        if block is None or block.GetNumberOfCells() == 0:
            continue
        check(abs(cell_areas(block) - areas[name]) < 1e-6 * max(1, areas[name]),
              ".exo side set %s area %g == .msh %g" % (name, cell_areas(block), areas[name]))

    xdmf = vtkXdmf3Reader()
    xdmf.SetFileName(os.path.abspath(base + ".xdmf"))
    xdmf.Update()
    grids = dict(blocks_of(xdmf.GetOutputDataObject(0)))
    check(sorted(grids) == ["cell_tags", "facet_tags", "mesh"],
          ".xdmf has the grids mesh, cell_tags, facet_tags (%s)" % sorted(grids))
    check(grids["mesh"].GetNumberOfCells() == tets, ".xdmf mesh has the %d tets" % tets)
    cell_tags = grids["cell_tags"].GetCellData().GetArray("cell_tags")
    xdmf_volumes = {}
    for c in range(cell_tags.GetNumberOfTuples()):
        t = int(cell_tags.GetTuple1(c))
        xdmf_volumes[t] = xdmf_volumes.get(t, 0) + 1
    check(xdmf_volumes == {t: sum(1 for tag, _ in gtets if tag == t) for t in volumes},
          ".xdmf cell_tags count the tets of each label (%s)" % xdmf_volumes)
    facet_tags = grids["facet_tags"].GetCellData().GetArray("facet_tags")
    xdmf_facets = {}
    for c in range(facet_tags.GetNumberOfTuples()):
        t = int(facet_tags.GetTuple1(c))
        xdmf_facets[t] = xdmf_facets.get(t, 0) + 1
    check(xdmf_facets == tris_per_tag, ".xdmf facet_tags are the .msh triangles (%s)" % xdmf_facets)

    vtp = vtkXMLPolyDataReader()
    vtp.SetFileName(base + "-surfaces.vtp")
    vtp.Update()
    tag_array = vtp.GetOutput().GetCellData().GetArray("SurfaceTag")
    vtp_tags = {}
    for c in range(tag_array.GetNumberOfTuples()):
        t = int(tag_array.GetTuple1(c))
        vtp_tags[t] = vtp_tags.get(t, 0) + 1
    check(vtp_tags == tris_per_tag, "--surfaces .vtp SurfaceTag are the .msh triangles")
    check(abs(cell_areas(vtp.GetOutput()) - sum(areas.values())) < 1e-6 * sum(areas.values()),
          "--surfaces .vtp area %g" % cell_areas(vtp.GetOutput()))
    return names


def run_all_formats(source, base, extra):
    outputs = ["--surfaces", base + "-surfaces.vtp"]
    for ext in ("vtu", "msh", "mesh", "xdmf", "exo"):
        outputs += ["-o", base + "." + ext]
    code, out, err = run_cli([source, "-q"] + extra + outputs)
    check(code == 0, "voxeltet wrote .vtu .msh .mesh .xdmf .exo .vtp from %s" % source,
          out + err)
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
# The string field data of the optimizer (FlipKinds, ...) are UTF-8 bytes in the .vtu.
kinds = reader.GetOutput().GetFieldData().GetArray("FlipKinds")
check(kinds is not None and kinds.GetDataTypeAsString() == "unsigned char",
      ".vtu FlipKinds is an unsigned char array")
text = bytes(int(kinds.GetTuple1(i)) for i in range(kinds.GetNumberOfTuples())).decode()
check(text.split("\n")[:2] == ["2-3", "3-2"], ".vtu FlipKinds decodes to the kinds (%s)" % text)

# The tags do not depend on the mesh: one material alone keeps boundary_1 = tag 1, and the
# two-material chain mesh (above) has boundary_2 = 2 and interface_1_2 = 100002.
check(names.get((2, 2)) == "boundary_2" and names.get((2, 100002)) == "interface_1_2",
      "two materials: boundary_2 is tag 2, interface_1_2 is tag 100002 (%s)" % names)
sphere = make_volume("sphere", 16, os.path.join(folder, "sphere.vti"))
code, out, err = run_cli([sphere, "-n", "100", "-q", "-o", os.path.join(folder, "sphere.msh")])
check(code == 0, "the sphere's .msh is written", out + err)
sphere_names = read_gmsh(os.path.join(folder, "sphere.msh"))[3]
check({k: v for k, v in sphere_names.items() if k[0] == 2} == {(2, 1): "boundary_1"},
      "one material: boundary_1 is tag 1 (%s)" % sphere_names)

# --scale multiplies every coordinate: the grid mesh in mm written in m.
code, out, err = run_cli([grid_path, "-q", "--stage", "dual", "--scale", "0.001", "-o",
                          os.path.join(folder, "scaled.msh"), "-o",
                          os.path.join(folder, "scaled.vtu"), "-o",
                          os.path.join(folder, "scaled.xdmf")])
check(code == 0, "--scale 0.001 writes .msh, .vtu, .xdmf", out + err)
scaled = read_gmsh(os.path.join(folder, "scaled.msh"))[0]
unscaled = read_gmsh(os.path.join(folder, "grid-out.msh"))[0]
check(len(scaled) == len(unscaled) and all(
    abs(scaled[i][k] - 0.001 * unscaled[i][k]) < 1e-12 for i in scaled for k in range(3)),
    ".msh coordinates are 0.001 x the unscaled ones")
reader.SetFileName(os.path.join(folder, "scaled.vtu"))
reader.Update()
bounds = reader.GetOutput().GetBounds()
check(abs(bounds[1] - 0.002) < 1e-12 and abs(bounds[0]) < 1e-12,
      ".vtu x range is [0, 0.002] (%s)" % (bounds,))

# Labels outside 1..21474 cannot follow the tag rule: .vtu is written, .msh is refused.
image = vtkImageData()
image.SetDimensions(3, 3, 3)
zero = vtkIntArray()
zero.SetName("MaterialId")
for c in range(8):
    zero.InsertNextValue(0 if c % 2 else 1)
image.GetCellData().AddArray(zero)
zero_tets = vtkDataSetTriangleFilter()
zero_tets.SetInputData(image)
zero_tets.TetrahedraOnlyOn()
zero_writer = vtkXMLUnstructuredGridWriter()
zero_writer.SetInputConnection(zero_tets.GetOutputPort())
zero_writer.SetFileName(os.path.join(folder, "label0.vtu"))
zero_writer.Write()
code, out, err = run_cli([os.path.join(folder, "label0.vtu"), "--stage", "dual", "-q", "-o",
                          os.path.join(folder, "label0-out.vtu")])
check(code == 0 and os.path.isfile(os.path.join(folder, "label0-out.vtu")),
      "label 0: .vtu (no facet tags) is written", out + err)
code, out, err = run_cli([os.path.join(folder, "label0.vtu"), "--stage", "dual", "-q", "-o",
                          os.path.join(folder, "label0-out.msh")])
check(code == 2 and "label 0 of the input is outside 1..21474" in err and
      not os.path.exists(os.path.join(folder, "label0-out.msh")),
      "label 0: .msh refused before the conversion (exit 2)", out + err)
# The same for an image whose background is not 0 (label 0 becomes a material).
code, out, err = run_cli([vti, "-n", "200", "-q", "--background-label", "2", "-o",
                          os.path.join(folder, "bg2.xdmf")])
check(code == 2 and "label 0 of the input is outside" in err and "density:" not in out,
      "an image with material label 0: .xdmf refused before the meshing (exit 2)", out + err)

# Output errors are found before the meshing starts: exit 2, a message, no stage run.
os.makedirs(os.path.join(folder, "a-folder.vtu"))
os.makedirs(os.path.join(folder, "taken.h5"))
for args, needle, what in (
        (["-o", os.path.join(folder, "no", "such", "dir", "o.msh")], "does not exist",
         "an output in a missing folder"),
        (["-o", os.path.join(folder, "a-folder.vtu")], "it is a folder", "a folder as output"),
        (["-o", os.path.join(folder, "taken.xdmf")], "it is a folder",
         "an .xdmf whose .h5 cannot be written"),
        (["-o", "/proc/voxeltet.vtu"], "cannot write", "a read-only file system"),
        (["-o", os.path.join(folder, "o.stl")], "unknown output format", "an unknown extension"),
        (["-o", os.path.join(folder, "o.vtu"), "--surfaces", os.path.join(folder, "s.vtu")],
         "must end in .vtp", "--surfaces to a .vtu"),
        (["-o", os.path.join(folder, "o.vti"), "--stage", "clustering", "--surfaces",
          os.path.join(folder, "s.vtp")], "--surfaces needs a mesh", "--surfaces without a mesh"),
        (["-o", os.path.join(folder, "o.vti"), "--stage", "density", "--scale", "2"],
         "--scale applies to mesh outputs", "--scale for an image"),
        (["-o", os.path.join(folder, "o.vtu"), "--scale", "0"], "scale", "--scale 0"),
        (["-o", os.path.join(folder, "o.vtu"), "--scale", "-1"], "scale", "--scale -1")):
    code, out, err = run_cli([vti, "-n", "200", "-q"] + args)
    check(code == 2 and needle in err and "density:" not in out,
          "%s: exit 2 before the meshing, '%s'" % (what, needle), "%d\n%s%s" % (code, out, err))

# Same input and seed: the same file, whatever the thread count.
one_thread = os.path.join(folder, "one-thread.msh")
code, out2, err = run_cli([vti, "-n", "200", "-q", "--number-of-threads", "1", "-o",
                           one_thread])
check(code == 0, "the run with one thread succeeds", out2 + err)
check(open(one_thread).read() == open(base + ".msh").read(),
      "one thread and all threads write the same .msh")
code, out2, err = run_cli([vti, "-n", "200", "-q", "--number-of-threads", "1", "-o",
                           os.path.join(folder, "one-thread.xdmf"), "-o",
                           os.path.join(folder, "one-thread.exo")])
check(code == 0, "the run with one thread writes .xdmf and .exo", out2 + err)
for ext in (".h5", ".exo"):
    check(open(os.path.join(folder, "one-thread" + ext), "rb").read() ==
          open(base + ext, "rb").read(), "one thread and all threads write the same " + ext)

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
