#!/usr/bin/python3
"""cbi_robot.py — a still CB-i robot on a SocketCAN bus, written with
python-can (Debian python3-can) and the frame layouts read from
port/dbc/cbi.dbc by canmatrix (Debian python3-canmatrix): an implementation
of the protocol (port/PROTOCOL.md) independent of the project's codec, played
towards iwpgpe-cbi-controller in the VM test (tests/vm/guest-can-tests.sh,
check_python_robot).

  cbi_robot.py --dbc cbi.dbc --interface vcan0 --stale-cycles N [options]
  cbi_robot.py --list-imports      (host: the files this script imports)

What it does, in order:
 1. answers each of the first --answer Syncs (0x080) with a JointState
    (0x180) for that cycle: the still posture --posture (default the reaching
    task's start posture, lib/include/iwpgpe/tasks/reaching_task.hpp, where
    the controller's homing begins), velocity 0, every joint enabled, every
    other signal 0 — whatever signals the DBC's JointState has (32 or 48
    bytes); CRC-8 SAE J1850 and the rolling counter computed here;
 2. then goes silent and checks the safe stop (PROTOCOL.md "Cycle"): the
    controller sends no command for the first cycles without a state, then,
    at most --stale-cycles Syncs after the last answered one, a JointCommand
    every cycle that holds the posture (DesiredPosition = the posture within
    1 LSB, DesiredVelocity 0, Torque 0), and its heartbeats report phase 0
    (kFault); watched for --watch more Syncs;
 3. prints `cbi_robot: waiting for the final stop` and waits for the
    controller's final heartbeat with the enable request off (SIGTERM to the
    controller), preceded by a holding command.
Every frame from the controller (Sync, JointCommand, ControllerHeartbeat:
the DBC's frames sent by node Controller) is checked throughout: CAN FD, the
DBC's length, the CRC recomputed here, the counter +1 mod 256 per frame of
its ID (the first one 0: start this before the controller), reserved
signals 0.

--canary injects four faults, each of which a check must catch: 3
JointStates with a wrong CRC that the summary does not declare (the guest's
comparison with the controller's bad_crc must fail), one received
JointCommand dropped before the checks (counter skip), one received
heartbeat with a flipped bit (CRC), and a safe stop expected one Sync
earlier than --stale-cycles (late safe stop).

Output: progress lines `cbi_robot: ...`, one `summary: key=value ...` line,
every failure as `cbi_robot: FAIL[kind] ...`, last `cbi_robot: PASS` or
`cbi_robot: FAIL (n)`. Exit 0 on PASS, 1 on a failure, 2 on a usage or
set-up error (a missing python-can or canmatrix is a failure, never a skip).
"""
import argparse
import decimal
import importlib.abc
import logging
import os
import sys
import time

# Imports refused here, on the host and in the guest alike, so that the VM's
# initramfs holds only what this script needs (and python starts faster
# there): canmatrix.formats imports every format it knows (xlsx, yaml, xml,
# ...) and skips those that fail to import — only the DBC reader is needed;
# python-can's asyncio import takes ssl when it is there and goes without
# (asyncio guards `import ssl`) — no TLS on a CAN bus (ssl is ~5.6 MB with
# libssl and libcrypto).


class _OnlyWhatIsNeeded(importlib.abc.MetaPathFinder):
    def find_spec(self, fullname, path, target=None):
        if (fullname.startswith("canmatrix.formats.") and fullname != "canmatrix.formats.dbc") or \
                fullname in ("ssl", "_ssl"):
            raise ImportError(fullname + ": not needed by cbi_robot.py")
        return None


sys.meta_path.insert(0, _OnlyWhatIsNeeded())
logging.getLogger("canmatrix").setLevel(logging.ERROR)  # "xlsx is not supported" ...

START_POSTURE_RAD = "0,0.1,0.15,0,0.3"  # ReachingTask::start_posture_rad()
PHASE_FAULT = 0                          # iwpgpe::control::Phase::kFault (phase.hpp)
JOINTS = 5


