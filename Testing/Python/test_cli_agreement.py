"""The CLI's image-agreement report (voxeltet::MeasureLabelAgreement, issue 11) equals the
independent numpy measure of Testing/Fuzz/voxeltet_measures.py on the same mesh and image: the
misclassified fraction within 0.2 % of the foreground (the two rasterisations may decide voxel
centres that lie exactly on a face differently), the median per-label volume error within 0.05 %
(both sum the same tet volumes), and the labels without a tet alike. Two synthetic volumes: two
nested materials and four touching blobs."""
import os
import re
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..",
                                "Fuzz"))
import voxeltet_measures as vm  # noqa: E402

from voxeltet_testing import check, finish, make_volume, run_cli, work_dir  # noqa: E402

AGREEMENT = re.compile(r"image agreement: ([0-9.]+) % of the (\d+) foreground voxels "
                       r"misclassified .*median \|volume error\| per label ([0-9.]+) %")
NO_TET = re.compile(r"labels of the image with no tet: (\d+)")

folder = work_dir("cli-agreement")
for name, size, n in (("two-materials", 32, 600), ("blobs", 32, 800)):
    volume = make_volume(name, size, os.path.join(folder, "%s.vti" % name))
    out = os.path.join(folder, "%s.vtu" % name)
    code, stdout, stderr = run_cli([volume, "-n", n, "-q", "-o", out])
    check(code == 0, "%s: voxeltet exit 0" % name, stdout + stderr)
    found = AGREEMENT.search(stdout)
    check(found is not None, "%s: the CLI prints the image agreement" % name, stdout)
    cli_mis, cli_fg, cli_median = float(found.group(1)), int(found.group(2)), float(found.group(3))
    image = vm.read_vti(volume)
    mesh, grid = vm.read_vtu(out)
    measured = vm.measure_mesh(image, mesh, grid, n_vertices=n)
    print("%s: CLI %.3f %% misclassified, median %.2f %%; numpy %.3f %%, %.2f %%" % (
        name, cli_mis, cli_median, 100 * measured["misclassification"],
        measured["median_volume_error"]))
    check(cli_fg == measured["foreground_voxels"], "%s: same foreground voxel count" % name)
    check(abs(cli_mis - 100 * measured["misclassification"]) <= 0.2,
          "%s: same misclassification" % name)
    check(abs(cli_median - measured["median_volume_error"]) <= 0.05,
          "%s: same median per-label volume error" % name)
    check(int(NO_TET.search(stdout).group(1)) == len(measured["labels_absent"]),
          "%s: same labels without a tet" % name)
finish(folder)
