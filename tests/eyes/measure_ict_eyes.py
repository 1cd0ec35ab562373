#!/usr/bin/python3
"""Measures the eyeball constants of nodes/eyes/gaze.cpp from the ICT-FaceKit meshes.

usage: /usr/bin/python3 tests/eyes/measure_ict_eyes.py [ICT_FOLDER]   (default $DDE_DATA_DIR/ict-face-model)

Model space = ICT's turned 180 degrees about x (x, -y, -z): +x subject's left, +y down, +z into the head.
Per eye (ICT "left" = the subject's left, +x):
- pivot: the rotation centre of the eyeball vertices (sclera + iris) under eyeLook{In,Out,Up,Down}
  (Kabsch rotation R per shape, centre c from (I - R) c = mean(p') - R mean(p), least squares over the four),
- rotation angle of each eyeLook shape at weight 1 (the Kabsch rotation's angle and its axis),
- radius: mean distance pivot -> sclera vertices; pupil: centroid of the iris vertices PupilDilate moves,
  its distance from the pivot (where the pupil sits on the eye's surface),
- the pivot relative to the eye corners (landmarks 36/39 = vertices 1507/1528, 42/45 = 3742/3721):
  offset from the corner midpoint, in cm and in units of the corner distance.
"""
import os, sys
import numpy as np

folder = sys.argv[1] if len(sys.argv) > 1 else os.path.join(
    os.environ.get('DDE_DATA_DIR', os.path.join(os.path.dirname(__file__), '../../../shared/data')), 'ict-face-model')


def load(name):
    v = []
    with open(os.path.join(folder, name + '.obj')) as f:
        for line in f:
            if line.startswith('v '):
                v.append([float(x) for x in line.split()[1:4]])
    v = np.array(v)
    return v * np.array([1, -1, -1])  # ICT -> model space


def kabsch(P, Q):
    pm, qm = P.mean(0), Q.mean(0)
    H = (P - pm).T @ (Q - qm)
    U, S, Vt = np.linalg.svd(H)
    d = np.sign(np.linalg.det(Vt.T @ U.T))
    R = Vt.T @ np.diag([1, 1, d]) @ U.T
    return R, pm, qm


def angle_axis(R):
    a = np.arccos(np.clip((np.trace(R) - 1) / 2, -1, 1))
    axis = np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]])
    return a, axis / (np.linalg.norm(axis) + 1e-12)


neutral = load('generic_neutral_mesh')
dilate = {'L': load('PupilDilate_L'), 'R': load('PupilDilate_R')}
eyes = {'L': (np.arange(21451, 23021), np.arange(21451, 22221), np.arange(22221, 23021), (3742, 3721)),
        'R': (np.arange(23021, 24591), np.arange(23021, 23791), np.arange(23791, 24591), (1528, 1507))}
for side, (ball, sclera, iris, corners) in eyes.items():
    A, b, rots = [], [], {}
    for look in ('In', 'Out', 'Up', 'Down'):
        moved = load('eyeLook%s_%s' % (look, side))
        P, Q = neutral[ball], moved[ball]
        R, pm, qm = kabsch(P, Q)
        A.append(np.eye(3) - R)
        b.append(qm - R @ pm)
        rots[look] = R
    c = np.linalg.lstsq(np.vstack(A), np.concatenate(b), rcond=None)[0]
    radius = np.linalg.norm(neutral[sclera] - c, axis=1)
    moved = np.linalg.norm(dilate[side][iris] - neutral[iris], axis=1) > 1e-5
    pupil = neutral[iris][moved].mean(0)
    inner, outer = neutral[corners[0]], neutral[corners[1]]
    mid, width = (inner + outer) / 2, np.linalg.norm(outer - inner)
    print('eye %s (subject\'s %s): pivot %s cm, sclera radius mean %.3f (min %.3f max %.3f) cm' % (
        side, 'left' if side == 'L' else 'right', np.round(c, 4), radius.mean(), radius.min(), radius.max()))
    print('  pupil centroid %s, %.3f cm from the pivot, direction %s; %d pupil vertices' % (
        np.round(pupil, 4), np.linalg.norm(pupil - c), np.round((pupil - c) / np.linalg.norm(pupil - c), 3), moved.sum()))
    print('  corners inner %s outer %s, width %.3f cm; pivot - corner midpoint %s cm = %s widths' % (
        np.round(inner, 3), np.round(outer, 3), width, np.round(c - mid, 4), np.round((c - mid) / width, 4)))
    for look, R in rots.items():
        a, axis = angle_axis(R)
        g = R @ ((pupil - c) / np.linalg.norm(pupil - c))
        print('  eyeLook%s_%s: %.2f deg about %s; gaze yaw %+.2f pitch %+.2f deg (yaw atan2(x,-z), pitch atan2(-y, hypot))' % (
            look, side, np.degrees(a), np.round(axis, 3),
            np.degrees(np.arctan2(g[0], -g[2])), np.degrees(np.arctan2(-g[1], np.hypot(g[0], g[2])))))
