"""Scanner coordinates: the CLI places the mesh where the image is in physical space. One
off-centre box of voxels (label 1) is written with a known voxel-to-world transform in each
format: NIfTI with an sform (rotation + anisotropic spacing + offset), an sform with a flipped
slice axis (qfac = -1) next to a different qform (the sform must win), a qform only;
MetaImage with TransformMatrix/Offset; NRRD with space directions/origin (raw and gzip); a
DICOM series with a rotated ImageOrientationPatient;
INRIMAGE-4 (.inr, .inr.gz, big-endian 16-bit). The expected placement is computed here from
the header's own formula (NIfTI: world = sform * (i, j, k, 1)), independently of VTK. Checked
for each mesh: valid, volume = voxel count x voxel volume, volume centroid = the world position
of the box's centre voxel, and the extent of the mesh along each image axis = the box's size
along it (between its voxel centres and its whole voxels) (which catches a wrong rotation, spacing or axis flip)."""
import os

import numpy as np

from voxeltet_geometry import (box_labels, mesh_moments, rotation, write_dicom_series,
                               write_inr, write_metaimage, write_nifti, write_nrrd)
from voxeltet_testing import check, finish, run_cli, work_dir

folder = work_dir("cli-coordinates")
dims = (20, 18, 16)
lo, hi = (2, 4, 2), (11, 12, 9)  # off-centre: a flipped or swapped axis moves the centroid
labels = box_labels(dims, lo, hi)
count = int(labels.sum())
centre = (np.array(lo) + np.array(hi)) / 2.0  # voxel index of the box's centre
size = np.array(hi) - np.array(lo) + 1  # voxels along each axis
N = 120


def check_placement(name, path, origin, direction, spacing, frame=None, extra=()):
    """direction: 3x3, column a = world direction of file axis a; spacing per axis."""
    direction = np.asarray(direction, dtype=float)
    spacing = np.asarray(spacing, dtype=float)
    out = os.path.join(folder, name + ".vtu")
    code, stdout, stderr = run_cli([path, "-n", N, "-q", "-o", out] + list(extra))
    check(code == 0 and "validity: valid" in stdout, "%s: meshed, valid (exit %d)" % (name, code),
          stdout + stderr)
    if frame:
        check("coordinates " + frame in stdout, "%s: the CLI names the %s frame" % (name, frame),
              stdout)
    volume, centroid, points = mesh_moments(out)
    # The mesh boundary runs through the boundary voxels (sites on the label boundary): its
    # volume lies between the box of voxel centres and the box of whole voxels.
    voxel = np.prod(spacing)
    low, high = np.prod(size - 1) * voxel, count * voxel
    check(0.97 * low <= volume <= 1.03 * high,
          "%s: mesh volume %.4g within [%.4g, %.4g] (the box's voxel centres, its voxels)"
          % (name, volume, low, high))
    # The centroid brought back to voxel indices by the expected transform: the box's centre
    # index, within a third of a voxel on each axis (the mesh is not exactly symmetric).
    index = (np.linalg.inv(direction) @ (centroid - np.asarray(origin, dtype=float))) / spacing
    check(np.abs(index - centre).max() <= 0.35,
          "%s: centroid %s is the box centre's world position %s (index %s, expected %s)"
          % (name, np.round(centroid, 3),
             np.round(np.asarray(origin) + direction @ (spacing * centre), 3),
             np.round(index, 3), centre))
    for a in range(3):
        along = points @ direction[:, a]
        width = along.max() - along.min()
        # The fitted surface (FitSurface, Documentation/Algorithm.md 5.1) may pass a little
        # beyond the voxel faces at the box's edges, and the chord compensation (up to half a
        # voxel) moves the vertices there further out (measured up to 0.42 voxel on each side).
        # The volume balance (5.2) then gives the box its voxels' volume, which the fit's
        # rounded edges lack: it moves each face out by at most the finest spacing.
        balance = 2 * spacing.min()
        check((size[a] - 1.3) * spacing[a] <= width <= (size[a] + 1.0) * spacing[a] + balance,
              "%s: extent %.3f along image axis %d is %d voxels x %g (less up to one voxel, more"
              " up to one and the balance's two finest spacings)"
              % (name, width, a, size[a], spacing[a]))


R = rotation(20.0, -10.0, 30.0)
spacing = np.array([0.8, 1.3, 2.1])
offset = np.array([-40.5, 12.25, 7.0])

# 1. NIfTI, sform only (sform_code 2: aligned to another scan), qform_code 0.
sform = np.hstack([R * spacing, offset[:, None]])
path = os.path.join(folder, "sform.nii")
write_nifti(path, labels, spacing, sform=sform, sform_code=2)
check_placement("nifti-sform", path, offset, R, spacing, "RAS")

# 2. NIfTI .nii.gz, sform with a reflected slice axis (qfac = -1, as many scanners write) and a
#    qform 100 mm away: the sform must be the one used (sform_code > 0).
flip = R @ np.diag([1.0, 1.0, -1.0])
sform2 = np.hstack([flip * spacing, offset[:, None]])
path = os.path.join(folder, "sform-flipped.nii.gz")
write_nifti(path, labels, spacing, sform=sform2, qform=(R, offset + 100.0), qfac=-1.0)
check_placement("nifti-sform-flipped", path, offset, flip, spacing, "RAS")

# 3. NIfTI, qform only, left-handed (qfac = -1): world = R diag(dx, dy, -dz) ijk + q.
R3 = rotation(-15.0, 25.0, 5.0)
q = np.array([3.0, -8.5, 60.0])
path = os.path.join(folder, "qform.nii")
write_nifti(path, labels, spacing, qform=(R3, q), qfac=-1.0)
check_placement("nifti-qform", path, q, R3 @ np.diag([1.0, 1.0, -1.0]), spacing, "RAS")

