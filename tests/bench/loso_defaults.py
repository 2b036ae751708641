#!/usr/bin/python3
"""Leave-one-set-out check of the default's parameters (docs/retrieval.md).

usage: loso_defaults.py DUMP_DIR [--shared ../shared]

DUMP_DIR holds <set>.rec.f32 and <set>.perm.i32 for dev, rot and dev2, written by
    build/tests/bench/feature_dump --record --meshes M --models L --out DUMP_DIR/<set>
(the rotated meshes from shapes-dev-rotated/make_rotated.py). For every (harmonic
scale s, local weight w, context k) of a grid it scores the default's distance
(minimum over the 48 cube poses of 2((1-w) d_g/M_g + w d_l/M_l), contextual
ranking over k) on each set by spec §4, then, for each set held out, picks the
setting with the best mean DCG on the other two and scores it on the held-out
one. Needs python3-numpy. The metrics equal radish eval's (checked against the
baselines' metrics.json).
"""
import argparse
import itertools

import numpy as np

CUBE = 54          # 6 faces x 3 x 3 cells
HARMONICS = 256    # 16 shells x 16 bands
SETS = {"dev": ("shapes-dev", "shapes-dev"), "rot": ("shapes-dev-rotated", "shapes-dev-rotated"),
        "dev2": ("shapes-dev2", "shapes-dev2")}


def labels(shared, s):
    folder, cla = SETS[s]
    lines = [l.strip() for l in open(f"{shared}/data/{folder}/{cla}.cla") if l.strip()]
    lab, i = {}, 2
    while i < len(lines):
        _, _, count = lines[i].split()
        name = lines[i].split()[0]
        for j in range(int(count)):
            lab[lines[i + 1 + j]] = name
        i += 1 + int(count)
    models = [l.strip() for l in open(f"{shared}/data/{folder}/models.txt") if l.strip()]
    return np.array([lab[m] for m in models])


def metrics(D, lab):
    """NN, FT, ST, E, DCG, AP (spec §4; ties by list order)."""
    out = []
    for i in range(len(lab)):
        C = (lab == lab[i]).sum()
        if C < 2:
            continue
        idx = [j for j in np.argsort(D[i], kind="stable") if j != i]
        hit = (lab[idx] == lab[i]).astype(float)
        h32 = hit[:32].sum()
        P, R = h32 / 32, h32 / (C - 1)
        disc = np.ones(len(hit))
        disc[1:] = 1 / np.log2(np.arange(2, len(hit) + 1))
        dcg = (hit * disc).sum() / (1 + sum(1 / np.log2(j) for j in range(2, C)))
        cum = np.cumsum(hit)
        rec, prec = cum / (C - 1), cum / np.arange(1, len(hit) + 1)
        ap = np.mean([prec[rec >= l - 1e-12].max() for l in np.arange(1, 21) * 0.05])
        out.append([hit[0], hit[:C - 1].sum() / (C - 1), hit[:2 * (C - 1)].sum() / (C - 1),
                    2 * P * R / (P + R) if h32 else 0, dcg, ap])
    return np.mean(out, axis=0)


def pose_distances(dump, s, n):
    R = np.fromfile(f"{dump}/{s}.rec.f32", dtype="<f4").reshape(n, -1).astype(np.float64)
    perm = np.fromfile(f"{dump}/{s}.perm.i32", dtype="<i4").reshape(48, -1)
    cube, sh, loc = R[:, :CUBE], R[:, CUBE:CUBE + HARMONICS], R[:, CUBE + HARMONICS:]
    pc, pl = perm[:, :CUBE], perm[:, CUBE + HARMONICS:] - (CUBE + HARMONICS)
    Dc, Dl = np.zeros((n, n, 48)), np.zeros((n, n, 48))
    for i in range(n):
        Dc[i] = np.abs(cube[i][pc][None] - cube[:, None, :]).sum(2)
        Dl[i] = np.abs(loc[i][pl][None] - loc[:, None, :]).mean(2)
    # The record stores the energies times 4 (the default's scale): undo it.
    Dsh = np.array([np.abs(sh - sh[i]).sum(1) for i in range(n)]) / 4
    return Dc, Dl, Dsh


def distance(Dc, Dl, Dsh, scale, w):
    Dg = (Dc + scale * Dsh[:, :, None]) / (CUBE + HARMONICS)
    return (2 * ((1 - w) * Dg / Dg[:, :, 0].max() + w * Dl / Dl[:, :, 0].max())).min(2)


def context(D, k):
    r = np.sort(D + np.diag(np.full(len(D), np.inf)), axis=1)[:, :k].mean(1)
    return D / np.sqrt(np.outer(r, r))


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("dump")
    ap.add_argument("--shared", default="../shared")
    a = ap.parse_args()
    sets = list(SETS)
    labs = {s: labels(a.shared, s) for s in sets}
    dist = {s: pose_distances(a.dump, s, len(labs[s])) for s in sets}
    grid = list(itertools.product([0, 1, 2, 4, 6], [0.5, 0.6, 0.7, 0.8], [10, 20, 40]))
    res = {}
    for c in grid:
        for s in sets:
            res[c + (s,)] = metrics(context(distance(*dist[s], c[0], c[1]), c[2]), labs[s])
        print("s=%g w=%g k=%d  " % c + "  ".join(
            "%s NN %.3f DCG %.3f" % (s, res[c + (s,)][0], res[c + (s,)][4]) for s in sets),
            " mean DCG %.3f" % np.mean([res[c + (s,)][4] for s in sets]), flush=True)
    for held in sets:
        train = [s for s in sets if s != held]
        best = max(grid, key=lambda c: np.mean([res[c + (s,)][4] for s in train]))
        print("held out %s: chosen on %s s=%g w=%g k=%d, held-out NN FT ST E DCG AP %s"
              % ((held, "+".join(train)) + best + (" ".join("%.3f" % x for x in res[best + (held,)]),)))


if __name__ == "__main__":
    main()
