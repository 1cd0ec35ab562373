#!/usr/bin/python3
"""The per-frame table of `expression_study clip` beside MediaPipe's reference (docs/expressions.md).

usage: expression_study.py STUDY.csv REF.csv.gz
On MediaPipe's smile frames (its mouthSmile mean in its top decile) against its calm frames
(bottom half), and on its blink frames (eyeBlink above 0.4) against open-eyed frames (below
0.1): the landmark measure, the regressed e (before post-processing), the post-processed e and
the displacements D at the mouth corners / eyelids, as means; and the correlations with
MediaPipe's curve over the whole clip.
"""
import gzip
import sys

import numpy as np


def read_reference(path):
    lines = (gzip.open(path, 'rt') if path.endswith('.gz') else open(path)).read().splitlines()
    names = lines[0].split(',')[3:3 + 52]
    out = {}
    for line in lines[1:]:
        r = line.split(',')
        if r[2] in ('', '-1') or int(r[2]) != 0:
            continue
        out[int(r[0])] = dict(zip(names, map(float, r[3:3 + 52])))
    return out


def main():
    study, ref = sys.argv[1], read_reference(sys.argv[2])
    lines = open(study).read().splitlines()
    head = lines[0].split(',')
    rows = [dict(zip(head, map(float, l.split(',')))) for l in lines[1:]]
    rows = [r for r in rows if int(r['frame']) in ref]
    col = lambda k: np.array([r[k] for r in rows])
    mp = lambda k: np.array([ref[int(r['frame'])][k] for r in rows])
    smile = 0.5 * (mp('mouthSmileLeft') + mp('mouthSmileRight'))
    blink = np.maximum(mp('eyeBlinkLeft'), mp('eyeBlinkRight'))
    groups = [
        ('smile', smile >= np.percentile(smile, 90), smile <= np.percentile(smile, 50),
         ['mouth_width', 'raw_mouthSmile_L', 'raw_mouthSmile_R', 'post_mouthSmile_L', 'post_mouthSmile_R', 'd_mouth'],
         smile),
        ('blink', blink > 0.4, blink < 0.1,
         ['eye_open_r', 'eye_open_l', 'raw_eyeBlink_L', 'raw_eyeBlink_R', 'post_eyeBlink_L', 'post_eyeBlink_R', 'd_lids'],
         blink),
    ]
    print('frames %d' % len(rows))
    for name, on, off, keys, curve in groups:
        print('%s: %d frames of MediaPipe\'s %s against %d calm ones (MediaPipe %.2f vs %.2f)' % (
            name, on.sum(), name, off.sum(), curve[on].mean(), curve[off].mean()))
        for k in keys:
            v = col(k)
            c = np.corrcoef(v, curve)[0, 1] if v.std() > 1e-9 else float('nan')
            spread = (np.percentile(v, 95) - np.percentile(v, 5)) / max(1e-9, np.percentile(curve, 95) - np.percentile(curve, 5))
            print('  %-18s %.3f vs %.3f  (corr with MediaPipe %.2f, p5..p95 spread %.2fx its)' % (k, v[on].mean(), v[off].mean(), c, spread))


if __name__ == '__main__':
    main()
