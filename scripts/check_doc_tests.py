#!/usr/bin/env python3
"""Every test a document cites exists: `Suite.Name` (GoogleTest) and `test_name` (pytest) in
README.md and docs/*.md, against the TEST/TEST_F/TEST_P definitions and `def test_` functions of
the tree. Exit 1 listing the missing ones. Run from the repository root (ctest runs it)."""
import glob
import os
import re
import sys

root = sys.argv[1] if len(sys.argv) > 1 else "."
defined = set()
for pattern in ("src/**/*.cpp", "tests/*.cpp", "apps/**/*.cpp", "python/tests/*.py", "examples/**/*.py"):
    for path in glob.glob(os.path.join(root, pattern), recursive=True):
        text = open(path, encoding="utf-8", errors="replace").read()
        for suite, name in re.findall(r"\bTEST(?:_F|_P)?\(\s*(\w+)\s*,\s*(\w+)\s*\)", text):
            defined.add(f"{suite}.{name}")
        defined.update(re.findall(r"^def (test_\w+)", text, re.M))
suites = {d.split(".")[0] for d in defined if "." in d}
missing = []
for doc in [os.path.join(root, "README.md")] + sorted(glob.glob(os.path.join(root, "docs", "*.md"))):
    text = open(doc, encoding="utf-8").read()
    for k, line in enumerate(text.split("\n"), 1):
        for cited in re.findall(r"`([A-Z]\w+\.[A-Z]\w+)`", line):
            if cited.split(".")[0] in suites and cited not in defined:
                missing.append(f"{os.path.relpath(doc, root)}:{k}: {cited}")
        for cited in re.findall(r"`(test_\w+)`", line):
            if cited not in defined:
                missing.append(f"{os.path.relpath(doc, root)}:{k}: {cited}")
for m in missing:
    print(f"cited test does not exist: {m}")
print(f"{len(defined)} tests defined; {len(missing)} cited tests missing")
sys.exit(1 if missing else 0)
