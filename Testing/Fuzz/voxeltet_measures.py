"""Image-to-mesh measures of a VoxelTet (or any) tet mesh against the label image it was made
from, computed with numpy, scipy.ndimage and vtkmodules only (no VoxelTet code), so that the
real-data suite (Testing/RealData) and the fuzz harness (Testing/Fuzz/voxeltet_fuzz.py) measure
every mesher the same way.

Conventions: a label image is a numpy array indexed [k, j, i] (x fastest, as VTK stores point
data); voxel (i, j, k) is the point origin + (i, j, k) * spacing (the voxel centre); the
background label is 0 unless told otherwise; a mesh is a .vtu of tetrahedra with the cell array
MaterialId holding label values.

Measures (measure_mesh):
- misclassification: the fraction of foreground voxel centres that lie in a tet of another
  label, or in no tet (every tet rasterised in numpy: barycentric coordinates of the voxel
  centres of its bounding box);
- background_in_mesh: background voxel centres inside a tet, over the foreground voxel count;
- vertex_stray: the largest distance of a vertex from the foreground (voxels, vertex_stray);
- per label: voxel volume, mesh volume (sum of |det|/6 per MaterialId), volume error in %, the
  share of its voxel centres that lie in a tet of its own label, its largest 6-connected
  component;
- per component (6-connected, of every label): the share of its voxel centres in a tet of its
  label ("present" when at least component_presence of them are);
- quality: Q1 (min dihedral, degrees), counts below 6 / 12 / 18 degrees, Q4 (mean ratio
  12 (3V)^(2/3) / sum l^2), as voxeltet::SummarizeQuality defines them;
- conformity: tets of volume <= 0, faces shared by more than two tets (a cheap check beside the
  CLI's CheckTetMesh, which also looks for overlaps).
"""

import math

import numpy as np
from scipy import ndimage
from vtkmodules.util import numpy_support
from vtkmodules.vtkCommonDataModel import vtkImageData
from vtkmodules.vtkIOXML import (vtkXMLImageDataReader, vtkXMLImageDataWriter,
                                 vtkXMLUnstructuredGridReader)

VTK_TETRA = 10


class Image:
    """A label (or grey) image: values[k, j, i], spacing, origin (of voxel (0, 0, 0))."""

    def __init__(self, values, spacing=(1.0, 1.0, 1.0), origin=(0.0, 0.0, 0.0)):
        self.values = np.ascontiguousarray(values)
        self.spacing = tuple(float(s) for s in spacing)
        self.origin = tuple(float(o) for o in origin)

    @property
    def dims(self):
        """(nx, ny, nz)."""
        return tuple(int(d) for d in self.values.shape[::-1])

    @property
    def voxel_volume(self):
        return self.spacing[0] * self.spacing[1] * self.spacing[2]


def write_vti(path, image, name="Labels"):
    data = vtkImageData()
    data.SetDimensions(*image.dims)
    data.SetSpacing(*image.spacing)
    data.SetOrigin(*image.origin)
    array = numpy_support.numpy_to_vtk(image.values.ravel(order="C"), deep=True)
    array.SetName(name)
    data.GetPointData().SetScalars(array)
    writer = vtkXMLImageDataWriter()
    writer.SetFileName(str(path))
    writer.SetInputData(data)
    writer.SetDataModeToBinary()
    writer.SetCompressorTypeToZLib()
    if writer.Write() != 1:
        raise IOError("cannot write " + str(path))


def read_vti(path):
    reader = vtkXMLImageDataReader()
    reader.SetFileName(str(path))
    reader.Update()
    data = reader.GetOutput()
    array = data.GetPointData().GetScalars()
    if array is None:
        array = data.GetPointData().GetArray(0)
    nx, ny, nz = data.GetDimensions()
    values = numpy_support.vtk_to_numpy(array).reshape(nz, ny, nx)
    return Image(values.copy(), data.GetSpacing(), data.GetOrigin())


