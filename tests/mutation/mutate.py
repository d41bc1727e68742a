#!/usr/bin/python3
"""tests/mutation/mutate.py — mutation testing of the safety code (issue 32).

Generates mutants mechanically from the sources named in FILES (a tokeniser
over each file; comments, preprocessor lines, static_asserts, template
arguments, enum bodies, case labels, array bounds and explicit
instantiations are never mutated), builds them in a private copy of the tree
(build/mutation-src; the live checkout is never written) with the `mutation`
configure preset, runs the ctests of the file's group against each, and
writes killed / survived / equivalent per file to a Markdown report.

How a mutant is built (README.md in this folder has the details):
  * schema (the default): every mutant of every file is compiled into one
    build, each behind a run-time switch (`IWPGPE_MUTANT=<id>` selects one;
    unset, the code is the original), so the source is built once and each
    mutant costs only its test run. A switch is never on in a constant
    evaluation, so a mutant that can only act at compile time (a constexpr
    variable or constructor, a static_assert on a constexpr function) goes
    to the rebuild path instead, and so does a site the compiler refuses in
    the schema (found from the error's line).
  * rebuild: the one mutant written into the source copy, the group's test
    targets rebuilt incrementally (ninja + ccache), the tests run, the file
    restored. Used for the compile-time mutants above, for every survivor of
    a constexpr function, for every survivor with --confirm, and for all
    mutants with --no-schema.

A mutant is killed when a ctest fails or times out (a hang is killed by the
timeout); survived when all pass; equivalent when it survives and is listed
in equivalent.txt (file | line | mutation | source line | reason); not
compiled when the rebuild path's compiler refuses it (-Werror included: not
a viable mutant, left out of the score).

Standard library only; /usr/bin/python3.
"""

import argparse
import datetime
import hashlib
import json
import os
import re
import shutil
import subprocess
import sys
import tarfile
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

# ---- what is mutated, and what runs against it ----------------------------------

# Test groups: the build targets (ninja target names, a regex) and the ctests
# (a regex over ctest names) a file's mutants are run against.
GROUPS = {
    'control': {
        'targets': r'^(control_(?!learning$)[a-z0-9_]+|c_abi_[a-z0-9_]+|test_c_abi[a-z0-9_]*)$',
        'tests': r'^(control|c_abi):',
    },
    'codec': {
        'targets': (r'^(port_(codec[a-z0-9_]*|dbc|cbi_decode[a-z0-9_]*|bus_load)|iwpgpe-dbc-decode'
                    r'|test_port_codec_log_gen|test_port_dbc_frames_gen)$'),
        'tests': r'^port:(codec[a-z0-9_]*|dbc|dbc_canmatrix|dbc_decode|cbi_decode[a-z0-9_]*|bus_load):',
    },
}

# (path, group, the functions to mutate or None for the whole file)
TICK_FAULT_PATH = ('configure', 'restore_learner', 'tick_without_input', 'disarm', 'run_tick', 'enter',
                   'start_rollout', 'abandon_rollout', 'latch', 'run_fault', 'run_homing', 'run_rollout',
                   'monitor', 'finish_output', 'bump')
FILES = [
    ('lib/include/iwpgpe/control/input_guard.hpp', 'control', None),
    ('lib/include/iwpgpe/control/clamp.hpp', 'control', None),
    ('lib/include/iwpgpe/control/phase.hpp', 'control', None),
    ('lib/include/iwpgpe/control/homing.hpp', 'control', None),
    ('lib/include/iwpgpe/control/tracking_monitor.hpp', 'control', None),
    ('lib/include/iwpgpe/control/tick_controller.hpp', 'control', TICK_FAULT_PATH),
    ('port/src/cbi_codec.cpp', 'codec', None),
]
SHORT = {os.path.basename(p): p for p, _, _ in FILES}

# Statements whose removal is "a clamp removed": any expression statement
# calling one of these, and in clamp.hpp every assignment statement.
CLAMP_CALLS = {'clamp_scalar', 'clamp_box', 'clamp_abs', 'clamp_position', 'deadband', 'setZero'}
CLAMP_ASSIGN_FILES = {'clamp.hpp'}
# Statements whose removal drops a safety action ("STMT"): calls that disarm,
# latch, forget or discard, and assignments of a status or fault.
SAFETY_CALLS = {'latch', 'abandon_rollout', 'disarm', 'reset', 'discard', 'reset_sequence'}
STATUS_TARGETS = {'s', 'pending_fault_', 'out.status', 'fault_reason_', 'cause', 'elapsed_ticks_', 'phase_'}

KEYWORDS = {
    'alignas', 'alignof', 'auto', 'bool', 'break', 'case', 'catch', 'char', 'class', 'const', 'constexpr',
    'const_cast', 'continue', 'decltype', 'default', 'delete', 'do', 'double', 'dynamic_cast', 'else', 'enum',
    'explicit', 'extern', 'false', 'float', 'for', 'friend', 'goto', 'if', 'inline', 'int', 'long', 'mutable',
    'namespace', 'new', 'noexcept', 'nullptr', 'operator', 'private', 'protected', 'public', 'register',
    'reinterpret_cast', 'return', 'short', 'signed', 'sizeof', 'static', 'static_assert', 'static_cast',
    'struct', 'switch', 'template', 'this', 'throw', 'true', 'try', 'typedef', 'typename', 'union', 'unsigned',
    'using', 'virtual', 'void', 'volatile', 'while', 'override', 'final'}
CONTROL_KW = {'if', 'for', 'while', 'switch', 'return', 'sizeof', 'static_assert', 'catch', 'noexcept',
              'decltype', 'alignof', 'alignas'}

PREC = {'*': 13, '/': 13, '%': 13, '+': 12, '-': 12, '<<': 11, '>>': 11, '<': 10, '>': 10, '<=': 10, '>=': 10,
        '==': 9, '!=': 9, '&': 8, '^': 7, '|': 6, '&&': 5, '||': 4}
STOPS = {';', ',', '?', ':', '=', '+=', '-=', '*=', '/=', '%=', '&=', '|=', '^=', '<<=', '>>=', '{', '}'}
REL_MUTANTS = {'<': ['<=', '>'], '<=': ['<', '>='], '>': ['>=', '<'], '>=': ['>', '<='],
               '==': ['!='], '!=': ['==']}

TOKEN_RE = re.compile(r'''
   (?P<ws>\s+)
  |(?P<comment>//[^\n]*|/\*.*?\*/)
  |(?P<string>"(?:\\.|[^"\\\n])*"|'(?:\\.|[^'\\\n])*')
  |(?P<number>(?:0[xX][0-9a-fA-F']+|[0-9][0-9']*(?:\.[0-9']*)?(?:[eE][+-]?[0-9]+)?|\.[0-9]+(?:[eE][+-]?[0-9]+)?)[uUlLfF]*)
  |(?P<ident>[A-Za-z_][A-Za-z_0-9]*)
  |(?P<punct><<=|>>=|->\*|\.\.\.|::|->|\+\+|--|<<|>>|<=|>=|==|!=|&&|\|\||\+=|-=|\*=|/=|%=|&=|\|=|\^=|[-+*/%<>=!~&|^?:;,.(){}\[\]\#])
''', re.S | re.X)


class Tok:
    __slots__ = ('kind', 'text', 'start', 'end', 'line')

    def __init__(self, kind, text, start, end, line):
        self.kind, self.text, self.start, self.end, self.line = kind, text, start, end, line