# A NIfTI with scl_inter: stored 12 in the box, 10 around it, scl_inter -10 (values 2 and 0):
# the domain value >= 1 is the box only if the scaling is applied.
path = os.path.join(folder, "scaled.nii.gz")
write_nifti(path, labels * 2 + 10, spacing, sform=sform, inter=-10.0)
check_placement("nifti-scl-inter", path, offset, R, spacing, "RAS",
                extra=["--use-iso-value", "on", "--iso-value", "1"])

# 4. MetaImage: TransformMatrix lists the direction of each image axis, then Offset.
path = os.path.join(folder, "rotated.mha")
write_metaimage(path, labels, spacing, offset, [R[:, a] for a in range(3)])
check_placement("metaimage", path, offset, R, spacing, "LPS")

# 5. NRRD: space directions are the world steps of the axes (raw, then gzip).
for gz in (False, True):
    name = "nrrd-gzip" if gz else "nrrd"
    path = os.path.join(folder, name + ".nrrd")
    write_nrrd(path, labels, [R[:, a] * spacing[a] for a in range(3)], offset, gzipped=gz)
    check_placement(name, path, offset, R, spacing, "LPS")

# 6. A DICOM series: ImagePositionPatient / ImageOrientationPatient / PixelSpacing (row, column)
#    of each slice, the file names in the reverse of the slice order.
path = os.path.join(folder, "dicom")
write_dicom_series(path, labels, spacing, offset, R[:, 0], R[:, 1], reverse_files=True)
check_placement("dicom", path, offset, R, spacing, "LPS")
# A CT-like series: stored value = HU + 1024, RescaleIntercept -1024; the domain HU >= 0.5 is
# the box only if the rescale is applied (the stored background, 1024, is above 0.5).
path = os.path.join(folder, "dicom-ct")
write_dicom_series(path, labels, spacing, offset, R[:, 0], R[:, 1], intercept=-1024)
check_placement("dicom-rescaled", path, offset, R, spacing, "LPS",
                extra=["--use-iso-value", "on", "--iso-value", "0.5"])

# 7. INRIMAGE-4: spacing only (no orientation in the format); .inr.gz; big-endian 16 bits.
inr_spacing = np.array([0.7, 0.9, 1.6])
for name, cpu, dtype in (("inr", "decm", np.uint8), ("inr.gz", "decm", np.uint8),
                         ("sun.inr", "sun", np.uint16)):
    path = os.path.join(folder, "box." + name)
    write_inr(path, box_labels(dims, lo, hi, label=1, dtype=dtype), inr_spacing, cpu=cpu)
    check_placement("inrimage-" + name, path, np.zeros(3), np.eye(3), inr_spacing)
# A grey-value INRIMAGE (float, as CGAL's skull_2.9.inr) meshed at an iso-value.
grey = box_labels(dims, lo, hi, label=5, dtype=np.float32)
path = os.path.join(folder, "grey.inr")
write_inr(path, grey, inr_spacing)
check_placement("inrimage-float", path, np.zeros(3), np.eye(3), inr_spacing,
                extra=["--use-iso-value", "on", "--iso-value", "2.5"])

# The reader class itself (the one the plugin registers for .nii / .nii.gz): its geometry, the
# transform it chose, and an error with an empty output for a missing file.
import voxeltet  # noqa: E402
from vtkmodules.vtkCommonCore import vtkCommand  # noqa: E402


def read_nifti(name):
    reader = voxeltet.vtkNIfTILabelReader()
    errors = []
    reader.AddObserver(vtkCommand.ErrorEvent, lambda o, e: errors.append(e))
    reader.SetFileName(os.path.join(folder, name))
    reader.Update()
    out = reader.GetOutput()
    m = out.GetDirectionMatrix()
    return (reader.GetLastTransform(), np.array(out.GetOrigin()), np.array(out.GetSpacing()),
            np.array([[m.GetElement(r, c) for c in range(3)] for r in range(3)]),
            out.GetNumberOfPoints(), errors)


how, o, sp, d, n, errors = read_nifti("sform.nii")
check(how == "sform" and np.allclose(o, offset, atol=1e-4) and np.allclose(sp, spacing, atol=1e-5)
      and np.allclose(d, R, atol=1e-5) and n == labels.size and not errors,
      "vtkNIfTILabelReader: %s, origin %s, spacing %s, direction = the sform's rotation"
      % (how, np.round(o, 4), np.round(sp, 4)))
how, o, sp, d, n, errors = read_nifti("qform.nii")
# qfac = -1: vtkNIFTIImageReader stores the slices in reverse order, so the VTK image's first
# slice is the file's last one: direction R (right-handed), origin at the file's last slice.
last = q + R3 @ np.diag([1.0, 1.0, -1.0]) @ (spacing * [0, 0, dims[2] - 1])
check(how == "qform" and np.allclose(d, R3, atol=1e-5) and np.allclose(o, last, atol=1e-4),
      "vtkNIfTILabelReader: qform with qfac = -1: direction R, origin at the last file slice")
write_nifti(os.path.join(folder, "pixdim.nii"), labels, spacing)
how, o, sp, d, n, errors = read_nifti("pixdim.nii")
check(how == "pixdim" and np.allclose(o, 0) and np.allclose(d, np.eye(3)) and
      np.allclose(sp, spacing, atol=1e-6), "vtkNIfTILabelReader: no transform: pixdim only")
how, o, sp, d, n, errors = read_nifti("missing.nii")
check(how == "" and n == 0 and len(errors) >= 1,
      "vtkNIfTILabelReader: a missing file is an error with an empty output")
finish(folder)
