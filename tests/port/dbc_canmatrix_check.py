#!/usr/bin/python3
"""tests/port/dbc_canmatrix_check.py DBC FRAMES — the CB-i codec checked
against the DBC by an independent tool, Debian's python3-canmatrix.

FRAMES is written by test_port_dbc_frames_gen: one codec-encoded frame a
line, `ID LENGTH FLAGS PAYLOAD Signal=value ...`, the values being the
physical values handed to the encoder. Each payload is decoded with
canmatrix from the DBC alone, and
  * the DBC must hold the 6 CB-i frames, each CAN FD with BRS, and every
    frame line must be on a DBC ID, FD, with the DBC's length;
  * every signal that carries a value must decode within half an LSB
    (factor / 2) of the encoded value, and the encoded values must reach
    the DBC's minimum and maximum of each such signal (the full range);
  * CRC must equal a CRC-8 SAE J1850 (poly 0x1D, init 0xFF, xorout 0xFF,
    PROTOCOL.md) computed here, bit by bit, over the ID's low and high byte
    and payload bytes 1..length-1; Counter must be 0 on the first frame of
    its ID and +1 mod 256 on each next; *Reserved* signals must be 0;
  * the DBC's ValidWhen signal attributes are exactly JointState's
    MeasuredTorqueN -> JointNTorqueValid, and a signal whose ValidWhen bit
    decodes as 0 must decode as 0 (no measurement, PROTOCOL.md);
  * every DBC signal is one of those, and canmatrix's encoding of the
    decoded values gives the payload back byte for byte.
A missing canmatrix is a failure (exit 1), never a skip. Prints the frames
decoded per kind and the worst |decoded - encoded| / LSB per signal kind;
the last line is `dbc_canmatrix: PASS ...` or `dbc_canmatrix: FAIL ...`.
"""
import collections
import re
import sys
from decimal import Decimal

EXPECTED_FRAMES = {0x010: "RobotFault", 0x020: "ControllerHeartbeat", 0x080: "Sync",
                   0x100: "JointCommand", 0x180: "JointState", 0x190: "Gyro"}
EXPECTED_VALID_WHEN = {(0x180, f"MeasuredTorque{j}"): f"Joint{j}TorqueValid" for j in range(5)}
MIN_FRAMES_PER_KIND = 100
SHOW = 5  # mismatch lines shown per signal


def crc8_sae_j1850(data):
    """CRC-8 SAE J1850: poly x^8+x^4+x^3+x^2+1 (0x1D), init 0xFF, MSB first,
    no reflection, final XOR 0xFF. Bitwise, written from the standard's
    parameters (not from the codec's table)."""
    reg = 0xFF
    for byte in data:
        reg ^= byte
        for _ in range(8):
            reg = ((reg << 1) ^ 0x1D) & 0xFF if reg & 0x80 else (reg << 1) & 0xFF
    return reg ^ 0xFF


def e2e_crc(can_id, payload):
    return crc8_sae_j1850(bytes([can_id & 0xFF, (can_id >> 8) & 0xFF]) + payload[1:])


def kind_of(name):
    """A signal's kind: its name without the joint / axis index."""
    return re.sub(r"\d", "#", name)


