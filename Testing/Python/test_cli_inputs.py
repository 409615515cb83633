"""voxeltet reads every input format: a synthetic .vti is written here as .mha, .mhd, .nrrd,
.nii, .nii.gz and a DICOM series folder, each is meshed, and the mesh must match the .vti
run's: valid, the same materials and the same per-material volumes."""
import os
import re

from voxeltet_testing import check, finish, make_volume, run_cli, work_dir
from voxeltet_formats import (read_vti, write_dicom_series, write_metaimage,
                              write_nifti, write_nrrd)

folder = work_dir("cli-inputs")
vti = make_volume("two-materials", 20, os.path.join(folder, "volume.vti"))
image = read_vti(vti)
N = 150

inputs = {"vti": vti}
for ext in ("mha", "mhd"):
    inputs[ext] = os.path.join(folder, "volume." + ext)
    write_metaimage(image, inputs[ext])
inputs["nrrd"] = os.path.join(folder, "volume.nrrd")
write_nrrd(image, inputs["nrrd"])
for ext in ("nii", "nii.gz"):
    inputs[ext] = os.path.join(folder, "volume." + ext)
    write_nifti(image, inputs[ext])
inputs["dicom"] = os.path.join(folder, "dicom")
write_dicom_series(image, inputs["dicom"])


def material_volumes(stdout):
    """{label: volume} from the CLI's material table."""
    return {int(m.group(1)): float(m.group(3)) for m in
            re.finditer(r"label\s+(-?\d+):\s+(\d+) tets, volume (\S+)", stdout)}


reference = None
for name, path in inputs.items():
    out = os.path.join(folder, "out-%s.vtu" % name.replace(".", "-"))
    code, stdout, stderr = run_cli([path, "-n", N, "-q", "-o", out])
    check(code == 0, "voxeltet reads the %s input (exit %d)" % (name, code), stdout + stderr)
    check(os.path.isfile(out), "%s: wrote %s" % (name, out))
    volumes = material_volumes(stdout)
    check(sorted(volumes) == [1, 2], "%s: materials 1 and 2 (%s)" % (name, volumes))
    check("validity: valid" in stdout, "%s: the mesh is valid" % name)
    reference = reference or volumes
    for label, v in volumes.items():
        check(abs(v - reference[label]) <= 0.02 * reference[label],
              "%s: material %d volume %g matches the .vti run's %g"
              % (name, label, v, reference[label]))

# A grey-value image (float, as from a CT scan) with an iso-value: one material, the union.
from vtkmodules.vtkImagingCore import vtkImageShiftScale  # noqa: E402
grey = vtkImageShiftScale()
grey.SetInputData(image)
grey.SetScale(100.0)
grey.SetOutputScalarTypeToFloat()
grey.Update()
grey_path = os.path.join(folder, "grey.nii.gz")
write_nifti(grey.GetOutput(), grey_path)
out = os.path.join(folder, "grey.vtu")
code, stdout, stderr = run_cli([grey_path, "-n", N, "-q", "--use-iso-value", "on",
                                "--iso-value", "50", "-o", out])
check(code == 0, "voxeltet meshes a float NIfTI with --use-iso-value", stdout + stderr)
volumes = material_volumes(stdout)
check("validity: valid" in stdout, "the grey-value mesh is valid", stdout)


def iso_volume(image, iso, samples=6):
    """Volume inside the trilinear iso-surface {g >= iso} of the point scalars (the surface fit's
    target, Algorithm.md section 5.1; beyond the image g = min(minimum, 2 iso - maximum)), by
    samples^3 points per voxel."""
    import numpy as np
    from scipy.ndimage import map_coordinates
    from vtkmodules.util import numpy_support
    nx, ny, nz = image.GetDimensions()
    g = numpy_support.vtk_to_numpy(image.GetPointData().GetScalars()).reshape(nz, ny, nx)
    beyond = min(float(g.min()), 2 * iso - float(g.max()))
    step = 1.0 / samples
    grid = np.mgrid[-1 + step / 2:nz:step, -1 + step / 2:ny:step, -1 + step / 2:nx:step]
    inside = map_coordinates(g.astype(float), grid, order=1, mode="constant", cval=beyond) >= iso
    sx, sy, sz = image.GetSpacing()
    return float(inside.sum()) * sx * sy * sz / samples ** 3


# The mesh of the grey values' iso-surface, which lies outside the voxels of label 2 (200 against
# 0, the iso-value 50 a quarter of the way): measured 4.11e6 against 4.50e6 (-8.7 %; the label
# run's union, inscribed in the voxels, is 3.30e6).
target = iso_volume(grey.GetOutput(), 50.0)
check(sorted(volumes) == [1] and abs(volumes[1] - target) <= 0.15 * target,
      "one material whose volume %s is within 15 %% of the iso-surface's %g" % (volumes, target))
finish(folder)
