#!/usr/bin/python3
"""How tight the pose-invariant key's bound is on real records (docs/performance.md).

usage: pose_key_bound.py DUMP_PREFIX [DUMP_PREFIX ...]

Each DUMP_PREFIX has .rec.f32 and .perm.i32 written by
    build/tests/bench/feature_dump --record --meshes M --models L --out DUMP_PREFIX
For the default record (G 310, L 936) and w = 0.6 it prints the mean ratio of
the key distance (index/search/pose_group.h: each orbit of coordinates under
the pose group sorted) to the minimum over the 48 poses, whether the bound
ever fails, and how often the exact top 10 lies within the key's top C.
Needs python3-numpy.
"""
import sys

import numpy as np

G, L, W = 310, 936, 0.6


def orbits(perm):
    parent = list(range(perm.shape[1]))

    def root(a):
        while parent[a] != a:
            parent[a] = parent[parent[a]]
            a = parent[a]
        return a

    for p in perm:
        for i, j in enumerate(p):
            a, b = root(i), root(int(j))
            if a != b:
                parent[max(a, b)] = min(a, b)
    groups = {}
    for i in range(perm.shape[1]):
        groups.setdefault(root(i), []).append(i)
    return [np.array(g) for g in groups.values() if len(g) > 1]


def components(a, b):
    return (np.abs(a[:, None, :G] - b[None, :, :G]).mean(-1),
            np.abs(a[:, None, G:] - b[None, :, G:]).mean(-1))


def main(prefix):
    perm = np.fromfile(prefix + ".perm.i32", dtype=np.int32).reshape(-1, G + L)
    rec = np.fromfile(prefix + ".rec.f32", dtype=np.float32).reshape(-1, G + L)
    key = rec.copy()
    for o in orbits(perm):
        key[:, o] = np.sort(rec[:, o], axis=1)
    dg, dl = zip(*(components(rec, rec[:, p]) for p in perm))
    dg, dl = np.array(dg), np.array(dl)
    mg, ml = dg[0].max(), dl[0].max()
    exact = (2 * ((1 - W) * dg / mg + W * dl / ml)).min(0)
    kg, kl = components(key, key)
    bound = 2 * ((1 - W) * kg / mg + W * kl / ml)
    off = exact > 0
    print(f"{prefix}: {len(rec)} records; bound > exact {int((bound > exact + 1e-5).sum())} "
          f"times; mean bound / exact {np.mean(bound[off] / exact[off]):.3f}")
    for c in (10, 20, 40, 80):
        hits = [len(set(np.argsort(exact[i], kind="stable")[:11]) &
                    set(np.argsort(bound[i], kind="stable")[:c + 1])) / 11
                for i in range(len(rec))]
        print(f"  exact top 10 (and the query) within the key's top {c}: {np.mean(hits):.3f}")


if __name__ == "__main__":
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    for p in sys.argv[1:]:
        main(p)