def blank_preprocessor(text):
    """Preprocessor lines (with their continuations) become spaces: same offsets."""
    out = []
    continued = False
    for line in text.split('\n'):
        if continued or line.lstrip().startswith('#'):
            continued = line.endswith('\\')
            out.append(' ' * len(line))
        else:
            out.append(line)
    return '\n'.join(out)


def tokenize(text):
    src = blank_preprocessor(text)
    toks = []
    pos = 0
    line = 1
    while pos < len(src):
        m = TOKEN_RE.match(src, pos)
        if not m:
            raise SyntaxError('cannot tokenise at line %d: %r' % (line, src[pos:pos + 20]))
        kind = m.lastgroup
        if kind not in ('ws', 'comment'):
            toks.append(Tok(kind, m.group(), m.start(), m.end(), line))
        line += m.group().count('\n')
        pos = m.end()
    return toks


# ---- the parse: brackets, template angles, skipped regions, functions ----------------

class Parsed:
    def __init__(self, text):
        self.text = text
        self.toks = tokenize(text)
        n = len(self.toks)
        self.match = {}      # bracket index -> partner index ((), [], {}, template <>)
        self.angle = set()   # indices of template angle brackets
        self.skip = [False] * n
        self.func = [None] * n        # enclosing function name
        self.constexpr_fn = [False] * n
        self.static_ctx = [False] * n  # only ever evaluated at compile time
        self._brackets()
        self._angles()
        self._regions()
        self._functions()

    def t(self, i):
        return self.toks[i].text if 0 <= i < len(self.toks) else ''

    def _brackets(self):
        stack = []
        pairs = {')': '(', ']': '[', '}': '{'}
        for i, tk in enumerate(self.toks):
            if tk.text in '([{' and tk.kind == 'punct':
                stack.append(i)
            elif tk.text in pairs and tk.kind == 'punct':
                j = stack.pop()
                assert self.toks[j].text == pairs[tk.text], 'unbalanced brackets at line %d' % tk.line
                self.match[i], self.match[j] = j, i

    def _angles(self):
        allowed_kinds = ('ident', 'number')
        allowed = {'::', ',', '*', '&'}
        toks = self.toks
        for i, tk in enumerate(toks):
            if tk.text != '<' or i in self.angle:
                continue
            if i == 0 or toks[i - 1].kind != 'ident':
                continue
            depth = 1
            opens = [i]
            j = i + 1
            ok = False
            while j < len(toks):
                x = toks[j]
                if x.text == '<':
                    if toks[j - 1].kind != 'ident':
                        break
                    depth += 1
                    opens.append(j)
                elif x.text in ('>', '>>'):
                    closes = 1 if x.text == '>' else 2
                    for _ in range(closes):
                        if opens:
                            o = opens.pop()
                            self.match[o] = j
                            self.angle.add(o)
                        depth -= 1
                    self.angle.add(j)
                    self.match.setdefault(j, i if depth <= 0 else opens[-1] if opens else i)
                    if depth <= 0:
                        ok = True
                        break
                elif x.kind in allowed_kinds or x.text in allowed:
                    pass
                else:
                    break
                j += 1
            if not ok:
                # roll back what this attempt marked
                for k in range(i, j + 1):
                    if k in self.angle and k >= i:
                        self.angle.discard(k)
                        self.match.pop(k, None)
            else:
                self.match[i] = j
                for k in range(i, j + 1):
                    self.skip[k] = True   # template arguments are types and shapes

    def _statement_end(self, i):
        """Index of the ';' that ends the statement starting at i (brackets skipped)."""
        j = i
        while j < len(self.toks) and self.toks[j].text != ';':
            if self.toks[j].text in '([{' and j in self.match:
                j = self.match[j]
            j += 1
        return j

    def _regions(self):
        toks = self.toks
        n = len(toks)
        i = 0
        while i < n:
            x = toks[i].text
            if x == 'static_assert' and self.t(i + 1) == '(':
                e = self._statement_end(i)
                for k in range(i, e + 1):
                    self.skip[k] = True
                i = e
            elif x == 'extern' and self.t(i + 1) == 'template':
                e = self._statement_end(i)
                for k in range(i, e + 1):
                    self.skip[k] = True
                i = e
            elif x == 'template' and self.t(i + 1) != '<' and (i == 0 or self.t(i - 1) in (';', '}', '{')):
                e = self._statement_end(i)   # an explicit instantiation
                for k in range(i, e + 1):
                    self.skip[k] = True
                i = e
            elif x == 'enum':
                j = i
                while j < n and toks[j].text not in ('{', ';'):
                    j += 1
                if j < n and toks[j].text == '{':
                    for k in range(i, self.match[j] + 1):
                        self.skip[k] = True
                    i = self.match[j]
            elif x == 'case':
                j = i
                while j < n and toks[j].text != ':':
                    j += 1
                for k in range(i, j + 1):
                    self.skip[k] = True
                i = j
            elif x == 'operator':
                self.skip[i] = True
                if i + 1 < n:
                    self.skip[i + 1] = True
            elif x == '[' and i >= 2 and toks[i - 1].kind == 'ident' and toks[i - 1].text not in KEYWORDS and (
                    (toks[i - 2].kind == 'ident' and toks[i - 2].text not in ('return', 'case', 'else', 'throw'))
                    or (i - 2) in self.angle):
                for k in range(i, self.match[i] + 1):   # an array bound in a declaration
                    self.skip[k] = True
                i = self.match[i]
            elif x == 'constexpr':
                # a constexpr variable: its initializer is evaluated at compile time
                j = i + 1
                while j < n and toks[j].text not in ('=', '{', '(', ';'):
                    if j in self.angle and toks[j].text == '<':
                        j = self.match[j]
                    j += 1
                if j < n and toks[j].text in ('=', '{'):
                    e = self._statement_end(j)
                    for k in range(j, e + 1):
                        self.static_ctx[k] = True
            i += 1

    def _functions(self):
        toks = self.toks
        n = len(toks)
        classes = []   # (name, body start, body end)
        for i, tk in enumerate(toks):
            if tk.text in ('struct', 'class') and i + 1 < n and toks[i + 1].kind == 'ident':
                j = i + 1
                while j < n and toks[j].text not in ('{', ';'):
                    j += 1
                if j < n and toks[j].text == '{':
                    classes.append((toks[i + 1].text, j, self.match[j]))
        i = 0
        while i < n:
            tk = toks[i]
            if tk.kind == 'ident' and tk.text not in KEYWORDS and self.t(i + 1) == '(' and not self.skip[i]:
                close = self.match[i + 1]
                j = close + 1
                while j < n and toks[j].text in ('const', 'noexcept', 'override', 'final'):
                    j += 1
                if j < n and toks[j].text == ':' and self.t(j + 1) != ':':   # constructor initializer list
                    while j < n and toks[j].text != '{':
                        j = self.match[j] + 1 if toks[j].text in '([' and j in self.match else j + 1
                        if j < n and toks[j].text == '{' and toks[j - 1].kind == 'ident':
                            j = self.match[j] + 1   # a braced member initializer
                if j < n and toks[j].text == '{':
                    body_end = self.match[j]
                    k = i - 1
                    is_constexpr = False
                    while k >= 0 and toks[k].text not in (';', '}', '{', ':') or (k >= 0 and toks[k].text == ':' and self.t(k - 1) == ':'):
                        if toks[k].text == 'constexpr':
                            is_constexpr = True
                        k -= 1
                    is_ctor = any(name == tk.text and s < i < e for name, s, e in classes)
                    for m in range(j, body_end + 1):
                        if self.func[m] is None:
                            self.func[m] = tk.text
                        if is_constexpr:
                            self.constexpr_fn[m] = True
                            if is_ctor:
                                self.static_ctx[m] = True
                    i = j
            i += 1

    # -- operand extents (C++ precedence) --

    def operand_end(self, i):
        """True if token i ends an operand (so a following +, -, *, & is binary)."""
        if i < 0:
            return False
        tk = self.toks[i]
        if tk.kind in ('number', 'string'):
            return True
        if tk.kind == 'ident':
            return tk.text not in KEYWORDS or tk.text in ('this', 'true', 'false', 'nullptr')
        if tk.text in (')', ']'):
            return True
        if tk.text == '>' and i in self.angle:
            return True
        return tk.text in ('++', '--')

    def binary_span(self, i):
        op = self.toks[i].text
        p = PREC[op]
        toks = self.toks
        # left operand: back over tighter (and, left-associative, equal) operators
        j = i - 1
        while j >= 0:
            x = toks[j]
            if x.text in (')', ']') or (x.text == '>' and j in self.angle):
                j = self.match[j] - 1
                continue
            if x.text in ('(', '[', '{', '}') or x.text in STOPS:
                break
            if x.kind == 'ident' and x.text in ('return', 'case', 'else', 'throw', 'do'):
                break
            if x.text in PREC:
                if self.operand_end(j - 1):
                    if PREC[x.text] < p:
                        break
                j -= 1
                continue
            if x.text in ('!', '~', '++', '--', '.', '->', '::') or x.kind in ('ident', 'number', 'string'):
                j -= 1
                continue
            break
        lo = j + 1
        # right operand: forward over tighter operators only
        j = i + 1
        expect = True
        while j < len(toks):
            x = toks[j]
            if x.text in ('(', '[') or (x.text == '<' and j in self.angle):
                j = self.match[j] + 1
                expect = False
                continue
            if x.text == '{' and j > 0 and (toks[j - 1].kind == 'ident' or (j - 1) in self.angle) and not expect:
                j = self.match[j] + 1   # a braced initializer: T{...}
                continue
            if x.text in (')', ']', '}') or x.text in STOPS:
                break
            if x.text in PREC:
                if expect:
                    j += 1   # unary
                    continue
                if PREC[x.text] <= p:
                    break
                expect = True
                j += 1
                continue
            if x.text in ('!', '~', '.', '->', '::'):   # a prefix operator or a member access: an operand follows
                expect = True
                j += 1
                continue
            if x.text in ('++', '--'):
                j += 1
                continue
            if x.kind in ('ident', 'number', 'string'):
                expect = False
                j += 1
                continue
            break
        hi = j - 1
        return lo, hi

    def is_declaration(self, i):
        """True if the statement starting at token i declares something: a
        (qualified, templated) type name, then * or &, then a name."""
        toks, j, n = self.toks, i, len(self.toks)
        while j < n and toks[j].text in ('const', 'static', 'constexpr', 'volatile'):
            j += 1
        if j >= n or toks[j].kind != 'ident':
            return False
        j += 1
        while j < n:
            if toks[j].text == '::' and j + 1 < n and toks[j + 1].kind == 'ident':
                j += 2
            elif toks[j].text == '<' and j in self.angle:
                j = self.match[j] + 1
            else:
                break
        while j < n and toks[j].text in ('*', '&', 'const'):
            j += 1
        return j < n and toks[j].kind == 'ident' and toks[j].text not in KEYWORDS

    def primary_end(self, j):
        """Last token of the postfix expression starting at token j (the operand
        of a unary operator), or -1."""
        toks, n = self.toks, len(self.toks)
        if j >= n:
            return -1
        if toks[j].text == '(':
            j = self.match[j] + 1
        elif toks[j].kind in ('ident', 'number'):
            j += 1
        else:
            return -1
        while j < n:
            x = toks[j].text
            if x in ('(', '['):
                j = self.match[j] + 1
            elif x == '<' and j in self.angle:
                j = self.match[j] + 1
            elif x in ('.', '->', '::') and j + 1 < n and toks[j + 1].kind == 'ident':
                j += 2
            else:
                break
        return j - 1

    def statement_span(self, i):
        """The expression statement starting at token i: (i, index of its ';')."""
        return i, self._statement_end(i)


