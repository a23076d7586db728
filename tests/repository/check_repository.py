#!/usr/bin/env python3
"""The repository stands alone and stays small enough to travel (docs/testing.md).

Fails (exit 1, one line per finding) when
  - the tracked tree is larger than LIMIT_BYTES (40 MB), or
  - a tracked text file refers to a path outside the repository: a relative path that climbs
    above the repository root from the file's own folder (a sibling folder of the checkout), an
    absolute path into the development machine's work folders, or the specification and notes
    that only the developers' machine has beside the checkout.

    check_repository.py [ROOT]      (default: the repository holding this file)
    check_repository.py --self-test  the checks themselves, on a made-up tree that breaks each

Tracked files are `git ls-files`; outside a git checkout, every file but build outputs.
"""
import os
import re
import subprocess
import sys

LIMIT_BYTES = 40_000_000
# Paths that name the developers' machine rather than the repository.
# (Spelled in pieces, so that this file names none of them itself.)
SIBLING = "sha" + "red"
FOREIGN = [
    re.compile(r"/work/(main|" + SIBLING + r")\b"),
    re.compile(r"(?<![\w.-])" + SIBLING + r"/(SPEC|STYLE|paper|notes|bench|hooks)\b"),
    re.compile(r"(?<![\w./-])(SPEC|STYLE)\.md\b"),
]
RELATIVE = re.compile(r"(?<![\w./-])((?:\.\./)+)([\w.$-]*)")
BINARY_SUFFIXES = (".pt", ".png", ".gz", ".xz", ".svg", ".pdf")


def tracked_files(root):
    try:
        out = subprocess.run(["git", "-C", root, "ls-files", "-z"], check=True, capture_output=True).stdout
        return [f for f in out.decode().split("\0") if f]
    except (OSError, subprocess.CalledProcessError):
        files = []
        for folder, dirs, names in os.walk(root):
            dirs[:] = [d for d in dirs if not (d.startswith("build") or d in (".git", "runs"))]
            files += [os.path.relpath(os.path.join(folder, n), root) for n in names]
        return files


def escapes(root, file, climb, rest):
    """True when `climb + rest`, read from the file's folder, lands outside the root."""
    target = os.path.normpath(os.path.join(root, os.path.dirname(file), climb + rest))
    return os.path.relpath(target, root).startswith("..")


def check(root, limit=LIMIT_BYTES):
    """The findings for the tree at root (empty when it passes), and its tracked size."""
    findings = []
    total = 0
    for file in tracked_files(root):
        path = os.path.join(root, file)
        if not os.path.isfile(path):
            continue  # deleted in the working tree, not yet committed
        total += os.path.getsize(path)
        if file.endswith(BINARY_SUFFIXES):
            continue
        with open(path, "rb") as f:
            data = f.read()
        if b"\0" in data[:8192]:
            continue
        text = data.decode("utf-8", errors="replace")
        for number, line in enumerate(text.splitlines(), 1):
            if "#include" in line:
                continue
            for pattern in FOREIGN:
                m = pattern.search(line)
                if m:
                    findings.append(f"{file}:{number}: refers to '{m.group(0)}', which is not in the repository")
            for m in RELATIVE.finditer(line):
                if escapes(root, file, m.group(1), m.group(2)):
                    findings.append(f"{file}:{number}: '{m.group(0)}' climbs out of the repository")
    if total > limit:
        findings.append(f"the tracked tree is {total / 1e6:.1f} MB, above the limit of {limit / 1e6:.0f} MB")
    return findings, total


def self_test():
    """Each rule must catch what it is for and pass what is allowed."""
    import tempfile
    with tempfile.TemporaryDirectory() as root:
        def write(name, text):
            os.makedirs(os.path.dirname(os.path.join(root, name)) or root, exist_ok=True)
            with open(os.path.join(root, name), "w") as f:
                f.write(text)
        write("src/ok.h", "// the plugin in ../lib/autowpt from the executable; bench/data/x.json\n")
        write("tests/ok.cpp", '#include "../x.h"\nread(DATA "/../../examples/a.json");\n')
        assert check(root) == ([], os.path.getsize(os.path.join(root, "src/ok.h")) + os.path.getsize(os.path.join(root, "tests/ok.cpp"))), check(root)
        write("README.md", f"see ../{SIBLING}/notes/a.md\n")
        write("bench/b.cpp", f'const char* f = "/work/{SIBLING}/bench/x.json";\n')
        write("docs/d.md", "as " + "STYLE" + ".md says\n")
        findings, total = check(root)
        assert any(f.startswith(f"README.md:1: '../{SIBLING}'") for f in findings), findings
        assert any(f.startswith("bench/b.cpp:1:") for f in findings), findings
        assert any(f.startswith("docs/d.md:1:") for f in findings), findings
        assert any("above the limit" in f for f in check(root, limit=total - 1)[0])
    print("check_repository: self-test passed")
    return 0


def main():
    if sys.argv[1:] == ["--self-test"]:
        return self_test()
    root = os.path.abspath(sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(__file__), "..", ".."))
    findings, total = check(root)
    for finding in findings:
        print(finding)
    if not findings:
        print(f"repository: self-contained, {total / 1e6:.1f} MB tracked (limit {LIMIT_BYTES / 1e6:.0f} MB)")
    return 1 if findings else 0


if __name__ == "__main__":
    sys.exit(main())
