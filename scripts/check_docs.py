#!/usr/bin/env python3
"""Runs the commands the documents show, as a new user would (issue 42; docs/RELIABILITY.md).

Every command in the code blocks of README.md and docs/*.md runs from a scratch copy of the
repository's root (tests/ and examples/ linked, scenes/ copied, out/ the quick demo's results),
in the documents' order, so that a file one command writes is there for the next. A command
fails on a non-zero exit, on an output it names (--out, --plot, --polar, --preview, --counts,
--write-capture, --write-reference) that is then missing, or on a time more than 3 times the one
its text states ("about 20 s", "about a minute", "19-20 s"); a command whose text states no time
must finish within a minute. Python lines run as one script per block; examples/python/*.py run
on the quick demo's light field.

A synopsis (a line with a placeholder such as FILE, CAPTURE_DIR, N or SCENE.json, or "...") does
not run: its subcommand and every option it names are checked against `luxfield SUB --help`, as
are the options of a runnable line's optional [groups], which are left out when it runs. So a
renamed option fails either way.

Markers, on a line of their own before a code block, apply to that block's commands:
  <!-- docs: skip PREFIX: REASON -->       commands starting with PREFIX do not run (installs,
                                           what runs this check); their options are still checked
  <!-- docs: quick PREFIX: ARGS: REASON -->  commands starting with PREFIX run with ARGS appended
                                           (a documented quick variant of a long command); a
                                           time in REASON ("about 30 s") is the variant's own
  <!-- docs: fails PREFIX: REASON -->      commands starting with PREFIX must exit non-zero (a
                                           transcript that shows the error)
A line "$ luxfield ..." in a transcript is a command; the lines after it are its output.

  scripts/check_docs.py [--options-only] [--keep] [--demo DIR] [--only TEXT]
"""
import argparse
import glob
import os
import re
import shlex
import shutil
import signal
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SHELL_START = re.compile(r"^(luxfield|PYTHONPATH=|/usr/bin/python3|python3|make|bash|cmake)\b")
PY_START = re.compile(r"^(import |from \w+ import|[A-Za-z_][\w, ]*=\s*luxfield\.|luxfield\.\w+\()")
MARKER = re.compile(r"<!--\s*docs:\s*(skip|quick|fails)\s+(.*?)\s*-->")
# FILE, CAPTURE_DIR, SCENE.json, N, WxH, "...", a|b; not setup A or B.
PLACEHOLDER = re.compile(r"^(\.\.\.|[A-Z][A-Z0-9_]{2,}(\.[a-z]+)?/?|[NSDK]|[A-Z]x[A-Z]|.*\|.*)$")
OUTPUT_OPTIONS = ("--out", "--plot", "--polar", "--preview", "--counts", "--write-capture",
                  "--write-reference")


class Command:
    def __init__(self, doc, line, text, note, kind, marker):
        self.doc, self.line, self.text, self.note, self.kind, self.marker = (
            doc, line, text, note, kind, marker)

    def where(self):
        return f"{self.doc}:{self.line}"


def code_blocks(path):
    """(first line number, lines, marker) of every fenced or indented code block."""
    lines = open(path, encoding="utf-8").read().split("\n")
    blocks, i, marker = [], 0, None
    while i < len(lines):
        m = MARKER.search(lines[i])
        if m:
            marker = marker or []
            marker.append((m.group(1), m.group(2)))
            i += 1
            continue
        if lines[i].strip().startswith("```"):
            j = i + 1
            while j < len(lines) and not lines[j].strip().startswith("```"):
                j += 1
            blocks.append((i + 2, lines[i + 1:j], marker))
            marker, i = None, j + 1
            continue
        prev_blank = i == 0 or not lines[i - 1].strip()
        if lines[i].startswith("    ") and prev_blank and not lines[i].lstrip().startswith(("-", "*", "|")):
            j = i
            while j < len(lines) and (lines[j].startswith("    ") or not lines[j].strip()):
                j += 1
            blocks.append((i + 1, [l[4:] for l in lines[i:j]], marker))
            marker, i = None, j
            continue
        if lines[i].strip():
            marker = None if not MARKER.search(lines[i]) else marker
        i += 1
    return blocks


