"""voxeltet's help, exit codes and messages: --help lists every filter parameter with the
filter's own default; bad command lines exit 2, unreadable inputs 3, failed meshing 1,
unwritable outputs 2 (checked before the meshing); -n above the voxel count is clamped with a
warning. Bad input files (issue 11), written broken here: every one exits 3 with a one-line
message that says what is wrong, before anything is meshed (never a crash, a hang or a silent
wrong result)."""
import gzip
import os
import re
import zlib

import numpy as np

import voxeltet
from voxeltet_formats import read_vti, write_dicom_series, write_metaimage, write_nifti, \
    write_nrrd
from voxeltet_geometry import box_labels, file_bytes, write_inr
from voxeltet_geometry import write_nifti as write_raw_nifti
from voxeltet_testing import check, finish, stage_classes, make_volume, run_cli, \
    work_dir

folder = work_dir("cli-errors")
vti = make_volume("two-materials", 16, os.path.join(folder, "volume.vti"))
good_out = os.path.join(folder, "out.vtu")

# --help: every option bound to a filter shows that filter's current default.
code, out, err = run_cli(["--help"])
check(code == 0 and "usage: voxeltet INPUT -n VERTICES -o OUTPUT" in out, "--help exits 0")
groups = re.split(r"\n(?=\S[^\n]*:\n)", out)
checked = 0
for cls in stage_classes():
    group = next((g for g in groups if "(%s)" % cls in g.split("\n")[0]), None)
    check(group is not None, "--help has a section for %s" % cls)
    obj = getattr(voxeltet, cls)()
    for m in re.finditer(r"--([a-z0-9-]+) \S+ .*\[([^\]]*)\]", group):
        camel = "".join(w.capitalize() for w in m.group(1).split("-"))
        renamed = re.search(r"\(filter property (\w+)\)", m.group(0))  # --dual-boundary-...
        camel = renamed.group(1) if renamed else camel
        getter = getattr(obj, "Get" + camel, None)
        check(getter is not None, "--%s is %s::Set/Get%s" % (m.group(1), cls, camel))
        value = getter()
        shown = m.group(2)
        if isinstance(value, bool) or shown in ("on", "off"):
            ok = shown == ("on" if value else "off")
        elif isinstance(value, str) or value is None:
            ok = shown == (value or "none")
        else:
            ok = abs(float(shown) - float(value)) <= 1e-9 * max(1.0, abs(float(value)))
        check(ok, "--%s default [%s] is the filter's %r" % (m.group(1), shown, value))
        checked += 1
check(checked >= 9, "%d filter options checked against their filters" % checked)
check("-n, --number-of-clusters" in out, "-n is --number-of-clusters")


def expect(args, code, needle, what):
    got, out, err = run_cli(args, timeout=120)  # a hang, not a slow start on a loaded machine
    lines = [line for line in err.splitlines() if line.startswith("voxeltet:")]
    check(got == code and needle in (out + err),
          "%s: exit %d and '%s'" % (what, code, needle), "exit %d\n%s%s" % (got, out, err))
    if code in (2, 3):
        check(len(lines) == 1 and len(err.strip().splitlines()) == 1,
              "%s: one error line (%s)" % (what, lines[0] if lines else ""), out + err)


bad = os.path.join(folder, "bad")
for ext in ("vti", "nii", "mha", "nrrd", "vtu", "xyz"):
    with open(bad + "." + ext, "w") as f:
        f.write("this is not a volume\n")
    expect([bad + "." + ext, "-o", good_out], 3,
           "unknown input format" if ext == "xyz" else "cannot read the input", "garbage ." + ext)
os.makedirs(os.path.join(folder, "empty-dicom"))
expect([os.path.join(folder, "empty-dicom"), "-o", good_out], 3, "cannot read the input",
       "an empty DICOM folder")
expect([os.path.join(folder, "missing.vti"), "-o", good_out], 3, "no such file", "missing file")
expect([vti, "--label-array", "Nope", "-o", good_out], 3, "no array named 'Nope'",
       "missing label array")

