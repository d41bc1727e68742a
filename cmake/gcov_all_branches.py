#!/usr/bin/python3
"""gcov for gcovr 5.2, with the branches GCC 12's text report leaves out.

Usage (cmake/CoverageCheck.cmake):
  IWPGPE_COVERAGE_ONLY=<regex> gcovr --gcov-executable \
      "/usr/bin/python3 cmake/gcov_all_branches.py /usr/bin/gcov-12" ...

gcov-12's text report (the .gcov files gcovr 5.2 reads) has no branch at
all for a template member function defined out of its class when one object
holds two or more instantiations of it: InputGuard::check in the
iwpgpe::control archive (four shapes) has its lines counted and none of its
74 branches. gcov's JSON report of the same counts has them all. So this
stands in for gcov: it runs gcov with --json-format --stdout on the file
gcovr names and writes, for each source file in the report whose absolute
path matches IWPGPE_COVERAGE_ONLY (every file when unset), a .gcov text file
in gcov's format — every source line with its count summed over the
functions that share it (gcov's own total line) and its branches, each
function's branch k added into the line's branch k (what gcovr does with
the instantiation blocks gcov does print) — then prints "Creating '<file>'"
for each, the line gcovr finds them by. The branches are those a condition
decides: the two edges of a call that may throw (its normal return and the
exception's, the latter to std::terminate inside a noexcept function) are
left out. Only the test programs have them (Catch2 needs exceptions; the
library is built without), and gcovr's --exclude-throw-branches drops only
the exception's edge: the normal one stays as a one-way "branch" at every
such call, and it shifts the numbering, so that the archive's branch k and a
test program's branch k of the same line were not the same condition. The source text, hence the GCOVR_EXCL markers, is the file's
own. No function or call records (the check counts lines and branches).
Writing only the files of the check also spares gcovr reading every Eigen
and Catch2 header once per object.

gcovr's other calls (--help, --help-hidden, to learn the options) go to gcov.
With IWPGPE_COVERAGE_RAW=<dir>, each call also leaves its counts there, and
`--exclusions <dir> <root> <file>...` lists the GCOVR_EXCL markers of the
files with what each hides (the check's report).
"""
import hashlib
import json
import os
import re
import subprocess
import sys


MARKER = re.compile(r'GCOVR_EXCL_((?:BR_)?(?:LINE|START|STOP))(.*)$')


def main():
    if sys.argv[1] == '--exclusions':
        return exclusions(sys.argv[2], sys.argv[3], sys.argv[4:])
    gcov = sys.argv[1]
    args = sys.argv[2:]
    inputs = [a for a in args if a.endswith(('.gcda', '.gcno'))]
    if not inputs:
        return subprocess.run([gcov] + args).returncode
    # gcovr's options but the text-file naming ones; the JSON goes to stdout.
    options = [a for a in args if a not in inputs and a not in ('--hash-filenames', '--preserve-paths')]
    dump = subprocess.run([gcov, '--json-format', '--stdout'] + options + inputs, capture_output=True, text=True)
    sys.stderr.write(dump.stderr)
    if dump.returncode != 0:
        return dump.returncode
    only = os.environ.get('IWPGPE_COVERAGE_ONLY')
    only = re.compile(only) if only else None
    sources = {}  # absolute path -> {line: [count, [taken, ...]]}
    for document in dump.stdout.splitlines():  # one JSON document per input
        if not document.strip():
            continue
        report = json.loads(document)
        cwd = report.get('current_working_directory', os.getcwd())
        for f in report['files']:
            path = os.path.normpath(os.path.join(cwd, f['file']))
            if only and not only.search(path):
                continue
            per_line = sources.setdefault(path, {})
            for line in f['lines']:
                entry = per_line.setdefault(line['line_number'], [0, []])
                entry[0] += line['count']
                branches = entry[1]
                for k, taken in enumerate(decisions(line['branches'])):
                    if k == len(branches):
                        branches.append(0)
                    branches[k] += taken
    for path, per_line in sorted(sources.items()):
        name = '%s##%s.gcov' % (os.path.basename(path), hashlib.md5(path.encode()).hexdigest())
        write(name, path, inputs[0], per_line)
        print("Creating '%s'" % name)
    raw = os.environ.get('IWPGPE_COVERAGE_RAW')
    if raw:  # this object's counts before any exclusion, for exclusions()
        os.makedirs(raw, exist_ok=True)
        name = os.path.join(raw, hashlib.md5(os.path.abspath(inputs[0]).encode()).hexdigest() + '.json')
        with open(name, 'w', encoding='utf-8') as f:
            json.dump(sources, f)
    return 0


