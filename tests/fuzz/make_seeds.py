#!/usr/bin/env python3
"""Writes the small hand-made seed inputs of tests/fuzz/corpus/ (run from anywhere; the
committed files are its output). Real files are too big to be seeds (the face model is tens of
MB, models/cpr2d.bin 7.7 MB); these are the smallest valid files of each format, so the
fuzzers start inside the structure. tools/fuzz.sh adds the shipped graphs and a few .pts files
from the data folder at run time."""
import os
import struct

here = os.path.join(os.path.dirname(os.path.abspath(__file__)), "corpus")


def write(target, name, data):
    os.makedirs(os.path.join(here, target), exist_ok=True)
    with open(os.path.join(here, target, name), "wb") as f:
        f.write(data if isinstance(data, bytes) else data.encode())


# Face model (nodes/face_model/model_file.cpp), without the trailing checksum that the fuzz
# target appends: 4 vertices, 2 triangles, 1 identity mode, the 53 expressions; format
# version 2: two eyeballs of 4 vertices and 2 triangles each.
V, T, N, E = 4, 2, 1, 53
m = b"DDEFACE\0" + struct.pack("<I", 2) + struct.pack("<4I", V, T, N, E)
for j in range(E):
    name = ("expr%02d" % j).encode()
    m += struct.pack("<I", len(name)) + name
m += struct.pack("<%df" % (3 * V), 0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0)
m += struct.pack("<6i", 0, 1, 2, 1, 3, 2)
m += struct.pack("<%df" % (3 * V * N), *([0.1] * (3 * V * N)))
m += struct.pack("<%df" % (3 * V * E), *([0.01] * (3 * V * E)))
m += struct.pack("<68i", *[k % V for k in range(68)])
m += struct.pack("<I", 2) + struct.pack("<I2i", 2, 0, 1) + struct.pack("<I3i", 3, 1, 2, 3)
m += struct.pack("<17d", *[k / 16 for k in range(17)])
m += struct.pack("<4i", 1, 0, 3, 2)
m += struct.pack("<I", 2) + struct.pack("<2d", 0.5, 0.9)
m += struct.pack("<I", 2)
for side in (1, -1):
    m += struct.pack("<2I", 4, 2)
    m += struct.pack("<12f", side, 0, -1, side + 1, 0, 0, side, 1, 0, side, 0, 1)
    m += struct.pack("<6i", 0, 1, 2, 0, 2, 3)
    m += struct.pack("<7f", side, 0, 0, 0, 0, -1, 1.0)  # centre, forward, radius
    m += struct.pack("<%df" % (3 * N), *([0.05] * (3 * N)))
write("face_model", "tiny_model", m)

# 2D landmark regressor (nodes/regression/landmark_model_2d.cpp, boosted_regressor.cpp):
# 3 landmarks, one stage of one depth-1 fern over two feature points, float32 outputs.
p = struct.pack("<Q", 1234)
mean = [0, 0, 1, 0, 0.5, 1]
p += struct.pack("<Q6d", 6, *mean)
p += struct.pack("<I", 1) + struct.pack("<Q6d", 6, *mean)
p += struct.pack("<i", 1) + struct.pack("<B4di", 1, 0.0, 0.0, 1.0, 1.0, 10)
p += struct.pack("<IIBI", 6, 3, 32, 1)                       # dimension, anchors, coding, stages
p += struct.pack("<Q", 2) + struct.pack("<3Bff", 0, 1, 2, 0.3, 0.3) + struct.pack("<3Bff", 2, 1, 0, 0.5, 0.2)
p += struct.pack("<II", 6, 2) + struct.pack("<12f", *[0.1 * k for k in range(12)])  # basis 6x2
p += struct.pack("<BI", 1, 1) + struct.pack("<HHf", 0, 1, 4.0)  # depth 1, one fern, its test
p += struct.pack("<4f", 0.5, -0.5, 0.25, -0.25)               # 2 bins x 2 basis columns


def fnv1a64(data):
    h = 14695981039346656037
    for c in data:
        h = ((h ^ c) * 1099511628211) & 0xFFFFFFFFFFFFFFFF
    return h


write("landmark_model", "tiny_payload", b"\x01" + p)
write("landmark_model", "tiny_file", b"\x00" + b"DDECPR2D" + struct.pack("<IQQ", 1, len(p), fnv1a64(p)) + p)

# .pts: no committed seeds (they would look like the data set's files); tools/fuzz.sh takes
# a few .pts files from the data folder at run time.

# Pixel formats: byte 0 format, width, height, extra stride bytes (u16 each), the buffer.
yuyv = bytes([0]) + struct.pack("<HHH", 4, 2, 0) + bytes(range(16))
write("pixel_format", "yuyv_4x2", yuyv)
write("pixel_format", "yuyv_4x2_padded", bytes([0]) + struct.pack("<HHH", 4, 2, 4) + bytes(range(24)))

# Graphs: a chain with an include's worth of keys, a back edge and an async node.
write("graph_loader", "chain.yaml",
      "max_in_flight: 2\nnodes:\n  - {name: source, type: Counter, params: {count: 5, rate: 0}}\n"
      "  - {name: work, type: Sleep, concurrency: 1, params: {delay_ms: 1}}\n"
      "  - {name: sub, include: sub.yaml}\n"
      "  - {name: learn, type: PassThrough, async: true, queue: 2}\n"
      "  - {name: sink, type: Print, params: {every: 2, prefix: x}}\n"
      "edges:\n  - source.OUT -> work.IN\n  - work.OUT -> sub.IN\n  - sub.OUT -> sink.IN\n"
      "  - sub.OUT -> learn.IN\n")
