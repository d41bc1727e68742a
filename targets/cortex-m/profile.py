"""profile.py — the engine of profile.sh: where the instructions of one
tick go, per function, on the M4F (QEMU's gdbstub, every instruction
stepped), on the host twin (valgrind's gdbserver, callgrind for the tick)
or on the aarch64 Linux twin (qemu-aarch64's gdbstub, every instruction
stepped).

All three talk the GDB remote protocol to the stub (no gdb needed). The run
is deterministic, so every pass sees the same ticks. Pass 1 runs to the
(U+1)-th iwpgpe_request_evaluation_of_mean (the one after update U; in an
LTO image, which inlines it into main, to the run_trial that follows it),
then reads every tick's output up to the end of the next update and picks:
  update  every tick of update U+1 (window full for U >= 16): the update is
          sliced (PgpeLearner::update_slice), one bounded slice per kUpdate
          tick, so it is the run of consecutive kUpdate ticks that ends with
          the one whose output's `updates` went up; their instructions are
          folded per symbol together, and each slice's own count is listed,
  record  the tick before the update's first tick (the learning record that
          made it due),
  rollout the middle tick (t = T/2) of the last rollout before the record,
  homing  the middle tick of the homing between that rollout and the record.
Pass 2 reruns to those ticks: on the M4F and aarch64 it single-steps each
(from fw_controller_tick's entry to its return; between two slices the
program runs free) and folds the PCs per symbol (nm -C of the image; on
aarch64 also the shared libraries' dynamic symbols at their load biases
from ld.so's link_map, the PLT stubs and the IFUNC targets the GOT holds),
with a shadow call stack for the inclusive column; on the host it turns
callgrind's instrumentation on at each tick's entry and off at its return,
and dumps. On the M4F a pass 0 first reads the image's own SysTick sums
(reaching_main.c's cost rows) at each evaluation request, where no stop
falls inside a measured tick (a debugger stop moves QEMU's virtual clock, so
passes 1 and 2 spoil them); the host twins' fw_counter() is 0 (no figures).
The M4F files also quote cost_baseline.txt's row of the test image (per
tick; for the update, per slice). Writes <out>/{m4f,host,a64}-<phase>.txt.
PROFILE_PCS=<file> (M4F, aarch64): also every stepped PC with its count,
summed over the stepped ticks, one "<hex pc> <count>" line each — to read
beside `objdump -d` where LTO folds most of a tick into one function.
Python 3 standard library only.
"""
import argparse
import bisect
import os
import re
import socket
import struct
import subprocess
import sys
import tempfile
import time

PHASES = ("fault", "homing", "rollout", "record", "update")
# Every offset the passes read (runner r's output and cost rows, the output's
# phase, t and update count) comes from the image's own fw_profile_layout
# table (reaching_main.c), written by the compiler: see Layout.
LAYOUT_MAGIC, LAYOUT_VERSION = 0x4C505749, 1
LAYOUT_FIELDS = ("magic", "version", "words", "runner_size", "out_in_runner", "cost_in_runner", "cost_rows",
                 "phase_cost_size", "calls_in_cost", "max_in_cost", "total_in_cost", "output_size",
                 "phase_in_output", "rollout_tick_in_output", "updates_in_output", "phase_count")
# The M4F files compare with the fw:cost-<board> check's reference (the per-tick
# mean and max of the 3-update test image, per board and build type), kept
# current with the code, rather than with README figures.
BASELINE = os.path.join(os.path.dirname(os.path.abspath(__file__)), "cost_baseline.txt")
STEP_LIMIT = 5000000  # per tick: a tick that does not return is a bug, not a profile


class Stub:
    """A GDB remote-protocol client (RLE replies decoded). No-ack mode when
    the stub accepts it; otherwise every reply is acked ('+'): QEMU 7.2's
    user-mode stub has no QStartNoAckMode and resends an unacked reply."""

    def __init__(self, rfile, wfile):
        self.r, self.w, self.buf, self.ack = rfile, wfile, b"", False

    def start(self):
        self.w(b"+")
        self.ack = True
        self.ack = self.cmd("QStartNoAckMode") != "OK"
        self.cmd("?")

    def send(self, data):
        b = data.encode()
        self.w(b"$%s#%02x" % (b, sum(b) & 0xFF))

    def recv_bytes(self):
        while True:
            i = self.buf.find(b"$")
            j = self.buf.find(b"#", i + 1) if i >= 0 else -1
            if j >= 0 and len(self.buf) >= j + 3:
                pkt, self.buf = self.buf[i + 1:j], self.buf[j + 3:]
                if self.ack:
                    self.w(b"+")
                return re.sub(rb"(.)\*(.)", lambda m: m.group(1) * (m.group(2)[0] - 28), pkt)
            d = self.r()
            if not d:
                raise EOFError("stub closed the connection")
            self.buf += d

    def recv(self):
        return self.recv_bytes().decode()

    def cmd(self, data):
        self.send(data)
        return self.recv()

    def xfer(self, obj, annex=""):
        """qXfer:<obj>:read (binary replies, '}' escapes)."""
        data = b""
        while True:
            self.send("qXfer:%s:read:%s:%x,%x" % (obj, annex, len(data), 0x400))
            rep = self.recv_bytes()
            if rep[:1] not in (b"m", b"l"):
                raise RuntimeError("qXfer:%s: %r" % (obj, rep))
            data += re.sub(rb"}(.)", lambda m: bytes([m.group(1)[0] ^ 0x20]), rep[1:], flags=re.S)
            if rep[:1] == b"l":
                return data

    def monitor(self, text):
        self.send("qRcmd," + text.encode().hex())
        out = ""
        while True:
            rep = self.recv()
            if rep.startswith("O") and rep != "OK":
                out += bytes.fromhex(rep[1:]).decode(errors="replace")
            else:
                return out

    def regs(self, width, count):
        g = self.cmd("g")
        n = 2 * width
        return [int.from_bytes(bytes.fromhex(g[k:k + n]), "little") for k in range(0, count * n, n)]

    def mem(self, addr, size):
        return bytes.fromhex(self.cmd("m%x,%x" % (addr, size)))

    def word(self, addr, size=4):
        return int.from_bytes(self.mem(addr, size), "little")

    def string(self, addr, limit=512):
        out = b""
        while b"\0" not in out and len(out) < limit:
            out += self.mem(addr + len(out), 64)
        return out.split(b"\0")[0].decode(errors="replace")


