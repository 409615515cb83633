"""The real label images of the regression suite (issue 11), converted to .vti.

Each case is read from a Debian package's file (mricron-data: the brain atlases; libcgal-demo:
CGAL's demo images inside /usr/share/doc/libcgal-dev/data.tar.gz), cropped to the bounding box
of its foreground (2 voxels of margin) and, where CI time needs it, downsampled by taking every
f-th voxel; the .vti has origin 0 (+ the crop offset) and the file's spacing, so that the mesh
the CLI makes from it and the measures of Testing/Fuzz/voxeltet_measures.py share one frame.

    /usr/bin/python3 realdata_cases.py CASE OUT.vti     # writes one case (used by the tests)
"""

import os
import sys
import tarfile

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "Fuzz"))
import voxeltet_measures as vm  # noqa: E402

TEMPLATES = "/usr/share/mricron/templates"
CGAL_DATA = "/usr/share/doc/libcgal-dev/data.tar.gz"

# name -> (source, how to read it, subsample factors (fx, fy, fz), CLI options beyond -n)
CASES = {
    "aal-1mm": (TEMPLATES + "/aal.nii.gz", "nifti", (1, 1, 1), []),
    "aal-2mm": (TEMPLATES + "/aal.nii.gz", "nifti", (2, 2, 2), []),
    "harvardoxford-1mm": (TEMPLATES + "/HarvardOxford-cort-maxprob-thr0-1mm.nii.gz", "nifti",
                          (1, 1, 1), []),
    "harvardoxford-2mm": (TEMPLATES + "/HarvardOxford-cort-maxprob-thr0-1mm.nii.gz", "nifti",
                          (2, 2, 2), []),
    "jhu-2mm": (TEMPLATES + "/JHU-WhiteMatter-labels-2mm.nii.gz", "nifti", (1, 1, 1), []),
    # mricron-data's other label maps, never tuned on (session 15): AICHA (193 labels, 2 mm, the
    # smallest 52 voxels), JHU 189 labels (every 2nd voxel: 2 mm), the macaque atlas
    # inia19-NeuroMaps (725 labels, 0.5 mm; every 2nd voxel: 1 mm; many labels of a few voxels)
    "aicha": (TEMPLATES + "/AICHAmc.nii.gz", "nifti", (1, 1, 1), []),
    "jhu189-2mm": (TEMPLATES + "/jhu189.nii.gz", "nifti", (2, 2, 2), []),
    "inia19-1mm": (TEMPLATES + "/inia19-NeuroMaps.nii.gz", "nifti", (2, 2, 2), []),
    # float grey CT 64^3, iso-value 2.9 (CGAL's mesh_3D_gray_image example); the reference
    # label image is value >= 2.9 (the CLI's --use-iso-value rule)
    "skull": ("data/images/skull_2.9.inr", "inr-grey", (1, 1, 1),
              ["--use-iso-value", "on", "--iso-value", "2.9"]),
    "liver": ("data/images/liver.inr.gz", "inr", (1, 1, 1), []),
    "liver-half": ("data/images/liver.inr.gz", "inr", (2, 2, 1), []),
    # every 3rd voxel in x and y, every 2nd in z: 1.85 x 1.85 x 2.67 mm, 113x95x70 voxels
    "liver-coarse": ("data/images/liver.inr.gz", "inr", (3, 3, 2), []),
}


def source_available(name):
    source = CASES[name][0]
    if source.startswith("data/"):
        return os.path.exists(CGAL_DATA)
    return os.path.exists(source)


def _extract(member, directory):
    """Extracts one file of CGAL's data.tar.gz into directory (the build tree), once."""
    target = os.path.join(directory, os.path.basename(member))
    if not os.path.exists(target):
        with tarfile.open(CGAL_DATA, "r:gz") as tar:
            f = tar.extractfile(member)
            tmp = target + ".part%d" % os.getpid()
            with open(tmp, "wb") as out:
                out.write(f.read())
            os.replace(tmp, target)
    return target


def load(name, directory):
    """The case as a voxeltet_measures.Image (labels, or grey values for 'inr-grey')."""
    source, kind, factors, _ = CASES[name]
    if kind == "nifti":
        image = vm.read_nifti(source)
    else:
        image = vm.read_inr(_extract(source, directory))
    if kind == "inr-grey":
        return image  # a 64^3 grey image, meshed whole
    image = vm.crop_to_foreground(image)
    if factors != (1, 1, 1):
        image = vm.subsample(image, factors)
    return image


def reference_labels(name, image):
    """The label image the mesh is measured against."""
    if CASES[name][1] == "inr-grey":
        return vm.Image((image.values >= 2.9).astype("uint8"), image.spacing, image.origin)
    return image


def write_case(name, path):
    directory = os.path.dirname(os.path.abspath(path))
    image = load(name, directory)
    vm.write_vti(path, image, "Values" if CASES[name][1] == "inr-grey" else "Labels")
    return image


if __name__ == "__main__":
    if len(sys.argv) != 3 or sys.argv[1] not in CASES:
        sys.exit("usage: realdata_cases.py CASE OUT.vti; CASE: " + ", ".join(CASES))
    img = write_case(sys.argv[1], sys.argv[2])
    ref = reference_labels(sys.argv[1], img)
    print("%s: %s voxels %s spacing %s, %d foreground voxels" % (
        sys.argv[1], sys.argv[2], img.dims, img.spacing, int((ref.values != 0).sum())))