expect([], 2, "no INPUT given", "no argument")
expect([vti], 2, "no output given", "no -o")
expect([vti, "-o", good_out, "--bogus", "1"], 2, "unknown option '--bogus'", "unknown option")
expect([vti, "-o", good_out, "-n"], 2, "needs a value", "missing value")
expect([vti, "-o", good_out, "-n", "many"], 2, "not an integer", "non-integer value")
expect([vti, "-o", good_out, "-n", "0"], 2, "out of range", "value below the range")
expect([vti, "-o", good_out, "--constrain-boundary-sites", "maybe"], 2, "expected on/off",
       "bad boolean")
expect([vti, "-o", os.path.join(folder, "out.xyz")], 2, "unknown output format", "bad output")
expect([vti, "-o", good_out, "--stage", "nowhere"], 2, "expected density", "bad stage")
expect([vti, "--stage", "clustering", "-o", os.path.join(folder, "out.vtu")], 2,
       "use .vti", "a mesh format after the clustering stage")
expect([vti, "one.vti", "-o", good_out], 2, "more than one INPUT", "two inputs")

# -n above the number of domain voxels (16^3 = 4096 voxels): clamped, with a warning.
expect([vti, "-n", "100000", "-q", "-o", good_out], 0, "clamped", "-n too large")
# An unwritable output is found before the meshing (exit 2: Testing/Python/test_cli_outputs.py
# has the other cases); an empty domain is a failure (exit 1).
expect([vti, "-n", "50", "-q", "-o", os.path.join(folder, "no", "such", "dir", "o.vtu")]
      , 2, "cannot write", "unwritable output")
expect([vti, "-n", "50", "-q", "--background-label", "7", "--use-iso-value", "on",
        "--iso-value", "1000", "-o", good_out], 3, "the domain is empty",
       "an empty domain (iso-value above every value)")
expect([vti, "-o", good_out, "-n", "-5"], 2, "out of range", "a negative N")
expect([vti, "-o", good_out, "--gradation", "0"], 2, "must be > 0", "--gradation 0")
expect([vti, "-o", good_out, "--gradation", "-1"], 2, "out of range", "--gradation -1")
expect([vti, "-o", good_out, "--gradation", "nan"], 2, "not a finite number", "--gradation nan")
expect([vti, "-o", good_out, "--minimum-size", "50", "--maximum-size", "10"], 2,
       "--minimum-size 50 is larger than --maximum-size 10", "minimum size above the maximum")
expect([vti, "-o", good_out, "--quality-measure", "1", "--target-quality", "30"], 2,
       "is not a ratio", "a ratio target above 1")

# ---- Bad input files (issue 11). Reference: a good 20^3 uchar volume in every format.
image = read_vti(make_volume("two-materials", 20, os.path.join(folder, "good.vti")))
labels = box_labels((20, 20, 20), (3, 4, 5), (15, 14, 13))
voxel_bytes = file_bytes(labels)  # 8000 bytes


def put(name, data):
    path = os.path.join(folder, name)
    with open(path, "wb") as f:
        f.write(data.encode("ascii") if isinstance(data, str) else data)
    return path


def bad(name, data, needle, what=None):
    expect([put(name, data), "-n", "50", "-q", "-o", good_out], 3, needle, what or name)


def mha(fields, data=voxel_bytes, element="MET_UCHAR", dims="20 20 20"):
    return ("ObjectType = Image\nNDims = 3\nDimSize = %s\n%sElementType = %s\n"
            "ElementDataFile = LOCAL\n" % (dims, fields, element)).encode("ascii") + data