# ---- mutant generation ---------------------------------------------------------------

def bump_literal(text):
    """A changed constant: integers +1 (kept in their base and suffix), floats
    doubled below 2 and +1 from 2 up, booleans flipped. None if not a literal."""
    if text in ('true', 'false'):
        return 'false' if text == 'true' else 'true'
    m = re.match(r"^(0[xX][0-9a-fA-F']+|[0-9][0-9']*)([uUlL]*)$", text)
    if m:
        digits = m.group(1).replace("'", '')
        if digits.lower().startswith('0x'):
            v = int(digits, 16) + 1
            width = len(digits) - 2
            s = ('0x%0' + str(width) + 'X') % v if digits[2:].isupper() or digits[2:].isdigit() else ('0x%0' + str(width) + 'x') % v
            return s + m.group(2)
        if len(digits) > 1 and digits.startswith('0'):
            return None   # octal: leave alone
        return str(int(digits) + 1) + m.group(2)
    m = re.match(r"^([0-9.]+(?:[eE][+-]?[0-9]+)?)([fFlL]?)$", text)
    if m and ('.' in m.group(1) or 'e' in m.group(1).lower()):
        v = float(m.group(1))
        nv = v * 2 if abs(v) < 2 else v + 1
        if nv == 0:
            nv = 1.0
        s = repr(nv)
        if 'e' not in s and '.' not in s:
            s += '.0'
        return s + m.group(2)
    return None


class Mutant:
    def __init__(self, path, op, lo, hi, orig, repl, line, desc, line_text, constexpr_fn, static, kind):
        self.path, self.op = path, op
        self.lo, self.hi = lo, hi          # character span in the original file
        self.orig, self.repl = orig, repl  # original text of the span and its replacement (plain)
        self.line, self.desc, self.line_text = line, desc, line_text
        self.constexpr_fn, self.static, self.kind = constexpr_fn, static, kind
        self.id = None
        self.key = '%s|%s|%s' % (os.path.basename(path), norm(line_text), desc)

    def as_dict(self):
        return {'id': self.id, 'file': os.path.basename(self.path), 'line': self.line, 'op': self.op,
                'desc': self.desc, 'line_text': self.line_text.strip(), 'key': self.key,
                'static': self.static, 'constexpr_fn': self.constexpr_fn}


def norm(s):
    return ' '.join(s.split())


