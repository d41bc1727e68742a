#!/usr/bin/python3
"""How many non-Markdown tracked files name each option of the schemas.

An option is a row of the X-macro tables of lib/include/iwpgpe/pgpe_schema.h
(the learner, PgpeConfig) and lib/include/iwpgpe/control/controller_schema.h
(the controller, ControllerConfig). It is named by its field name (the same
in C++ and in C's iwpgpe_config) and by its command-line flags (the flag and
flag_off columns: a flag with a hyphen in any spelling, "some-flag" or
"--some-flag"; a one-word flag only as "--word", since the bare word is
ordinary text). A file names an option when one of these
occurs in it as a whole word.

A new learner option is a change to the schema and one test: a row added
after ABI 6 (a *_TABLE_LATER block) may be named in at most 4 non-Markdown
files (the schema, its use, its test, and one more). The rows of ABI 6 and
before are counted and printed, not limited: many are named by the tasks,
the firmware and their tests, which is use, not plumbing.

  tests/static_analysis/option_files.py          every option, most-named first:
                                                 count, name, files
  tests/static_analysis/option_files.py --check  the ctest static_analysis:option_files:
                                                 exit 1 when a row after ABI 6 is named
                                                 in more than 4 files

Counted: every file `git ls-files` lists (without git: every file of the
tree outside build*/ and dot-directories), except Markdown (*.md), binary
files, this checker and its baseline, and targets/host-sim/results/: the
committed outputs of runs (search.py's logs and best configurations as
JSON, reference returns), data that records the options of the run it came
from rather than code that must change with an option.
"""
import os
import re
import subprocess
import sys

MAX_FILES = 4
ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
SCHEMAS = ("lib/include/iwpgpe/pgpe_schema.h", "lib/include/iwpgpe/control/controller_schema.h")
# The data of runs, not code: they record the options of the run they come from.
EXCLUDED_DIRS = ("targets/host-sim/results/",)
# The checker itself: its words ("baseline") are not options.
EXCLUDED_FILES = ("tests/static_analysis/option_files.py",)


def table_rows(path):
    """(table, name, flag, flag_off) of every X row of the *_TABLE_* macros."""
    text = open(os.path.join(ROOT, path), encoding="utf-8").read().replace("\\\n", " ")
    rows = []
    for define in re.finditer(r"^#define (IWPGPE_\w*TABLE\w*)\(X\)(.*)$", text, re.M):
        macro, body = define.group(1), define.group(2)
        if "PAPER" in macro:
            continue  # the paper preset names rows of the table, it adds none
        for args in _calls(body):
            if len(args) != 11:
                continue  # a block of blocks: IWPGPE_PGPE_TABLE_ABI3(X) ...
            rows.append((macro, args[0], _flag(args[7]), _flag(args[8])))
    return rows


def _calls(body):
    """The argument lists of the X(...) calls in body (quotes and parentheses respected)."""
    i = 0
    while True:
        m = re.compile(r"\bX\(").search(body, i)
        if not m:
            return
        i = m.end()
        args, depth, cur, quoted = [], 0, "", False
        while i < len(body):
            c = body[i]
            i += 1
            if quoted:
                cur += c
                if c == "\\":
                    cur += body[i]
                    i += 1
                elif c == '"':
                    quoted = False
            elif c == '"':
                quoted, cur = True, cur + c
            elif c == "(":
                depth, cur = depth + 1, cur + c
            elif c == ")" and depth:
                depth, cur = depth - 1, cur + c
            elif c == ")":
                args.append(cur.strip())
                break
            elif c == "," and not depth:
                args.append(cur.strip())
                cur = ""
            else:
                cur += c
        yield args


def _flag(arg):
    return arg[1:-1] if arg.startswith('"') else None


def options():
    """{name: (later, [regex of each spelling])}, the rows of both schemas."""
    out = {}
    for schema in SCHEMAS:
        for macro, name, flag, flag_off in table_rows(schema):
            later = macro.endswith("_TABLE_LATER")
            spellings = [r"(?<!\w)" + re.escape(name) + r"(?!\w)"]
            for f in (flag, flag_off):
                if not f or f == name:
                    continue
                if "-" in f:
                    spellings.append(r"(?<![\w-])(?:--)?" + re.escape(f) + r"(?![\w-])")
                else:
                    spellings.append(r"(?<![\w-])--" + re.escape(f) + r"(?![\w-])")
            prev = out.get(name, (False, []))
            out[name] = (prev[0] or later, prev[1] + spellings)
    return out


def listed_files():
    try:
        listed = subprocess.run(["git", "-C", ROOT, "ls-files", "-z"], check=True,
                                capture_output=True).stdout.decode().split("\0")
        return [p for p in listed if p]
    except (OSError, subprocess.CalledProcessError):
        out = []
        for top, dirs, files in os.walk(ROOT):
            dirs[:] = [d for d in dirs if not d.startswith((".", "build"))]
            out += [os.path.relpath(os.path.join(top, f), ROOT) for f in files]
        return out


def counted_files():
    for path in listed_files():
        if (path.lower().endswith(".md") or path.startswith(EXCLUDED_DIRS)
                or path in EXCLUDED_FILES):
            continue
        full = os.path.join(ROOT, path)
        if not os.path.isfile(full):
            continue
        data = open(full, "rb").read()
        if b"\0" in data:
            continue  # binary: images
        yield path, data.decode("utf-8", "replace")


def count():
    """{name: (later, [files naming it])}."""
    opts = options()
    patterns = {name: re.compile("|".join(sp)) for name, (_later, sp) in opts.items()}
    files = {name: [] for name in opts}
    for path, text in counted_files():
        for name, pattern in patterns.items():
            if pattern.search(text):
                files[name].append(path)
    return {name: (opts[name][0], paths) for name, paths in files.items()}


def main(argv):
    files = count()
    worst = sorted(files.items(), key=lambda kv: (-len(kv[1][1]), kv[0]))
    if "--check" not in argv:
        for name, (later, paths) in worst:
            print(f"{len(paths):3d} {name}{' (after ABI 6)' if later else ''}: {' '.join(paths)}")
        over = sum(1 for _n, (_l, p) in worst if len(p) > MAX_FILES)
        print(f"{len(files)} options; {over} named in more than {MAX_FILES} non-Markdown files")
        return 0
    failed = 0
    for name, (later, paths) in worst:
        if later and len(paths) > MAX_FILES:
            failed += 1
            print(f"FAIL {name} (a row after ABI 6) is named in {len(paths)} non-Markdown files, "
                  f"more than {MAX_FILES}: {' '.join(paths)}")
    over = sum(1 for _n, (_l, p) in worst if len(p) > MAX_FILES)
    later_rows = sum(1 for _n, (l, _p) in worst if l)
    print(f"{len(files)} options ({later_rows} after ABI 6), {over} named in more than {MAX_FILES} files; "
          f"{failed} rows after ABI 6 over {MAX_FILES}")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
