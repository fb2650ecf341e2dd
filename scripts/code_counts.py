#!/usr/bin/env python3
"""The code's shape in numbers (docs/ARCHITECTURE.md "Shape"): functions over 60 and 100 lines,
files over 800 lines, history in comments ("issue N", dates), CLI flag names in library messages,
nlohmann::json::parse outside util/json. Run from the repository root:

    python3 scripts/code_counts.py [--list]

A function is counted from its opening brace to its closing one (lambdas inside it are part of it);
tests, benchmarks and fuzz harnesses are left out, as are generated files."""
import os
import re
import sys

ROOTS = ["src", "apps", "python"]
SKIP = re.compile(r"(_test|_stattest|_testutil)\.(cpp|h)$")
CONTROL = {"if", "for", "while", "switch", "catch", "return", "sizeof", "decltype", "static_assert"}


def strip(text):
    """Comments and string/char literals blanked (newlines kept), so braces in them do not count."""
    out, i, n = [], 0, len(text)
    while i < n:
        c = text[i]
        if text.startswith("//", i):
            j = text.find("\n", i)
            j = n if j < 0 else j
            out.append(" " * (j - i)); i = j
        elif text.startswith("/*", i):
            j = text.find("*/", i + 2)
            j = n if j < 0 else j + 2
            out.append(re.sub(r"[^\n]", " ", text[i:j])); i = j
        elif text.startswith('R"', i):
            m = re.match(r'R"([^(]*)\(', text[i:])
            end = text.find(")" + (m.group(1) if m else "") + '"', i)
            j = n if end < 0 else end + len(m.group(1) if m else "") + 2
            out.append(re.sub(r"[^\n]", " ", text[i:j])); i = j
        elif c in "\"'":
            j = i + 1
            while j < n and text[j] != c:
                j += 2 if text[j] == "\\" else 1
            out.append(" " * (j + 1 - i)); i = j + 1
        else:
            out.append(c); i += 1
    return "".join(out)


def functions(path):
    """(name, first line, lines) of every function body at namespace or class scope."""
    text = strip(open(path, encoding="utf-8", errors="replace").read())
    found, stack, i = [], [], 0  # stack: (kind, start offset)
    for m in re.finditer(r"[{}]", text):
        pos = m.start()
        if m.group() == "{":
            head = text[max(0, pos - 400):pos]
            head = re.split(r"[;{}]", head)[-1]
            in_function = any(k == "fn" for k, _, _ in stack)
            kind = "block"
            if not in_function:
                hm = re.search(r"([~\w:<>]+)\s*\(([^()]|\([^()]*\))*\)\s*(const|noexcept|override|final|mutable|->\s*[\w:<>,\s*&]+|\s)*$", head)
                if hm and hm.group(1).split("::")[-1] not in CONTROL and not re.search(r"\b(namespace|class|struct|enum|union)\b", head):
                    kind = "fn"
                elif re.search(r"\b(namespace|class|struct|union)\b", head):
                    kind = "scope"
            name = hm.group(1) if kind == "fn" else ""
            stack.append((kind, pos, name))
        elif stack:
            kind, start, name = stack.pop()
            if kind == "fn":
                first = text.count("\n", 0, start) + 1
                last = text.count("\n", 0, pos) + 1
                found.append((name, first, last - first + 1))
    return found


def main():
    listing = "--list" in sys.argv
    fns, big_files, history, flags, parses = [], [], [], [], []
    for root in ROOTS:
        for d, _, files in os.walk(root):
            for f in files:
                p = os.path.join(d, f)
                if not f.endswith((".cpp", ".h", ".py")) or SKIP.search(f) or "/tests/" in p:
                    continue
                lines = open(p, encoding="utf-8", errors="replace").read().split("\n")
                if len(lines) > 800:
                    big_files.append((p, len(lines)))
                for k, line in enumerate(lines, 1):
                    c = line.find("//") if f.endswith((".cpp", ".h")) else line.find("#")
                    if c >= 0 and re.search(r"[Ii]ssues? \d+|\b20\d\d-\d\d-\d\d\b", line[c:]):
                        history.append(f"{p}:{k}")
                    if p.startswith("src/") and re.search(r"\"[^\"]*(?<![\w-])--[a-z][a-z-]+", line) and c < 0 or (
                            p.startswith("src/") and c > 0 and re.search(r"\"[^\"]*(?<![\w-])--[a-z][a-z-]+", line[:c])):
                        flags.append(f"{p}:{k}")
                    if "json::parse(" in line and not p.startswith("src/luxfield/util/json") and (c < 0 or line.find("json::parse(") < c):
                        parses.append(f"{p}:{k}")
                if f.endswith((".cpp", ".h")):
                    fns += [(n, p, a, l) for n, a, l in functions(p)]
    over60 = sorted([x for x in fns if x[3] > 60], key=lambda x: -x[3])
    over100 = [x for x in over60 if x[3] > 100]
    print(f"functions over 100 lines: {len(over100)}")
    print(f"functions over 60 lines:  {len(over60)}")
    print(f"files over 800 lines:     {len(big_files)}")
    print(f"history in comments:      {len(history)}")
    print(f"flag names in src/:       {len(flags)}")
    print(f"json::parse outside util/json: {len(parses)}")
    if listing:
        for n, p, a, l in over60:
            print(f"  {l:4d}  {p}:{a}  {n}")
        for p, l in big_files:
            print(f"  file {l:5d}  {p}")
        for x in history + flags + parses:
            print(f"  {x}")


if __name__ == "__main__":
    main()