def crc8_sae_j1850(data):
    """CRC-8 SAE J1850: poly 0x1D, init 0xFF, MSB first, no reflection,
    final XOR 0xFF; bit by bit from the standard's parameters."""
    reg = 0xFF
    for byte in data:
        reg ^= byte
        for _ in range(8):
            reg = ((reg << 1) ^ 0x1D) & 0xFF if reg & 0x80 else (reg << 1) & 0xFF
    return reg ^ 0xFF


def e2e_crc(can_id, payload):
    """PROTOCOL.md: over the 11-bit ID as two bytes, low first, then bytes 1..len-1."""
    return crc8_sae_j1850(bytes([can_id & 0xFF, (can_id >> 8) & 0xFF]) + bytes(payload[1:]))


class Protocol:
    """The frames of the DBC, by name; what this robot sends and checks."""

    def __init__(self, dbc_path):
        import canmatrix.formats
        self.db = canmatrix.formats.loadp_flat(dbc_path)
        if self.db is None:
            raise SystemExit(f"cbi_robot: error: {dbc_path} holds no bus")
        self.by_name = {f.name: f for f in self.db.frames}
        for name in ("Sync", "JointCommand", "ControllerHeartbeat", "JointState"):
            if name not in self.by_name:
                raise SystemExit(f"cbi_robot: error: {dbc_path} has no frame {name}")
        # What the controller sends: the DBC's frames of node Controller.
        self.rx = {f.arbitration_id.id: f for f in self.db.frames if "Controller" in f.transmitters}
        self.state = self.by_name["JointState"]
        self.state_id = self.state.arbitration_id.id
        for f in list(self.rx.values()) + [self.state]:
            for sig in ("CRC", "Counter"):
                if f.signal_by_name(sig) is None:
                    raise SystemExit(f"cbi_robot: error: {f.name} has no {sig} signal")

    @staticmethod
    def raw(frame, signal, physical):
        s = frame.signal_by_name(signal)
        if s is None:
            raise SystemExit(f"cbi_robot: error: {frame.name} has no signal {signal}")
        return int(s.phys2raw(decimal.Decimal(str(physical))))

    def state_template(self, posture):
        """Raw values of a JointState: every DBC signal 0, then the posture,
        velocity 0, the joints enabled."""
        v = {s.name: 0 for s in self.state.signals}
        for j in range(JOINTS):
            v[f"Position{j}"] = self.raw(self.state, f"Position{j}", posture[j])
            v[f"Velocity{j}"] = self.raw(self.state, f"Velocity{j}", 0)
            v[f"Joint{j}Enabled"] = 1
        return v

    def encode_state(self, template, cycle, counter, corrupt_crc=False):
        v = dict(template)
        v["Cycle"] = cycle & ((1 << self.state.signal_by_name("Cycle").size) - 1)
        v["Counter"] = counter
        v["CRC"] = 0
        payload = bytes(self.state.encode(v))
        crc = e2e_crc(self.state_id, payload)
        if corrupt_crc:
            crc ^= 0xFF
        # the CRC signal alone (where the DBC puts it), merged into the payload
        crc_bytes = bytes(self.state.encode({"CRC": crc}))
        return bytes(a | b for a, b in zip(payload, crc_bytes))