def strip_comment(line):
    """The line without its trailing # comment (outside quotes), and the comment."""
    quote = None
    for k, c in enumerate(line):
        if c in "\"'" and quote in (None, c):
            quote = None if quote == c else c
        elif c == "#" and quote is None and (k == 0 or line[k - 1] == " "):
            return line[:k].rstrip(), line[k + 1:].strip()
    return line.rstrip(), ""


def commands(doc, path):
    out = []
    for first, lines, marker in code_blocks(path):
        k = 0
        python = []
        while k < len(lines):
            raw = lines[k].rstrip()
            if raw.strip().startswith("$ "):  # a transcript's prompt
                raw = raw.strip()[2:]
            body, comment = strip_comment(raw.strip())
            # A Python script goes on from its first line to the block's end or the next shell
            # command (continuation lines, assignments from other objects, comments).
            if PY_START.match(body) or (python and not SHELL_START.match(body)):
                python.append((first + k, raw.strip()))
                k += 1
                continue
            if python:
                out.append(Command(doc, python[0][0], "\n".join(l for _, l in python), "", "python", marker))
                python = []
            if not SHELL_START.match(body) or body.startswith("luxfield:"):
                k += 1
                continue
            line, notes = first + k, [comment]
            while body.endswith("\\") and k + 1 < len(lines):
                k += 1
                more, c = strip_comment(lines[k].strip())
                body = body[:-1].rstrip() + " " + more
                notes.append(c)
            k += 1
            while k < len(lines) and lines[k].strip().startswith("#"):
                notes.append(lines[k].strip()[1:].strip())
                k += 1
            out.append(Command(doc, line, body, " ".join(n for n in notes if n), "shell", marker))
        if python:
            out.append(Command(doc, python[0][0], "\n".join(l for _, l in python), "", "python", marker))
    return out


def stated_seconds(note):
    """The longest time the text states, in seconds (None: none)."""
    found = []
    for m in re.finditer(r"(\d+(?:\.\d+)?)(?:\s*-\s*(\d+(?:\.\d+)?))?\s*(s|seconds?|min|minutes?)\b", note):
        v = float(m.group(2) or m.group(1))
        found.append(v * (60 if m.group(3).startswith("min") else 1))
    if re.search(r"\babout a minute\b|\ba minute\b", note):
        found.append(60)
    if re.search(r"\bin seconds\b", note):
        found.append(10)
    return max(found) if found else None


def without_optional_groups(text):
    """The command without its [optional] groups, and the options those groups name."""
    # Only groups of options ("[--json]", "[--seed 1]"), not a Python list in a quoted argument.
    optional = re.findall(r"\s\[(-[^\]]*)\]", text)
    return (re.sub(r"\s+\[-[^\]]*\]", "", text),
            [o for g in optional for o in re.findall(r"--[\w-]+", g)])


def is_synopsis(tokens):
    return any(PLACEHOLDER.match(t) for t in tokens[1:])