def generate(path, text, functions):
    p = Parsed(text)
    toks = p.toks
    lines = text.split('\n')
    out = []
    seen_on_line = {}

    def occurrence(line, what):
        k = (line, what)
        seen_on_line[k] = seen_on_line.get(k, 0) + 1
        return seen_on_line[k]

    def add(op, lo_tok, hi_tok, repl_fn, what, new, kind):
        tk = toks[lo_tok] if kind != 'op' else toks[what_index[0]]
        lo, hi = toks[lo_tok].start, toks[hi_tok].end
        orig = text[lo:hi]
        repl = repl_fn(orig)
        line = tk.line
        n = occurrence(line, (op, what))
        desc = "%s '%s' -> '%s'%s" % (op, what, new, '' if n == 1 else ' #%d' % n)
        i0 = what_index[0]
        out.append(Mutant(path, op, lo, hi, orig, repl, line, desc, lines[line - 1],
                          p.constexpr_fn[i0], p.static_ctx[i0], kind))

    what_index = [0]
    base = os.path.basename(path)
    for i, tk in enumerate(toks):
        if p.skip[i]:
            continue
        if functions is not None and p.func[i] not in functions:
            continue
        if p.func[i] is None and tk.text not in ('true', 'false') and tk.kind != 'number':
            continue   # outside any function body only default member initializers (constants) are mutated
        what_index[0] = i
        x = tk.text
        if tk.kind == 'punct' and x in REL_MUTANTS and i not in p.angle:
            if p.t(i - 1) == 'operator':
                continue
            lo_t, hi_t = p.binary_span(i)
            if lo_t >= i or hi_t <= i:
                continue
            for new in REL_MUTANTS[x]:
                kind = 'ROR-boundary' if new.strip('=') == x.strip('=') and x not in ('==', '!=') else 'ROR'
                a, b = toks[i].start - toks[lo_t].start, toks[i].end - toks[lo_t].start
                add(kind, lo_t, hi_t, lambda o, a=a, b=b, new=new: '((' + o[:a] + ')' + new + '(' + o[b:] + '))', x, new,
                    'op')
        elif tk.kind == 'punct' and x in ('&&', '||'):
            lo_t, hi_t = p.binary_span(i)
            if lo_t >= i or hi_t <= i:
                continue
            new = '||' if x == '&&' else '&&'
            a, b = toks[i].start - toks[lo_t].start, toks[i].end - toks[lo_t].start
            add('LCR', lo_t, hi_t, lambda o, a=a, b=b, new=new: '((' + o[:a] + ')' + new + '(' + o[b:] + '))', x, new,
                'op')
        elif tk.kind == 'number' or x in ('true', 'false'):
            new = bump_literal(x)
            if new is None:
                continue
            if p.func[i] is None:
                # a default member initializer (`T name = v;` / `T name{v}` in a class body)
                if not (p.t(i - 1) in ('=', '{') and p.t(i + 1) in (';', '}')):
                    continue
            add('CONST', i, i, lambda o, new=new: new, x, new, 'expr')
        elif x == 'return' and p.func[i] is not None:
            # an early return: the whole body of an `if` that has no else and is
            # followed by more statements of the same block
            e = p.statement_span(i)[1]
            body_open = None
            if p.t(i - 1) == '{' and p.t(e + 1) == '}' and p.match.get(e + 1) == i - 1:
                body_open, body_close = i - 1, e + 1
                cond_close = body_open - 1
            else:
                body_close = e
                cond_close = i - 1
            if p.t(cond_close) != ')' or p.t(p.match.get(cond_close, 0) - 1) != 'if':
                continue
            after = body_close + 1
            if p.t(after) in ('}', 'else', ''):
                continue
            what = norm(text[tk.start:toks[e].end])
            add('RET', i, e, lambda o: '{}', what, 'removed', 'stmt')
        elif tk.kind == 'ident' and p.func[i] is not None and (i == 0 or p.t(i - 1) in (';', '{', '}', ')')) and (
                p.t(i - 1) != ')' or p.t(p.match.get(i - 1, 0) - 1) in ('if', 'for', 'while') or
                (p.t(i - 2) == 'void' and p.t(i - 3) == '(')):
            # an expression statement: removable if it is a clamp
            start = i
            if p.t(i - 1) == ')' and p.t(i - 2) == 'void':
                start = i - 3
            if x in KEYWORDS and x != 'void':
                continue
            e = p.statement_span(i)[1]
            body = toks[i:e]
            if p.is_declaration(i) or any(b.text == '{' for b in body):
                continue
            names = {b.text for b in body}
            eq = next((k for k, b in enumerate(body) if b.text in ('=', '|=')), None)
            lhs = norm(''.join(b.text for b in body[:eq])) if eq is not None else None
            if names & CLAMP_CALLS or (base in CLAMP_ASSIGN_FILES and eq is not None):
                op = 'CLAMP'
            elif names & SAFETY_CALLS or lhs in STATUS_TARGETS:
                op = 'STMT'
            else:
                continue
            what = norm(text[toks[start].start:toks[e].end])
            what_index[0] = i
            add(op, start, e, lambda o: '{}', what, 'removed', 'stmt')
        elif x == '!' and tk.kind == 'punct' and p.func[i] is not None:
            e = p.primary_end(i + 1)
            if e <= i:
                continue
            operand = text[toks[i + 1].start:toks[e].end]
            add('NEG', i, e, lambda o, operand=operand: '(' + operand + ')', '!', 'removed', 'expr')
        elif x == 'std' and p.t(i + 1) == '::' and p.t(i + 2) in ('max', 'min') and p.t(i + 3) == '(' \
                and p.func[i] is not None:
            close = p.match[i + 3]
            args = toks[i + 4:close]
            depth = 0
            comma = None
            for k, a in enumerate(args):
                if a.text in '([{':
                    depth += 1
                elif a.text in ')]}':
                    depth -= 1
                elif a.text == ',' and depth == 0:
                    comma = i + 4 + k
            if comma is None:
                continue
            for which, (s, e) in (('first', (i + 4, comma - 1)), ('second', (comma + 1, close - 1))):
                arg = text[toks[s].start:toks[e].end]
                what = 'std::%s(...)' % p.t(i + 2)
                add('CLAMP', i, close, lambda o, arg=arg: '(' + arg + ')', what, arg.strip(), 'expr')
    # the same mutation on identical lines of one file: numbered in file order
    # (" @2"), so that every mutant's key is unique
    seen = {}
    for m in out:
        k = (norm(m.line_text), m.desc)
        seen[k] = seen.get(k, 0) + 1
    nth = {}
    for m in out:
        k = (norm(m.line_text), m.desc)
        if seen[k] > 1:
            nth[k] = nth.get(k, 0) + 1
            m.desc += ' @%d' % nth[k]
        m.desc = m.desc.replace(' | ', ' |')
        m.key = '%s|%s|%s' % (os.path.basename(m.path), norm(m.line_text), m.desc)
    return out, p


# ---- schema rendering ----------------------------------------------------------------

SELECTOR = r'''
#ifndef IWPGPE_MUTANT_SCHEMA_SELECTOR
#define IWPGPE_MUTANT_SCHEMA_SELECTOR
#include <cstdlib>
namespace iwpgpe_mutant {
inline int& active_slot() noexcept { static int v = -2; return v; }
inline int active() noexcept {
  int& v = active_slot();
  if (v == -2) {
    const char* s = std::getenv("IWPGPE_MUTANT");
    int n = -1;
    if (s != nullptr && *s != 0) {
      n = 0;
      for (; *s >= '0' && *s <= '9'; ++s) { n = n * 10 + static_cast<int>(*s - '0'); }
    }
    v = n;
  }
  return v;
}
constexpr bool on(int id) noexcept { return __builtin_is_constant_evaluated() ? false : active() == id; }
}  // namespace iwpgpe_mutant
#endif
'''


