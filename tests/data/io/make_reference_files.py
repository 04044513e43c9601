#!/usr/bin/env python3
"""Writes the binary reference files of tests/io with nothing but the Python standard library,
so that the readers are checked against bytes that relief's own writers did not produce.

    python3 tests/data/io/make_reference_files.py   # rewrites the files next to this script

The expected values are repeated in tests/io/*_test.cpp; change both together.
"""
import os
import struct

HERE = os.path.dirname(os.path.abspath(__file__))

PCL_HEADER = """# .PCD v0.7 - Point Cloud Data file format
VERSION 0.7
FIELDS {fields}
SIZE {sizes}
TYPE {types}
COUNT {counts}
WIDTH {width}
HEIGHT {height}
VIEWPOINT 0 0 0 1 0 0 0
POINTS {points}
DATA {data}
"""


def write(name, data):
    with open(os.path.join(HERE, name), "wb") as f:
        f.write(data)


def pcl_header(fields, sizes, types, counts, width, height, data):
    return PCL_HEADER.format(fields=" ".join(fields), sizes=" ".join(map(str, sizes)),
                             types=" ".join(types), counts=" ".join(map(str, counts)),
                             width=width, height=height, points=width * height,
                             data=data).encode("ascii")


# PCL 1.6 and older wrote pcl::PointXYZ with its 4 bytes of SSE padding as a field "_".
def pcl_binary_xyz_padded():
    points = [(1.0, 2.0, 3.0), (-1.5, 0.25, 8.0), (100.0, -200.0, 0.5)]
    body = b"".join(struct.pack("<fff", *p) + b"\0\0\0\0" for p in points)
    header = pcl_header(["x", "y", "z", "_"], [4, 4, 4, 1], ["F", "F", "F", "U"], [1, 1, 1, 4],
                        len(points), 1, "binary")
    write("pcl_binary_xyz_padded.pcd", header + body)


# An organized 2x2 pcl::PointXYZRGB cloud; rgb is PCL's packed colour stored as a float, and an
# invalid pixel has NaN coordinates.
def pcl_binary_xyzrgb_organized():
    def rgb(r, g, b):
        return struct.unpack("<f", struct.pack("<I", (r << 16) | (g << 8) | b))[0]
    nan = float("nan")
    points = [(0.5, 1.0, 2.0, rgb(255, 0, 0)), (nan, nan, nan, rgb(0, 0, 0)),
              (-0.5, 1.0, 2.0, rgb(0, 255, 0)), (0.0, -1.0, 4.0, rgb(0, 0, 255))]
    body = b"".join(struct.pack("<ffff", *p) for p in points)
    header = pcl_header(["x", "y", "z", "rgb"], [4] * 4, ["F"] * 4, [1] * 4, 2, 2, "binary")
    write("pcl_binary_xyzrgb_organized.pcd", header + body)


# binary_compressed: uint32 compressed size, uint32 uncompressed size, then LZF of the fields
# stored one after the other (all x, all y, all z, all intensity). The LZF stream is assembled
# by hand: literal runs (control byte = length - 1) and one back reference.
def pcl_binary_compressed_xyzi():
    xs = [1.0, 2.0, 3.0, 4.0, 5.0]
    ys = [-1.0, -2.0, -3.0, -4.0, -5.0]
    zs = [0.5, 0.25, 0.125, 0.0625, 0.03125]
    intensity = 7.0  # the same for all 5 points, so 16 of its 20 bytes repeat the first 4
    raw = struct.pack("<5f", *xs) + struct.pack("<5f", *ys) + struct.pack("<5f", *zs)
    uncompressed = raw + struct.pack("<5f", *([intensity] * 5))

    lzf = bytearray()
    for start in range(0, len(raw), 32):  # x, y, z: literal runs of at most 32 bytes
        chunk = raw[start:start + 32]
        lzf += bytes([len(chunk) - 1]) + chunk
    lzf += bytes([3]) + struct.pack("<f", intensity)  # first intensity as a literal
    # Back reference: copy 16 bytes from 4 bytes back. Length code 16 - 2 = 14 >= 7, so the
    # control byte holds 7 and the next byte 14 - 7; the distance code is 4 - 1 = 3.
    lzf += bytes([7 << 5 | (3 >> 8), 14 - 7, 3 & 0xFF])

    header = pcl_header(["x", "y", "z", "intensity"], [4] * 4, ["F"] * 4, [1] * 4, 5, 1,
                        "binary_compressed")
    write("pcl_binary_compressed_xyzi.pcd",
          header + struct.pack("<II", len(lzf), len(uncompressed)) + bytes(lzf))


# Big-endian PLY with a face element before the vertices, an edge element after them, vertex
# properties out of x y z order in several types, and a list property inside the vertex.
def ply_big_endian_mesh():
    header = b"""ply
format binary_big_endian 1.0
comment written by tests/data/io/make_reference_files.py
obj_info big-endian reference
element face 2
property list uchar int vertex_indices
element vertex 3
property uchar ring
property float z
property double x
property list uint8 int16 tags
property float32 y
property int16 t
element edge 1
property int vertex1
property int vertex2
end_header
"""
    faces = struct.pack(">B3i", 3, 0, 1, 2) + struct.pack(">B4i", 4, 0, 1, 2, 0)
    vertices = [  # ring, z, x, tags, y, t
        (3, 0.5, 1.25, [], -2.0, -7),
        (250, -1.5, 1e10, [1, -2], 4.0, 300),
        (0, 2.0, -0.75, [5], 0.125, -32768),
    ]
    body = faces
    for ring, z, x, tags, y, t in vertices:
        body += struct.pack(">Bfd", ring, z, x)
        body += struct.pack(">B", len(tags)) + b"".join(struct.pack(">h", v) for v in tags)
        body += struct.pack(">fh", y, t)
    body += struct.pack(">ii", 0, 2)
    write("ply_big_endian_mesh.ply", header + body)


if __name__ == "__main__":
    pcl_binary_xyz_padded()
    pcl_binary_xyzrgb_organized()
    pcl_binary_compressed_xyzi()
    ply_big_endian_mesh()
