"""File formats for the CLI tests: writes a labeled .vti as MetaImage, NIfTI (VTK's writers),
NRRD and a DICOM series (small writers here: VTK has none), and reads back the Gmsh 2.2 and
Medit meshes that voxeltet writes (no reader in VTK)."""
import os
import struct

from vtkmodules.vtkIOImage import vtkMetaImageWriter, vtkNIFTIImageWriter
from vtkmodules.vtkIOXML import vtkXMLImageDataReader


def read_vti(path):
    reader = vtkXMLImageDataReader()
    reader.SetFileName(path)
    reader.Update()
    return reader.GetOutput()


def labels_of(image):
    scalars = image.GetPointData().GetScalars()
    return [int(scalars.GetTuple1(i)) for i in range(scalars.GetNumberOfTuples())]


def write_metaimage(image, path):
    writer = vtkMetaImageWriter()
    writer.SetInputData(image)
    writer.SetFileName(path)
    if path.endswith(".mhd"):
        writer.SetRAWFileName(path[:-4] + ".raw")
    writer.SetCompression(False)
    writer.Write()


def write_nifti(image, path):
    writer = vtkNIFTIImageWriter()
    writer.SetInputData(image)
    writer.SetFileName(path)
    writer.Write()


def write_nrrd(image, path):
    """NRRD 4, raw little-endian unsigned char, with spacings and origin."""
    nx, ny, nz = image.GetDimensions()
    sx, sy, sz = image.GetSpacing()
    ox, oy, oz = image.GetOrigin()
    header = ("NRRD0004\ntype: unsigned char\ndimension: 3\nsizes: %d %d %d\n"
              "space dimension: 3\nspace directions: (%r,0,0) (0,%r,0) (0,0,%r)\n"
              "space origin: (%r,%r,%r)\nencoding: raw\nendian: little\n\n"
              % (nx, ny, nz, sx, sy, sz, ox, oy, oz))
    with open(path, "wb") as f:
        f.write(header.encode("ascii"))
        f.write(bytes(labels_of(image)))


def _element(group, element, vr, value):
    """One explicit-VR little-endian data element; value is bytes, padded to even length."""
    if len(value) % 2:
        value += b"\0" if vr in (b"UI", b"OB") else b" "
    if vr in (b"OB", b"OW", b"SQ", b"UN", b"UT"):
        return struct.pack("<HH2sHI", group, element, vr, 0, len(value)) + value
    return struct.pack("<HH2sH", group, element, vr, len(value)) + value


def _us(group, element, v):
    return _element(group, element, b"US", struct.pack("<H", v))


def _ds(group, element, values):
    return _element(group, element, b"DS", "\\".join("%g" % v for v in values).encode())


def write_dicom_series(image, folder):
    """One CT-like file per slice (16-bit unsigned, explicit VR little endian)."""
    os.makedirs(folder, exist_ok=True)
    nx, ny, nz = image.GetDimensions()
    sx, sy, sz = image.GetSpacing()
    ox, oy, oz = image.GetOrigin()
    labels = labels_of(image)
    syntax = b"1.2.840.10008.1.2.1"
    sop_class = b"1.2.840.10008.5.1.4.1.1.2"
    for k in range(nz):
        instance = b"1.2.826.0.1.3680043.2.1125.%d" % (k + 1)
        meta = (_element(2, 1, b"OB", b"\0\1") + _element(2, 2, b"UI", sop_class) +
                _element(2, 3, b"UI", instance) + _element(2, 0x10, b"UI", syntax))
        meta = _element(2, 0, b"UL", struct.pack("<I", len(meta))) + meta
        pixels = struct.pack("<%dH" % (nx * ny), *labels[k * nx * ny:(k + 1) * nx * ny])
        data = (_element(8, 0x16, b"UI", sop_class) + _element(8, 0x18, b"UI", instance) +
                _element(8, 0x60, b"CS", b"CT") +
                _element(0x20, 0xD, b"UI", b"1.2.826.0.1.3680043.2.1125.1000") +
                _element(0x20, 0xE, b"UI", b"1.2.826.0.1.3680043.2.1125.1001") +
                _element(0x20, 0x11, b"IS", b"1") +
                _ds(0x18, 0x50, [sz]) + _element(0x20, 0x13, b"IS", b"%d" % (k + 1)) +
                _ds(0x20, 0x32, [ox, oy, oz + k * sz]) + _ds(0x20, 0x37, [1, 0, 0, 0, 1, 0]) +
                _ds(0x20, 0x1041, [oz + k * sz]) +
                _us(0x28, 2, 1) + _element(0x28, 4, b"CS", b"MONOCHROME2") +
                _us(0x28, 0x10, ny) + _us(0x28, 0x11, nx) + _ds(0x28, 0x30, [sy, sx]) +
                _us(0x28, 0x100, 16) + _us(0x28, 0x101, 16) + _us(0x28, 0x102, 15) +
                _us(0x28, 0x103, 0) + _ds(0x28, 0x1052, [0]) + _ds(0x28, 0x1053, [1]) +
                _element(0x7FE0, 0x10, b"OW", pixels))
        with open(os.path.join(folder, "slice%03d.dcm" % k), "wb") as f:
            f.write(b"\0" * 128 + b"DICM" + meta + data)


