"""profile.py — the engine of profile.sh: where the instructions of one
tick go, per function, on the M4F (QEMU's gdbstub, every instruction
stepped) or on the host twin (valgrind's gdbserver, callgrind for the tick).

Both talk the GDB remote protocol to the stub (no gdb needed). The run is
deterministic, so every pass sees the same ticks. Pass 1 runs to the
(U+1)-th iwpgpe_request_evaluation_of_mean (the one after update U), then
reads every tick's output up to the next update tick and picks:
  update  the first update tick (update U+1, window full for U >= 16),
  record  the tick before it (the learning record that made it due),
  rollout the middle tick (t = T/2) of the last rollout before the record,
  homing  the middle tick of the homing between that rollout and the record.
Pass 2 reruns to those ticks: on the M4F it single-steps each and folds the
PCs per symbol (arm-none-eabi-nm -C), with a shadow call stack for the
inclusive column; on the host it turns callgrind's instrumentation on at
the tick's entry and off at its return, and dumps. On the M4F a pass 0
first reads the image's own SysTick sums (reaching_main.c's cost rows) at
each evaluation request, where no stop falls inside a measured tick (a
debugger stop moves QEMU's virtual clock, so passes 1 and 2 spoil them).
Writes <out>/{m4f,host}-<phase>.txt. Python 3 standard library only.
"""
import argparse
import bisect
import os
import re
import socket
import subprocess
import sys
import tempfile
import time

PHASES = ("fault", "homing", "rollout", "record", "update")
OUT_PHASE, OUT_TICK, OUT_UPDATES = 60, 72, 80  # offsets in iwpgpe_output (iwpgpe.h)
README = {"rollout": 4736, "homing": 3452, "record": 3793, "update": 142777}  # README "Figures" means


class Stub:
    """A GDB remote-protocol client (no-ack mode, RLE replies decoded)."""

    def __init__(self, rfile, wfile):
        self.r, self.w, self.buf = rfile, wfile, b""

    def send(self, data):
        b = data.encode()
        self.w(b"$%s#%02x" % (b, sum(b) & 0xFF))

    def recv(self):
        while True:
            i = self.buf.find(b"$")
            j = self.buf.find(b"#", i + 1) if i >= 0 else -1
            if j >= 0 and len(self.buf) >= j + 3:
                pkt, self.buf = self.buf[i + 1:j], self.buf[j + 3:]
                return re.sub(rb"(.)\*(.)", lambda m: m.group(1) * (m.group(2)[0] - 28), pkt).decode()
            d = self.r()
            if not d:
                raise EOFError("stub closed the connection")
            self.buf += d

    def cmd(self, data):
        self.send(data)
        return self.recv()

    def monitor(self, text):
        self.send("qRcmd," + text.encode().hex())
        out = ""
        while True:
            rep = self.recv()
            if rep.startswith("O") and rep != "OK":
                out += bytes.fromhex(rep[1:]).decode(errors="replace")
            else:
                return out

    def regs(self, width):
        g = self.cmd("g")
        n = 2 * width
        return [int.from_bytes(bytes.fromhex(g[k:k + n]), "little") for k in range(0, 17 * n, n)]

    def word(self, addr):
        return int.from_bytes(bytes.fromhex(self.cmd("m%x,4" % addr)), "little")


class Session:
    """Breakpoints, and continue/step that step off a breakpoint first."""

    def __init__(self, stub, width, pc, sp, arg2):
        self.s, self.width, self.ipc, self.isp, self.iarg = stub, width, pc, sp, arg2
        self.bps = set()

    def regs(self):
        return self.s.regs(self.width)

    def bp(self, addr, on=True):
        self.s.cmd("%s0,%x,%d" % ("Z" if on else "z", addr, 2 if self.width == 4 else 1))
        (self.bps.add if on else self.bps.discard)(addr)

    def cont(self):
        pc = self.regs()[self.ipc]
        if pc in self.bps:
            self.s.cmd("z0,%x,%d" % (pc, 2 if self.width == 4 else 1))
            self.s.cmd("s")
            self.s.cmd("Z0,%x,%d" % (pc, 2 if self.width == 4 else 1))
        rep = self.s.cmd("c")
        if rep[:1] in ("W", "X"):
            raise EOFError("the program ended (%s) before the ticks were found" % rep)
        return self.regs()