def render_schema(text, mutants):
    """The file with every (non-static) mutant behind iwpgpe_mutant::on(id).
    Nested sites are rendered recursively; a mutant's own replacement keeps
    the original text of its inner sites (only one is ever on). Newlines in
    replacements are flattened so that every line keeps its number."""
    sites = sorted(mutants, key=lambda m: (m.lo, -m.hi))
    # drop sites that overlap partially (they go to the rebuild path)
    kept = []
    for m in sites:
        bad = False
        for k in kept:
            if k.lo < m.lo < k.hi < m.hi or m.lo < k.lo < m.hi < k.hi:
                bad = True
                break
        if bad:
            m.static = True
        else:
            kept.append(m)

    def render(lo, hi, items):
        out = []
        pos = lo
        idx = 0
        while idx < len(items):
            m = items[idx]
            # children: later items inside m's span
            group = [m]
            j = idx + 1
            while j < len(items) and items[j].lo >= m.lo and items[j].hi <= m.hi:
                group.append(items[j])
                j += 1
            # items with the same span: all alternatives at this site
            same = [g for g in group if g.lo == m.lo and g.hi == m.hi]
            inner = [g for g in group if not (g.lo == m.lo and g.hi == m.hi)]
            out.append(text[pos:m.lo])
            inner_text = render(m.lo, m.hi, inner)
            expr = m.kind != 'stmt'
            for s in same:
                flat = s.repl.replace('\n', ' ')
                if expr:
                    inner_text = '(iwpgpe_mutant::on(%d) ? (%s) : (%s))' % (s.id, flat, inner_text)
                else:
                    inner_text = '{ if (!iwpgpe_mutant::on(%d)) { %s } }' % (s.id, inner_text)
            out.append(inner_text)
            pos = m.hi
            idx = j
        out.append(text[pos:hi])
        return ''.join(out)

    return insert_selector(render(0, len(text), kept))


def selector_line(text):
    """The schema's one added line (#include of the selector) goes after this
    line (1-based): the last #include, or #pragma once."""
    last = 0
    for k, l in enumerate(text.split('\n')):
        if l.lstrip().startswith('#include') or l.lstrip().startswith('#pragma once'):
            last = k + 1
    return last


def insert_selector(body):
    lines = body.split('\n')
    at = selector_line(body)
    lines.insert(at, '#include "%s"' % SELECTOR_PATH[0])
    return '\n'.join(lines)


SELECTOR_PATH = ['']   # set in main(): <src>/build/iwpgpe_mutant_schema.hpp


# ---- the source copy, the build, the tests -----------------------------------------------

def run(cmd, cwd=None, env=None, timeout=None, capture=True):
    return subprocess.run(cmd, cwd=cwd, env=env, timeout=timeout, stdout=subprocess.PIPE if capture else None,
                          stderr=subprocess.STDOUT if capture else None, text=True)


def git(*args):
    r = run(['git', '-C', ROOT] + list(args))
    if r.returncode != 0:
        raise SystemExit('git %s: %s' % (' '.join(args), r.stdout))
    return r.stdout


def sync_tree(src_dir, rev, worktree):
    """Makes src_dir hold the tracked files of `rev` (or, with worktree, the
    live checkout's tracked and untracked-but-not-ignored files), writing only
    the files whose content differs, so that the incremental build rebuilds
    only what changed. Returns the list of files that differ from rev when
    worktree is set."""
    wanted = {}
    if worktree:
        names = [n for n in git('ls-files', '-co', '--exclude-standard', '-z').split('\0') if n]
        for n in names:
            fp = os.path.join(ROOT, n)
            if n.startswith('build/') or not os.path.isfile(fp) or os.path.islink(fp):
                continue
            with open(fp, 'rb') as f:
                wanted[n] = (f.read(), os.stat(fp).st_mode & 0o777)
    else:
        data = subprocess.run(['git', '-C', ROOT, 'archive', '--format=tar', rev], stdout=subprocess.PIPE,
                              check=True).stdout
        with tempfile.TemporaryFile() as tf:
            tf.write(data)
            tf.seek(0)
            with tarfile.open(fileobj=tf) as tar:
                for mem in tar.getmembers():
                    if mem.isfile():
                        wanted[mem.name] = (tar.extractfile(mem).read(), mem.mode & 0o777)
    os.makedirs(src_dir, exist_ok=True)
    written = 0
    for name, (content, mode) in wanted.items():
        dst = os.path.join(src_dir, name)
        try:
            with open(dst, 'rb') as f:
                same = f.read() == content
        except OSError:
            same = False
        if not same:
            os.makedirs(os.path.dirname(dst), exist_ok=True)
            with open(dst, 'wb') as f:
                f.write(content)
            written += 1
        if (os.stat(dst).st_mode & 0o777) != mode:
            os.chmod(dst, mode)
    removed = 0
    for dirpath, dirnames, filenames in os.walk(src_dir):
        rel = os.path.relpath(dirpath, src_dir)
        if rel == 'build' or rel.startswith('build' + os.sep):
            dirnames[:] = []
            continue
        for fn in filenames:
            r = os.path.normpath(os.path.join(rel, fn))
            if r not in wanted:
                os.remove(os.path.join(dirpath, fn))
                removed += 1
    dirty = []
    if worktree:
        dirty = [l[3:] for l in git('status', '--porcelain').split('\n') if l.strip()]
    return written, removed, dirty


class Builder:
    def __init__(self, src, build, jobs, log):
        self.src, self.build, self.jobs, self.log = src, build, jobs, log
        self.env = dict(os.environ)
        self.env.pop('IWPGPE_MUTANT', None)

    def configure(self):
        """Configures the build (the `mutation` preset) the first time, and
        regenerates it every run (the tree may have new targets)."""
        if not os.path.exists(os.path.join(self.build, 'build.ninja')):
            cmd = ['cmake', '-S', self.src, '--preset', 'mutation', '-B', self.build]
        else:
            cmd = ['cmake', '-S', self.src, '-B', self.build]
        r = run(cmd, cwd=self.src, env=self.env)
        if r.returncode != 0:
            self.log(r.stdout[-3000:])
            raise SystemExit('configure failed (the source needs the `mutation` preset of CMakePresets.json)')

    def targets(self, regex):
        r = run(['ninja', '-C', self.build, '-t', 'targets', 'all'], env=self.env)
        out = []
        for l in r.stdout.split('\n'):
            name, _, rule = l.partition(': ')
            if rule.strip() == 'phony' and re.match(regex, name) and '/' not in name:
                out.append(name)
        return sorted(set(out))

    def build_targets(self, targets):
        r = run(['nice', '-n', '5', 'cmake', '--build', self.build, '-j', str(self.jobs), '--target'] + targets,
                env=self.env)
        return r.returncode == 0, r.stdout


