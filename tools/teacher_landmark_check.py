#!/usr/bin/env python3
"""The tracker's landmarks against teacher labels of clips it never trained on, by region
(docs/expressions.md, stage 14):

    build/dde label video CLIP --mediapipe MP.csv.gz --out FRAMES/KEY     # per check clip, outside the repo
    tools/expressive_check.sh RUN [--set ...]                             # the tracker's RUN/KEY.jsonl
    tools/teacher_landmark_check.py FRAMES RUN [RUN2 ...]

For each clip folder FRAMES/KEY (index.tsv and FRAME.pts from `dde label video`) with
RUN/KEY.jsonl, the tracker's landmarks are moved into the label crops' pixels (index.tsv's x0,
y0, scale) and compared with the labels: the mean point error over the labels' outer eye-corner
distance, per region, and the inner-lip opening's correlation with the labelled one. One line
per clip and run, then the median over clips per run."""
import glob, json, os, sys
import numpy as np

REGIONS = {'jaw': range(0, 17), 'brows': range(17, 27), 'nose': range(27, 36), 'eyes': range(36, 48),
           'mouth': range(48, 68), 'inner lips': range(60, 68)}


def read_pts(path):
    lines = open(path).read().split('{')[1].split('}')[0].split()
    return np.array(lines, float).reshape(-1, 2)


def opening(p):
    width = np.linalg.norm(p[54] - p[48])
    gap = sum(np.linalg.norm(p[a] - p[b]) for a, b in ((61, 67), (62, 66), (63, 65))) / 3
    return gap / width if width > 0 else 0.0


def tracked_frames(frames, jsonl):
    """(frame name, the tracker's 68 landmarks moved into that frame's label crop) for each
    recorded frame with a face that FRAMES (a `dde label video` folder) labelled."""
    index = {}
    for line in open(os.path.join(frames, 'index.tsv')).read().splitlines()[1:]:
        f = line.split('\t')
        index[f[0]] = (float(f[4]), float(f[5]), float(f[6]))
    for line in open(jsonl):
        record = json.loads(line)
        name = '%05d' % record['frame']
        if name in index and record['faces']:
            x0, y0, s = index[name]
            yield name, (np.array(record['faces'][0]['landmarks'], float) - [x0, y0]) * s


def clip_errors(frames, jsonl):
    errors = {r: [] for r in REGIONS}
    ours, theirs = [], []
    for name, tracked in tracked_frames(frames, jsonl):
        label = read_pts(os.path.join(frames, name + '.pts'))
        eyes = np.linalg.norm(label[36] - label[45])
        distance = np.linalg.norm(tracked - label, axis=1) / eyes
        for region, points in REGIONS.items():
            errors[region].append(distance[list(points)].mean())
        ours.append(opening(tracked)), theirs.append(opening(label))
    if len(ours) < 3:
        return None
    row = {r: 100 * np.mean(v) for r, v in errors.items()}
    row['opening r'] = np.corrcoef(ours, theirs)[0, 1]
    row['frames'] = len(ours)
    return row


def main():
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    frames_root, runs = sys.argv[1], sys.argv[2:]
    columns = list(REGIONS) + ['opening r']
    print('%-44s %-24s' % ('clip', 'run') + ''.join('%11s' % c for c in columns))
    table = {run: [] for run in runs}
    for frames in sorted(glob.glob(os.path.join(frames_root, '*/'))):
        key = os.path.basename(frames.rstrip('/'))
        for run in runs:
            jsonl = os.path.join(run, key + '.jsonl')
            row = clip_errors(frames, jsonl) if os.path.exists(jsonl) else None
            if row is None:
                continue
            table[run].append(row)
            print('%-44s %-24s' % (key[:44], os.path.basename(run.rstrip('/'))[:24]) +
                  ''.join('%10.2f%s' % (row[c], '' if c == 'opening r' else '%') for c in columns))
    print('median over clips:')
    for run, rows in table.items():
        if rows:
            print('%-44s %-24s' % ('', os.path.basename(run.rstrip('/'))[:24]) +
                  ''.join('%10.2f%s' % (np.median([r[c] for r in rows]), '' if c == 'opening r' else '%')
                          for c in columns))


if __name__ == '__main__':
    main()
