#!/usr/bin/env python3
"""Checks which libraries a program of the build links, from its link line.

`ldd` cannot tell: with --as-needed a library the program never calls is
dropped, so a graphics dependency of radish-index would hide there. The link
line is what the target graph asks for. Reads build.ninja (Ninja) or the
target's link.txt (Makefiles).

  link_libraries_check.py --build_dir B --target radish-index \\
      --forbid OpenMesh --forbid EGL ...   (fails if the link line has any)
      --require OpenMesh ...               (fails unless it has each)
"""
import argparse
import os
import re
import sys


def ninja_link_line(build_dir, target):
    path = os.path.join(build_dir, "build.ninja")
    if not os.path.exists(path):
        return None
    lines = open(path, encoding="utf-8").read().split("\n")
    for i, line in enumerate(lines):
        m = re.match(r"build (\S+): CXX_EXECUTABLE_LINKER\S* ", line)
        if not m or os.path.basename(m.group(1)) != target:
            continue
        for follow in lines[i + 1:]:
            if not follow.startswith("  "):
                break
            key, _, value = follow.strip().partition(" = ")
            if key == "LINK_LIBRARIES":
                return value
        return ""
    return None


def make_link_line(build_dir, target):
    for root, dirs, files in os.walk(build_dir):
        if os.path.basename(root) == target + ".dir" and "link.txt" in files:
            return open(os.path.join(root, "link.txt"), encoding="utf-8").read()
    return None


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--build_dir", required=True)
    parser.add_argument("--target", required=True)
    parser.add_argument("--forbid", action="append", default=[],
                        help="a library name (case-insensitive) that must not "
                        "be linked, e.g. OpenMesh, EGL, png")
    parser.add_argument("--require", action="append", default=[],
                        help="a library name that must be linked")
    args = parser.parse_args()

    line = ninja_link_line(args.build_dir, args.target)
    if line is None:
        line = make_link_line(args.build_dir, args.target)
    if line is None:
        print(f"no link line for {args.target} in {args.build_dir}")
        return 1
    # One entry per library: -lfoo, /path/libfoo.so or .a, or a bare file.
    libraries = [os.path.basename(item) for item in line.split()
                 if item.startswith("-l") or re.search(r"\.(so|a)(\.|$)", item)]
    failures = []
    for name in args.forbid:
        hits = [lib for lib in libraries if name.lower() in lib.lower()]
        if hits:
            failures.append(f"{args.target} links {name}: {', '.join(hits)}")
    for name in args.require:
        if not any(name.lower() in lib.lower() for lib in libraries):
            failures.append(f"{args.target} does not link {name}")
    for failure in failures:
        print(failure)
    if not failures:
        print(f"{args.target}: {len(libraries)} libraries, as expected")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