class Tests:
    """The ctests of one group, in two stages (fast first) with --stop-on-failure."""

    def __init__(self, build, regex, jobs, log):
        self.build, self.regex, self.jobs, self.log = build, regex, jobs, log
        self.numbers = {}
        self.durations = {}
        self.excluded = []
        self.stages = []
        self.kills = {}

    def list_tests(self):
        r = run(['ctest', '--test-dir', self.build, '-N'])
        for l in r.stdout.split('\n'):
            m = re.match(r'^\s*Test\s+#(\d+): (.*)$', l)
            if m and re.match(self.regex, m.group(2)):
                self.numbers[m.group(2)] = int(m.group(1))

    def baseline(self, env, timeout):
        self.list_tests()
        if not self.numbers:
            raise SystemExit('no ctest matches %s' % self.regex)
        ok, out, dt = self.run_numbers(sorted(self.numbers.values()), env, timeout, stop=False)
        for l in out.split('\n'):
            m = re.match(r'^\s*\d+/\d+ Test\s+#(\d+): (.*?) \.+\s*(\S.*?)\s+([\d.]+) sec', l)
            if m:
                name = m.group(2).strip()
                self.durations[name] = float(m.group(4))
                if not m.group(3).startswith('Passed'):
                    self.excluded.append(name)
        for name in self.excluded:
            self.numbers.pop(name, None)
        fast = sorted(n for t, n in self.numbers.items() if self.durations.get(t, 99) <= 1.0)
        slow = sorted(n for t, n in self.numbers.items() if self.durations.get(t, 99) > 1.0)
        slowest = max([self.durations.get(t, 1) for t in self.numbers] + [1])
        self.stages = [(fast, 10), (slow, max(60, int(5 * slowest) + 10))]
        self.stages = [(s, t) for s, t in self.stages if s]
        return dt

    def run_numbers(self, numbers, env, timeout, stop=True):
        cmd = ['ctest', '--test-dir', self.build, '-j', str(self.jobs), '--timeout', str(timeout),
               '-I', '0,0,0,' + ','.join(str(n) for n in numbers)]
        if stop:
            cmd.append('--stop-on-failure')
        t0 = time.time()
        r = run(cmd, env=env)
        return r.returncode == 0, r.stdout, time.time() - t0

    def kill(self, env, file_key):
        """(killed, killer): the first failing test name, '(timeout)' appended
        on a timeout. The tests that killed most mutants of this file so far run
        first (a stage of their own), then the other fast ones, then the slow."""
        counts = self.kills.setdefault(file_key, {})
        fast, fast_timeout = self.stages[0]
        top = sorted((n for n in fast if counts.get(n, 0) > 0), key=lambda n: -counts[n])[:8]
        stages = ([(sorted(top), fast_timeout)] if top else []) + \
            [([n for n in fast if n not in top], fast_timeout)] + self.stages[1:]
        for numbers, timeout in stages:
            if not numbers:
                continue
            ok, out, _ = self.run_numbers(numbers, env, timeout)
            if not ok:
                killer = '?'
                m = re.search(r'The following tests FAILED:\s*\n\s*(\d+) - (.*?) \(([\w ]+)\)', out)
                if not m:
                    m = re.search(r'Test\s+#(\d+): (.*?) \.+\s*\*+(Timeout|Failed|Exception)', out)
                if m:
                    killer = m.group(2) + (' (timeout)' if 'Timeout' in m.group(3) else '')
                    n = int(m.group(1))
                    counts[n] = counts.get(n, 0) + 1
                return True, killer
        return False, ''


# ---- equivalents ---------------------------------------------------------------------------

def read_equivalents(path):
    """file | line | mutation | source line | reason  (the line is a hint: the
    match is on file, mutation and the source line's text)."""
    eq = {}
    if not os.path.exists(path):
        return eq
    with open(path, encoding='utf-8') as f:
        for n, l in enumerate(f, 1):
            if not l.strip() or l.lstrip().startswith('#'):
                continue
            # the source line may hold " | " itself: the reason is after the last one
            parts = l.rstrip('\n').split(' | ', 3)
            if len(parts) == 4 and ' | ' in parts[3]:
                parts = parts[:3] + parts[3].rsplit(' | ', 1)
            parts = [x.strip() for x in parts]
            if len(parts) != 5 or not parts[4]:
                raise SystemExit('%s:%d: want "file | line | mutation | source line | reason"' % (path, n))
            key = '%s|%s|%s' % (parts[0], norm(parts[3]), parts[2])
            eq[key] = {'line': parts[1], 'reason': parts[4], 'used': False}
    return eq


# ---- the run -------------------------------------------------------------------------------