def exclusions(raw, root, files):
    """--exclusions RAW ROOT FILE...: every GCOVR_EXCL marker in FILE... (a
    _START/_STOP pair once), with its reason (the comment after it) and what
    it hides — the branches and lines of its line or range, taken / run as
    counted before any exclusion (the raw counts the gcov runs left in RAW,
    all objects added up). One line each, then `exclusions N unreasoned M`.
    A reason is at least three words."""
    counts = {}
    for name in sorted(os.listdir(raw)):
        with open(os.path.join(raw, name), encoding='utf-8') as f:
            for path, per_line in json.load(f).items():
                merged = counts.setdefault(path, {})
                for number, (count, branches) in per_line.items():
                    entry = merged.setdefault(int(number), [0, []])
                    entry[0] += count
                    for k, taken in enumerate(branches):
                        if k == len(entry[1]):
                            entry[1].append(0)
                        entry[1][k] += taken
    total = 0
    unreasoned = 0
    for path in files:
        with open(path, encoding='utf-8', errors='surrogateescape') as f:
            text = f.read().splitlines()
        per_line = counts.get(os.path.normpath(path), {})
        start = None
        for number, code in enumerate(text, 1):
            m = MARKER.search(code)
            if not m:
                continue
            kind, rest = m.group(1), m.group(2)
            if kind.endswith('START'):
                start = (number, kind, rest)
                continue
            if kind.endswith('STOP'):
                if start is None:
                    continue
                first, kind, rest = start
                start = None
                span = range(first, number + 1)
            else:
                first, span = number, range(number, number + 1)
            reason = re.sub(r'^[: ]+', '', rest).strip()
            if len(re.findall(r'\w+', reason)) < 3:
                unreasoned += 1
                reason = '(no reason given)'
            total += 1
            lines = [per_line[n][0] for n in span if n in per_line]
            branches = [t for n in span if n in per_line for t in per_line[n][1]]
            hidden = 'branches %d of %d taken' % (sum(1 for t in branches if t > 0), len(branches))
            if not kind.startswith('BR_'):
                hidden += ', lines %d of %d run' % (sum(1 for c in lines if c > 0), len(lines))
            print('  %s:%d: GCOVR_EXCL_%s: %s [%s]' % (os.path.relpath(path, root), first, kind, reason, hidden))
    print('exclusions %d unreasoned %d' % (total, unreasoned))
    return 0


def decisions(branches):
    """The counts of the branches that a condition decides: without the two
    edges of a call that may throw (gcov lists them as a pair, the normal
    return marked fallthrough, then the exception's marked throw), which
    only the test programs have (the library is built without exceptions:
    no such pair there), so that a line's branch k is the same condition in
    every object."""
    out = []
    k = 0
    while k < len(branches):
        b = branches[k]
        if b['throw']:
            k += 1
        elif b['fallthrough'] and k + 1 < len(branches) and branches[k + 1]['throw']:
            k += 2
        else:
            out.append(b['count'])
            k += 1
    return out


def write(name, path, data, per_line):
    try:
        with open(path, encoding='utf-8', errors='surrogateescape') as f:
            text = f.read().splitlines()
    except OSError:
        text = []
    last = max([len(text)] + list(per_line))
    out = ['        -:    0:Source:%s' % path, '        -:    0:Data:%s' % data]
    for number in range(1, last + 1):
        code = text[number - 1] if number <= len(text) else ''
        entry = per_line.get(number)
        if entry is None:
            out.append('        -:%5d:%s' % (number, code))
            continue
        count, branches = entry
        out.append('%9s:%5d:%s' % (count if count > 0 else '#####', number, code))
        for k, taken in enumerate(branches):
            out.append('branch %2d taken %d' % (k, taken))
    with open(name, 'w', encoding='utf-8', errors='surrogateescape') as f:
        f.write('\n'.join(out) + '\n')


if __name__ == '__main__':
    sys.exit(main())