class Arch:
    """Where the stub's 'g' packet keeps pc, sp, the link register and the
    third argument (the iwpgpe_output*), and the breakpoint kind."""

    def __init__(self, width, count, pc, sp, lr, arg2, kind, thumb=False):
        self.width, self.count, self.ipc, self.isp, self.ilr, self.iarg = width, count, pc, sp, lr, arg2
        self.kind, self.thumb = kind, thumb


ARM_M = Arch(4, 17, 15, 13, 14, 2, 2, thumb=True)  # r0-r15 first
X86_64 = Arch(8, 17, 16, 7, None, 3, 1)             # rax rbx rcx rdx rsi rdi rbp rsp r8-r15 rip
AARCH64 = Arch(8, 33, 32, 31, 30, 2, 4)             # x0-x30 sp pc


class Session:
    """Breakpoints, and continue/step that step off a breakpoint first."""

    def __init__(self, stub, arch):
        self.s, self.a = stub, arch
        self.ipc, self.isp, self.iarg = arch.ipc, arch.isp, arch.iarg
        self.bps = set()

    def regs(self):
        return self.s.regs(self.a.width, self.a.count)

    def bp(self, addr, on=True):
        self.s.cmd("%s0,%x,%d" % ("Z" if on else "z", addr, self.a.kind))
        (self.bps.add if on else self.bps.discard)(addr)

    def cont(self):
        pc = self.regs()[self.ipc]
        if pc in self.bps:
            self.s.cmd("z0,%x,%d" % (pc, self.a.kind))
            self.s.cmd("s")
            self.s.cmd("Z0,%x,%d" % (pc, self.a.kind))
        rep = self.s.cmd("c")
        if rep[:1] in ("W", "X"):
            raise EOFError("the program ended (%s) before the ticks were found" % rep)
        return self.regs()


def elf_bytes(path, addr, size):
    """`size` bytes at virtual address `addr` of the ELF file's sections
    (ELF32 or ELF64, little-endian), read from the file itself."""
    with open(path, "rb") as f:
        data = f.read()
    if data[:4] != b"\x7fELF" or data[5] != 1:
        sys.exit("profile: %s is not a little-endian ELF file" % path)
    wide = data[4] == 2
    if wide:
        shoff, = struct.unpack_from("<Q", data, 0x28)
        shentsize, shnum = struct.unpack_from("<HH", data, 0x3A)
    else:
        shoff, = struct.unpack_from("<I", data, 0x20)
        shentsize, shnum = struct.unpack_from("<HH", data, 0x2E)
    for k in range(shnum):
        h = shoff + k * shentsize
        if wide:
            sh_type, = struct.unpack_from("<I", data, h + 4)
            sh_addr, sh_offset, sh_size = struct.unpack_from("<QQQ", data, h + 0x10)
        else:
            sh_type, = struct.unpack_from("<I", data, h + 4)
            sh_addr, sh_offset, sh_size = struct.unpack_from("<III", data, h + 0x0C)
        if sh_type != 8 and sh_addr <= addr and addr + size <= sh_addr + sh_size:  # not NOBITS
            return data[sh_offset + addr - sh_addr:sh_offset + addr - sh_addr + size]
    sys.exit("profile: %s: no section holds 0x%x..0x%x" % (path, addr, addr + size))


class Layout:
    """reaching_main.c's fw_profile_layout, read from the image file: the
    offsets of runner r's members and of the iwpgpe_output fields the passes
    read. Refuses (exits) an image without the table, with another magic,
    version or size, a phase count other than PHASES', or a runner symbol
    whose size is not the table's sizeof(runner)."""

    def __init__(self, image, sizes):
        if "fw_profile_layout" not in sizes:
            sys.exit("profile: %s has no fw_profile_layout (an image from before the table, or not reaching_main.c)" % image)
        addr, size = sizes["fw_profile_layout"]
        if size != 4 * len(LAYOUT_FIELDS):
            sys.exit("profile: fw_profile_layout is %d bytes, this profile.py reads %d: rebuild, or update LAYOUT_FIELDS"
                     % (size, 4 * len(LAYOUT_FIELDS)))
        words = struct.unpack("<%dI" % len(LAYOUT_FIELDS), elf_bytes(image, addr, size))
        for k, v in zip(LAYOUT_FIELDS, words):
            setattr(self, k, v)
        if (self.magic, self.version, self.words) != (LAYOUT_MAGIC, LAYOUT_VERSION, len(LAYOUT_FIELDS)):
            sys.exit("profile: fw_profile_layout magic 0x%x version %d words %d, expected 0x%x %d %d" % (
                self.magic, self.version, self.words, LAYOUT_MAGIC, LAYOUT_VERSION, len(LAYOUT_FIELDS)))
        if self.phase_count != len(PHASES) or self.cost_rows != len(PHASES) + 1:
            sys.exit("profile: the image has %d phases and %d cost rows, profile.py knows %d phases (%s)" % (
                self.phase_count, self.cost_rows, len(PHASES), ", ".join(PHASES)))
        name = runner_symbol(sizes)
        runner = sizes.get(name) if name else None
        if runner is None or runner[1] != self.runner_size:
            sys.exit("profile: runner r (%s) is %s bytes in the symbol table, %d in fw_profile_layout" % (
                name or "r.<n>", runner[1] if runner else "no", self.runner_size))
        self.out_span = max(self.phase_in_output, self.rollout_tick_in_output, self.updates_in_output) + 4


def image_label(image):
    """The image's path from the repository's root (else its name)."""
    root = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    rel = os.path.relpath(os.path.abspath(image), root)
    return os.path.basename(image) if rel.startswith("..") else rel


RUNNER_SYMBOL = re.compile(r"r\.[0-9]+(\.lto_priv\.[0-9]+)?$")


def runner_symbol(names):
    """The name of main's `static runner r`: r.0 (GCC's name for a function's
    static), r.1.lto_priv.0 where LTO privatised it beside C++ units (the
    save image); exits when more than one symbol looks like it."""
    hits = sorted(n for n in names if RUNNER_SYMBOL.match(n))
    if len(hits) > 1:
        sys.exit("profile: %d symbols look like main's runner r: %s" % (len(hits), ", ".join(hits)))
    return hits[0] if hits else None


def find(names, prefix):
    """(name, address) of the symbol `prefix` or of its one GCC clone
    (prefix.constprop.0, .isra.0, ... under LTO); (None, None) if neither."""
    if prefix in names:
        return prefix, names[prefix]
    hits = sorted(n for n in names if n.startswith(prefix + "."))
    if len(hits) > 1:
        sys.exit("profile: %d clones of %s: %s" % (len(hits), prefix, ", ".join(hits)))
    return (hits[0], names[hits[0]]) if hits else (None, None)