def main():
    ap = argparse.ArgumentParser(description=__doc__.split('\n\n')[0], formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument('--rev', default='HEAD', help='commit whose tracked files are mutated (default HEAD)')
    ap.add_argument('--worktree', action='store_true',
                    help='mutate the live checkout\'s files instead (uncommitted work included; the report lists it)')
    ap.add_argument('--src', default=os.path.join(ROOT, 'build', 'mutation-src'), help='the private source copy')
    ap.add_argument('--build', default=os.path.join(ROOT, 'build', 'mutation'), help='its build directory')
    ap.add_argument('--files', default='', help='comma-separated basenames (default: all of FILES)')
    ap.add_argument('--sample', type=int, default=0, help='a deterministic sample of N mutants per file')
    ap.add_argument('--max', type=int, default=0, help='at most N mutants in all (after --sample)')
    ap.add_argument('--only', default='', help='regex over mutant keys or "file:line": run only these')
    ap.add_argument('--rerun', default='', help='a results JSON: run only the mutants that survived there')
    ap.add_argument('--list', action='store_true', help='list the mutants and exit')
    ap.add_argument('--no-schema', action='store_true', help='rebuild every mutant (slow; the literal method)')
    ap.add_argument('--confirm', action='store_true', help='rebuild each schema survivor and run it again')
    ap.add_argument('--jobs', type=int, default=2)
    ap.add_argument('--equivalents', default=os.path.join(ROOT, 'tests', 'mutation', 'equivalent.txt'))
    ap.add_argument('--report', default=os.path.join(ROOT, 'tests', 'mutation', 'REPORT.md'))
    ap.add_argument('--results', default='', help='JSON results (default <build>/mutation-results.json)')
    ap.add_argument('--report-from', default='', help='write the report of this results JSON (no build, no run)')
    args = ap.parse_args()
    if args.report_from:
        return report_from(args)

    t_start = time.time()
    logf = open(os.path.join(args.build + '-log.txt'), 'w') if not args.list else None

    def log(msg):
        line = '[%6.0fs] %s' % (time.time() - t_start, msg)
        if logf:
            logf.write(line + '\n')
            logf.flush()
        print(line, flush=True)

    rev = git('rev-parse', args.rev).strip()
    written, removed, dirty = sync_tree(args.src, rev, args.worktree) if not args.list else (0, 0, [])
    chosen = [f for f in FILES if not args.files or os.path.basename(f[0]) in args.files.split(',')]
    mutants = []
    originals = {}
    for path, group, functions in chosen:
        if args.list:
            text = git('show', '%s:%s' % (rev, path)) if not args.worktree else open(os.path.join(ROOT, path)).read()
        else:
            with open(os.path.join(args.src, path), encoding='utf-8') as f:
                text = f.read()
        originals[path] = text
        ms, _ = generate(path, text, functions)
        for m in ms:
            m.group = group
        if args.sample:
            ms = sorted(ms, key=lambda m: hashlib.sha1(m.key.encode()).hexdigest())[:args.sample]
            ms.sort(key=lambda m: m.lo)
        mutants.extend(ms)
    if args.only:
        mutants = [m for m in mutants if re.search(args.only, m.key) or
                   args.only == '%s:%d' % (os.path.basename(m.path), m.line)]
    if args.rerun:
        with open(args.rerun) as f:
            again = {r['key'] for r in json.load(f)['results'] if r['status'] in ('survived', 'equivalent')}
        mutants = [m for m in mutants if m.key in again]
    if args.max:
        mutants = mutants[:args.max]
    for k, m in enumerate(mutants):
        m.id = k
    if args.list:
        for m in mutants:
            flags = (' static' if m.static else '') + (' constexpr-fn' if m.constexpr_fn else '')
            print('%4d %s:%d %s%s   | %s' % (m.id, os.path.basename(m.path), m.line, m.desc, flags, norm(m.line_text)))
        print('%d mutants' % len(mutants))
        return 0

    SELECTOR_PATH[0] = os.path.join(args.src, 'build', 'iwpgpe_mutant_schema.hpp')
    os.makedirs(os.path.dirname(SELECTOR_PATH[0]), exist_ok=True)
    with open(SELECTOR_PATH[0], 'w', encoding='utf-8') as f:
        f.write(SELECTOR.lstrip('\n'))
    equivalents = read_equivalents(args.equivalents)
    log('rev %s%s; source copy %s (%d files written, %d removed); %d mutants' % (
        rev[:10], ' + worktree (%d files differ)' % len(dirty) if args.worktree else '', args.src, written,
        removed, len(mutants)))
    b = Builder(args.src, args.build, args.jobs, log)
    b.configure()
    groups = sorted({m.group for m in mutants})
    gtargets = {g: b.targets(GROUPS[g]['targets']) for g in groups}

    def restore_all():
        for path, text in originals.items():
            fp = os.path.join(args.src, path)
            with open(fp, encoding='utf-8') as f:
                if f.read() == text:
                    continue
            with open(fp, 'w', encoding='utf-8') as f:
                f.write(text)

    # 1. the original: build, and the baseline of every group's tests
    restore_all()
    all_targets = sorted({t for g in groups for t in gtargets[g]})
    ok, out = b.build_targets(all_targets)
    if not ok:
        log(out[-4000:])
        raise SystemExit('the original does not build')
    gtargets = {g: b.targets(GROUPS[g]['targets']) for g in groups}   # after a reconfigure
    tests = {}
    env0 = dict(b.env)
    for g in groups:
        tests[g] = Tests(args.build, GROUPS[g]['tests'], args.jobs, log)
        dt = tests[g].baseline(env0, 600)
        log('group %s: targets %s; %d ctests (%d excluded, failing on the original: %s), baseline %.0f s; '
            'stages of %s ctests' % (g, ' '.join(gtargets[g]), len(tests[g].numbers), len(tests[g].excluded),
                                     ', '.join(tests[g].excluded), dt,
                                     ' + '.join('%d (timeout %d s)' % (len(n), t) for n, t in tests[g].stages)))
    log('original built and tested')

    results = {}

    def record(m, status, killer, mode, seconds):
        results[m.id] = dict(m.as_dict(), status=status, killer=killer, mode=mode, seconds=round(seconds, 1))

    # 2. the schema: every mutant not static, one build
    schema_ms = [] if args.no_schema else [m for m in mutants if not m.static]
    for attempt in range(8):
        if not schema_ms:
            break
        for path, text in originals.items():
            ms = [m for m in schema_ms if m.path == path]
            if not ms:
                continue
            schema = render_schema(text, ms)
            with open(os.path.join(args.src, path), 'w', encoding='utf-8') as f:
                f.write(schema)
        schema_ms = [m for m in schema_ms if not m.static]   # partial overlaps moved out
        ok, out = b.build_targets(all_targets)
        if ok:
            break
        # the sites on the lines the compiler refused go to the rebuild path
        refused = set()
        for l in out.split('\n'):
            mm = re.match(r'^([^:\s]+):(\d+):\d+: error', l)
            if mm:
                fp = os.path.relpath(os.path.normpath(os.path.join(args.build, mm.group(1))), args.src)
                refused.add((fp, int(mm.group(2))))
        moved = 0
        for m in schema_ms:
            first = m.line
            last = first + originals[m.path][m.lo:m.hi].count('\n')
            added = selector_line(originals[m.path])
            for fp, line in refused:
                if fp == m.path and first <= (line - 1 if line > added else line) <= last:
                    m.static = True
                    moved += 1
                    break
        log('schema build refused %d line(s); %d mutants moved to the rebuild path' % (len(refused), moved))
        if not moved:
            log(out[-6000:])
            restore_all()
            raise SystemExit('the schema does not build, and no mutant site explains it')
        schema_ms = [m for m in schema_ms if not m.static]
    if schema_ms:
        for g in groups:   # the schema with no mutant on must pass as the original does
            ok, out, dt = tests[g].run_numbers(sorted(tests[g].numbers.values()), env0, 600, stop=False)
            if not ok:
                log(out[-4000:])
                restore_all()
                raise SystemExit('the schema with no mutant on fails group %s' % g)
        log('schema built: %d mutants behind IWPGPE_MUTANT, its baseline passes' % len(schema_ms))
        for k, m in enumerate(schema_ms):
            env = dict(env0, IWPGPE_MUTANT=str(m.id))
            t0 = time.time()
            killed, killer = tests[m.group].kill(env, m.path)
            record(m, 'killed' if killed else 'survived', killer, 'schema', time.time() - t0)
            if not killed or (k + 1) % 25 == 0:
                log('%d/%d %s:%d %s: %s %s' % (k + 1, len(schema_ms), os.path.basename(m.path), m.line, m.desc,
                                               'killed by' if killed else 'SURVIVED', killer))

    # 3. the rebuild path
    rebuild = [m for m in mutants if m.id not in results]
    rebuild += [m for m in mutants if m.id in results and results[m.id]['status'] == 'survived'
                and (args.confirm or m.constexpr_fn)]
    restore_all()
    if rebuild:
        log('rebuild path: %d mutants' % len(rebuild))
    for k, m in enumerate(rebuild):
        text = originals[m.path]
        mutated = text[:m.lo] + m.repl + text[m.hi:]
        fp = os.path.join(args.src, m.path)
        with open(fp, 'w', encoding='utf-8') as f:
            f.write(mutated)
        t0 = time.time()
        ok, out = b.build_targets(gtargets[m.group])
        if not ok:
            err = next((l for l in out.split('\n') if ': error' in l), 'build failed')
            record(m, 'not compiled', err.strip()[:160], 'rebuild', time.time() - t0)
        else:
            killed, killer = tests[m.group].kill(env0, m.path)
            record(m, 'killed' if killed else 'survived', killer, 'rebuild', time.time() - t0)
        with open(fp, 'w', encoding='utf-8') as f:
            f.write(text)
        r = results[m.id]
        log('rebuild %d/%d %s:%d %s: %s %s (%.0f s)' % (k + 1, len(rebuild), os.path.basename(m.path), m.line,
                                                         m.desc, r['status'], r['killer'], r['seconds']))
    restore_all()

    # 4. equivalents, the report
    apply_equivalents(results, equivalents)
    elapsed = time.time() - t_start
    res_path = args.results or os.path.join(args.build, 'mutation-results.json')
    groups = {g: {'regex': t.regex, 'ctests': len(t.numbers), 'excluded': t.excluded} for g, t in tests.items()}
    with open(res_path, 'w') as f:
        json.dump({'rev': rev, 'worktree_dirty': dirty, 'elapsed_s': elapsed, 'argv': sys.argv[1:],
                   'date': datetime.datetime.now().strftime('%Y-%m-%d %H:%M'), 'files': [p for p, _, _ in chosen],
                   'groups': groups, 'results': [results[k] for k in sorted(results)]}, f, indent=1)
    write_report(args, rev, dirty, results, equivalents, elapsed, chosen, groups, sys.argv[1:],
                 datetime.datetime.now().strftime('%Y-%m-%d %H:%M'))
    log('done in %.0f s; report %s' % (elapsed, args.report))
    return 0


def report_from(args):
    """--report-from: the report of an earlier run's results JSON, with the
    equivalents as equivalent.txt has them now (a survivor explained after the
    run is marked without running it again)."""
    with open(args.report_from) as f:
        d = json.load(f)
    results = {r['id']: r for r in d['results']}
    for r in results.values():
        if r['status'] == 'equivalent':
            r['status'] = 'survived'
        r.pop('reason', None)
        r.pop('listed_equivalent_but', None)
    equivalents = read_equivalents(args.equivalents)
    apply_equivalents(results, equivalents)
    files = d.get('files') or [p for p, _, _ in FILES]
    chosen = [f for f in FILES if f[0] in files]
    groups = d.get('groups')
    if groups is None:   # a results file from before groups were recorded: count them in the build
        groups = {}
        for g in sorted({grp for p, grp, _ in chosen}):
            t = Tests(args.build, GROUPS[g]['tests'], args.jobs, None)
            t.list_tests()
            groups[g] = {'regex': t.regex, 'ctests': len(t.numbers), 'excluded': []}
    write_report(args, d['rev'], d.get('worktree_dirty', []), results, equivalents, d['elapsed_s'], chosen, groups,
                 d.get('argv', []), d.get('date') or datetime.datetime.fromtimestamp(
                     os.path.getmtime(args.report_from)).strftime('%Y-%m-%d %H:%M'))
    return 0


def apply_equivalents(results, equivalents):
    for r in results.values():
        if r['status'] == 'survived' and r['key'] in equivalents:
            r['status'] = 'equivalent'
            r['reason'] = equivalents[r['key']]['reason']
            equivalents[r['key']]['used'] = True
        elif r['key'] in equivalents:
            equivalents[r['key']]['used'] = True
            r['listed_equivalent_but'] = r['status']


def write_report(args, rev, dirty, results, equivalents, elapsed, chosen, groups, argv, date):
    rows = []
    totals = [0] * 6
    for path, group, functions in chosen:
        base = os.path.basename(path)
        rs = [r for r in results.values() if r['file'] == base]
        k = sum(r['status'] == 'killed' for r in rs)
        s = sum(r['status'] == 'survived' for r in rs)
        e = sum(r['status'] == 'equivalent' for r in rs)
        nc = sum(r['status'] == 'not compiled' for r in rs)
        viable = k + s
        score = '%.1f %%' % (100.0 * k / viable) if viable else '—'
        rows.append('| `%s`%s | %d | %d | %d | %d | %d | %s |' % (
            base, ' (fault path)' if functions else '', len(rs), k, s, e, nc, score))
        for idx, v in enumerate((len(rs), k, s, e, nc)):
            totals[idx] += v
    viable = totals[1] + totals[2]
    out = ['# Mutation report', '',
           'Run %s on commit `%s`%s, by `/usr/bin/python3 tests/mutation/mutate.py%s` '
           '(tests/mutation/README.md), in %.0f min (%.0f s) on the shared 2-core machine.%s' % (
               date, rev[:10], ' plus the working tree (%d files differing: %s)' % (len(dirty), ', '.join(dirty))
               if dirty else '', ''.join(' ' + a for a in argv), elapsed / 60, elapsed,
               ' Equivalents as `equivalent.txt` had them at %s (`--report-from`).' % (
                   datetime.datetime.now().strftime('%Y-%m-%d %H:%M')) if args.report_from else ''),
           '',
           'A mutant is killed when one of its group\'s ctests fails or times out, equivalent when it survives '
           'and `equivalent.txt` gives the reason, not compiled when the compiler (warnings as errors) refuses '
           'it on the rebuild path (not viable: out of the score). Score = killed / (killed + survived), '
           'equivalents left out.', '',
           '| file | mutants | killed | survived | equivalent | not compiled | killed of non-equivalent |',
           '| --- | ---: | ---: | ---: | ---: | ---: | ---: |']
    out += rows
    out.append('| **all** | %d | %d | %d | %d | %d | %s |' % (
        totals[0], totals[1], totals[2], totals[3], totals[4],
        '%.1f %%' % (100.0 * totals[1] / viable) if viable else '—'))
    out.append('')
    by_mode = {}
    for r in results.values():
        by_mode[r['mode']] = by_mode.get(r['mode'], 0) + 1
    out.append('Built as: %s. Tests per group: %s.' % (
        ', '.join('%s %d' % kv for kv in sorted(by_mode.items())),
        '; '.join('%s: %d ctests (`%s`)%s' % (g, t['ctests'], t['regex'],
                                              ', excluded as failing on the original: ' + ', '.join(t['excluded'])
                                              if t['excluded'] else '') for g, t in sorted(groups.items()))))
    out.append('')
    surv = [r for r in results.values() if r['status'] == 'survived']
    out.append('## Survivors (%d)' % len(surv))
    out.append('')
    if surv:
        out += ['| file:line | mutation | source line |', '| --- | --- | --- |']
        out += ['| %s:%d | %s | `%s` |' % (r['file'], r['line'], r['desc'], r['line_text']) for r in
                sorted(surv, key=lambda r: (r['file'], r['line']))]
    else:
        out.append('None.')
    out.append('')
    eqs = [r for r in results.values() if r['status'] == 'equivalent']
    out.append('## Equivalent (%d, reasons from equivalent.txt)' % len(eqs))
    out.append('')
    if eqs:
        out += ['| file:line | mutation | source line | reason |', '| --- | --- | --- | --- |']
        out += ['| %s:%d | %s | `%s` | %s |' % (r['file'], r['line'], r['desc'], r['line_text'], r['reason'])
                for r in sorted(eqs, key=lambda r: (r['file'], r['line']))]
    out.append('')
    odd = [r for r in results.values() if 'listed_equivalent_but' in r]
    unused = [k for k, v in equivalents.items() if not v['used']]
    if odd or unused:
        out.append('## equivalent.txt entries that did not apply')
        out.append('')
        out += ['- %s:%d %s: listed as equivalent but %s' % (r['file'], r['line'], r['desc'],
                                                              r['listed_equivalent_but']) for r in odd]
        out += ['- `%s`: no such mutant in this run' % k for k in unused]
        out.append('')
    nc = [r for r in results.values() if r['status'] == 'not compiled']
    if nc:
        out.append('## Not compiled (%d)' % len(nc))
        out.append('')
        out += ['- %s:%d %s — %s' % (r['file'], r['line'], r['desc'], r['killer'].split(': error: ')[-1])
                for r in sorted(nc, key=lambda r: (r['file'], r['line']))]
        out.append('')
    killers = {}
    for r in results.values():
        if r['status'] == 'killed':
            name = re.sub(r' \(timeout\)$', '', r['killer'])
            exe = ':'.join(name.split(':')[:2])
            killers[exe] = killers.get(exe, 0) + 1
    timeouts = sum(1 for r in results.values() if r['status'] == 'killed' and 'timeout' in r['killer'])
    out.append('## First killer, by test executable')
    out.append('')
    out.append(', '.join('`%s` %d' % kv for kv in sorted(killers.items(), key=lambda kv: -kv[1])) +
               ('; %d of the kills by a timeout.' % timeouts if timeouts else '.'))
    out.append('')
    with open(args.report, 'w', encoding='utf-8') as f:
        f.write('\n'.join(out))


if __name__ == '__main__':
    sys.exit(main())
