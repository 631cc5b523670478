#!/usr/bin/env python3
"""Independent reference check of the Unitree A1 low-level UDP wire format.

Written from the published layout in shared/unitree-a1-low-level.md ("On the wire", "CRC"),
independently of src/ftquad/deploy (no C++ code was read).  For every JSONL record
{"kind": "command"|"state", "fields": {...}, "bytes": "<hex>"} it (a) encodes `fields`
itself, CRC included, and requires byte-for-byte equality with `bytes`, and (b) decodes
`bytes` itself and requires every field to equal `fields` (floats compared as float32;
scaled int16 fields compared as the truncated, saturated int16) and the stored CRC to equal
its own.  The CRC is a plain bytewise CRC-32/MPEG-2 fed each 32-bit word's bytes in reverse
order, which is the point: it cross-checks a word-wise implementation.

  python3 tests/deploy/a1_wire_check.py VECTORS.jsonl     # exit 0 iff all records agree
  python3 tests/deploy/a1_wire_check.py --self-test
"""
import binascii
import json
import struct
import sys

# ---- layout: a leaf is "[count]fmt[*scale]"; a list is a sub-struct; (n, list) an array ----
HEADER = [("level_flag", "B"), ("comm_version", "H"), ("robot_id", "H"), ("sn", "I"),
          ("bandwidth", "B")]
CMD_MOTOR = [("mode", "B"), ("q", "f"), ("dq", "f"), ("tau", "h*256"), ("kp", "h*32"),
             ("kd", "h*16"), ("reserve", "3I")]
IMU = [("quaternion", "4f"), ("gyroscope", "3f"), ("accelerometer", "3f"), ("rpy", "3f"),
       ("temperature", "b")]
STATE_MOTOR = [("mode", "B"), ("q", "f"), ("dq", "f"), ("ddq", "h"), ("tau_est", "h*256"),
               ("q_raw", "f"), ("dq_raw", "f"), ("ddq_raw", "h"), ("temperature", "b"),
               ("reserve", "2I")]
COMMAND = HEADER + [("motors", (20, CMD_MOTOR)), ("led", "12B"), ("wireless_remote", "40B"),
                    ("reserve", "I")]
STATE = HEADER + [("imu", IMU), ("motors", (20, STATE_MOTOR)), ("foot_force", "4h"),
                  ("foot_force_est", "4h"), ("tick", "I"), ("wireless_remote", "40B"),
                  ("reserve", "I")]
LAYOUTS = {"command": (COMMAND, 610), "state": (STATE, 771)}

def parse_leaf(spec):
    body, _, scale = spec.partition("*")
    return int(body[:-1] or 0), body[-1], int(scale or 0)   # count 0 = scalar

def size_of(spec):
    if isinstance(spec, tuple):
        return spec[0] * size_of(spec[1])
    if isinstance(spec, list):
        return sum(size_of(s) for _, s in spec)
    n, fmt, _ = parse_leaf(spec)
    return max(n, 1) * struct.calcsize("<" + fmt)

def offsets(layout):
    out, off = [], 0
    for _, spec in layout:
        out.append(off)
        off += size_of(spec)
    return out + [off]

# Layout self-check against the fact sheet: every top-level offset, then the CRC's place.
assert size_of(CMD_MOTOR) == 27 and size_of(STATE_MOTOR) == 32 and size_of(IMU) == 53
assert offsets(COMMAND) == [0, 1, 3, 5, 9, 10, 550, 562, 602, 606] and size_of(COMMAND) + 4 == 610
assert offsets(STATE) == [0, 1, 3, 5, 9, 10, 63, 703, 711, 719, 723, 763, 767] \
    and size_of(STATE) + 4 == 771

# ---- CRC-32/MPEG-2 (poly 0x04C11DB7, init 0xFFFFFFFF, MSB first, no reflection/xorout) ----
def _entry(c):
    for _ in range(8):
        c = ((c << 1) ^ 0x04C11DB7) if c & 0x80000000 else (c << 1)
    return c & 0xFFFFFFFF

_TABLE = [_entry(i << 24) for i in range(256)]

def crc32_mpeg2(data, crc=0xFFFFFFFF):
    for b in data:
        crc = ((crc << 8) & 0xFFFFFFFF) ^ _TABLE[((crc >> 24) ^ b) & 0xFF]
    return crc

