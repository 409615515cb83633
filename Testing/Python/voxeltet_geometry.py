"""Volumes with a known physical placement for the coordinate tests, written byte by byte here
(not by VTK's writers, whose conventions are what is tested): NIfTI-1 with an sform or a
qform, MetaImage with TransformMatrix/Offset, NRRD with space directions/origin, INRIMAGE-4.
Each writer takes the labels as a numpy array indexed [i, j, k] (file order: i fastest)."""
import gzip
import math
import struct

import numpy as np


def box_labels(dims, lo, hi, label=1, dtype=np.uint8):
    """A labels[i, j, k] array of zeros with the box lo <= (i, j, k) <= hi set to label."""
    labels = np.zeros(dims, dtype=dtype)
    labels[lo[0]:hi[0] + 1, lo[1]:hi[1] + 1, lo[2]:hi[2] + 1] = label
    return labels


def file_bytes(labels, big_endian=False):
    """The voxels in file order (i fastest, then j, then k)."""
    data = np.ascontiguousarray(labels.transpose(2, 1, 0))
    if big_endian:
        data = data.astype(data.dtype.newbyteorder(">"))
    return data.tobytes()


def rotation(ax, ay, az):
    """Rz(az) Ry(ay) Rx(ax), angles in degrees."""
    ax, ay, az = (math.radians(a) for a in (ax, ay, az))
    rx = np.array([[1, 0, 0], [0, math.cos(ax), -math.sin(ax)], [0, math.sin(ax), math.cos(ax)]])
    ry = np.array([[math.cos(ay), 0, math.sin(ay)], [0, 1, 0], [-math.sin(ay), 0, math.cos(ay)]])
    rz = np.array([[math.cos(az), -math.sin(az), 0], [math.sin(az), math.cos(az), 0], [0, 0, 1]])
    return rz @ ry @ rx


def quaternion_of(r):
    """(b, c, d) of the unit quaternion (a >= 0) of a proper rotation matrix, as NIfTI stores."""
    a = 0.5 * math.sqrt(max(0.0, 1 + r[0, 0] + r[1, 1] + r[2, 2]))
    b = (r[2, 1] - r[1, 2]) / (4 * a)
    c = (r[0, 2] - r[2, 0]) / (4 * a)
    d = (r[1, 0] - r[0, 1]) / (4 * a)
    return b, c, d


NIFTI_TYPES = {np.dtype(np.uint8): (2, 8), np.dtype(np.int16): (4, 16),
               np.dtype(np.float32): (16, 32), np.dtype(np.uint16): (512, 16)}


def write_nifti(path, labels, pixdim, sform=None, qform=None, qfac=1.0,
                sform_code=None, qform_code=None, slope=1.0, inter=0.0):
    """A NIfTI-1 single file (.nii or .nii.gz). sform: a 3x4 matrix (srow_x, srow_y, srow_z);
    qform: (rotation 3x3 proper, offset 3): world = R * diag(pixdim * (1, 1, qfac)) * ijk + q."""
    datatype, bitpix = NIFTI_TYPES[labels.dtype]
    h = bytearray(348)
    struct.pack_into("<i", h, 0, 348)
    struct.pack_into("<8h", h, 40, 3, *labels.shape, 1, 1, 1, 1)
    struct.pack_into("<hh", h, 70, datatype, bitpix)
    struct.pack_into("<8f", h, 76, qfac, *pixdim, 0, 0, 0, 0)
    struct.pack_into("<f", h, 108, 352.0)  # vox_offset
    struct.pack_into("<ff", h, 112, slope, inter)  # scl_slope, scl_inter
    struct.pack_into("<B", h, 123, 2)  # mm
    if qform is not None:
        r, offset = qform
        struct.pack_into("<h", h, 252, 1 if qform_code is None else qform_code)
        struct.pack_into("<6f", h, 256, *quaternion_of(np.asarray(r)), *offset)
    if sform is not None:
        struct.pack_into("<h", h, 254, 1 if sform_code is None else sform_code)
        struct.pack_into("<12f", h, 280, *np.asarray(sform, dtype=float).ravel())
    h[344:348] = b"n+1\0"
    data = bytes(h) + b"\0\0\0\0" + file_bytes(labels)
    opener = gzip.open if path.endswith(".gz") else open
    with opener(path, "wb") as f:
        f.write(data)


def write_metaimage(path, labels, spacing, offset, columns, element="MET_UCHAR", extra=""):
    """A .mha: columns[a] is the world direction of image axis a (TransformMatrix lists them)."""
    tm = " ".join("%r" % float(x) for c in columns for x in c)
    header = ("ObjectType = Image\nNDims = 3\nBinaryData = True\nBinaryDataByteOrderMSB = False\n"
              "TransformMatrix = %s\nOffset = %r %r %r\nElementSpacing = %r %r %r\n"
              "DimSize = %d %d %d\n%sElementType = %s\nElementDataFile = LOCAL\n"
              % (tm, *offset, *spacing, *labels.shape, extra, element))
    with open(path, "wb") as f:
        f.write(header.encode("ascii") + file_bytes(labels))


def write_nrrd(path, labels, axes, origin, space="left-posterior-superior", gzipped=False):
    """A .nrrd: axes[a] is the world vector of one step along image axis a."""
    vecs = " ".join("(%r,%r,%r)" % tuple(float(x) for x in v) for v in axes)
    header = ("NRRD0004\ntype: uint8\ndimension: 3\nspace: %s\nsizes: %d %d %d\n"
              "space directions: %s\nspace origin: (%r,%r,%r)\nencoding: %s\n\n"
              % (space, *labels.shape, vecs, *origin, "gzip" if gzipped else "raw"))
    data = file_bytes(labels)
    with open(path, "wb") as f:
        f.write(header.encode("ascii") + (gzip.compress(data) if gzipped else data))