def skip(ses, ev_addr, after, on_hit=lambda k: None):
    """Runs to the entry of the (after+1)-th iwpgpe_request_evaluation_of_mean
    (main calls it once before the first update and once after each)."""
    ses.bp(ev_addr)
    for k in range(after + 1):
        ses.cont()
        on_hit(k)
    ses.bp(ev_addr, False)


def survey(ses, tick_addr, read_out):
    """Pass 1 from there: [(phase, t, updates)] of every tick up to the next
    update tick; a tick's output is read at the next tick's entry."""
    ses.bp(tick_addr)
    out = ses.cont()[ses.iarg]
    rows = []
    while not rows or rows[-1][0] != "update":
        ses.cont()
        phase, t, u = read_out(out)
        rows.append((PHASES[phase], t, u))
    return rows


def ret_addr(ses, r):
    return (r[14] & ~1) if ses.width == 4 else ses.s.word(r[ses.isp]) | ses.s.word(r[ses.isp] + 4) << 32


def pick(rows):
    """The four ticks of the module docstring: {phase: index in rows}."""
    u = len(rows) - 1
    rec = u - 1
    assert rows[rec][0] == "record", "the update does not follow a record"
    end = max(i for i in range(rec) if rows[i][0] == "rollout")
    start = end
    while start > 0 and rows[start - 1][0] == "rollout":
        start -= 1
    h = [i for i in range(end + 1, rec) if rows[i][0] == "homing"]
    return {"rollout": start + (end - start + 1) // 2, "homing": h[len(h) // 2], "record": rec, "update": u}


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
    ("libc memcpy/memset/memmove", r"^(__)?mem(cpy|set|move)(_\w+)?$"),
    ("libm", r"^(__ieee754_|__kernel_|__math_|exp|log|pow|sin|cos|sqrt|fmod|scalbn|floor|fabs)|^__\w+f_fma$|^(xflowf|with_errnof)$"),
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
    def __init__(self, elf):
        rows, self.sizes = [], {}
        out = subprocess.run(["arm-none-eabi-nm", "-S", "-C", "--defined-only", elf],
                             check=True, capture_output=True, text=True).stdout
        for line in out.splitlines():
            p = line.split(" ", 3)
            if len(p) == 4 and p[2] in "tTwW":
                rows.append((int(p[0], 16), int(p[1], 16), p[3]))
            if len(p) == 4:
                self.sizes[p[3]] = (int(p[0], 16), int(p[1], 16))
        by_addr = {}
        for a, n, name in sorted(rows, key=lambda r: (r[0], not r[2].startswith("__aeabi"), r[2])):
            by_addr.setdefault(a, (a, n, name))
        self.rows = sorted(by_addr.values())
        self.starts = [r[0] for r in self.rows]
        self.cache = {}

    def size(self, name):
        return self.sizes[name][1]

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
            self.cache[pc] = k
        return k


def step_tick(ses, syms):
    """Single-steps one tick from its entry; {name: [self, incl, calls]}, count."""
    r = ses.regs()
    ret, sp0 = r[14] & ~1, r[13]
    for b in list(ses.bps):
        ses.bp(b, False)
    own, incl, calls = {}, {}, {}
    stack = []  # (symbol index, sp at entry)
    pc, sp, n = r[15], sp0, 0
    while not (pc == ret and sp == sp0):
        k = syms.at(pc)
        if k >= 0 and pc == syms.rows[k][0]:
            stack.append((k, sp))
            calls[k] = calls.get(k, 0) + 1
        while stack and stack[-1][0] != k and sp >= stack[-1][1] and len(stack) > 1:
            stack.pop()
        own[k] = own.get(k, 0) + 1
        for j in {e[0] for e in stack} | {k}:
            incl[j] = incl.get(j, 0) + 1
        ses.s.cmd("s")
        r = ses.regs()
        pc, sp, n = r[15], r[13], n + 1
    name = lambda k: syms.rows[k][2] if k >= 0 else "?? (no symbol)"
    return {name(k): [own.get(k, 0), incl.get(k, 0), calls.get(k, 0)] for k in set(own) | set(incl)}, n


# ---- the two back ends -------------------------------------------------------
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
    for _ in range(200):
        if os.path.exists(path):
            break
        time.sleep(0.05)
    s = socket.socket(socket.AF_UNIX)
    s.connect(path)
    stub = Stub(lambda: s.recv(65536), s.sendall)
    stub.w(b"+")
    stub.cmd("QStartNoAckMode")
    stub.cmd("?")
    return q, Session(stub, 4, 15, 13, 2)


def read_out_fn(ses):
    def read(out):
        h = ses.s.cmd("m%x,%x" % (out + OUT_PHASE, OUT_UPDATES + 4 - OUT_PHASE))
        w = lambda off: int.from_bytes(bytes.fromhex(h[2 * (off - OUT_PHASE):2 * (off - OUT_PHASE) + 8]), "little")
        return w(OUT_PHASE), w(OUT_TICK), w(OUT_UPDATES)
    return read


def fw_costs(ses, syms):
    """The image's own per-phase SysTick sums (reaching_main.c: runner r's
    last member, phase_cost cost[IWPGPE_PHASE_COUNT + 1] of {u32 calls, u32
    max, u64 total}), read at the skip's stops, which lie outside any tick."""
    base = syms.addr("r.0") + syms.size("r.0") - 16 * (len(PHASES) + 1)

    def read():
        h = ses.s.cmd("m%x,%x" % (base, 16 * len(PHASES)))
        w = [int.from_bytes(bytes.fromhex(h[k:k + 8]), "little") for k in range(0, len(h), 8)]
        return {ph: (w[4 * i], w[4 * i + 2] | w[4 * i + 3] << 32) for i, ph in enumerate(PHASES)}
    return read


def run_m4f(a):
    syms = Symbols(a.image)
    ev, tk = syms.addr("iwpgpe_request_evaluation_of_mean"), syms.addr("fw_controller_tick")
    tmp = a.tmp
    q, ses = qemu_session(a.image, tmp)
    costs, read_costs = [], fw_costs(ses, syms)
    try:  # pass 0: the image's own figures; its stops lie outside every tick
        skip(ses, ev, a.after_updates + 1, lambda k: costs.append(read_costs()))
    finally:
        q.kill()
        q.wait()
    q, ses = qemu_session(a.image, tmp)
    try:
        skip(ses, ev, a.after_updates)
        rows = survey(ses, tk, read_out_fn(ses))
    finally:
        q.kill()
        q.wait()
    picks = pick(rows)
    per_update = [(c1["update"][1] - c0["update"][1]) / 1.6 for c0, c1 in zip(costs, costs[1:])]
    q, ses = qemu_session(a.image, tmp)
    try:
        skip(ses, ev, a.after_updates)
        ses.bp(tk)
        for i in range(max(picks.values()) + 1):
            ses.cont()
            for ph in [p for p, j in picks.items() if j == i]:
                out = ses.regs()[2]
                funcs, n = step_tick(ses, syms)
                got = read_out_fn(ses)(out)
                assert (PHASES[got[0]], got[1], got[2]) == rows[i], "pass 2 saw another tick: %r vs %r" % (got, rows[i])
                ses.bp(tk)
                calls, total = costs[-1][ph]
                head = [
                    "M4F %s tick: %s, QEMU 7.2 mps2-an386 -icount shift=6,sleep=off, every instruction single-stepped (gdbstub)" % (ph, os.path.basename(a.image)),
                    "the %s tick %d ticks after update %d's evaluation request (t = %d; updates after it: %d)" % (ph, i, a.after_updates, got[1], got[2]),
                    "%d instructions from fw_controller_tick's entry to its return" % n,
                    "the image's own SysTick figure (counts / 1.6, ~10 of them the measurement), mean of its first %d %s ticks: %.0f; README: %d" % (
                        calls, ph, total / max(calls, 1) / 1.6, README[ph]),
                ]
                if ph == "update":
                    head.append("the image's own SysTick figure of this very update: %.0f; of each update 1..%d: %s" % (
                        per_update[-1], len(per_update), " ".join("%.0f" % x for x in per_update)))
                head.append("made by targets/cortex-m/profile.sh; self = instructions with the PC in the function, incl = with it on the call stack")
                write_table(os.path.join(a.out, "m4f-%s.txt" % ph), head, funcs, n)
                print("m4f %-8s %8d instructions (image's SysTick mean %.0f; README %d)" % (ph, n, total / max(calls, 1) / 1.6, README[ph]))
    finally:
        q.kill()
        q.wait()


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
    stub.w(b"+")
    stub.cmd("QStartNoAckMode")
    stub.cmd("?")
    return v, g, Session(stub, 8, 16, 7, 3)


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
    tmp = a.tmp
    outfile = os.path.join(tmp, "callgrind.out")

    def start():
        v, g, ses = valgrind_session(a.image, tmp, outfile)
        base = host_base(v.pid, a.image) if pie else 0
        return v, g, ses, base + table["iwpgpe_request_evaluation_of_mean"], base + table["fw_controller_tick"]

    v, g, ses, ev, tk = start()
    try:
        skip(ses, ev, a.after_updates)
        rows = survey(ses, tk, read_out_fn(ses))
    finally:
        v.kill(), g.kill(), v.wait(), g.wait()
    picks = pick(rows)
    v, g, ses, ev, tk = start()
    done = []
    try:
        skip(ses, ev, a.after_updates)
        ses.bp(tk)
        for i in range(max(picks.values()) + 1):
            r = ses.cont()
            phs = [p for p, j in picks.items() if j == i]
            if not phs:
                continue
            ret = ret_addr(ses, r)  # per tick: tick() is inlined at several call sites
            out = r[ses.iarg]
            ses.s.monitor("zero")
            ses.s.monitor("instrumentation on")
            ses.bp(ret)
            ses.cont()
            ses.s.monitor("instrumentation off")
            ses.s.monitor("dump " + phs[0])
            ses.bp(ret, False)
            got = read_out_fn(ses)(out)
            assert (PHASES[got[0]], got[1], got[2]) == rows[i], "pass 2 saw another tick: %r vs %r" % (got, rows[i])
            done.append((phs[0], i, got))
    finally:
        v.kill(), g.kill(), v.wait(), g.wait()
    dumps = sorted((f for f in os.listdir(tmp) if f.startswith("callgrind.out.")), key=lambda f: int(f.rsplit(".", 1)[1]))
    for (ph, i, got), dump in zip(done, dumps):
        funcs, total = parse_callgrind(os.path.join(tmp, dump))
        head = [
            "host twin %s tick: %s, %s --tool=callgrind, instrumentation on for this tick only" % (
                ph, os.path.basename(a.image), subprocess.run(["valgrind", "--version"], capture_output=True, text=True).stdout.strip()),
            "the %s tick %d ticks after update %d's evaluation request (t = %d; updates after it: %d)" % (ph, i, a.after_updates, got[1], got[2]),
            "%d Ir (x86-64 instructions) from fw_controller_tick's entry to its return" % total,
            "made by targets/cortex-m/profile.sh --host; self/incl/calls from callgrind's dump",
        ]
        write_table(os.path.join(a.out, "host-%s.txt" % ph), head, funcs, total)
        print("host %-8s %8d Ir" % (ph, total))


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--host", action="store_true", help="the host twin under callgrind")
    p.add_argument("--after-updates", type=int, default=20, help="U: profile the cycle after update U (20)")
    p.add_argument("image")
    p.add_argument("out")
    a = p.parse_args()
    os.makedirs(a.out, exist_ok=True)
    with tempfile.TemporaryDirectory(prefix="iwpgpe-profile-") as a.tmp:
        (run_host if a.host else run_m4f)(a)


if __name__ == "__main__":
    main()
