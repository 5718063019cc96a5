#!/usr/bin/env python3
"""Checks that every C++ source is as clang-format leaves it (the project's .clang-format:
Google style, 100 columns).

Usage: check_format.py SOURCE_DIR      names each file clang-format would change, exit 1 if any
       check_format.py --self-test     checks that a misformatted file in a scratch tree is named
       check_format.py --fix SOURCE_DIR formats every source in place
"""
import os
import shutil
import subprocess
import sys
import tempfile

SUFFIXES = (".cpp", ".hpp", ".h", ".cc")
TOPS = ("core", "idl", "runtime", "libs", "components", "cli", "tests", "bench")
SKIP = ("node_modules",)


def clang_format():
    for name in ("clang-format-14", "clang-format"):
        path = shutil.which(name)
        if path:
            return path
    sys.exit("check_format: no clang-format on PATH (scripts/setup.sh installs clang-format-14)")


def sources(root):
    out = []
    for top in TOPS:
        for folder, dirs, files in os.walk(os.path.join(root, top)):
            dirs[:] = sorted(d for d in dirs if d not in SKIP)
            out += [os.path.join(folder, f) for f in sorted(files) if f.endswith(SUFFIXES)]
    return out


def misformatted(root):
    tool = clang_format()
    bad = []
    files = sources(root)
    for i in range(0, len(files), 50):
        batch = files[i:i + 50]
        run = subprocess.run([tool, "--dry-run", "-Werror", "--style=file"] + batch,
                             capture_output=True, text=True, cwd=root)
        if run.returncode != 0:
            named = {line.split(":", 1)[0] for line in run.stderr.splitlines() if ": error:" in line}
            bad += [os.path.relpath(f, root) for f in batch if f in named or os.path.relpath(f, root) in named]
            if not named:
                sys.exit("check_format: clang-format failed: " + run.stderr.strip())
    return bad


def self_test():
    here = os.path.dirname(os.path.abspath(__file__))
    with tempfile.TemporaryDirectory() as root:
        shutil.copy(os.path.join(here, "..", ".clang-format"), root)
        os.makedirs(os.path.join(root, "core"))
        with open(os.path.join(root, "core", "clean.hpp"), "w") as f:
            f.write("#pragma once\n\nint one();\n")
        if misformatted(root):
            print("self-test: a clean file was named:", misformatted(root))
            return 1
        with open(os.path.join(root, "core", "wide.cpp"), "w") as f:
            f.write("int f(int a,int b){return a+b;}  // " + "x" * 120 + "\n")
        found = misformatted(root)
        if found != ["core/wide.cpp"]:
            print("self-test: expected core/wide.cpp named, found", found)
            return 1
        print("self-test: the misformatted file was named, the clean one not")
        return 0


def main(argv):
    if argv[1:] == ["--self-test"]:
        return self_test()
    if len(argv) == 3 and argv[1] == "--fix":
        files = sources(argv[2])
        for i in range(0, len(files), 50):
            subprocess.check_call([clang_format(), "-i", "--style=file"] + files[i:i + 50], cwd=argv[2])
        print(f"formatted {len(files)} sources")
        return 0
    if len(argv) != 2:
        print(__doc__.strip(), file=sys.stderr)
        return 2
    bad = misformatted(argv[1])
    for f in bad:
        print(f"{f}: not as clang-format leaves it (scripts/check_format.py --fix .)")
    if bad:
        return 1
    print(f"every C++ source ({len(sources(argv[1]))}) is as clang-format leaves it")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