class Program:
    """Where the picks hang in reaching_main.c: the tick (fw_controller_tick),
    the evaluation request (iwpgpe_request_evaluation_of_mean or, where LTO
    inlined it into main, the run_trial it is followed by) and runner r."""

    def __init__(self, names, layout, bias=0):
        self.layout = layout
        name, tick = find(names, "fw_controller_tick")
        request, trial = (find(names, n)[1] for n in ("iwpgpe_request_evaluation_of_mean", "run_trial"))
        runner_name = runner_symbol(names)
        runner = names.get(runner_name) if runner_name else None
        if tick is None or runner is None or (request is None and trial is None):
            sys.exit("profile: fw_controller_tick, runner r (r.<n>) or the evaluation request not found (not reaching_main.c?)")
        self.tick = bias + tick
        self.request = None if request is None else bias + request
        self.trial = None if trial is None else bias + trial
        self.out = bias + runner + layout.out_in_runner
        self.args = name == "fw_controller_tick"  # a clone (LTO's constprop) may have lost them
        self.note = "" if self.args and request is not None else (
            "; LTO: the tick is %s (its output runner r's), the evaluation request inlined into main (found by run_trial)" % name)

    def out_of(self, ses, regs):
        """The tick's iwpgpe_output*, at its entry."""
        if self.args:
            assert regs[ses.iarg] == self.out, "the tick's output is not runner r's + %d (fw_profile_layout)" % (
                self.layout.out_in_runner)
        return self.out


def skip(ses, prog, after, on_hit=lambda k: None):
    """Runs to update `after`'s evaluation request: the entry of the
    (after+1)-th iwpgpe_request_evaluation_of_mean (main calls it once
    before the first update and once after each) or, where it was inlined,
    of the first run_trial entered with out.updates == after (the
    evaluation's trial, right after the request; the trials that collect
    for update k are entered with k-1 updates). on_hit(k) at each k's."""
    if prog.request is not None:
        ses.bp(prog.request)
        for k in range(after + 1):
            ses.cont()
            on_hit(k)
        ses.bp(prog.request, False)
        return
    ses.bp(prog.trial)
    k, read = 0, read_out_fn(ses, prog.layout)
    while k <= after:
        ses.cont()
        u = read(prog.out)[2]
        assert u <= k, "update %d's evaluation trial not seen (updates %d)" % (k, u)
        if u == k:
            on_hit(k)
            k += 1
    ses.bp(prog.trial, False)


def survey(ses, prog, read_out):
    """Pass 1 from there: [(phase, t, updates)] of every tick up to the end
    of the next update (the kUpdate tick after which `updates` went up); a
    tick's output is read at the next tick's entry."""
    ses.bp(prog.tick)
    out = prog.out_of(ses, ses.cont())
    rows = []
    while not rows or not (rows[-1][0] == "update" and rows[-1][2] > rows[0][2]):
        ses.cont()
        phase, t, u = read_out(out)
        rows.append((PHASES[phase], t, u))
    return rows


def ret_addr(ses, r):
    """The return address at a function's entry."""
    if ses.a.ilr is not None:
        return r[ses.a.ilr] & ~1 if ses.a.thumb else r[ses.a.ilr]
    return ses.s.word(r[ses.isp], 8)