def read_inr(path):
    """An INRIMAGE-4 file (.inr or .inr.gz): 256-byte text header (XDIM, YDIM, ZDIM, VDIM=1,
    TYPE, PIXSIZE, VX, VY, VZ, CPU), then the raw voxels, x fastest."""
    import gzip
    opener = gzip.open if str(path).endswith(".gz") else open
    with opener(path, "rb") as f:
        raw = f.read()
    end = raw.index(b"##}\n") + 4
    header = raw[:end].decode("ascii", "replace")
    fields = dict(line.split("=", 1) for line in header.splitlines() if "=" in line)
    nx, ny, nz = (int(fields[k]) for k in ("XDIM", "YDIM", "ZDIM"))
    if int(fields.get("VDIM", "1")) != 1:
        raise ValueError("only scalar .inr images are read")
    bits = int(fields["PIXSIZE"].split()[0])
    kind = fields["TYPE"].strip()
    big = fields.get("CPU", "decm").strip() in ("sun", "sgi")
    if kind == "float":
        dtype = np.dtype("f%d" % (bits // 8))
    elif kind == "unsigned fixed":
        dtype = np.dtype("u%d" % (bits // 8))
    elif kind == "signed fixed":
        dtype = np.dtype("i%d" % (bits // 8))
    else:
        raise ValueError("unknown .inr TYPE " + kind)
    dtype = dtype.newbyteorder(">" if big else "<")
    count = nx * ny * nz
    values = np.frombuffer(raw, dtype=dtype, count=count, offset=end)
    values = values.astype(dtype.newbyteorder("=")).reshape(nz, ny, nx)
    spacing = tuple(float(fields[k]) for k in ("VX", "VY", "VZ"))
    return Image(values, spacing)


def read_nifti(path):
    """The voxels and spacing of a NIfTI file (vtkNIFTIImageReader); the origin is 0: the tests
    hand the CLI the .vti they write, so the frame of the mesh is that of the .vti."""
    from vtkmodules.vtkIOImage import vtkNIFTIImageReader
    reader = vtkNIFTIImageReader()
    reader.SetFileName(str(path))
    reader.Update()
    data = reader.GetOutput()
    nx, ny, nz = data.GetDimensions()
    values = numpy_support.vtk_to_numpy(data.GetPointData().GetScalars()).reshape(nz, ny, nx)
    return Image(values.copy(), data.GetSpacing())


def crop_to_foreground(image, background=0, margin=2):
    fg = np.argwhere(image.values != background)
    lo = np.maximum(fg.min(axis=0) - margin, 0)
    hi = np.minimum(fg.max(axis=0) + margin + 1, image.values.shape)
    values = image.values[lo[0]:hi[0], lo[1]:hi[1], lo[2]:hi[2]]
    origin = tuple(image.origin[a] + lo[2 - a] * image.spacing[a] for a in range(3))
    return Image(values.copy(), image.spacing, origin)


def subsample(image, factors):
    """Every f-th voxel along each axis (nearest-neighbour downsampling of a label image);
    factors = (fx, fy, fz)."""
    fx, fy, fz = factors
    values = image.values[::fz, ::fy, ::fx]
    spacing = (image.spacing[0] * fx, image.spacing[1] * fy, image.spacing[2] * fz)
    return Image(values.copy(), spacing, image.origin)


class Mesh:
    def __init__(self, points, tets, material):
        self.points = points
        self.tets = tets
        self.material = material


def read_vtu(path):
    reader = vtkXMLUnstructuredGridReader()
    reader.SetFileName(str(path))
    reader.Update()
    grid = reader.GetOutput()
    return mesh_from_grid(grid), grid


def mesh_from_grid(grid):
    points = numpy_support.vtk_to_numpy(grid.GetPoints().GetData()).astype(np.float64) \
        if grid.GetNumberOfPoints() else np.zeros((0, 3))
    n = grid.GetNumberOfCells()
    if n == 0:
        return Mesh(points, np.zeros((0, 4), np.int64), np.zeros(0, np.int64))
    types = numpy_support.vtk_to_numpy(grid.GetCellTypesArray())
    if not np.all(types == VTK_TETRA):
        raise ValueError("the mesh has cells that are not tetrahedra")
    conn = numpy_support.vtk_to_numpy(grid.GetCells().GetConnectivityArray())
    tets = conn.reshape(n, 4).astype(np.int64)
    array = grid.GetCellData().GetArray("MaterialId")
    material = numpy_support.vtk_to_numpy(array).astype(np.int64) if array is not None \
        else np.ones(n, np.int64)
    return Mesh(points, tets, material)


def signed_volumes(mesh):
    p = mesh.points[mesh.tets]
    a, b, c = p[:, 1] - p[:, 0], p[:, 2] - p[:, 0], p[:, 3] - p[:, 0]
    return np.einsum("ij,ij->i", a, np.cross(b, c)) / 6.0


def dihedral_angles(mesh):
    """(m, 6) dihedral angles in degrees, from the outward face normals."""
    p = mesh.points[mesh.tets]
    # face k is opposite vertex k
    faces = [(1, 2, 3), (0, 3, 2), (0, 1, 3), (0, 2, 1)]
    normals = []
    vol = signed_volumes(mesh)
    orient = np.where(vol >= 0, 1.0, -1.0)[:, None]
    for (a, b, c) in faces:
        n = np.cross(p[:, b] - p[:, a], p[:, c] - p[:, a]) * orient
        length = np.linalg.norm(n, axis=1)[:, None]
        normals.append(n / np.where(length > 0, length, 1.0))
    angles = []
    for i in range(4):
        for j in range(i + 1, 4):
            cosine = -np.einsum("ij,ij->i", normals[i], normals[j])
            angles.append(np.degrees(np.arccos(np.clip(cosine, -1.0, 1.0))))
    angles = np.stack(angles, axis=1)
    angles[vol <= 0] = 0.0
    return angles


def mean_ratio(mesh):
    p = mesh.points[mesh.tets]
    vol = signed_volumes(mesh)
    sum_l2 = np.zeros(len(vol))
    for i in range(4):
        for j in range(i + 1, 4):
            sum_l2 += np.sum((p[:, i] - p[:, j]) ** 2, axis=1)
    q = 12.0 * np.cbrt((3.0 * np.maximum(vol, 0.0)) ** 2) / np.where(sum_l2 > 0, sum_l2, 1.0)
    q[vol <= 0] = 0.0
    return q


def conformity(mesh):
    """(tets of volume <= 0, faces shared by more than two tets)."""
    if len(mesh.tets) == 0:
        return 0, 0
    vol = signed_volumes(mesh)
    faces = np.concatenate([mesh.tets[:, [1, 2, 3]], mesh.tets[:, [0, 2, 3]],
                            mesh.tets[:, [0, 1, 3]], mesh.tets[:, [0, 1, 2]]])
    faces = np.sort(faces, axis=1)
    _, counts = np.unique(faces, axis=0, return_counts=True)
    return int(np.count_nonzero(vol <= 0)), int(np.count_nonzero(counts > 2))


NO_TET = np.iinfo(np.int64).min


def probe_labels(image, mesh, chunk=2000000, eps=1e-9):
    """The MaterialId of the tet containing each voxel centre of the image, NO_TET outside the
    mesh; same shape as image.values. Rasterises every tet in index space: the voxel centres
    of its bounding box, kept when their barycentric coordinates are all >= -eps (a centre on
    a face shared by two tets gets one of them)."""
    out = np.full(image.values.shape, NO_TET, np.int64)
    if len(mesh.tets) == 0:
        return out
    dims = np.array(image.dims)
    q = (mesh.points - np.array(image.origin)) / np.array(image.spacing)
    tq = q[mesh.tets]  # (m, 4, 3) in voxel index units (x, y, z)
    edges = tq[:, 1:] - tq[:, :1]
    det = np.linalg.det(edges)
    keep = np.abs(det) > 1e-12
    lo = np.clip(np.ceil(tq.min(axis=1) - eps), 0, dims - 1).astype(np.int64)
    hi = np.clip(np.floor(tq.max(axis=1) + eps), 0, dims - 1).astype(np.int64)
    ext = hi - lo + 1
    inside_image = np.all(tq.max(axis=1) >= -eps, axis=1) & np.all(tq.min(axis=1) <= dims - 1 + eps,
                                                                   axis=1)
    keep &= inside_image & np.all(ext > 0, axis=1)
    ids = np.nonzero(keep)[0]
    if len(ids) == 0:
        return out
    inv = np.zeros((len(mesh.tets), 3, 3))
    inv[ids] = np.linalg.inv(edges[ids])
    count = np.prod(ext[ids], axis=1)
    flat = out.reshape(-1)
    nx, ny = int(dims[0]), int(dims[1])
    begin = 0
    while begin < len(ids):
        # a chunk of tets with at most `chunk` candidate centres (at least one tet)
        total = np.cumsum(count[begin:])
        stop = begin + max(1, int(np.searchsorted(total, chunk, side="right")))
        t = ids[begin:stop]
        c = count[begin:stop]
        tid = np.repeat(t, c)
        offsets = np.repeat(np.cumsum(c) - c, c)
        local = np.arange(int(c.sum()), dtype=np.int64) - offsets
        e = ext[tid]
        l0 = lo[tid]
        i = l0[:, 0] + local % e[:, 0]
        j = l0[:, 1] + (local // e[:, 0]) % e[:, 1]
        k = l0[:, 2] + local // (e[:, 0] * e[:, 1])
        d = np.stack([i, j, k], axis=1) - tq[tid, 0]
        bary = np.einsum("ni,nij->nj", d, inv[tid])
        inside = np.all(bary >= -eps, axis=1) & (bary.sum(axis=1) <= 1.0 + eps)
        flat[(k * ny + j)[inside] * nx + i[inside]] = mesh.material[tid[inside]]
        begin = stop
    return out


def label_statistics(labels, correct, background=0):
    """Per label (6-connected components, in the label's bounding box): voxel count, voxels
    whose centre is in a tet of the label, and every component as (voxels, covered voxels)."""
    structure = ndimage.generate_binary_structure(3, 1)
    values = np.unique(labels)
    values = values[values != background]
    # bounding boxes of every label at once: labels -> 1..len(values)
    index = np.searchsorted(values, labels)
    index = np.where(labels == background, 0, index + 1)
    boxes = ndimage.find_objects(index.astype(np.int32))
    stats = {}
    for k, value in enumerate(values):
        box = boxes[k]
        mask = labels[box] == value
        covered = correct[box] & mask
        cmap, count = ndimage.label(mask, structure=structure)
        sizes = np.bincount(cmap.ravel(), minlength=count + 1)[1:]
        hits = np.bincount(cmap[covered], minlength=count + 1)[1:]
        thick = np.bincount(cmap[thick_voxels(mask)], minlength=count + 1)[1:]
        stats[int(value)] = {"voxels": int(sizes.sum()), "covered_voxels": int(hits.sum()),
                             "components": list(zip(sizes.tolist(), hits.tolist())),
                             "thick": thick.tolist()}
    return stats


def resolvable_components(image, n_vertices, background=0, resolvable_clusters=8.0):
    """The (label, voxels) of the 6-connected components whose part three voxels thick in every
    direction has at least resolvable_clusters * foreground / N voxels: what a mesh of N
    vertices must show (measure_mesh's "resolvable")."""
    labels = image.values.astype(np.int64)
    fg = int(np.count_nonzero(labels != background))
    threshold = resolvable_clusters * fg / float(max(1, n_vertices))
    structure = ndimage.generate_binary_structure(3, 1)
    found = []
    for value in np.unique(labels):
        if value == background:
            continue
        mask = labels == value
        cmap, count = ndimage.label(mask, structure=structure)
        sizes = np.bincount(cmap.ravel(), minlength=count + 1)[1:]
        thick = np.bincount(cmap[thick_voxels(mask)], minlength=count + 1)[1:]
        found += [(int(value), int(size)) for size, t in zip(sizes, thick) if t >= threshold]
    return found


def thick_voxels(mask):
    """The voxels of mask whose six face neighbours are all in mask (a 6-erosion): the part of
    a region at least three voxels thick in every direction. A 1- or 2-voxel sheet or tube has
    none: clusters span its thickness, so their boundary-constrained sites (and centroids) all
    lie on its mid-surface or axis and no tet of the dual can hold its voxel centres (README,
    "Parts thinner than the clustering can resolve")."""
    return ndimage.binary_erosion(mask, structure=ndimage.generate_binary_structure(3, 1),
                                  border_value=0)


def vertex_stray(image, mesh, fg_mask):
    """The largest distance of a mesh vertex from the foreground voxel centre nearest to its own
    voxel (clamped to the image), in units of the largest spacing: an upper bound, within about
    a voxel, of its distance to the foreground. A vertex on the voxel faces of the boundary is
    about half a voxel away; the optimizer's fit and relocations move it by at most a few."""
    if len(mesh.points) == 0 or not fg_mask.any():
        return 0.0
    spacing = np.array(image.spacing, dtype=float)
    _, nearest = ndimage.distance_transform_edt(~fg_mask, sampling=spacing[::-1],
                                                return_indices=True)
    q = (mesh.points - np.array(image.origin)) / spacing  # (x, y, z) index units
    dims = np.array(image.dims)
    idx = np.clip(np.rint(q), 0, dims - 1).astype(np.int64)
    k, j, i = (nearest[a][idx[:, 2], idx[:, 1], idx[:, 0]] for a in range(3))
    centre = np.stack([i, j, k], axis=1) * spacing + np.array(image.origin)
    return float(np.linalg.norm(mesh.points - centre, axis=1).max() / spacing.max())


def measure_mesh(image, mesh, grid, n_vertices=None, background=0, presence=0.5,
                 resolvable_clusters=8.0):
    """Every measure of the module docstring, as a dict. n_vertices: the vertex budget N the
    mesh was made with (for the "resolvable" threshold: components with at least
    resolvable_clusters * foreground / N voxels in their part at least three voxels thick in
    every direction, thick_voxels); default: the mesh's vertex count."""
    labels = image.values.astype(np.int64)
    fg_mask = labels != background
    fg = int(np.count_nonzero(fg_mask))
    vv = image.voxel_volume
    n = n_vertices if n_vertices else max(1, len(mesh.points))
    resolvable = resolvable_clusters * fg / float(n)

    probed = probe_labels(image, mesh)
    correct = probed == labels
    misclassified = int(np.count_nonzero(fg_mask & ~correct))
    background_in = int(np.count_nonzero(~fg_mask & (probed != NO_TET)))

    vol = signed_volumes(mesh) if len(mesh.tets) else np.zeros(0)
    mesh_labels = set(np.unique(mesh.material).tolist())
    volume_by_label = {}
    if len(vol):
        materials, inverse = np.unique(mesh.material, return_inverse=True)
        sums = np.bincount(inverse, weights=np.abs(vol))
        volume_by_label = dict(zip(materials.tolist(), sums.tolist()))
    stats = label_statistics(labels, correct, background)
    per_label = {}
    per_component = []
    for value, st in stats.items():
        voxels = st["voxels"]
        mesh_volume = float(volume_by_label.get(value, 0.0))
        per_label[value] = {
            "voxels": voxels,
            "voxel_volume": voxels * vv,
            "mesh_volume": mesh_volume,
            "error_percent": 100.0 * (mesh_volume - voxels * vv) / (voxels * vv),
            "covered": float(st["covered_voxels"]) / voxels,
            "largest_component": max(size for size, _ in st["components"]),
            "largest_thick_part": max(st["thick"]) if st["thick"] else 0,
            "in_mesh": value in mesh_labels,
        }
        for (size, hits), thick in zip(st["components"], st["thick"]):
            if thick >= resolvable:
                share = float(hits) / size
                per_component.append({"label": value, "voxels": size, "covered": share,
                                      "present": share >= presence})
    errors = [abs(v["error_percent"]) for v in per_label.values()]
    resolvable_labels = [k for k, v in per_label.items() if v["largest_thick_part"] >= resolvable]
    missing = [k for k in resolvable_labels if not per_label[k]["in_mesh"]]
    overgrown = [k for k in resolvable_labels
                 if per_label[k]["mesh_volume"] > 2.0 * per_label[k]["voxel_volume"]]
    total_mesh = float(np.sum(np.abs(vol)))
    angles = dihedral_angles(mesh).min(axis=1) if len(mesh.tets) else np.zeros(0)
    q4 = mean_ratio(mesh) if len(mesh.tets) else np.zeros(0)
    flat, over_shared = conformity(mesh)
    return {
        "vertices": int(len(mesh.points)),
        "tets": int(len(mesh.tets)),
        "foreground_voxels": fg,
        "labels": len(per_label),
        "misclassification": misclassified / float(max(fg, 1)),
        "background_in_mesh": background_in / float(max(fg, 1)),
        "mesh_over_foreground": total_mesh / (fg * vv) if fg else math.inf,
        "vertex_stray": vertex_stray(image, mesh, fg_mask),
        "median_volume_error": float(np.median(errors)) if errors else 0.0,
        "labels_1000_off_10": sorted(k for k, v in per_label.items()
                                     if v["voxels"] > 1000 and abs(v["error_percent"]) > 10.0),
        "labels_absent": sorted(k for k, v in per_label.items() if not v["in_mesh"]),
        "resolvable_voxels": resolvable,
        "missing_resolvable": sorted(missing),
        "overgrown_resolvable": sorted(overgrown),
        "components_checked": len(per_component),
        "components_missing": [(c["label"], c["voxels"], round(c["covered"], 3))
                               for c in per_component if not c["present"]],
        "q1_min": float(angles.min()) if len(angles) else 0.0,
        "below6": int(np.count_nonzero(angles < 6.0)),
        "below12": int(np.count_nonzero(angles < 12.0)),
        "below18": int(np.count_nonzero(angles < 18.0)),
        "q4_mean": float(q4.mean()) if len(q4) else 0.0,
        "flat_tets": flat,
        "over_shared_faces": over_shared,
        "per_label": per_label,
    }


def summary_line(m):
    return ("vertices %d, tets %d, misclassification %.2f %%, background in mesh %.2f %%, "
            "mesh/foreground %.3f, median |volume error| %.2f %%, labels >1000 voxels off >10 %%: "
            "%d, absent labels %s, missing resolvable %s, overgrown resolvable %s, components "
            "missing %d of %d, Q1 min %.2f deg, below 6/12/18: %d/%d/%d, mean Q4 %.3f" % (
                m["vertices"], m["tets"], 100 * m["misclassification"],
                100 * m["background_in_mesh"], m["mesh_over_foreground"],
                m["median_volume_error"], len(m["labels_1000_off_10"]), m["labels_absent"],
                m["missing_resolvable"], m["overgrown_resolvable"], len(m["components_missing"]),
                m["components_checked"], m["q1_min"], m["below6"], m["below12"], m["below18"],
                m["q4_mean"]))