def main():
    if len(sys.argv) != 3:
        print("usage: dbc_canmatrix_check.py DBC FRAMES")
        return 2
    dbc_path, frames_path = sys.argv[1], sys.argv[2]
    try:
        import canmatrix
        import canmatrix.formats
    except ImportError as e:
        print(f"dbc_canmatrix: FAIL: canmatrix is not importable ({e}); "
              "install Debian's python3-canmatrix (scripts/setup.sh)")
        return 1

    # Self-test of the CRC: the catalogue check value of "123456789".
    assert crc8_sae_j1850(b"123456789") == 0x4B, "CRC-8 SAE J1850 self-test"

    failures = collections.Counter()  # what failed -> count
    shown = collections.Counter()

    def fail(key, text):
        failures[key] += 1
        if shown[key] < SHOW:
            shown[key] += 1
            print(f"MISMATCH {text}")

    dbs = canmatrix.formats.loadp(dbc_path)
    if len(dbs) != 1:
        print(f"dbc_canmatrix: FAIL: {dbc_path} loaded as {len(dbs)} buses")
        return 1
    db = next(iter(dbs.values()))
    frames = {f.arbitration_id.id: f for f in db.frames}
    if sorted(frames) != sorted(EXPECTED_FRAMES):
        fail("dbc frame set", f"DBC frame IDs {[hex(i) for i in sorted(frames)]}")
    for fid, f in frames.items():
        if not f.is_fd:
            fail("dbc frame format", f"{f.name}: not CAN FD in the DBC")
        if str(f.attribute("CANFD_BRS", db)).strip('"') != "1":
            fail("dbc frame format", f"{f.name}: CANFD_BRS is not 1")
        if fid in EXPECTED_FRAMES and f.name != EXPECTED_FRAMES[fid]:
            fail("dbc frame set", f"0x{fid:03X} is {f.name}, expected {EXPECTED_FRAMES[fid]}")

    valid_when = {}  # (frame id, signal) -> the bit signal that qualifies it
    for fid, f in frames.items():
        for sig in f.signals:
            bit = str(sig.attribute("ValidWhen", db) or "").strip('"')
            if bit:
                valid_when[(fid, sig.name)] = bit
                b = f.signal_by_name(bit)
                if b is None or b.size != 1:
                    fail("dbc ValidWhen", f"{f.name}.{sig.name}: ValidWhen {bit} is not a 1-bit signal of the frame")
    if valid_when != EXPECTED_VALID_WHEN:
        fail("dbc ValidWhen", f"ValidWhen attributes {sorted(valid_when.items())}")

    per_kind = collections.Counter()
    worst = {}          # signal kind -> (|err| / LSB, signal, line)
    worst_off_half = collections.Counter()  # the same, values not on an exact half step
    seen_range = {}     # (frame id, signal) -> [min encoded, max encoded, zero seen]
    counters = {}
    n = 0
    for lineno, line in enumerate(open(frames_path), 1):
        parts = line.split()
        if not parts:
            continue
        can_id, length, flags, payload = int(parts[0], 16), int(parts[1]), parts[2], bytes.fromhex(parts[3])
        encoded = dict(p.split("=", 1) for p in parts[4:])
        where = f"line {lineno} 0x{can_id:03X}"
        f = frames.get(can_id)
        if f is None:
            fail("unknown id", f"{where}: not a DBC frame")
            continue
        where = f"line {lineno} {f.name}"
        if flags != "FDBRS":
            fail("frame format", f"{where}: flags {flags}, expected FDBRS")
        if length != len(payload) or length != f.size:
            fail("length", f"{where}: length {length} / {len(payload)} bytes, DBC {f.size}")
            continue
        decoded = f.decode(payload)
        n += 1
        per_kind[f.name] += 1
        unused = set(encoded)
        for sig in f.signals:
            d = decoded[sig.name]
            phys = Decimal(d.phys_value)
            if sig.name == "CRC":
                want = e2e_crc(can_id, payload)
                if phys != want:
                    fail(f"{f.name}.CRC", f"{where}: CRC decoded 0x{int(phys):02X}, recomputed 0x{want:02X}")
            elif sig.name == "Counter":
                want = (counters[can_id] + 1) % 256 if can_id in counters else 0
                counters[can_id] = int(phys)
                if phys != want:
                    fail(f"{f.name}.Counter", f"{where}: Counter {int(phys)}, expected {want}")
            elif "Reserved" in sig.name:
                if phys != 0:
                    fail(f"{f.name}.{sig.name}", f"{where}: {sig.name} = {phys}, must be 0")
            elif sig.name not in encoded:
                fail(f"{f.name}.{sig.name}", f"{where}: DBC signal {sig.name} has no encoded value")
            else:
                unused.discard(sig.name)
                bit = valid_when.get((can_id, sig.name))
                if bit is not None and bit in decoded and int(decoded[bit].raw_value) == 0 and int(d.raw_value) != 0:
                    fail(f"{f.name}.{sig.name}", f"{where}: {sig.name} raw {int(d.raw_value)} while {bit} is 0")
                value = Decimal(encoded[sig.name])
                lsb = Decimal(sig.factor)
                err = abs(phys - value) / lsb
                # half an LSB, plus the binary rounding of the encoded value's last digit
                if err > Decimal("0.5000001"):
                    fail(f"{f.name}.{sig.name}",
                         f"{where}: {sig.name} decoded {phys}, encoded {value} ({float(err):.3f} LSB off)")
                k = kind_of(sig.name) if f.name != "Sync" or sig.name != "Cycle" else "Sync.Cycle"
                if k not in worst or err > worst[k][0]:
                    worst[k] = (err, sig.name, lineno)
                steps = value / lsb
                if abs(abs(steps - steps.to_integral_value(rounding="ROUND_FLOOR")) - Decimal("0.5")) > Decimal("1e-6"):
                    worst_off_half[k] = max(worst_off_half[k], err)
                r = seen_range.setdefault((can_id, sig.name), [value, value, False])
                r[0], r[1], r[2] = min(r[0], value), max(r[1], value), r[2] or abs(value) < lsb / 2
        for name in sorted(unused):
            fail(f"{f.name}.{name}", f"{where}: encoded {name} is not a signal of the DBC's {f.name}")
        try:
            again = bytes(f.encode({s.name: decoded[s.name].raw_value for s in f.signals}))  # 0.9.5: encode() packs raw values
        except Exception as e:  # noqa: BLE001 — any canmatrix error is a failure here
            again = f"error {e}"
        if again != payload:
            fail(f"{f.name} re-encode", f"{where}: canmatrix re-encodes {again!r}, payload {payload.hex().upper()}")

    # Every kind decoded often enough, and every value signal over its full range.
    for fid, name in EXPECTED_FRAMES.items():
        if per_kind[name] < MIN_FRAMES_PER_KIND:
            fail("coverage", f"{name}: {per_kind[name]} frames decoded, fewer than {MIN_FRAMES_PER_KIND}")
        f = frames.get(fid)
        for sig in (f.signals if f is not None else []):
            if (fid, sig.name) not in seen_range:
                continue
            lo, hi, zero = seen_range[(fid, sig.name)]
            half = Decimal(sig.factor) / 2
            if lo > Decimal(sig.min) + half or hi < Decimal(sig.max) - half or not zero:
                fail("coverage", f"{name}.{sig.name}: encoded {lo} .. {hi} (zero {zero}), "
                                 f"DBC range {sig.min} .. {sig.max}")

    print(f"canmatrix {getattr(canmatrix, '__version__', '?')} ({canmatrix.__file__}), {dbc_path}")
    print(f"frames decoded: {n} (" + ", ".join(f"{k} {per_kind[k]}" for k in EXPECTED_FRAMES.values()) + ")")
    print("worst |decoded - encoded| / LSB per signal kind (all values; values off the exact half steps):")
    for k in sorted(worst):
        err, name, lineno = worst[k]
        print(f"  {k:26s} {float(err):.9f}  {float(worst_off_half[k]):.9f}  ({name}, line {lineno})")
    if failures:
        print("mismatched: " + ", ".join(f"{k} ({v})" for k, v in sorted(failures.items())))
        print(f"dbc_canmatrix: FAIL ({sum(failures.values())} mismatches in {n} frames)")
        return 1
    print(f"dbc_canmatrix: PASS ({n} frames, every value within 1/2 LSB, CRC-8 and counters recomputed)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