def pick(rows):
    """The ticks of the module docstring: {phase: [indices in rows]} (one
    index each but the update's, all its slices)."""
    last = len(rows) - 1
    first = last
    while first > 0 and rows[first - 1][0] == "update":
        first -= 1
    assert all(rows[i][2] == rows[0][2] for i in range(last)), "updates went up before the update's last slice: %r" % rows[first:]
    rec = first - 1
    assert rows[rec][0] == "record", "the update does not follow a record"
    end = max(i for i in range(rec) if rows[i][0] == "rollout")
    start = end
    while start > 0 and rows[start - 1][0] == "rollout":
        start -= 1
    h = [i for i in range(end + 1, rec) if rows[i][0] == "homing"]
    return {"rollout": [start + (end - start + 1) // 2], "homing": [h[len(h) // 2]], "record": [rec],
            "update": list(range(first, last + 1))}


def merge_funcs(parts):
    """Sums {name: [self, incl, calls]} over the slices of an update."""
    out = {}
    for funcs in parts:
        for name, v in funcs.items():
            m = out.setdefault(name, [0, 0, 0])
            for k in range(3):
                m[k] += v[k]
    return out


def top_function(funcs):
    name, v = min(funcs.items(), key=lambda kv: (-kv[1][0], kv[0]))
    return "%s (%d)" % (shorten(name), v[0])


def slice_lines(picks, counts, parts, unit):
    """Header lines: each slice's own count, its top function, the worst."""
    lines = ["slice   tick  %12s  top function (self)" % unit]
    for k, (i, n, funcs) in enumerate(zip(picks, counts, parts)):
        lines.append("%5d %6d  %12d  %s" % (k + 1, i, n, top_function(funcs)))
    w = max(range(len(counts)), key=lambda k: (counts[k], -k))
    lines.append("worst slice: %d of %d (tick %d), %d %s; mean %.0f" % (
        w + 1, len(counts), picks[w], counts[w], unit, sum(counts) / len(counts)))
    return lines


# ---- symbols and the folded table -------------------------------------------
def shorten(name):
    """Drops parameter lists and template arguments below depth 1; at most
    140 characters."""
    name = re.sub(r" \[clone [^\]]*\]$", "", name)
    out, k = [], 0
    while k < len(name):  # a "(" right after a name or ">" or ")" opens a parameter list
        ch = name[k]
        before = "".join(out[-12:])
        if ch == "(" and ((re.search(r"[\w>)]$", before) and not before.endswith("operator"))
                          or re.search(r"operator[^\w\s(]+$", before)):
            depth = 0
            while k < len(name):
                depth += {"(": 1, ")": -1}.get(name[k], 0)
                k += 1
                if depth == 0:
                    break
            continue
        out.append(ch)
        k += 1
    name = re.sub(r" const$", "", "".join(out))
    out, depth = [], 0
    for ch in name:
        if ch == "<":
            depth += 1
            if depth == 2:
                out.append("<…")
        elif ch == ">":
            depth -= 1
            if depth == 1:
                out.append(">")
                continue
        if depth < 2:
            out.append(ch)
    s = "".join(out)
    return s if len(s) <= 140 else s[:60] + "…" + s[-79:]  # keep the member's own name


GROUPS = [
    ("soft double (libgcc)", r"^__aeabi_(d|cd|f2d|i2d|ui2d|l2d|ul2d)|^__\w*df\d$|^__(float|fix)\w*df|^__(extendsfdf|truncdfsf)2$"),
    ("64-bit integer (libgcc)", r"^__(aeabi_(uldivmod|ldivmod|llsl|llsr|lasr|lmul)|udivmoddi4|\w*di3)$"),
    ("libc memcpy/memset/memmove", r"^(__)?mem(cpy|set|move)(_\w+)?( \[IFUNC target\])?$"),
    ("PLT stubs", r"@plt$|^\(PLT0\)$"),
    ("libm", r"^(__ieee754_|__kernel_|__math_|exp|log|pow|sin|cos|sqrt|fmod|scalbn|floor|fabs)|^__\w+f_fma$|^(xflowf|with_errnof)$|^\?\? \(libm\."),
    ("Eigen (out of line)", r"^((void|bool|float|double)( __vector(\(\d+\))?)? )?Eigen::"),
    ("C ABI (c_abi.cpp)", r"^iwpgpe_|\(anonymous namespace\)::"),
    ("firmware main (fw_*)", r"^fw_"),
    ("control (tick controller, guard, monitor, path, status counters)", r"iwpgpe::control::|iwpgpe::StatusCounters"),
    ("learner (PGPE, estimator, Gaussian, RNG, ring, nth_element)",
     r"iwpgpe::(PgpeLearner|detail::|DiagonalGaussian|RingBuffer|NormalSampler|Pcg|LinearPolicy|Reinforce)|^void std::(nth_element|__introselect)"),
    ("task (reaching reward and features)", r"iwpgpe::tasks::"),
]


def group_of(name):
    for label, rx in GROUPS:
        if re.search(rx, name):
            return label
    return "other"


def write_table(path, header, funcs, total):
    """funcs: {name: [self, incl, calls]}; rows merged by shortened name
    (instantiations of one template), sorted by self."""
    merged = {}
    for name, v in funcs.items():
        m = merged.setdefault(shorten(name), [0, 0, 0, 0])
        for k in range(3):
            m[k] += v[k]
        m[3] += 1 if v[0] else 0
    groups = {}
    for name, (own, _, _) in funcs.items():
        groups[group_of(name)] = groups.get(group_of(name), 0) + own
    with open(path, "w") as f:
        f.write("".join("# %s\n" % h for h in header))
        f.write("#\n# by group (self)\n")
        for label, own in sorted(groups.items(), key=lambda kv: -kv[1]):
            if own:
                f.write("%9d %5.1f%%  %s\n" % (own, 100.0 * own / total, label))
        f.write("#\n#     self      %      incl   calls  function (self > 0; demangled, without parameters and template arguments below depth 1, instantiations merged)\n")
        for name, (own, incl, calls, inst) in sorted(merged.items(), key=lambda kv: (-kv[1][0], kv[0])):
            if own:
                more = "  [%d instantiations]" % inst if inst > 1 else ""
                f.write("%10d %5.1f%% %9d %7d  %s%s\n" % (own, 100.0 * own / total, incl, calls, name, more))
        f.write("%10d 100.0%%                   total\n" % total)


class Symbols:
    """Function symbols of the image (nm -S -C; its data symbols by name
    too) and of shared libraries (nm -D) at load biases; a PC no symbol
    covers is counted under its object ("?? (libm.so.6)") or "?? (no
    symbol)"."""

    def __init__(self, nm, image, bias=0):
        self.nm, self.rows, self.sizes, self.objects, self.shared = nm, [], {}, [], set()
        self.add_object(image, bias, dynamic=False)

    def add_object(self, path, bias, dynamic=True, label=None):
        out = subprocess.run([self.nm, "-S", "-C", "--defined-only"] + (["-D"] if dynamic else []) + [path],
                             check=True, capture_output=True, text=True).stdout
        for line in out.splitlines():
            p = line.split(" ", 3)
            if len(p) != 4:
                continue
            name = re.sub(r"@.*$", "", p[3]) if dynamic else p[3]
            if p[2] in "tTwWi":
                self.rows.append((bias + int(p[0], 16), int(p[1], 16), name))
                if dynamic:
                    self.shared.add(bias + int(p[0], 16))
            if not dynamic:
                self.sizes[p[3]] = (bias + int(p[0], 16), int(p[1], 16))
        if label:
            for lo, hi in exec_segments(path):
                self.objects.append((bias + lo, bias + hi, "?? (%s)" % label))
        self.index()

    def add_rows(self, rows):
        self.rows += rows
        self.index()

    def index(self):
        by_addr = {}
        # one name per address: on the M4F libgcc's __aeabi_* one, in a shared
        # library the public one (expf, not its alias __expf_finite)
        key = lambda r: (r[0], not r[2].startswith("__aeabi"), r[0] in self.shared and r[2].startswith("_"), r[2])
        for a, n, name in sorted(self.rows, key=key):
            by_addr.setdefault(a, (a, n, name))
        self.rows = sorted(by_addr.values())
        self.starts = [r[0] for r in self.rows]
        self.cache = {}

    def size(self, name):
        return self.sizes[name][1]

    def names(self):
        """{name: address} of the image's symbols (aliases included)."""
        return {n: a for n, (a, _) in self.sizes.items()}

    def addr(self, prefix):
        if prefix in self.sizes:
            return self.sizes[prefix][0]
        hits = [r[0] for r in self.rows if r[2].startswith(prefix)]
        if len(hits) != 1:
            sys.exit("profile: %d symbols start with %r" % (len(hits), prefix))
        return hits[0]

    def at(self, pc):
        k = self.cache.get(pc)
        if k is None:
            k = bisect.bisect_right(self.starts, pc) - 1
            while k >= 0 and not (self.rows[k][0] <= pc < self.rows[k][0] + self.rows[k][1]):
                k -= 1
            if k < 0:
                k = next((len(self.rows) + j for j, (lo, hi, _) in enumerate(self.objects) if lo <= pc < hi), -1)
            self.cache[pc] = k
        return k

    def start(self, k):
        return self.rows[k][0] if 0 <= k < len(self.rows) else None

    def name(self, k):
        if k < 0:
            return "?? (no symbol)"
        return self.rows[k][2] if k < len(self.rows) else self.objects[k - len(self.rows)][2]


def exec_segments(path):
    """[(vaddr, vaddr + memsz)] of an ELF file's executable LOAD segments."""
    out = subprocess.run(["readelf", "-lW", path], check=True, capture_output=True, text=True).stdout
    segs = []
    for line in out.splitlines():
        p = line.split()
        if p and p[0] == "LOAD" and "E" in p[6:-1]:
            segs.append((int(p[2], 16), int(p[2], 16) + int(p[5], 16)))
    return segs


PCS = {} if os.environ.get("PROFILE_PCS") else None  # PROFILE_PCS=file: every stepped PC's count, to file


def step_tick(ses, syms):
    """Single-steps one tick from its entry; {name: [self, incl, calls]}, count."""
    r = ses.regs()
    ret, sp0 = ret_addr(ses, r), r[ses.isp]
    for b in list(ses.bps):
        ses.bp(b, False)
    own, incl, calls = {}, {}, {}
    stack = []  # (symbol index, sp at entry)
    pc, sp, n = r[ses.ipc], sp0, 0
    while not (pc == ret and sp == sp0):
        k = syms.at(pc)
        if pc == syms.start(k):
            stack.append((k, sp))
            calls[k] = calls.get(k, 0) + 1
        while stack and stack[-1][0] != k and sp >= stack[-1][1] and len(stack) > 1:
            stack.pop()
        own[k] = own.get(k, 0) + 1
        if PCS is not None:
            PCS[pc] = PCS.get(pc, 0) + 1
        for j in {e[0] for e in stack} | {k}:
            incl[j] = incl.get(j, 0) + 1
        ses.s.cmd("s")
        r = ses.regs()
        pc, sp, n = r[ses.ipc], r[ses.isp], n + 1
        if n > STEP_LIMIT:
            sys.exit("profile: no return from the tick after %d steps (pc %#x)" % (n, pc))
    if PCS is not None:
        with open(os.environ["PROFILE_PCS"], "w") as f:
            f.writelines("%x %d\n" % (p, c) for p, c in sorted(PCS.items()))
    return {syms.name(k): [own.get(k, 0), incl.get(k, 0), calls.get(k, 0)] for k in set(own) | set(incl)}, n


def step_picks(ses, prog, picks, rows, syms):
    """Pass 2 from the skip: {phase: [(tick index, funcs, count)]}."""
    wanted = {i: ph for ph, idx in picks.items() for i in idx}
    done = {ph: [] for ph in picks}
    ses.bp(prog.tick)
    for i in range(max(wanted) + 1):
        r = ses.cont()
        if i not in wanted:
            continue
        out = prog.out_of(ses, r)
        funcs, n = step_tick(ses, syms)
        got = read_out_fn(ses, prog.layout)(out)
        assert (PHASES[got[0]], got[1], got[2]) == rows[i], "pass 2 saw another tick: %r vs %r" % (got, rows[i])
        ses.bp(prog.tick)
        done[wanted[i]].append((i, funcs, n))
    return done


def tick_lines(ph, idx, rows, after, counts, unit, parts, what):
    """The header lines that say which tick(s) and how many instructions."""
    i0, i1 = idx[0], idx[-1]
    if ph != "update":
        return ["the %s tick %d ticks after update %d's evaluation request (t = %d; updates after it: %d)" % (
                    ph, i0, after, rows[i0][1], rows[i0][2]),
                "%d %s from fw_controller_tick's entry to its return" % (counts[0], unit)]
    return (["update %d, sliced: %d kUpdate ticks, ticks %d..%d after update %d's evaluation request (updates after the last: %d)" % (
                 rows[i1][2], len(idx), i0, i1, after, rows[i1][2]),
             "%d %s in all: the sum over its slices, each from fw_controller_tick's entry to its return; %s" % (
                 sum(counts), unit, what)]
            + slice_lines(idx, counts, parts, unit))


# ---- the back ends -----------------------------------------------------------
def qemu_session(image, sock_dir):
    path = os.path.join(sock_dir, "gdb.sock")
    if os.path.exists(path):
        os.unlink(path)
    q = subprocess.Popen(["qemu-system-arm", "-M", "mps2-an386", "-cpu", "cortex-m4", "-nographic",
                          "-monitor", "none", "-semihosting-config", "enable=on,target=native",
                          "-icount", "shift=6,sleep=off", "-S",
                          "-chardev", "socket,path=%s,server=on,wait=off,id=g" % path, "-gdb", "chardev:g",
                          "-kernel", image], stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL,
                         stderr=subprocess.DEVNULL)
    return q, Session(unix_stub(path), ARM_M)


def unix_stub(path):
    for _ in range(200):
        if os.path.exists(path):
            break
        time.sleep(0.05)
    s = socket.socket(socket.AF_UNIX)
    s.connect(path)
    stub = Stub(lambda: s.recv(65536), s.sendall)
    stub.start()
    return stub


def read_out_fn(ses, layout):
    """read(out) -> (phase, t, updates) of the iwpgpe_output at `out`, at the
    image's offsets (one memory read)."""
    lo = min(layout.phase_in_output, layout.rollout_tick_in_output, layout.updates_in_output)

    def read(out):
        h = ses.s.cmd("m%x,%x" % (out + lo, layout.out_span - lo))
        w = lambda off: int.from_bytes(bytes.fromhex(h[2 * (off - lo):2 * (off - lo) + 8]), "little")
        return w(layout.phase_in_output), w(layout.rollout_tick_in_output), w(layout.updates_in_output)
    return read


def fw_costs(ses, syms, layout):
    """The image's own per-phase SysTick sums (reaching_main.c: runner r's
    phase_cost cost[IWPGPE_PHASE_COUNT + 1] of {calls, max, u64 total}, at
    fw_profile_layout's offsets), read at the skip's stops, which lie
    outside any tick: {phase: (calls, total, max)}."""
    base = syms.addr(runner_symbol(syms.names())) + layout.cost_in_runner
    n = layout.phase_cost_size

    def read():
        raw = bytes.fromhex(ses.s.cmd("m%x,%x" % (base, n * len(PHASES))))
        row = lambda i, off, width: int.from_bytes(raw[i * n + off:i * n + off + width], "little")
        return {ph: (row(i, layout.calls_in_cost, 4), row(i, layout.total_in_cost, 8), row(i, layout.max_in_cost, 4))
                for i, ph in enumerate(PHASES)}
    return read


def unpack(done_ph):
    """[(tick index, funcs, count)] -> indices, per-slice funcs, counts, merged funcs, total."""
    idx = [i for i, _, _ in done_ph]
    parts = [f for _, f, _ in done_ph]
    counts = [n for _, _, n in done_ph]
    return idx, parts, counts, merge_funcs(parts), sum(counts)


def tick_word(ph):
    return "ticks (the whole update)" if ph == "update" else "tick"


def baseline(image):
    """The key mps2-an386/<build type>/iwpgpe-fw-reaching of cost_baseline.txt
    (the build type from the image's CMakeCache.txt) and its rows,
    {phase: (mean_counts, max_counts)}; {} if none."""
    d, build_type = os.path.dirname(os.path.abspath(image)), "?"
    while d != os.path.dirname(d):
        if os.path.isfile(os.path.join(d, "CMakeCache.txt")):
            with open(os.path.join(d, "CMakeCache.txt")) as f:
                m = re.search(r"^CMAKE_BUILD_TYPE:STRING=(.*)$", f.read(), re.M)
            build_type = m.group(1) if m else "?"
            break
        d = os.path.dirname(d)
    key, rows = "mps2-an386/%s/iwpgpe-fw-reaching" % build_type, {}
    if os.path.isfile(BASELINE):
        with open(BASELINE) as f:
            for line in f:
                p = line.split()
                if len(p) == 4 and p[0] == key:
                    rows[p[1]] = (int(p[2]), int(p[3]))
    return key, rows


def survey_pass(open_session, program_of, after):
    """Pass 1 on a fresh session: run to update `after`, read every tick's
    output up to the next update, pick the ticks. Returns (program, rows,
    picks); the session is closed whatever happens."""
    q, ses = open_session()
    try:
        prog = program_of(ses)
        skip(ses, prog, after)
        rows = survey(ses, prog, read_out_fn(ses, prog.layout))
    finally:
        q.kill()
        q.wait()
    return prog, rows, pick(rows)


def run_m4f(a):
    syms = Symbols("arm-none-eabi-nm", a.image)
    prog = Program(syms.names(), Layout(a.image, syms.sizes))
    tmp = a.tmp
    q, ses = qemu_session(a.image, tmp)
    costs, read_costs = [], fw_costs(ses, syms, prog.layout)
    try:  # pass 0: the image's own figures; its stops lie outside every tick
        skip(ses, prog, a.after_updates + 1, lambda k: costs.append(read_costs()))
    finally:
        q.kill()
        q.wait()
    _, rows, picks = survey_pass(lambda: qemu_session(a.image, tmp), lambda ses: prog, a.after_updates)
    if a.check_rollout is not None:  # the quick check: the rollout tick only
        picks = {"rollout": picks["rollout"]}
    base_key, base = baseline(a.image)
    # per update k (1..U+1): its SysTick sum over its slices / 1.6, and its slices
    per_update = [((c1["update"][1] - c0["update"][1]) / 1.6, c1["update"][0] - c0["update"][0])
                  for c0, c1 in zip(costs, costs[1:])]
    q, ses = qemu_session(a.image, tmp)
    try:
        skip(ses, prog, a.after_updates)
        done = step_picks(ses, prog, picks, rows, syms)
    finally:
        q.kill()
        q.wait()
    for ph in (p for p in ("rollout", "homing", "record", "update") if p in done):
        idx, parts, counts, funcs, total = unpack(done[ph])
        calls, cost_total, cost_max = costs[-1][ph]
        mean = cost_total / max(calls, 1) / 1.6
        ref = ("%s (%s): mean %.0f, max %.0f" % (os.path.basename(BASELINE), base_key, base[ph][0] / 1.6, base[ph][1] / 1.6)
               if ph in base else "no %s row for %s" % (os.path.basename(BASELINE), base_key))
        head = ["M4F %s %s: %s, QEMU 7.2 mps2-an386 -icount shift=6,sleep=off, every instruction single-stepped (gdbstub)" % (
            ph, tick_word(ph), image_label(a.image))]
        if ph != "update":
            head += tick_lines(ph, idx, rows, a.after_updates, counts, "instructions", parts, "")
            head.append("the image's own SysTick figure (counts / 1.6, ~10 of them the measurement), mean of its first %d %s ticks: %.0f, max %.0f; %s" % (
                calls, ph, mean, cost_max / 1.6, ref))
        else:
            this, nslices = per_update[-1]
            head += tick_lines(ph, idx, rows, a.after_updates, counts, "instructions", parts,
                               "the image's own SysTick figure of this very update (counts / 1.6, ~10 a slice the measurement): %.0f over %d slices" % (
                                   this, nslices))
            head.append("the image's own SysTick figures per kUpdate tick (slice), its first %d updates: mean %.0f, max %.0f, over %d slices; per slice, %s" % (
                len(per_update), mean, cost_max / 1.6, calls, ref))
            head.append("the image's own SysTick figure of each update 1..%d, instructions (slices): %s" % (
                len(per_update), " ".join("%.0f (%d)" % x for x in per_update)))
        head.append("made by targets/cortex-m/profile.sh; self = instructions with the PC in the function, incl = with it on the call stack" + prog.note)
        write_table(os.path.join(a.out, "m4f-%s.txt" % ph), head, funcs, total)
        if ph == "update":
            print("m4f %-8s %8d instructions in %d slices, worst %d (image's SysTick: %.0f in %d slices, per slice mean %.0f max %.0f; %s)" % (
                ph, total, len(counts), max(counts), per_update[-1][0], per_update[-1][1], mean, cost_max / 1.6, ref))
        else:
            print("m4f %-8s %8d instructions (image's SysTick mean %.0f; %s)" % (ph, total, mean, ref))
        if ph == "rollout" and a.check_rollout is not None:
            # The stepped tick against the image's own figure: the mean of its
            # rollout ticks but the first (those draw θ) — a tick in the
            # middle of a rollout is a typical one, and ~10 of the SysTick
            # figure's instructions are the measurement itself.
            off = abs(total - mean) / mean * 100.0
            print("m4f rollout: stepped %d vs SysTick mean %.1f instructions: %.2f %% apart (at most %.2f %%): %s" % (
                total, mean, off, a.check_rollout, "OK" if off <= a.check_rollout else "FAIL"))
            if off > a.check_rollout:
                sys.exit(1)


# ---- aarch64: qemu-aarch64's gdbstub -----------------------------------------
A64_SYSROOT = "/usr/aarch64-linux-gnu"


def qemu_user_session(image, sock_dir):
    path = os.path.join(sock_dir, "gdb-a64.sock")
    if os.path.exists(path):
        os.unlink(path)
    q = subprocess.Popen(["qemu-aarch64", "-L", A64_SYSROOT, "-g", path, image],
                         stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    return q, Session(unix_stub(path), AARCH64)


def elf_entry(path):
    out = subprocess.run(["readelf", "-hW", path], check=True, capture_output=True, text=True).stdout
    return int(re.search(r"Entry point address:\s+(0x[0-9a-f]+)", out).group(1), 16)


def load_bias(ses, image):
    """The PIE's load bias: AT_ENTRY (auxv) minus the ELF entry point."""
    auxv = ses.s.xfer("auxv")
    pairs = [(int.from_bytes(auxv[k:k + 8], "little"), int.from_bytes(auxv[k + 8:k + 16], "little"))
             for k in range(0, len(auxv) - 15, 16)]
    return dict(pairs)[9] - elf_entry(image)  # AT_ENTRY


def dynamic_addr(image):
    out = subprocess.run(["readelf", "-lW", image], check=True, capture_output=True, text=True).stdout
    return int(next(l.split()[2] for l in out.splitlines() if l.split()[:1] == ["DYNAMIC"]), 16)


def link_map(ses, image, bias):
    """[(l_addr, l_name)] from ld.so's r_debug (the image's DT_DEBUG)."""
    dyn, r_debug = bias + dynamic_addr(image), 0
    for k in range(0, 4096, 16):
        tag, val = ses.s.word(dyn + k, 8), ses.s.word(dyn + k + 8, 8)
        if tag == 0:
            break
        if tag == 21:  # DT_DEBUG
            r_debug = val
    if not r_debug:
        sys.exit("profile: DT_DEBUG not filled in (no r_debug)")
    out, lm = [], ses.s.word(r_debug + 8, 8)
    while lm and len(out) < 64:
        l_addr, l_name = ses.s.word(lm, 8), ses.s.word(lm + 8, 8)
        out.append((l_addr, ses.s.string(l_name) if l_name else ""))
        lm = ses.s.word(lm + 24, 8)
    return out


def a64_symbols(ses, image, bias):
    """The image's symbols, its PLT stubs, the shared libraries' dynamic
    symbols and the IFUNC targets the image's GOT holds (memcpy & co.:
    glibc's implementations are local symbols, absent from .dynsym; a
    target's extent runs to the next symbol)."""
    syms = Symbols("aarch64-linux-gnu-nm", image, bias)
    libs = []
    for l_addr, name in link_map(ses, image, bias)[1:]:
        path = next((c for c in (A64_SYSROOT + name, name) if name and os.path.isfile(c)), None)
        if path is None:
            sys.exit("profile: shared library %r not found under %s" % (name, A64_SYSROOT))
        syms.add_object(path, l_addr, label=os.path.basename(name))
        libs.append((os.path.basename(name), l_addr))
    out = subprocess.run(["aarch64-linux-gnu-objdump", "-d", "-j", ".plt", image], check=True,
                         capture_output=True, text=True).stdout
    labels = [(int(m.group(1), 16), m.group(2)) for m in re.finditer(r"^([0-9a-f]+) <([^>]+)>:", out, re.M)]
    plt_end = max(a for a, _ in labels) + 16
    syms.add_rows([(bias + a, (labels[k + 1][0] if k + 1 < len(labels) else plt_end) - a, "(PLT0)" if n == ".plt" else n)
                   for k, (a, n) in enumerate(labels)])
    relocs = subprocess.run(["readelf", "-rW", image], check=True, capture_output=True, text=True).stdout
    targets = []
    for line in relocs.splitlines():
        p = line.split()
        if len(p) >= 5 and p[2] == "R_AARCH64_JUMP_SLOT":
            target, name = ses.s.word(bias + int(p[0], 16), 8), re.sub(r"@.*$", "", p[4])
            k = syms.at(target)
            if k >= len(syms.rows):  # inside a library, under no symbol
                nxt = bisect.bisect_right(syms.starts, target)
                hi = syms.objects[k - len(syms.rows)][1]
                end = min(syms.starts[nxt], hi) if nxt < len(syms.starts) else hi
                targets.append((target, end - target, name + " [IFUNC target]"))
    syms.add_rows(targets)
    return syms, libs


def run_a64(a):
    tmp = a.tmp
    image_syms = Symbols("aarch64-linux-gnu-nm", a.image)
    names, layout = image_syms.names(), Layout(a.image, image_syms.sizes)
    biases = []  # the PIE load bias of each run: it must not move between them

    def program_of(ses):
        biases.append(load_bias(ses, a.image))
        return Program(names, layout, biases[-1])

    prog, rows, picks = survey_pass(lambda: qemu_user_session(a.image, tmp), program_of, a.after_updates)
    bias1 = biases[0]
    q, ses = qemu_user_session(a.image, tmp)
    try:
        bias = load_bias(ses, a.image)
        assert bias == bias1, "the load bias moved between runs: %#x vs %#x" % (bias1, bias)
        skip(ses, prog, a.after_updates)
        syms, libs = a64_symbols(ses, a.image, bias)
        done = step_picks(ses, prog, picks, rows, syms)
    finally:
        q.kill()
        q.wait()
    version = subprocess.run(["qemu-aarch64", "--version"], capture_output=True, text=True).stdout.split("\n")[0]
    for ph in [p for p in ("rollout", "homing", "record", "update") if p in done]:
        idx, parts, counts, funcs, total = unpack(done[ph])
        head = ["aarch64 host twin %s %s: %s, %s, user mode (-L %s), every instruction single-stepped (gdbstub)" % (
            ph, tick_word(ph), image_label(a.image), version, A64_SYSROOT)]
        head += tick_lines(ph, idx, rows, a.after_updates, counts, "instructions", parts,
                           "the image's own cost rows are 0 on the host twins (fw_counter)")
        head.append("PIE at %#x; the shared libraries (ld.so's link_map: %s) are stripped: their .dynsym only, a PC under none of its symbols is '?? (<library>)'; memcpy & co. are glibc's IFUNC targets, named from the image's GOT" % (
            bias, ", ".join("%s at %#x" % l for l in libs)))
        head.append("made by targets/cortex-m/profile.sh --aarch64; self = instructions with the PC in the function, incl = with it on the call stack")
        write_table(os.path.join(a.out, "a64-%s.txt" % ph), head, funcs, total)
        if ph == "update":
            print("a64 %-8s %8d instructions in %d slices, worst %d" % (ph, total, len(counts), max(counts)))
        else:
            print("a64 %-8s %8d instructions" % (ph, total))


# ---- the host twin: valgrind's gdbserver and callgrind -----------------------
def host_base(pid, image):
    real = os.path.realpath(image)
    with open("/proc/%d/maps" % pid) as f:
        for line in f:
            p = line.split()
            if len(p) >= 6 and os.path.realpath(p[5]) == real and int(p[2], 16) == 0:
                return int(p[0].split("-")[0], 16)
    sys.exit("profile: %s not mapped in valgrind %d" % (image, pid))


def host_symbols(image):
    out = subprocess.run(["nm", "--defined-only", image], check=True, capture_output=True, text=True).stdout
    table = {p[2]: int(p[0], 16) for p in (l.split() for l in out.splitlines()) if len(p) == 3}
    pie = "DYN" in subprocess.run(["readelf", "-h", image], capture_output=True, text=True).stdout
    return table, pie


def valgrind_session(image, tmp, outfile):
    prefix = os.path.join(tmp, "vgdb")
    v = subprocess.Popen(["valgrind", "--tool=callgrind", "--instr-atstart=no", "--vgdb=yes", "--vgdb-error=0",
                          "--vgdb-prefix=" + prefix, "--callgrind-out-file=" + outfile, image],
                         stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    for _ in range(600):
        if any(n.startswith("vgdb-pipe-from-vgdb-to-%d" % v.pid) for n in os.listdir(tmp)):
            break
        time.sleep(0.05)
    g = subprocess.Popen(["vgdb", "--pid=%d" % v.pid, "--vgdb-prefix=" + prefix],
                         stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.DEVNULL)
    fd = g.stdout.fileno()
    stub = Stub(lambda: os.read(fd, 65536), lambda b: (g.stdin.write(b), g.stdin.flush()))
    stub.start()
    return v, g, Session(stub, X86_64)


def parse_callgrind(path):
    """{name: [self, incl, calls]} and the total Ir of one callgrind dump."""
    names, funcs = {}, {}
    fn = cfn = None
    pending_calls = 0

    def ref(s):
        m = re.match(r"\((\d+)\)(?: (.*))?$", s)
        if not m:
            return s
        if m.group(2) is not None:
            names[m.group(1)] = m.group(2)
        return names[m.group(1)]

    with open(path) as f:
        for line in f:
            line = line.rstrip("\n")
            if line.startswith("fn="):
                fn = ref(line[3:])
                funcs.setdefault(fn, [0, 0, 0])
            elif line.startswith("cfn="):
                cfn = ref(line[4:])
                funcs.setdefault(cfn, [0, 0, 0])
            elif line.startswith("calls="):
                pending_calls = int(line[6:].split()[0])
            elif line[:1].isdigit() or (line[:1] and line[0] in "+-*"):
                cost = int(line.split()[1]) if len(line.split()) > 1 else 0
                if pending_calls:
                    funcs[fn][1] += cost
                    funcs[cfn][2] += pending_calls
                    pending_calls = 0
                else:
                    funcs[fn][0] += cost
                    funcs[fn][1] += cost
    total = sum(v[0] for v in funcs.values())
    return funcs, total


def run_host(a):
    table, pie = host_symbols(a.image)
    layout = Layout(a.image, Symbols("nm", a.image).sizes)
    tmp = a.tmp
    outfile = os.path.join(tmp, "callgrind.out")

    def start():
        v, g, ses = valgrind_session(a.image, tmp, outfile)
        return v, g, ses, Program(table, layout, host_base(v.pid, a.image) if pie else 0)

    v, g, ses, prog = start()
    try:
        skip(ses, prog, a.after_updates)
        rows = survey(ses, prog, read_out_fn(ses, prog.layout))
    finally:
        v.kill(), g.kill(), v.wait(), g.wait()
    picks = pick(rows)
    wanted = {i: ph for ph, idx in picks.items() for i in idx}
    v, g, ses, prog = start()
    done = []
    try:
        skip(ses, prog, a.after_updates)
        ses.bp(prog.tick)
        for i in range(max(wanted) + 1):
            r = ses.cont()
            if i not in wanted:
                continue
            ret = ret_addr(ses, r)  # per tick: tick() is inlined at several call sites
            out = prog.out_of(ses, r)
            ses.s.monitor("zero")
            ses.s.monitor("instrumentation on")
            ses.bp(ret)
            ses.cont()
            ses.s.monitor("instrumentation off")
            ses.s.monitor("dump %s-%d" % (wanted[i], i))
            ses.bp(ret, False)
            got = read_out_fn(ses, prog.layout)(out)
            assert (PHASES[got[0]], got[1], got[2]) == rows[i], "pass 2 saw another tick: %r vs %r" % (got, rows[i])
            done.append((wanted[i], i))
    finally:
        v.kill(), g.kill(), v.wait(), g.wait()
    dumps = sorted((f for f in os.listdir(tmp) if f.startswith("callgrind.out.")), key=lambda f: int(f.rsplit(".", 1)[1]))
    assert len(dumps) == len(done), "%d dumps for %d ticks" % (len(dumps), len(done))
    parsed = {}
    for (ph, i), dump in zip(done, dumps):
        funcs, total = parse_callgrind(os.path.join(tmp, dump))
        parsed.setdefault(ph, []).append((i, funcs, total))
    version = subprocess.run(["valgrind", "--version"], capture_output=True, text=True).stdout.strip()
    for ph in ("rollout", "homing", "record", "update"):
        idx, parts, counts, funcs, total = unpack(parsed[ph])
        head = ["host twin %s %s: %s, %s --tool=callgrind, instrumentation on for %s only" % (
            ph, tick_word(ph), image_label(a.image), version, "these ticks" if ph == "update" else "this tick")]
        head += tick_lines(ph, idx, rows, a.after_updates, counts, "Ir", parts,
                           "Ir = x86-64 instructions; the image's own cost rows are 0 on the host twins (fw_counter)")
        if ph != "update":
            head[-1] = head[-1].replace(" Ir ", " Ir (x86-64 instructions) ")
        head.append("made by targets/cortex-m/profile.sh --host; self/incl/calls from callgrind's dumps%s" % (
            ", summed over the slices" if ph == "update" else ""))
        write_table(os.path.join(a.out, "host-%s.txt" % ph), head, funcs, total)
        if ph == "update":
            print("host %-8s %8d Ir in %d slices, worst %d" % (ph, total, len(counts), max(counts)))
        else:
            print("host %-8s %8d Ir" % (ph, total))


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--host", action="store_true", help="the host twin under callgrind")
    p.add_argument("--aarch64", action="store_true", help="the aarch64 Linux twin under qemu-aarch64's gdbstub")
    p.add_argument("--after-updates", type=int, default=20, help="U: profile the cycle after update U (20)")
    p.add_argument("--check-rollout", type=float, default=None, metavar="PCT",
                   help="M4F: step the rollout tick only and fail unless it is within PCT %% of the image's SysTick mean")
    p.add_argument("image")
    p.add_argument("out")
    a = p.parse_args()
    os.makedirs(a.out, exist_ok=True)
    with tempfile.TemporaryDirectory(prefix="iwpgpe-profile-") as a.tmp:
        (run_host if a.host else run_a64 if a.aarch64 else run_m4f)(a)


if __name__ == "__main__":
    main()
