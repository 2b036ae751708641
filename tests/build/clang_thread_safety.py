#!/usr/bin/python3
"""clang's -Wthread-safety over radish's own translation units.

usage: clang_thread_safety.py --clang CLANG --compile_commands FILE
                              --source_root DIR [--jobs N] [--dirs a,b,c]
                              [--known_failing FILE]

gcc, which builds radish, ignores the ABSL_GUARDED_BY / ABSL_*_LOCKS_REQUIRED
annotations; this runs clang -fsyntax-only -Wthread-safety -Werror on every
entry of compile_commands.json whose file lies under the given directories of
the source root and which uses an annotation (itself or through a project
header), with the entry's own flags. It first checks that the analysis
catches a known violation, so a broken setup cannot pass silently. Units in
--known_failing may fail (they are being fixed); the check fails when one of
them passes, so the list can only shrink.
Exit 0: no violation; 1: violations (printed); 2: usage or setup error.
"""
import argparse
import concurrent.futures
import json
import os
import re
import shlex
import subprocess
import sys
import tempfile

FLAGS = ["-fsyntax-only", "-Wthread-safety", "-Werror=thread-safety",
         "-Wno-unknown-warning-option", "-Wno-unused-command-line-argument"]

# A guarded member written without its lock: the analysis must refuse it.
VIOLATION = """
#include "absl/base/thread_annotations.h"
#include "index/sync.h"
struct Counter {
  radish::index::Mutex mu;
  int n ABSL_GUARDED_BY(mu) = 0;
  void Bump() { ++n; }
};
"""


ANNOTATION = re.compile(r"\bABSL_(GUARDED_BY|PT_GUARDED_BY|EXCLUSIVE_LOCKS_REQUIRED|"
                        r"SHARED_LOCKS_REQUIRED|LOCKS_EXCLUDED|ACQUIRED_BEFORE|"
                        r"ACQUIRED_AFTER|LOCKABLE|SCOPED_LOCKABLE|"
                        r"EXCLUSIVE_LOCK_FUNCTION|SHARED_LOCK_FUNCTION|UNLOCK_FUNCTION)\b")
INCLUDE = re.compile(r'^\s*#\s*include\s+"([^"]+)"', re.M)


def annotated(path, root, memo):
    """Whether `path` or a project header it includes (transitively) carries
    a thread-safety annotation: only such units can break the analysis."""
    if path in memo:
        return memo[path]
    memo[path] = False  # include cycles
    try:
        text = open(path, errors="replace").read()
    except OSError:
        return False
    found = bool(ANNOTATION.search(text)) or any(
        annotated(os.path.join(root, inc), root, memo)
        for inc in INCLUDE.findall(text)
        if os.path.exists(os.path.join(root, inc)))
    memo[path] = found
    return found


def clang_args(entry, clang):
    """The entry's command with clang, without the output and -c."""
    args = entry["arguments"] if "arguments" in entry else shlex.split(entry["command"])
    out, skip = [], False
    for a in args[1:]:
        if skip:
            skip = False
            continue
        if a == "-o":
            skip = True
            continue
        if a == "-c" or os.path.basename(a) in ("ccache",) or a.endswith(("c++", "g++")):
            continue
        out.append(a)
    return [clang] + FLAGS + out


def check(entry, clang):
    r = subprocess.run(clang_args(entry, clang), cwd=entry["directory"],
                       capture_output=True, text=True)
    return entry["file"], r.returncode, r.stderr


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--clang", required=True)
    p.add_argument("--compile_commands", required=True)
    p.add_argument("--source_root", required=True)
    p.add_argument("--jobs", type=int, default=2)
    p.add_argument("--dirs", default="index,services,clients")
    p.add_argument("--known_failing", default="",
                   help="units (paths from the source root) that fail today")
    a = p.parse_args()
    try:
        entries = json.load(open(a.compile_commands))
    except OSError as e:
        print(f"cannot read {a.compile_commands}: {e}", file=sys.stderr)
        return 2
    root = os.path.realpath(a.source_root)
    dirs = [os.path.join(root, d) + os.sep for d in a.dirs.split(",")]
    mine = [e for e in entries
            if any(os.path.realpath(os.path.join(e["directory"], e["file"])).startswith(d)
                   for d in dirs)]
    if not mine:
        print("no translation units found under " + ", ".join(dirs), file=sys.stderr)
        return 2
    memo = {}
    known = set()
    if a.known_failing:
        for line in open(a.known_failing):
            line = line.split("#")[0].strip()
            if line:
                known.add(os.path.join(root, line))
    checked = [e for e in mine
               if annotated(os.path.realpath(os.path.join(e["directory"], e["file"])), root, memo)]
    # The analysis is on: a violation with the same flags must fail.
    with tempfile.NamedTemporaryFile("w", suffix=".cc", delete=False) as f:
        f.write(VIOLATION)
    probe = dict(mine[0], file=f.name)
    if "arguments" in probe:
        probe["arguments"] = [x if x != mine[0]["file"] else f.name for x in probe["arguments"]]
    else:
        probe["command"] = probe["command"].replace(mine[0]["file"], f.name)
    _, rc, err = check(probe, a.clang)
    os.unlink(f.name)
    if rc == 0 or "thread-safety" not in err:
        print("the known violation was not reported; is the analysis on?\n" + err,
              file=sys.stderr)
        return 2
    failed, still_known, fixed = 0, 0, []
    with concurrent.futures.ThreadPoolExecutor(a.jobs) as pool:
        for path, rc, err in pool.map(lambda e: check(e, a.clang), checked):
            real = os.path.realpath(path)
            if rc != 0 and real in known:
                still_known += 1
            elif rc != 0:
                failed += 1
                print(f"--- {path}\n{err}")
            elif real in known:
                fixed.append(os.path.relpath(real, root))
    print(f"{len(checked)} of {len(mine)} translation units use annotations; "
          f"{failed} new with errors, {still_known} known (--known_failing)")
    if fixed:
        # The list only shrinks: a unit that passes leaves it.
        print("now passing, remove from the known list: " + ", ".join(fixed))
        return 1
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