def signed_volume(a, b, c, d):
    u = [b[i] - a[i] for i in range(3)]
    v = [c[i] - a[i] for i in range(3)]
    w = [d[i] - a[i] for i in range(3)]
    return (u[0] * (v[1] * w[2] - v[2] * w[1]) - u[1] * (v[0] * w[2] - v[2] * w[0]) +
            u[2] * (v[0] * w[1] - v[1] * w[0])) / 6.0


def read_gmsh(path):
    """Gmsh 2.2 ASCII: returns (nodes, triangles [(tag, ids)], tets [(tag, ids)], names)."""
    lines = open(path).read().split("\n")
    assert lines[0] == "$MeshFormat" and lines[1] == "2.2 0 8", "not a Gmsh 2.2 ASCII file"
    i = lines.index("$PhysicalNames")
    names = {}
    for line in lines[i + 2:i + 2 + int(lines[i + 1])]:
        dim, tag, name = line.split(" ", 2)
        names[(int(dim), int(tag))] = name.strip('"')
    i = lines.index("$Nodes")
    nodes = {}
    for line in lines[i + 2:i + 2 + int(lines[i + 1])]:
        f = line.split()
        nodes[int(f[0])] = tuple(float(x) for x in f[1:4])
    i = lines.index("$Elements")
    triangles, tets = [], []
    for line in lines[i + 2:i + 2 + int(lines[i + 1])]:
        f = [int(x) for x in line.split()]
        kind, ntags = f[1], f[2]
        ids = f[3 + ntags:]
        (tets if kind == 4 else triangles).append((f[3], ids))
        assert kind in (2, 4), "element type %d" % kind
    return nodes, triangles, tets, names


def read_medit(path):
    """Medit .mesh ASCII: returns (vertices [xyz], triangles [(ref, ids)], tets [(ref, ids)],
    comments)."""
    tokens, comments = [], []
    for line in open(path):
        if line.startswith("#"):
            comments.append(line[1:].strip())
        else:
            tokens.extend(line.split())
    assert tokens[:4] == ["MeshVersionFormatted", "2", "Dimension", "3"], tokens[:4]
    pos = 4
    vertices, triangles, tets = [], [], []
    while tokens[pos] != "End":
        keyword, count = tokens[pos], int(tokens[pos + 1])
        pos += 2
        width = {"Vertices": 4, "Triangles": 4, "Tetrahedra": 5}[keyword]
        for _ in range(count):
            f = tokens[pos:pos + width]
            pos += width
            if keyword == "Vertices":
                vertices.append(tuple(float(x) for x in f[:3]))
            else:
                entry = (int(f[-1]), [int(x) for x in f[:-1]])
                (triangles if keyword == "Triangles" else tets).append(entry)
    return vertices, triangles, tets, comments


def triangle_area(a, b, c):
    u = [b[i] - a[i] for i in range(3)]
    v = [c[i] - a[i] for i in range(3)]
    n = (u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0])
    return 0.5 * sum(x * x for x in n) ** 0.5
