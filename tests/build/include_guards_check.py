#!/usr/bin/env python3
"""Every header's include guard is its path: a/b/c.h -> RADISH_A_B_C_H_.

A guard that names another path survives a move unnoticed until two headers
collide. Usage: include_guards_check.py --source_root DIR
"""
import argparse
import os
import re
import sys

ROOTS = ("clients", "index", "proto", "services", "tests")


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--source_root", required=True)
    args = parser.parse_args()
    bad = []
    count = 0
    for top in ROOTS:
        for root, _, files in os.walk(os.path.join(args.source_root, top)):
            for name in sorted(files):
                if not name.endswith(".h"):
                    continue
                path = os.path.join(root, name)
                rel = os.path.relpath(path, args.source_root)
                want = "RADISH_" + re.sub(r"[/.]", "_", rel).upper() + "_"
                text = open(path, encoding="utf-8").read()
                m = re.search(r"#ifndef (\w+)\n#define \1\n", text)
                count += 1
                if not m or m.group(1) != want:
                    got = m.group(1) if m else "no guard"
                    bad.append(f"{rel}: {got}, want {want}")
    for line in bad:
        print(line)
    print(f"{count} headers, {len(bad)} with a guard that is not their path")
    return 1 if bad or count == 0 else 0


if __name__ == "__main__":
    sys.exit(main())