def list_imports(dbc_path):
    """Host side of can-vm.sh --python: exercise every import path of a run
    (DBC load, encode, decode, a python-can Message and the socketcan module),
    then print the files of every loaded module (and their .pyc), one a line."""
    import importlib.util
    import can
    import can.interfaces.socketcan  # noqa: F401 — what can.Bus(interface="socketcan") loads
    p = Protocol(dbc_path)
    payload = p.encode_state(p.state_template([0.0] * JOINTS), 1, 0)
    p.state.decode(payload)
    for f in p.rx.values():
        f.decode(bytes(f.size))
    can.Message(arbitration_id=p.state_id, is_extended_id=False, is_fd=True, bitrate_switch=True, data=payload)
    argparse.ArgumentParser().parse_args([])
    files = set()
    for m in list(sys.modules.values()):
        f = getattr(m, "__file__", None)
        if not f or not os.path.isabs(f) or not os.path.exists(f):
            continue
        files.add(f)
        if f.endswith(".py"):
            c = importlib.util.cache_from_source(f)
            if os.path.exists(c):
                files.add(c)
    for f in sorted(files):
        print(f)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    here = os.path.dirname(os.path.abspath(__file__))
    ap.add_argument("--dbc", default=os.path.join(here, "..", "..", "port", "dbc", "cbi.dbc"))
    ap.add_argument("--interface", default="vcan0")
    ap.add_argument("--answer", type=int, default=300, help="Syncs answered before going silent [300]")
    ap.add_argument("--stale-cycles", type=int, help="the controller's --stale-ms in cycles (ms x rate / 1000)")
    ap.add_argument("--watch", type=int, default=30, help="Syncs watched after the stale limit [30]")
    ap.add_argument("--posture", default=START_POSTURE_RAD, help="ψ of the 5 joints, rad [%(default)s]")
    ap.add_argument("--start-timeout", type=float, default=180, help="s to wait for the first Sync [180]")
    ap.add_argument("--gap-timeout", type=float, default=60, help="longest s between controller frames [60]")
    ap.add_argument("--canary", action="store_true", help="inject the faults the checks must catch")
    ap.add_argument("--list-imports", action="store_true", help=argparse.SUPPRESS)
    a = ap.parse_args()
    if a.list_imports:
        list_imports(a.dbc)
        return 0
    if a.stale_cycles is None or a.stale_cycles < 1 or a.answer < 1:
        ap.error("--stale-cycles N >= 1 is required, --answer >= 1")
    posture = [float(x) for x in a.posture.split(",")]
    if len(posture) != JOINTS:
        ap.error("--posture needs 5 values")
    assert crc8_sae_j1850(b"123456789") == 0x4B, "CRC-8 SAE J1850 self-test (check value 0x4B)"
    t_import = time.monotonic()
    try:
        import can
    except ImportError as e:
        print(f"cbi_robot: FAIL[setup] python-can is not importable ({e}): install python3-can (scripts/setup.sh)")
        return 1
    try:
        p = Protocol(a.dbc)
    except ImportError as e:
        print(f"cbi_robot: FAIL[setup] canmatrix is not importable ({e}): install python3-canmatrix")
        return 1
    template = p.state_template(posture)
    cmd = p.by_name["JointCommand"]
    hb = p.by_name["ControllerHeartbeat"]
    sync = p.by_name["Sync"]
    print(f"cbi_robot: python-can {can.__version__}, DBC {a.dbc}: JointState 0x{p.state_id:03X} {p.state.size} B, "
          f"checking {', '.join(f'{f.name} 0x{i:03X} {f.size} B' for i, f in sorted(p.rx.items()))} "
          f"(imports + DBC {time.monotonic() - t_import:.2f} s)", flush=True)

    failures = []

    def fail(kind, text):
        failures.append(kind)
        if failures.count(kind) <= 5:
            print(f"cbi_robot: FAIL[{kind}] {text}", flush=True)

    filters = [{"can_id": i, "can_mask": 0x7FF, "extended": False} for i in p.rx]
    try:
        bus = can.Bus(interface="socketcan", channel=a.interface, fd=True, can_filters=filters)
    except Exception as e:  # noqa: BLE001 — any error opening the bus is a set-up failure
        print(f"cbi_robot: FAIL[setup] cannot open {a.interface}: {e}")
        return 1
    print("cbi_robot: ready", flush=True)

    expect_stale = a.stale_cycles - 1 if a.canary else a.stale_cycles
    bad_crc_at = {40, 80, 120} if a.canary else set()   # answers sent with a wrong CRC
    drop_command_at = 5 if a.canary else -1             # the 5th JointCommand received: dropped
    flip_heartbeat_at = 2 if a.canary else -1           # the 2nd heartbeat received: a bit flipped

    counters = {}         # id -> last counter
    frames = {i: 0 for i in p.rx}
    states_sent = bad_crc_sent = 0
    tx_counter = 0
    answered = 0
    silent_syncs = -1     # Syncs since the last answered one (-1: still answering)
    t_last_answer = 0.0
    first_safe = None     # silent_syncs at the first command after the silence began
    first_safe_ms = None
    commands_per_silent_cycle = {}
    unsafe = 0
    heartbeats_in_stop = heartbeats_not_fault = 0
    final_enable_off = False
    last_command_safe = None
    waiting_final = False
    latencies = []
    sync_cycles_skipped = 0
    last_sync_cycle = None
    brs_missing = 0
    t0 = time.monotonic()
    timeout = a.start_timeout

    def is_safe(d):
        for j in range(JOINTS):
            pos = cmd.signal_by_name(f"DesiredPosition{j}")
            if abs(float(d[f"DesiredPosition{j}"].phys_value) - posture[j]) > float(pos.factor) * 1.0001:
                return False
            if d[f"DesiredVelocity{j}"].raw_value != 0 or d[f"Torque{j}"].raw_value != 0:
                return False
        return True

    while not final_enable_off:
        msg = bus.recv(timeout=timeout)
        if msg is None:
            fail("bus", f"no frame from the controller for {timeout:g} s "
                        f"({'before the first Sync' if timeout == a.start_timeout else 'mid-run'})")
            break
        timeout = a.gap_timeout
        t_rx = time.monotonic()
        fid = msg.arbitration_id
        f = p.rx.get(fid)
        if f is None or msg.is_extended_id:
            fail("id", f"unexpected frame 0x{fid:X} (the filter passes only the controller's IDs)")
            continue
        frames[fid] += 1
        data = bytearray(msg.data)
        if fid == cmd.arbitration_id.id and frames[fid] == drop_command_at:
            continue  # canary: as if this frame had been lost
        if fid == hb.arbitration_id.id and frames[fid] == flip_heartbeat_at:
            data[2] ^= 0x04  # canary: one bit flipped in transit
        if not msg.is_fd or len(data) != f.size:
            fail("format", f"{f.name}: FD {msg.is_fd}, {len(data)} B (DBC: FD, {f.size} B)")
            continue
        if not msg.bitrate_switch:
            brs_missing += 1
        d = f.decode(bytes(data))
        crc = int(d["CRC"].raw_value)
        want = e2e_crc(fid, data)
        if crc != want:
            fail("crc", f"{f.name} #{frames[fid]}: CRC 0x{crc:02X}, computed 0x{want:02X}")
        c = int(d["Counter"].raw_value)
        if fid in counters:
            if c != (counters[fid] + 1) % 256:
                fail("counter", f"{f.name} #{frames[fid]}: counter {c} after {counters[fid]} (must be +1 mod 256)")
        elif c != 0:
            fail("counter", f"{f.name}: first counter {c}, expected 0 (the controller's first frame of the ID)")
        counters[fid] = c
        for s in f.signals:
            if "Reserved" in s.name and d[s.name].raw_value != 0:
                fail("reserved", f"{f.name}.{s.name} = {d[s.name].raw_value}")

        if fid == sync.arbitration_id.id:
            cycle = int(d["Cycle"].raw_value)
            if last_sync_cycle is not None and cycle != last_sync_cycle + 1:
                sync_cycles_skipped += 1
            last_sync_cycle = cycle
            if silent_syncs < 0:
                corrupt = answered in bad_crc_at
                payload = p.encode_state(template, cycle, tx_counter, corrupt_crc=corrupt)
                try:
                    bus.send(can.Message(arbitration_id=p.state_id, is_extended_id=False, is_fd=True,
                                         bitrate_switch=True, data=payload))
                except can.CanError as e:
                    fail("send", f"JointState for cycle {cycle}: {e}")
                    continue
                latencies.append(time.monotonic() - t_rx)
                tx_counter = (tx_counter + 1) % 256
                states_sent += 1  # (the canary's wrong CRCs are left out of bad_crc_sent on purpose)
                answered += 1
                t_last_answer = time.monotonic()
                if answered == a.answer:
                    silent_syncs = 0
                    print(f"cbi_robot: answered {answered} Syncs (up to cycle {cycle}); silent from now on", flush=True)
            else:
                silent_syncs += 1
                if silent_syncs == a.stale_cycles + a.watch and not waiting_final:
                    waiting_final = True
                    print("cbi_robot: waiting for the final stop", flush=True)
        elif fid == cmd.arbitration_id.id:
            safe = is_safe(d)
            last_command_safe = safe
            if silent_syncs >= 1:  # a command while no state came: the safe stop
                commands_per_silent_cycle[silent_syncs] = commands_per_silent_cycle.get(silent_syncs, 0) + 1
                if first_safe is None:
                    first_safe = silent_syncs
                    first_safe_ms = (time.monotonic() - t_last_answer) * 1e3
                if not safe:
                    unsafe += 1
                    if unsafe <= 3:
                        vals = " ".join(f"{s.name}={d[s.name].phys_value}" for s in f.signals if s.name[0] in "DT")
                        fail("safe-stop", f"command {silent_syncs} Syncs into the silence does not hold the posture: {vals}")
        elif fid == hb.arbitration_id.id:
            if first_safe is not None and silent_syncs > first_safe:
                heartbeats_in_stop += 1
                if int(d["Phase"].raw_value) != PHASE_FAULT:
                    heartbeats_not_fault += 1
            if waiting_final and int(d["EnableRequest"].raw_value) == 0:
                final_enable_off = True
    bus.shutdown()

    # The safe stop: within the stale limit, then a holding command every cycle.
    if silent_syncs < 0:
        fail("run", f"only {answered} of {a.answer} Syncs answered")
    elif first_safe is None:
        fail("safe-stop", f"no command in {silent_syncs} Syncs of silence")
    else:
        if first_safe > expect_stale:
            fail("safe-stop", f"the safe stop began {first_safe} Syncs into the silence, later than the stale limit "
                              f"of {expect_stale}")
        last = min(silent_syncs, a.stale_cycles + a.watch) - 1
        gaps = [k for k in range(first_safe, last + 1) if commands_per_silent_cycle.get(k, 0) != 1]
        if gaps:
            fail("safe-stop", f"not one command per cycle in the safe stop: cycles {gaps[:10]} of the silence")
        if heartbeats_in_stop == 0 or heartbeats_not_fault:
            fail("safe-stop", f"heartbeats in the safe stop: {heartbeats_in_stop}, {heartbeats_not_fault} not phase "
                              f"kFault ({PHASE_FAULT})")
    if not final_enable_off:
        fail("final", "no heartbeat with the enable request off after the watch")
    elif not last_command_safe:
        fail("final", "the last command before the final heartbeat does not hold the posture")
    for fid, f in p.rx.items():
        if frames[fid] == 0:
            fail("run", f"no {f.name} frame received")
    latencies.sort()
    lat = (f"{latencies[len(latencies) // 2] * 1e3:.2f}", f"{latencies[-1] * 1e3:.2f}") if latencies else ("-", "-")
    print(f"summary: states_sent={states_sent} bad_crc_sent={bad_crc_sent} "
          + " ".join(f"rx_{f.name}={frames[i]}" for i, f in sorted(p.rx.items()))
          + f" crc_errors={failures.count('crc')} counter_errors={failures.count('counter')}"
          f" safe_stop_after_syncs={first_safe if first_safe is not None else '-'}"
          f" safe_stop_after_ms={f'{first_safe_ms:.1f}' if first_safe_ms is not None else '-'}"
          f" stale_cycles={a.stale_cycles} unsafe_commands={unsafe} heartbeats_in_stop={heartbeats_in_stop}"
          f" final_enable_off={int(final_enable_off)} sync_gaps={sync_cycles_skipped} brs_missing={brs_missing}"
          f" answer_p50_ms={lat[0]} answer_max_ms={lat[1]} run_s={time.monotonic() - t0:.1f}", flush=True)
    if failures:
        print(f"cbi_robot: FAIL ({len(failures)})")
        return 1
    print("cbi_robot: PASS")
    return 0


if __name__ == "__main__":
    sys.exit(main())