class Checker:
    def __init__(self, args):
        self.args = args
        self.bin = os.path.abspath(args.bin)
        self.failures, self.ran, self.checked, self.skipped = [], 0, 0, []
        self.help_cache = {}

    def fail(self, cmd, why):
        self.failures.append(f"{cmd.where()}: {why}\n    {cmd.text.splitlines()[0][:160]}")
        print(f"FAIL {cmd.where()}: {why}", flush=True)

    def help_of(self, words):
        key = tuple(words)
        if key not in self.help_cache:
            r = subprocess.run([self.bin, *words, "--help"], capture_output=True, text=True)
            self.help_cache[key] = r.stdout if r.returncode == 0 else None
        return self.help_cache[key]

    def check_options(self, cmd, tokens, extra):
        """The subcommand (and a study's kind) exists, and every option it names is in its --help."""
        words = [t for t in tokens[1:] if not t.startswith("-")][:2]
        sub = []
        for w in words:
            if self.help_of(sub + [w]) is None:
                break
            sub.append(w)
            if "Subcommands:" not in (self.help_of(sub) or ""):
                break
        if not sub and len(tokens) > 1 and not tokens[1].startswith("-"):
            return self.fail(cmd, f"`luxfield {tokens[1]}` is not a command")
        text = self.help_of(sub) or ""
        global_help = self.help_of([]) or ""
        for opt in [t.split("=")[0] for t in tokens if t.startswith("--")] + extra:
            if not re.search(re.escape(opt) + r"\b", text) and not re.search(re.escape(opt) + r"\b", global_help):
                self.fail(cmd, f"`luxfield {' '.join(sub)}` has no option {opt}")
        self.checked += 1

    def prepare(self):
        """The quick demo, once; each document then runs in its own scratch root (new_root)."""
        self.scratch = tempfile.mkdtemp(prefix="luxfield-docs-")
        self.demo = self.args.demo
        if not self.demo:
            self.demo = os.path.join(self.scratch, "demo")
            print("the quick demo (about a minute) ...", flush=True)
            t = time.time()
            subprocess.run([self.bin, "--quiet", "demo", "--quick", "--out", self.demo], check=True)
            print(f"  {time.time() - t:.0f} s", flush=True)
        self.env = dict(os.environ, PATH=os.path.dirname(self.bin) + os.pathsep + os.environ["PATH"],
                        PYTHONPATH=os.path.abspath(self.args.python_path), MPLBACKEND="Agg")

    def new_root(self, name):
        self.work = os.path.join(self.scratch, name.replace("/", "_"))
        os.makedirs(self.work)
        for d in ("tests", "examples", "docs", "python"):
            os.symlink(os.path.join(ROOT, d), os.path.join(self.work, d))
        shutil.copytree(os.path.join(ROOT, "scenes"), os.path.join(self.work, "scenes"))
        os.makedirs(os.path.join(self.work, "build"))
        os.symlink(os.path.dirname(self.bin), os.path.join(self.work, "build", "bin"))
        os.symlink(os.path.abspath(self.args.python_path), os.path.join(self.work, "build", "python"))
        shutil.copytree(self.demo, os.path.join(self.work, "out"), symlinks=True)

    def timed(self, cmd, argv, limit, shell=False, fails=False):
        t = time.time()
        # Its own process group, so that a command past its time is stopped with its children.
        p = subprocess.Popen(argv, cwd=self.work, env=self.env, stdout=subprocess.PIPE,
                             stderr=subprocess.PIPE, text=True, shell=shell, start_new_session=True)
        try:
            out, err = p.communicate(timeout=limit)
        except subprocess.TimeoutExpired:
            os.killpg(p.pid, signal.SIGKILL)
            p.communicate()
            self.fail(cmd, f"ran past {limit:.0f} s")
            return None, time.time() - t
        except KeyboardInterrupt:
            os.killpg(p.pid, signal.SIGKILL)
            raise
        r = subprocess.CompletedProcess(argv, p.returncode, out, err)
        if fails:
            if r.returncode == 0:
                self.fail(cmd, "exit 0, where the text shows it failing")
            return None, time.time() - t
        if r.returncode != 0:
            last = (r.stderr.strip().splitlines() or r.stdout.strip().splitlines() or [""])[-1]
            self.fail(cmd, f"exit {r.returncode}: {last[:200]}")
            return None, time.time() - t
        return r, time.time() - t

    def marker_for(self, cmd):
        for kind, value in cmd.marker or []:
            prefix, _, rest = value.partition(":")
            if cmd.text.startswith(prefix.strip()):
                return kind, rest.strip()
        return None, None

    def limit_of(self, note):
        stated = stated_seconds(note)
        return (3 * stated, f"3 x the {stated:.0f} s it states") if stated else (60, "a minute (no time stated)")

    def run_shell(self, cmd):
        kind, rest = self.marker_for(cmd)
        text, optional = without_optional_groups(cmd.text)
        tokens = shlex.split(text)
        if tokens[0] == "luxfield":
            self.check_options(cmd, tokens, optional)
            if is_synopsis(tokens):
                return
        if kind == "skip" or self.args.options_only:
            if kind == "skip":
                self.skipped.append(f"{cmd.where()}: {cmd.text[:60]} ({rest})")
            return
        limit, why = self.limit_of(cmd.note)
        if kind == "quick":
            args, _, reason = rest.partition(":")
            text += " " + args.strip()
            quick = stated_seconds(reason)  # the quick variant's own time, in the marker
            if quick:
                limit, why = 3 * quick, f"3 x the {quick:.0f} s its quick variant states"
        print(f"run  {cmd.where()}: {text[:110]}", flush=True)
        r, seconds = self.timed(cmd, text, limit + 5, shell=True, fails=kind == "fails")
        self.ran += 1
        if r is None:
            return
        print(f"     {seconds:.1f} s (limit {limit:.0f} s)", flush=True)
        if seconds > limit:
            self.fail(cmd, f"took {seconds:.0f} s, more than {why}")
        toks = shlex.split(text)
        for k, t in enumerate(toks[:-1]):
            if t in OUTPUT_OPTIONS and not os.path.exists(os.path.join(self.work, toks[k + 1])):
                self.fail(cmd, f"{t} {toks[k + 1]} was not written")

    def run_python(self, cmd):
        kind, rest = self.marker_for(cmd)
        if kind == "skip" or self.args.options_only:
            return
        limit, why = self.limit_of(cmd.text)  # a Python block states its time in a comment
        print(f"run  {cmd.where()}: python ({len(cmd.text.splitlines())} lines)", flush=True)
        r, seconds = self.timed(cmd, ["/usr/bin/python3", "-c", cmd.text], limit + 5)
        self.ran += 1
        if r is not None:
            print(f"     {seconds:.1f} s (limit {limit:.0f} s)", flush=True)
        if r is not None and seconds > limit:
            self.fail(cmd, f"took {seconds:.0f} s, more than {why}")

    def run_examples(self):
        for script in sorted(glob.glob(os.path.join(ROOT, "examples", "python", "*.py"))):
            cmd = Command("examples/python", os.path.basename(script), script, "", "python", None)
            if self.args.options_only or (self.args.only and self.args.only not in script):
                continue
            out = os.path.join(self.work, "example_" + os.path.basename(script)[:-3])
            os.makedirs(out)
            print(f"run  {script}", flush=True)
            r, seconds = self.timed(cmd, ["/usr/bin/python3", script, "out/maglite.lf.exr", out], 120)
            self.ran += 1
            if r is not None and not os.listdir(out):
                self.fail(cmd, "wrote nothing")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--bin", default=os.path.join(ROOT, "build", "bin", "luxfield"))
    ap.add_argument("--python-path", default=os.path.join(ROOT, "build", "python"))
    ap.add_argument("--options-only", action="store_true", help="only check the options (seconds)")
    ap.add_argument("--demo", help="a quick demo's output folder to copy instead of running it")
    ap.add_argument("--only", help="only the commands whose text holds this")
    ap.add_argument("--docs", help="only these documents (comma-separated: README.md,docs/CAPTURE.md)")
    ap.add_argument("--keep", action="store_true", help="keep the scratch folder")
    args = ap.parse_args()
    c = Checker(args)
    docs = ["README.md"] + sorted(os.path.relpath(p, ROOT) for p in glob.glob(os.path.join(ROOT, "docs", "*.md")))
    if args.docs:
        docs = [d for d in docs if d in args.docs.split(",")]
    cmds = [x for d in docs for x in commands(d, os.path.join(ROOT, d))]
    if args.only:
        cmds = [x for x in cmds if args.only in x.text]
    if not args.options_only:
        c.prepare()
    try:
        for doc in docs:
            mine = [x for x in cmds if x.doc == doc]
            if not mine:
                continue
            if not args.options_only:
                c.new_root(doc)
            for cmd in mine:
                (c.run_shell if cmd.kind == "shell" else c.run_python)(cmd)
        if not args.docs or "examples" in args.docs:
            if not args.options_only:
                c.new_root("examples")
            c.run_examples()
    finally:
        if not args.options_only and not args.keep:
            shutil.rmtree(c.scratch, ignore_errors=True)
        elif not args.options_only:
            print(f"scratch folder kept: {c.scratch}")
    print(f"{len(cmds)} commands in {len(docs)} documents: {c.checked} option checks, {c.ran} runs, "
          f"{len(c.skipped)} skipped by a marker, {len(c.failures)} failures")
    for s in c.skipped:
        print("  skipped " + s)
    for f in c.failures:
        print("  " + f)
    return 1 if c.failures else 0


if __name__ == "__main__":
    sys.exit(main())
