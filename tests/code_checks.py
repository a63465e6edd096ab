#!/usr/bin/env python3
# SPDX-License-Identifier: Apache-2.0
"""Checks of the code itself (docs/ARCHITECTURE.md "How the layout is checked"):

  code_checks.py SRC format     every C++ file clean under .clang-format (clang-format-14)
  code_checks.py SRC functions  no function of a process shell, of the CLI or of a core over
                                80 lines (universal-ctags gives each function's first and
                                last line)

Files are the repository's (git ls-files), or, outside a git checkout, the same folders."""
import glob
import os
import shutil
import subprocess
import sys

MAX_LINES = 80
FUNCTION_FILES = ["*/process/*.cpp", "tools/cli/*.cpp", "common/src/*.cpp", "world/src/*.cpp",
                  "agents/src/*.cpp", "decision/src/*.cpp", "eval/src/*.cpp"]


def files(src, patterns):
    try:
        out = subprocess.run(["git", "-C", src, "ls-files"] + patterns, capture_output=True,
                             text=True, check=True).stdout.split()
        if out:
            return out
    except (OSError, subprocess.CalledProcessError):
        pass
    found = []
    for p in patterns:
        found += [os.path.relpath(f, src) for f in glob.glob(os.path.join(src, "**", p), recursive=True)
                  if "/build" not in f]
    return sorted(set(found))


def check_format(src):
    tool = shutil.which("clang-format-14") or shutil.which("clang-format")
    if not tool:
        print("SKIP: no clang-format (Debian package clang-format)")
        return 77
    bad = []
    for f in files(src, ["*.cpp", "*.h"]):
        r = subprocess.run([tool, "--dry-run", "-Werror", os.path.join(src, f)],
                           capture_output=True, text=True)
        if r.returncode != 0:
            bad.append(f)
    if bad:
        print("FAIL: not clean under .clang-format (clang-format-14 -i FILE):\n  " + "\n  ".join(bad))
        return 1
    print("ok: every C++ file is clean under .clang-format")
    return 0


def check_functions(src):
    if not shutil.which("ctags"):
        print("SKIP: no ctags (Debian package universal-ctags)")
        return 77
    long_ones = []
    for f in files(src, FUNCTION_FILES):
        out = subprocess.run(["ctags", "--fields=+ne", "--kinds-c++=f", "-o", "-", os.path.join(src, f)],
                             capture_output=True, text=True).stdout
        for line in out.splitlines():
            parts = line.split("\t")
            fields = dict(p.split(":", 1) for p in parts[3:] if ":" in p)
            if "line" in fields and "end" in fields:
                n = int(fields["end"]) - int(fields["line"]) + 1
                if n > MAX_LINES:
                    long_ones.append("%4d lines: %s:%s %s" % (n, f, fields["line"], parts[0]))
    if long_ones:
        print("FAIL: functions over %d lines:\n  " % MAX_LINES + "\n  ".join(sorted(long_ones, reverse=True)))
        return 1
    print("ok: no function over %d lines in the shells, the CLI and the cores" % MAX_LINES)
    return 0


if __name__ == "__main__":
    src, what = sys.argv[1], sys.argv[2]
    sys.exit({"format": check_format, "functions": check_functions}[what](src))