def packet_crc(pkt):
    """First len//4 - 1 LE words, each fed to the bytewise CRC as bytes 3, 2, 1, 0."""
    return crc32_mpeg2(b"".join(pkt[i:i + 4][::-1] for i in range(0, (len(pkt) // 4 - 1) * 4, 4)))

# ---- value normalisation (what actually goes on the wire) ----
def f32(x):
    return struct.unpack("<f", struct.pack("<f", x))[0]

def to_i16(x, scale):
    v = f32(x) * scale                       # exact: scale is a power of two
    if v != v:
        raise ValueError("NaN cannot be converted to int16")
    return int(max(-32768.0, min(32767.0, v)))   # saturate (also +-inf), then truncate to 0

def norm(spec, value):
    n, fmt, scale = parse_leaf(spec)
    vals = list(value) if n else [value]
    if len(vals) != max(n, 1):
        raise ValueError("expected %d values, got %d" % (max(n, 1), len(vals)))
    if scale:
        return [to_i16(v, scale) for v in vals]
    if fmt != "f" and not all(type(v) is int for v in vals):
        raise TypeError("integer field given %r" % (vals,))
    return [f32(v) if fmt == "f" else v for v in vals]

def leaves(layout, fields=None, path=""):
    """Yield (path, spec, value) per leaf in wire order; with fields, check keys/lengths exactly."""
    if fields is not None and set(fields) != {k for k, _ in layout}:
        raise KeyError("%s keys %s" % (path or "fields", sorted(set(fields) ^ {k for k, _ in layout})))
    for name, spec in layout:
        p, v = path + name, None if fields is None else fields[name]
        if isinstance(spec, tuple):
            if v is not None and len(v) != spec[0]:
                raise ValueError("%s: expected %d entries, got %d" % (p, spec[0], len(v)))
            for i in range(spec[0]):
                yield from leaves(spec[1], None if v is None else v[i], "%s[%d]." % (p, i))
        elif isinstance(spec, list):
            yield from leaves(spec, v, p + ".")
        else:
            yield p, spec, v

def encode(kind, fields):
    layout, size = LAYOUTS[kind]
    out = bytearray()
    for _, spec, v in leaves(layout, fields):
        n, fmt, _ = parse_leaf(spec)
        out += struct.pack("<%d%s" % (max(n, 1), fmt), *norm(spec, v))
    out += struct.pack("<I", packet_crc(out + b"\0\0\0\0"))
    assert len(out) == size
    return bytes(out)

def leaf_map(layout, pkt):
    """Decode to {path: (offset, spec, raw values)}."""
    out, off = {}, 0
    for p, spec, _ in leaves(layout):
        n, fmt, _ = parse_leaf(spec)
        out[p] = (off, spec, list(struct.unpack_from("<%d%s" % (max(n, 1), fmt), pkt, off)))
        off += size_of(spec)
    return out

def bits(vals):   # floats compared by their float32 bit pattern (so NaN == NaN, -0.0 != 0.0)
    return [struct.pack("<f", v) if isinstance(v, float) else v for v in vals]

def check_record(rec):
    """Return a list of disagreement strings for one record (empty if it agrees)."""
    errs, kind = [], rec.get("kind")
    if kind not in LAYOUTS:
        return ["unknown kind %r" % kind]
    layout, size = LAYOUTS[kind]
    try:
        hexs = rec["bytes"]
        pkt = binascii.unhexlify(hexs)
    except (KeyError, TypeError, binascii.Error) as e:
        return ["bytes: not a hex string: %s" % e]
    if hexs != hexs.lower():
        errs.append("bytes: hex is not lowercase")
    if len(pkt) != size:
        return errs + ["bytes: length %d, expected %d" % (len(pkt), size)]
    decoded = leaf_map(layout, pkt)
    try:
        mine = encode(kind, rec["fields"])
        wanted = list(leaves(layout, rec["fields"]))
    except (KeyError, ValueError, TypeError, OverflowError, struct.error) as e:
        return errs + ["fields: cannot encode: %s: %s" % (type(e).__name__, e)]
    diffs = [i for i in range(size) if mine[i] != pkt[i]]
    if diffs:
        at = diffs[0]
        where = max((v[0], p) for p, v in decoded.items() if v[0] <= at)[1] if at < size - 4 else "crc"
        errs.append("(a) encode: %d bytes differ, first at offset %d (%s): vector has %02x, "
                    "encoding its fields gives %02x" % (len(diffs), at, where, pkt[at], mine[at]))
    for p, spec, v in wanted:
        exp, got = norm(spec, v), decoded[p][2]
        if bits(exp) != bits(got):
            errs.append("(b) decode: %s at offset %d: fields give %r, bytes decode to %r"
                        % (p, decoded[p][0], exp, got))
    stored, crc = struct.unpack_from("<I", pkt, size - 4)[0], packet_crc(pkt)
    if stored != crc:
        errs.append("(b) crc at offset %d: stored %08x, computed %08x" % (size - 4, stored, crc))
    return errs

def run_file(path, show=5):
    bad = total = 0
    with open(path) as fh:
        for idx, line in enumerate(l for l in fh if l.strip()):
            total += 1
            try:
                rec = json.loads(line)
                errs = check_record(rec) if isinstance(rec, dict) else ["not a JSON object"]
            except ValueError as e:
                rec, errs = {}, ["invalid JSON: %s" % e]
            if errs:
                bad += 1
                if bad <= show:
                    for e in errs[:show]:
                        print("record %d (%s): %s" % (idx, rec.get("kind"), e), file=sys.stderr)
    if bad or not total:
        print("%d of %d record(s) disagree" % (bad, total) if total else "no records", file=sys.stderr)
        return 1
    print("%d record(s) agree" % total)
    return 0

def sample(kind, k):
    """A deterministic packet's fields, including values that truncate and saturate."""
    hdr = {"level_flag": 0xFF, "comm_version": 3 + k, "robot_id": 0xA1, "sn": 0xDEADBEEF - k,
           "bandwidth": 0x3A}
    if kind == "command":
        m = [{"mode": 0x0A, "q": 2.146e9 if k == 0 else 0.1 * i - 1.0, "dq": 16000.0,
              "tau": [0.0, 1.234, -1.234, 200.0, -200.0, -0.003][i % 6], "kp": 20.0 + i * 50,
              "kd": 0.5 + i * 0.37, "reserve": [i, 0, 0xFFFFFFFF]} for i in range(20)]
        return dict(hdr, motors=m, led=list(range(12)), wireless_remote=[k] * 40, reserve=7)
    m = [{"mode": 0x0A, "q": -0.9 + 0.05 * i, "dq": 1e-3 * i, "ddq": -32768 + i * 3000,
          "tau_est": [33.3, -33.3, 150.0, -150.0][i % 4], "q_raw": float(i), "dq_raw": -float(i),
          "ddq_raw": 32767 - i, "temperature": -5 + 3 * i, "reserve": [i, k]} for i in range(20)]
    imu = {"quaternion": [1.0, 0.0, 0.0, 0.0], "gyroscope": [0.1, -0.2, 0.3],
           "accelerometer": [0.0, 0.0, 9.81], "rpy": [0.01, 0.02, 0.03], "temperature": -40}
    return dict(hdr, imu=imu, motors=m, foot_force=[1, -2, 300, -32768],
                foot_force_est=[32767, 0, 5, -5], tick=123456789 + k, wireless_remote=list(range(40)),
                reserve=0xCAFEBABE)

def crc32_mpeg2_bitwise(data, crc=0xFFFFFFFF):   # self-test cross-check of the table
    for b in data:
        crc ^= b << 24
        for _ in range(8):
            crc = ((crc << 1) ^ 0x04C11DB7 if crc & 0x80000000 else crc << 1) & 0xFFFFFFFF
    return crc

def self_test():
    ok = crc32_mpeg2(b"123456789") == crc32_mpeg2_bitwise(b"123456789") == 0x0376E6E7
    ok &= all(crc32_mpeg2_bitwise(bytes([i]), 0) == _TABLE[i] for i in range(256))
    ok &= binascii.crc32(b"123456789") != 0x0376E6E7          # zlib's reflected CRC differs
    ok &= (to_i16(200.0, 256), to_i16(-200.0, 256), to_i16(-0.003, 256), to_i16(1.234, 256)) == \
        (32767, -32768, 0, 315)
    c, st = encode("command", sample("command", 1)), encode("state", sample("state", 1))
    ok &= c[0] == 0xFF and c[5:9] == bytes.fromhex("eebeadde") and c[550:562] == bytes(range(12))
    ok &= struct.unpack_from("<hhh", c, 10 + 27 + 9) == (315, 2240, 13)   # motor 1 tau, kp, kd
    ok &= struct.unpack_from("<I", st, 719)[0] == 123456790 and st[766] == 0xCA and st[703] == 1
    for kind in ("command", "state"):
        for k in range(3):
            pkt = encode(kind, sample(kind, k))
            rec = {"kind": kind, "fields": sample(kind, k), "bytes": pkt.hex()}
            ok &= check_record(rec) == []
            bad = bytearray(pkt)
            bad[17] ^= 1                                           # tamper: must be caught
            ok &= len(check_record(dict(rec, bytes=bad.hex()))) >= 2
    print("self-test %s" % ("passed" if ok else "FAILED"), file=sys.stderr)
    return 0 if ok else 1

if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    sys.exit(self_test() if sys.argv[1] == "--self-test" else run_file(sys.argv[1]))
