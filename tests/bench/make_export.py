#!/usr/bin/python3
"""Writes a synthetic `radish export` folder of N records for import benchmarks.

    make_export.py --template EXPORT_DIR --n 100000 --out DIR [--seed 1]

The records are perturbed copies of a real export's (EXPORT_DIR, e.g. of the
300 shapes-dev models, which gives the record's identity and profile), made
as index_bench.cc makes its synthetic items: each copies a parent drawn from
the template and the previous chunk's copies, x = max(0, p * (1 + sigma z)) with
sigma ~ U(0.02, 0.15) per copy and z ~ N(0, 1) per value, clipped to the
largest value of the template's column (the index refuses values outside a
record kind's bounds, and the template's lie inside them). Rows are written
in chunks, so memory stays at a few chunks whatever N is. The folder follows
docs/operations.md "Export format"; ids are "s0000000".., sorted.
"""
import argparse
import json
import os
import shutil

import numpy as np

CHUNK = 10000


def npy_header(rows, cols):
    header = "{'descr': '<f4', 'fortran_order': False, 'shape': (%d, %d), }" % (
        rows, cols)
    # NPY 1.0: magic, version, header length, header padded to 64 bytes.
    pad = 64 - (10 + len(header) + 1) % 64
    header += " " * pad + "\n"
    return b"\x93NUMPY\x01\x00" + len(header).to_bytes(2, "little") + \
        header.encode("latin1")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--template", required=True)
    ap.add_argument("--n", type=int, required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("--seed", type=int, default=1)
    a = ap.parse_args()
    manifest = json.load(open(os.path.join(a.template, "manifest.json")))
    g0 = np.load(os.path.join(a.template, "g.npy"))
    l0 = np.load(os.path.join(a.template, "l.npy"))
    base = np.hstack([g0, l0]).astype(np.float32)
    gs = g0.shape[1]
    ceiling = base.max(axis=0)
    if os.path.exists(a.out):
        shutil.rmtree(a.out)
    os.makedirs(a.out)
    rng = np.random.default_rng(a.seed)
    # Parents: the template's rows and the previous chunk (copies of copies).
    parents_of = base
    with open(os.path.join(a.out, "g.npy"), "wb") as gf, \
            open(os.path.join(a.out, "l.npy"), "wb") as lf, \
            open(os.path.join(a.out, "items.jsonl"), "w") as items:
        gf.write(npy_header(a.n, gs))
        lf.write(npy_header(a.n, base.shape[1] - gs))
        done = 0
        while done < a.n:
            m = min(CHUNK, a.n - done)
            parents = parents_of[rng.integers(0, parents_of.shape[0], m)]
            sigma = rng.uniform(0.02, 0.15, (m, 1)).astype(np.float32)
            z = rng.standard_normal(parents.shape, dtype=np.float32)
            x = np.clip(parents * (1 + sigma * z), 0, ceiling).astype(
                np.float32)
            gf.write(np.ascontiguousarray(x[:, :gs]).tobytes())
            lf.write(np.ascontiguousarray(x[:, gs:]).tobytes())
            for j in range(done, done + m):
                items.write(json.dumps({"id": "s%07d" % j, "metadata": {
                    "class": "c%d" % (j % 100)}, "facts": {}}) + "\n")
            parents_of = np.vstack([base, x])
            done += m
    manifest["count"] = a.n
    json.dump(manifest, open(os.path.join(a.out, "manifest.json"), "w"),
              indent=2)


if __name__ == "__main__":
    main()