def write_inr(path, labels, spacing, cpu="decm"):
    """INRIMAGE-4: a 256-byte text header, then the voxels; .gz: the whole file gzipped."""
    kinds = {np.dtype(np.uint8): ("unsigned fixed", 8), np.dtype(np.uint16): ("unsigned fixed", 16),
             np.dtype(np.int16): ("signed fixed", 16), np.dtype(np.float32): ("float", 32)}
    kind, bits = kinds[labels.dtype]
    text = ("#INRIMAGE-4#{\nXDIM=%d\nYDIM=%d\nZDIM=%d\nVDIM=1\nTYPE=%s\nPIXSIZE=%d bits\n"
            "SCALE=2**0\nCPU=%s\nVX=%r\nVY=%r\nVZ=%r\n" % (*labels.shape, kind, bits, cpu, *spacing))
    text += "\n" * (252 - len(text)) + "##}\n"
    assert len(text) == 256
    data = text.encode("ascii") + file_bytes(labels, big_endian=cpu in ("sun", "sgi"))
    opener = gzip.open if path.endswith(".gz") else open
    with opener(path, "wb") as f:
        f.write(data)


def read_vtu(path):
    from vtkmodules.vtkIOXML import vtkXMLUnstructuredGridReader
    from vtkmodules.util.numpy_support import vtk_to_numpy
    reader = vtkXMLUnstructuredGridReader()
    reader.SetFileName(path)
    reader.Update()
    grid = reader.GetOutput()
    points = vtk_to_numpy(grid.GetPoints().GetData()).astype(float)
    cells = vtk_to_numpy(grid.GetCells().GetConnectivityArray()).reshape(-1, 4)
    return points, cells


def mesh_moments(path):
    """(volume, centroid) of the tets of a .vtu."""
    points, tets = read_vtu(path)
    p = points[tets]
    vol = np.einsum("ij,ij->i", np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]),
                    p[:, 3] - p[:, 0]) / 6.0
    centres = p.mean(axis=1)
    total = vol.sum()
    return total, (centres * vol[:, None]).sum(axis=0) / total, points


def write_dicom_series(path, labels, spacing, position, row_dir, col_dir, reverse_files=False,
                       intercept=0):
    """One CT-like slice per k (16-bit unsigned, explicit VR little endian) with the patient
    geometry: voxel (i, j, k) at position + i*dx*row_dir + j*dy*col_dir + k*dz*normal. The
    file names run against the slice order when reverse_files (the reader must sort). With an
    intercept, the stored values are labels - intercept and RescaleIntercept says so (CT)."""
    import os
    from voxeltet_formats import _ds, _element, _us
    os.makedirs(path, exist_ok=True)
    nx, ny, nz = labels.shape
    row_dir, col_dir = np.asarray(row_dir, float), np.asarray(col_dir, float)
    normal = np.cross(row_dir, col_dir)
    syntax, sop_class = b"1.2.840.10008.1.2.1", b"1.2.840.10008.5.1.4.1.1.2"
    for k in range(nz):
        instance = b"1.2.826.0.1.3680043.2.1125.7.%d" % (k + 1)
        meta = (_element(2, 1, b"OB", b"\0\1") + _element(2, 2, b"UI", sop_class) +
                _element(2, 3, b"UI", instance) + _element(2, 0x10, b"UI", syntax))
        meta = _element(2, 0, b"UL", struct.pack("<I", len(meta))) + meta
        ipp = np.asarray(position, float) + k * spacing[2] * normal
        pixels = (np.ascontiguousarray(labels[:, :, k].T).astype(np.int64) - intercept)
        pixels = pixels.astype("<u2").tobytes()
        data = (_element(8, 0x16, b"UI", sop_class) + _element(8, 0x18, b"UI", instance) +
                _element(8, 0x60, b"CS", b"CT") +
                _element(0x20, 0xD, b"UI", b"1.2.826.0.1.3680043.2.1125.7000") +
                _element(0x20, 0xE, b"UI", b"1.2.826.0.1.3680043.2.1125.7001") +
                _ds(0x18, 0x50, [spacing[2]]) + _element(0x20, 0x13, b"IS", b"%d" % (k + 1)) +
                _ds(0x20, 0x32, list(ipp)) + _ds(0x20, 0x37, list(row_dir) + list(col_dir)) +
                _us(0x28, 2, 1) + _element(0x28, 4, b"CS", b"MONOCHROME2") +
                _us(0x28, 0x10, ny) + _us(0x28, 0x11, nx) + _ds(0x28, 0x30, [spacing[1], spacing[0]]) +
                _us(0x28, 0x100, 16) + _us(0x28, 0x101, 16) + _us(0x28, 0x102, 15) +
                _us(0x28, 0x103, 0) +
                (_ds(0x28, 0x1052, [intercept]) + _ds(0x28, 0x1053, [1]) if intercept else b"") +
                _element(0x7FE0, 0x10, b"OW", pixels))
        name = "s%03d.dcm" % ((nz - 1 - k) if reverse_files else k)
        with open(os.path.join(path, name), "wb") as f:
            f.write(b"\0" * 128 + b"DICM" + meta + data)
