#!/usr/bin/python3
"""Measures the eyeball constants of nodes/eyes/gaze.h and the eyeLook facts of gaze.cpp from ICT-FaceKit.

usage: /usr/bin/python3 tests/eyes/measure_ict_eyes.py [ICT_FOLDER]   (default $DDE_DATA_DIR/ict-face-model)
(needs numpy: Debian's python3-numpy)

Model space = ICT's turned 180 degrees about x (x, -y, -z): +x the subject's left, +y down, +z into the head.
Subject's left eye (ICT "Eyeball left", vertices 21451-23020: sclera shell 21451-22220, iris 22221-23020):
- eyeball centre: a sphere least-squares fitted to the sclera shell's back (z > centre - 0.3 cm; three
  rounds, so the cornea bulge is left out),
- pupil: the centroid of the iris vertices that PupilDilate_L moves, and its distance from the centre,
- the centre relative to the eye corners (landmarks 42/45 = vertices 3742/3721),
- eyeLook*_L: how far they move the eyeball vertices (not at all: ICT turns the eyeballs outside the
  blendshapes) and the rotation about the eyeball centre that best explains the lid parts that sit on the
  eyeball (eye occlusion mesh 25047-25198, lacrimal fluid 24591-24794).
"""
import os, sys
import numpy as np

folder = sys.argv[1] if len(sys.argv) > 1 else os.path.join(
    os.environ.get('DDE_DATA_DIR', os.path.join(os.path.dirname(os.path.abspath(__file__)), '../../../shared/data')),
    'ict-face-model')


def load(name):
    with open(os.path.join(folder, name + '.obj')) as f:
        v = np.array([[float(x) for x in line.split()[1:4]] for line in f if line.startswith('v ')])
    return v * np.array([1, -1, -1])


def sphere(P):
    A = np.c_[2 * P, np.ones(len(P))]
    s = np.linalg.lstsq(A, (P ** 2).sum(1), rcond=None)[0]
    c = s[:3]
    return c, np.sqrt(s[3] + c @ c)


def rotation_about(P, Q, c):
    U, S, Vt = np.linalg.svd((P - c).T @ (Q - c))
    d = np.sign(np.linalg.det(Vt.T @ U.T))
    R = Vt.T @ np.diag([1, 1, d]) @ U.T
    return np.degrees(np.arccos(np.clip((np.trace(R) - 1) / 2, -1, 1)))


N = load('generic_neutral_mesh')
sclera, iris = N[21451:22221], N[22221:23021]
c, r = sphere(sclera)
for _ in range(3):
    c, r = sphere(sclera[sclera[:, 2] > c[2] - 0.3])
moved = np.linalg.norm(load('PupilDilate_L')[22221:23021] - iris, axis=1) > 1e-4
pupil = iris[moved].mean(0)
inner, outer = N[3742], N[3721]
mid, width = (inner + outer) / 2, np.linalg.norm(outer - inner)
d = pupil - c
print('corners 42/45: %s %s, width %.3f cm, midpoint %s' % (inner.round(3), outer.round(3), width, mid.round(3)))
print('eyeball centre %s, sclera radius %.3f cm; centre - corner midpoint %s cm' % (c.round(4), r, (c - mid).round(4)))
print('pupil (%d vertices) %s, %.3f cm from the centre; rest direction yaw %.4f rad (%.2f deg, outwards), pitch %.4f rad (%.2f deg, up)' % (
    moved.sum(), pupil.round(4), np.linalg.norm(d), np.arctan2(d[0], -d[2]), np.degrees(np.arctan2(d[0], -d[2])),
    np.arcsin(-d[1] / np.linalg.norm(d)), np.degrees(np.arcsin(-d[1] / np.linalg.norm(d)))))
for look in ('In', 'Out', 'Up', 'Down'):
    M = load('eyeLook%s_L' % look)
    ball = np.abs(M[21451:23021] - N[21451:23021]).max()
    lids = np.r_[24591:24795, 25047:25199]
    print('eyeLook%s_L: eyeball vertices move %.4f cm at most; lid parts on the eyeball turn %.2f deg about its centre' % (
        look, ball, rotation_about(N[lids], M[lids], c)))