# MetaImage headers: every case the fuzzing found, and its neighbours.
bad("negative.mha", mha("", dims="32 -32 32"), "not a positive voxel count", "DimSize 32 -32 32")
bad("exp.mha", mha("", dims="1e5 1e5 1e5"), "is not three integers", "DimSize 1e5 1e5 1e5")
bad("huge.mha", mha("", dims="100000 100000 100000"), "too large", "DimSize 100000^3")
bad("zero.mha", mha("", dims="20 0 20"), "not a positive voxel count", "DimSize 20 0 20")
bad("cut.mha", mha("")[:-5000], "is truncated", "an .mha truncated by 5000 bytes")
bad("nodata.mha", mha("", data=b""), "is truncated", "a header without data")
bad("type.mha", mha("", element="MET_FOO"), "unknown ElementType 'MET_FOO'", "ElementType")
bad("flat.mha", mha("").replace(b"NDims = 3", b"NDims = 2"), "2D", "NDims = 2")
bad("slab.mha", mha("", dims="20 20 1", data=voxel_bytes[:400]), "the image is 2D",
    "DimSize 20 20 1")
bad("spacing.mha", mha("ElementSpacing = -1 1 1\n"), "spacing -1 1 1 is not finite and "
    "positive", "ElementSpacing -1")
bad("nanspacing.mha", mha("ElementSpacing = nan 1 1\n"), "spacing nan 1 1", "ElementSpacing NaN")
bad("nanorigin.mha", mha("Offset = 0 nan 0\n"), "origin 0 nan 0 is not finite", "Offset NaN")
bad("shear.mha", mha("TransformMatrix = 1 0 0 0.5 1 0 0 0 1\n"), "not orthonormal",
    "a sheared TransformMatrix")
bad("channels.mha", mha("ElementNumberOfChannels = 3\n"), "ElementNumberOfChannels",
    "three channels")
bad("zcut.mha", mha("CompressedData = True\n", data=zlib.compress(voxel_bytes)[:-40]),
    "is truncated", "truncated compressed MetaImage data")
bad("zbad.mha", mha("CompressedData = True\n", data=b"\x78\x9c" + b"\xff" * 200),
    "corrupt", "corrupt compressed MetaImage data")
put("detached.mhd", "ObjectType = Image\nNDims = 3\nDimSize = 20 20 20\n"
    "ElementType = MET_UCHAR\nElementDataFile = detached.raw\n")
expect([os.path.join(folder, "detached.mhd"), "-o", good_out], 3, "does not exist",
       "a .mhd whose data file is missing")
put("detached.raw", voxel_bytes[:3000])
expect([os.path.join(folder, "detached.mhd"), "-o", good_out], 3, "is truncated",
       "a .mhd whose data file is short")

# NRRD
nrrd_header = ("NRRD0004\ntype: uint8\ndimension: 3\nsizes: 20 20 20\nencoding: %s\n%s\n")
bad("cut.nrrd", (nrrd_header % ("raw", "")).encode() + voxel_bytes[:-1], "is truncated",
    "a truncated .nrrd")
bad("gzcut.nrrd", (nrrd_header % ("gzip", "")).encode() + gzip.compress(voxel_bytes)[:-30],
    "is truncated", "a truncated gzip .nrrd")
bad("dirs.nrrd", (nrrd_header % ("raw", "space directions: (1,0,0) (0,0,0) (0,0,1)\n"))
    .encode() + voxel_bytes, "is zero or not finite", "a zero space direction")
bad("enc.nrrd", (nrrd_header % ("bzip2", "")).encode() + voxel_bytes, "not supported",
    "bzip2 .nrrd")

