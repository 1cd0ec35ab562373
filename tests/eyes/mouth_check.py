#!/usr/bin/env python3
"""The mouth reader (nodes/eyes/mouth.h) against teacher labels of clips it never saw, beside the
tracker's own landmarks (models/expressions.md, "jawOpen from the mouth's pixels"):

    build/dde label video CLIP --mediapipe MP.csv.gz --out FRAMES/KEY      # per check clip, outside the repo
    tools/expressive_check.sh RUN                                          # the tracker's RUN/KEY.jsonl
    tests/eyes/mouth_check.py build/mouth.bin FRAMES RUN WORK

For each clip folder FRAMES/KEY with RUN/KEY.jsonl, the tracker's landmarks are moved into the
label crops' pixels (index.tsv's x0, y0, scale) and written as WORK/KEY/*.pts beside links to the
crops; build/tests/eyes/mouth_eval reads the mouth at the labels' corners and at the tracker's.
Printed: per clip and pooled, the correlation with the labelled inner-lip opening and the mean
|error| on closed (< 0.05), half and wide (>= 0.25) mouths, of the reading (at both placements)
and of the tracker's landmarks."""
import glob, json, os, subprocess, sys
import numpy as np

EVAL = os.path.join(os.path.dirname(__file__), '..', '..', 'build', 'tests', 'eyes', 'mouth_eval')
RANGES = ((0, .05, 'closed'), (.05, .25, 'half'), (.25, 9, 'wide'))


def tracker_pts(jsonl, frames, out):
    idx = {}
    for line in open(os.path.join(frames, 'index.tsv')).read().splitlines()[1:]:
        f = line.split('\t')
        idx[f[0]] = (float(f[4]), float(f[5]), float(f[6]))
    os.makedirs(out, exist_ok=True)
    for line in open(jsonl):
        r = json.loads(line)
        name = '%05d' % r['frame']
        if name not in idx or not r['faces']:
            continue
        x0, y0, s = idx[name]
        with open(os.path.join(out, name + '.pts'), 'w') as f:
            f.write('version: 1\nn_points: 68\n{\n' + ''.join(
                '%.3f %.3f\n' % ((x - x0) * s, (y - y0) * s) for x, y in r['faces'][0]['landmarks']) + '}\n')
        link = os.path.join(out, name + '.jpg')
        if not os.path.lexists(link):
            os.symlink(os.path.abspath(os.path.join(frames, name + '.jpg')), link)


def read(model, folder, tsv):
    subprocess.run([EVAL, model, folder, tsv], check=True, stdout=subprocess.DEVNULL)
    rows = [l.split('\t') for l in open(tsv).read().splitlines()[1:]]
    return {os.path.basename(n): (float(l), float(r)) for n, l, r in rows}


def corr(a, b):
    m = np.isfinite(a) & np.isfinite(b)
    return np.corrcoef(a[m], b[m])[0, 1] if m.sum() > 2 else float('nan')


def summary(label, x):
    s = 'r %.2f' % corr(label, x)
    for lo, hi, name in RANGES:
        m = (label >= lo) & (label < hi) & np.isfinite(x)
        if m.any():
            s += ', %s %.3f (|err| %.3f)' % (name, x[m].mean(), np.abs(x[m] - label[m]).mean())
    return s


def main():
    if len(sys.argv) != 5:
        sys.exit(__doc__)
    model, frames_root, run, work = sys.argv[1:]
    pooled = {}
    for frames in sorted(glob.glob(os.path.join(frames_root, '*/'))):
        key = os.path.basename(frames.rstrip('/'))
        jsonl = os.path.join(run, key + '.jsonl')
        if not os.path.exists(jsonl):
            continue
        tracker_pts(jsonl, frames, os.path.join(work, key))
        at_labels = read(model, frames, os.path.join(work, key + '.labels.tsv'))
        at_tracker = read(model, os.path.join(work, key), os.path.join(work, key + '.tracker.tsv'))
        names = sorted(set(at_labels) & set(at_tracker))
        label = np.array([at_labels[n][0] for n in names])
        cols = {'reading at the labels\' corners': np.array([at_labels[n][1] for n in names]),
                'reading at the tracker\'s corners': np.array([at_tracker[n][1] for n in names]),
                'the tracker\'s landmarks': np.array([at_tracker[n][0] for n in names])}
        print('%s: %d frames, labelled p95 %.2f' % (key, len(names), np.percentile(label, 95)))
        for c, x in cols.items():
            print('  %-34s %s' % (c, summary(label, x)))
            pooled.setdefault(c, []).append((label, x))
    print('pooled over the clips (median of the clips\' correlations):')
    for c, v in pooled.items():
        label, x = np.concatenate([a for a, _ in v]), np.concatenate([b for _, b in v])
        print('  %-34s %s (median r %.3f)' % (c, summary(label, x), np.median([corr(a, b) for a, b in v])))


if __name__ == '__main__':
    main()
