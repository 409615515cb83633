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
total = sum(reference.values())
check("validity: valid" in stdout, "the grey-value mesh is valid", stdout)
# A loose band: this run has no boundary enhancement (the optimizer takes integer labels
# only), so its surface is not the labeled run's (measured 9 % larger, 2026-12-14).
check(sorted(volumes) == [1] and abs(volumes[1] - total) <= 0.15 * total,
      "one material whose volume %s is within 15 %% of the union's %g" % (volumes, total))
finish(folder)