# NIfTI
nii = os.path.join(folder, "good.nii")
write_nifti(image, nii)
nii_bytes = open(nii, "rb").read()
bad("cut.nii", nii_bytes[:-5000], "is truncated", "a truncated .nii")
bad("cut.nii.gz", gzip.compress(nii_bytes)[:len(gzip.compress(nii_bytes)) // 2], "truncated",
    "a truncated .nii.gz")
bad("header.nii", nii_bytes[:300], "NIfTI", "a .nii cut inside its header")
shear = np.array([[1.0, 0.5, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0]])
write_raw_nifti(os.path.join(folder, "shear.nii"), labels, (1, 1, 1), sform=shear)
expect([os.path.join(folder, "shear.nii"), "-o", good_out], 3, "shear", "a sheared sform")
write_raw_nifti(os.path.join(folder, "nanpix.nii"), labels, (1, float("nan"), 1))
expect([os.path.join(folder, "nanpix.nii"), "-o", good_out], 3, "spacing", "pixdim NaN")

# INRIMAGE
inr = os.path.join(folder, "good.inr")
write_inr(inr, labels, (1, 1, 1))
inr_bytes = open(inr, "rb").read()
bad("cut.inr", inr_bytes[:-100], "is truncated", "a truncated .inr")
bad("cut.inr.gz", gzip.compress(inr_bytes)[:-20], "is truncated", "a truncated .inr.gz")
bad("head.inr", inr_bytes[:200], "no complete", "an .inr cut in its header")

# VTK XML, legacy VTK, DICOM
good_vti = os.path.join(folder, "good.vti")
vti_bytes = open(good_vti, "rb").read()
bad("cut.vti", vti_bytes[:len(vti_bytes) // 2], "cannot read the input", "a truncated .vti")
from vtkmodules.vtkIOLegacy import vtkStructuredPointsWriter  # noqa: E402
legacy = vtkStructuredPointsWriter()
legacy.SetInputData(image)
legacy.SetFileName(os.path.join(folder, "good.vtk"))
legacy.SetFileTypeToBinary()
legacy.Write()
vtk_bytes = open(os.path.join(folder, "good.vtk"), "rb").read()
bad("cut.vtk", vtk_bytes[:len(vtk_bytes) - 3000], "cannot read the input", "a truncated .vtk")
dicom = os.path.join(folder, "dicom")
write_dicom_series(image, dicom)
slices = sorted(os.listdir(dicom))
expect([os.path.join(dicom, slices[0]), "-o", good_out], 3, "the image is 2D",
       "a single DICOM slice")
cut = os.path.join(dicom, slices[7])
dcm_bytes = open(cut, "rb").read()
put(os.path.join(dicom, slices[7]), dcm_bytes[:len(dcm_bytes) - 300])
expect([dicom, "-o", good_out], 3, "is truncated: its pixel data", "a truncated DICOM slice")
os.remove(cut)
expect([dicom, "-o", good_out], 3, "not evenly spaced", "a DICOM series with a missing slice")
put(cut, dcm_bytes.replace(b"1.2.826.0.1.3680043.2.1125.1001", b"1.2.826.0.1.3680043.2.1125.1002"))
expect([dicom, "-o", good_out], 3, "holds 2 DICOM series", "a folder with two DICOM series")
for ext in ("vti", "vtu", "vtk", "mha", "mhd", "nrrd", "nhdr", "nii", "nii.gz", "inr",
            "inr.gz", "dcm"):
    bad("empty." + ext, b"", "is empty", "an empty ." + ext)

# What the file holds: NaN in a float image, a 2D image, only background.
from vtkmodules.util.numpy_support import numpy_to_vtk  # noqa: E402
from vtkmodules.vtkCommonDataModel import vtkImageData  # noqa: E402
from vtkmodules.vtkIOXML import vtkXMLImageDataWriter  # noqa: E402


def write_image(name, values):
    img = vtkImageData()
    img.SetDimensions(*values.shape)
    array = numpy_to_vtk(np.ascontiguousarray(values.transpose(2, 1, 0)).ravel(), deep=True)
    array.SetName("labels")
    img.GetPointData().SetScalars(array)
    writer = vtkXMLImageDataWriter()
    writer.SetInputData(img)
    writer.SetFileName(os.path.join(folder, name))
    writer.Write()
    return os.path.join(folder, name)


grey = labels.astype(np.float32) * 10.0
grey[7, 8, 9] = np.nan
expect([write_image("nan.vti", grey), "--use-iso-value", "on", "--iso-value", "5", "-o",
        good_out], 3, "holds nan at voxel (7, 8, 9)", "NaN in a float image")
expect([write_image("flat.vti", labels[:, :, :1]), "-o", good_out], 3, "the image is 2D",
       "a 2D image")
expect([write_image("background.vti", np.zeros((10, 10, 10), np.uint8)), "-o", good_out], 3,
       "every voxel has the background label 0", "an image with only background")
finish(folder)
