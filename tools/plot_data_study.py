#!/usr/bin/python3
"""Plots tools/data_study.sh's table: validation NME against the number of training faces.

usage: plot_data_study.py DATA_STUDY.csv OUT.png
"""
import csv
import sys

import matplotlib

matplotlib.use('Agg')
import matplotlib.pyplot as plt


def main(table, out):
    rows = list(csv.DictReader(open(table)))
    fig, ax = plt.subplots(figsize=(6.4, 4.0), dpi=110)
    for kind, colour in (('real', '#1f77b4'), ('synthesized', '#d62728')):
        chosen = sorted((int(r['faces']), float(r['mean_nme']), float(r['median_nme'])) for r in rows if r['synthesis'] == kind)
        if not chosen:
            continue
        faces = [c[0] for c in chosen]
        label = 'photos' if kind == 'real' else 'photos + synthesized copies'
        ax.plot(faces, [c[1] for c in chosen], 'o-', color=colour, label=label + ', mean')
        ax.plot(faces, [c[2] for c in chosen], 's--', color=colour, label=label + ', median')
    ax.set_xscale('log')
    ax.set_xlabel('training faces (train split; each also mirrored)')
    ax.set_ylabel('validation NME (% of the eye-corner distance)')
    ax.set_title('2D landmark regressor: error against training data')
    ax.grid(True, which='both', alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out)
    print('wrote', out)


if __name__ == '__main__':
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2])
