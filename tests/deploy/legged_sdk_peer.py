#!/usr/bin/env python3
"""Unitree's own binding of the UDP SDK (PyPI's unitree-legged-sdk 3.8.20231105, module
unitree_legged_sdk.robot_interface) as a second reference in ftquad's tests: the vendor's
Safety for the A1 and its UDP for the Go1, none of ftquad's code. Each mode writes one JSON
document to OUT (the library prints to stdout itself).

  limits SEED N OUT        random leg targets (inside, outside and at the limits) and what
                           Safety(A1).PositionLimit makes of them, with its limits
  fixed-points IN OUT      IN: a JSON list of A1 command datagrams (byte lists); OUT: each leg
                           whose q PositionLimit would change, with the Kp on the wire
  power SEED N OUT         N random state sequences and Safety(A1).PowerProtect's answer to
                           each state (1, or -1 once tripped), with boundary sequences
  go1 SEED N OUT           the vendor's UDP on 127.0.0.1 only: N random commands captured as
                           sent, checked against the layout in docs/deploy.md ("The Go1") with
                           the A1's plain CRC; N random states of that layout sent to it, each
                           accepted and decoded field for field, and each with its CRC spoiled
                           refused. Exit 1 on any disagreement.
"""
import json
import random
import select
import socket
import sys
import time

import numpy as np
from unitree_legged_sdk import robot_interface as ri

import a1_wire_check as wire  # the A1's reference encoder and CRC: the Go1 reuses its parts

LEGS = 12


def f32(x):
    return float(np.float32(x))


# ---- Safety(LeggedType.A1) ----

def position_limit(safety, q):
    """The leg targets as the vendor's struct holds them (float32) and after PositionLimit."""
    cmd = ri.LowCmd()
    for j, v in enumerate(q):
        cmd.motorCmd[j].q = v
    held = [cmd.motorCmd[j].q for j in range(LEGS)]
    safety.PositionLimit(cmd)
    return held, [cmd.motorCmd[j].q for j in range(LEGS)]


def limits(seed, n, out):
    rng, safety = random.Random(seed), ri.Safety(ri.LeggedType.A1)
    lower = position_limit(safety, [-1e9] * LEGS)[1][:3]   # the vendor's own limits
    upper = position_limit(safety, [1e9] * LEGS)[1][:3]
    def target(j):
        lo, hi = lower[j % 3], upper[j % 3]
        edge = rng.choice([lo, hi])
        return rng.choice([
            rng.uniform(lo - 1.5, hi + 1.5), rng.uniform(lo - 1.5, hi + 1.5), rng.uniform(-1e4, 1e4), edge,
            float(np.nextafter(np.float32(edge), np.float32(np.inf))),
            float(np.nextafter(np.float32(edge), np.float32(-np.inf)))])
    cases = []
    for _ in range(n):
        q, limited = position_limit(safety, [target(j) for j in range(LEGS)])
        cases.append({"q": q, "limited": limited})
    json.dump({"lower": lower, "upper": upper, "cases": cases}, out)


def fixed_points(packets_file, out):
    safety, changed = ri.Safety(ri.LeggedType.A1), []
    with open(packets_file) as f:
        packets = json.load(f)
    for i, packet in enumerate(packets):
        fields = wire.leaf_map(wire.COMMAND, bytes(packet))
        q = [fields["motors[%d].q" % j][2][0] for j in range(LEGS)]
        _, limited = position_limit(safety, q)
        for j in range(LEGS):
            if limited[j] != q[j]:
                kp = fields["motors[%d].kp" % j][2][0] / 32
                changed.append({"packet": i, "motor": j, "q": q[j], "limited": limited[j], "kp": kp})
    json.dump(changed, out)


def power_sequence(factor, states):
    """PowerProtect's answer to each state ({motor: (tauEst, dq)}), with a fresh Safety."""
    safety, cmd, answers = ri.Safety(ri.LeggedType.A1), ri.LowCmd(), []
    for s in states:
        state = ri.LowState()
        for j, (tau, dq) in s.items():
            state.motorState[j].tauEst, state.motorState[j].dq = tau, dq
        answers.append(safety.PowerProtect(cmd, state, factor))
    return answers


def random_state(rng, target_w):
    """Legs at about target_w of |tauEst x dq| (tauEst on the A1 wire's 1/256 grid), and motors
    12-19 with power of their own, which the rule leaves out."""
    tau = [round(rng.uniform(2, 33.5) * rng.choice([-1, 1]) * 256) / 256 for _ in range(LEGS)]
    dq = [rng.uniform(-21, 21) for _ in range(LEGS)]
    scale = target_w / sum(abs(t * d) for t, d in zip(tau, dq))
    s = {j: (tau[j], f32(dq[j] * scale)) for j in range(LEGS)}
    s.update({j: (round(rng.uniform(-100, 100) * 256) / 256, f32(rng.uniform(-21, 21))) for j in range(LEGS, 20)})
    return s


def power(seed, n, out):
    rng, sequences = random.Random(seed), []
    for _ in range(n):
        factor = rng.randint(1, 10)
        limit, over = 100.0 * factor, rng.uniform(0.3, 0.8)   # the SDK's 100 W per step of factor
        # Every state at least 2% from the limit: rounding (the vendor's floats, our doubles) cannot decide.
        level = lambda: rng.uniform(1.02, 1.5) if rng.random() < over else rng.uniform(0.5, 0.98)
        states = [random_state(rng, limit * level()) for _ in range(rng.randint(10, 40))]
        sequences.append((factor, states))
    for factor in range(1, 11):   # exactly at the limit, and one float step of dq above it
        at = 10.0 * factor
        sequences.append((factor, [{0: (10.0, at)}] * 10))
        sequences.append((factor, [{0: (10.0, float(np.nextafter(np.float32(at), np.float32(np.inf))))}] * 8))
    json.dump([{"factor": factor,
                "tau_est": [[s.get(j, (0.0, 0.0))[0] for j in range(20)] for s in states],
                "dq": [[s.get(j, (0.0, 0.0))[1] for j in range(20)] for s in states],
                "vendor": power_sequence(factor, states)} for factor, states in sequences], out)


# ---- the Go1's UDP (what the vendor's UDP sends and accepts) ----

GO1_HEADER = [("head", "2B"), ("level_flag", "B"), ("frame_reserve", "B"), ("sn", "2I"), ("version", "2I"),
              ("bandwidth", "H")]
GO1_BMS_STATE = [("version_h", "B"), ("version_l", "B"), ("bms_status", "B"), ("soc", "B"), ("current", "i"),
                 ("cycle", "H"), ("bq_ntc", "2b"), ("mcu_ntc", "2b"), ("cell_vol", "10B")]
GO1_COMMAND = GO1_HEADER + [("motors", (20, wire.CMD_MOTOR)), ("bms", "4B"), ("wireless_remote", "40B"),
                            ("reserve", "I")]
GO1_STATE = GO1_HEADER + [("imu", wire.IMU), ("motors", (20, wire.STATE_MOTOR)), ("bms", GO1_BMS_STATE),
                          ("foot_force", "4h"), ("foot_force_est", "4h"), ("tick", "I"),
                          ("wireless_remote", "40B"), ("reserve", "I")]
wire.LAYOUTS.update({"go1_command": (GO1_COMMAND, 614), "go1_state": (GO1_STATE, 807)})


def u(rng, bits):
    return rng.getrandbits(bits)


def random_go1_command(rng, udp):
    """Vendor's struct and our fields, in the int16 range of the fixed-point ones (beyond it the
    vendor's conversion wraps where ours saturates: docs/deploy.md). The head and level flag are
    the vendor's (InitCmdData, which also resets the motors, so it comes first)."""
    cmd, motors = ri.LowCmd(), []
    udp.InitCmdData(cmd)
    for j in range(20):
        m = cmd.motorCmd[j]
        m.mode, m.q, m.dq = u(rng, 8), rng.uniform(-5, 5), rng.uniform(-30, 30)
        m.tau, m.Kp, m.Kd = rng.uniform(-127, 127), rng.uniform(0, 1000), rng.uniform(0, 2000)
        m.reserve = [u(rng, 32) for _ in range(3)]
        motors.append({"mode": m.mode, "q": m.q, "dq": m.dq, "tau": m.tau, "kp": m.Kp, "kd": m.Kd,
                       "reserve": list(m.reserve)})
    cmd.frameReserve, cmd.SN, cmd.version = u(rng, 8), [u(rng, 32), u(rng, 32)], [u(rng, 32), u(rng, 32)]
    cmd.bandWidth = u(rng, 16)
    cmd.bms.off, cmd.bms.reserve = u(rng, 8), [u(rng, 8) for _ in range(3)]
    cmd.wirelessRemote, cmd.reserve = [u(rng, 8) for _ in range(40)], u(rng, 32)
    fields = {"head": list(cmd.head), "level_flag": cmd.levelFlag, "frame_reserve": cmd.frameReserve,
              "sn": list(cmd.SN), "version": list(cmd.version), "bandwidth": cmd.bandWidth, "motors": motors,
              "bms": [cmd.bms.off] + list(cmd.bms.reserve), "wireless_remote": list(cmd.wirelessRemote),
              "reserve": cmd.reserve}
    return cmd, fields


def random_go1_state(rng):
    i8 = lambda: u(rng, 8) - 128
    motors = [{"mode": u(rng, 8), "q": rng.uniform(-3, 3), "dq": rng.uniform(-40, 40), "ddq": u(rng, 16) - 32768,
               "tau_est": rng.uniform(-127, 127), "q_raw": rng.uniform(-3, 3), "dq_raw": rng.uniform(-40, 40),
               "ddq_raw": u(rng, 16) - 32768, "temperature": i8(), "reserve": [u(rng, 32), u(rng, 32)]}
              for _ in range(20)]
    imu = {"quaternion": [rng.uniform(-1, 1) for _ in range(4)], "gyroscope": [rng.uniform(-9, 9) for _ in range(3)],
           "accelerometer": [rng.uniform(-30, 30) for _ in range(3)], "rpy": [rng.uniform(-3, 3) for _ in range(3)],
           "temperature": i8()}
    bms = {"version_h": u(rng, 8), "version_l": u(rng, 8), "bms_status": u(rng, 8), "soc": u(rng, 8),
           "current": u(rng, 32) - 2**31, "cycle": u(rng, 16), "bq_ntc": [i8(), i8()], "mcu_ntc": [i8(), i8()],
           "cell_vol": [u(rng, 8) for _ in range(10)]}
    return {"head": [0xFE, 0xEF], "level_flag": 0xFF, "frame_reserve": u(rng, 8), "sn": [u(rng, 32), u(rng, 32)],
            "version": [u(rng, 32), u(rng, 32)], "bandwidth": u(rng, 16), "imu": imu, "motors": motors, "bms": bms,
            "foot_force": [u(rng, 16) - 32768 for _ in range(4)],
            "foot_force_est": [u(rng, 16) - 32768 for _ in range(4)], "tick": u(rng, 32),
            "wireless_remote": [u(rng, 8) for _ in range(40)], "reserve": u(rng, 32)}


def vendor_fields(s):
    """The vendor's decoded LowState in the layout's terms (its cell_vol is the byte x 32)."""
    b = s.bms
    return {"head": list(s.head), "level_flag": s.levelFlag, "frame_reserve": s.frameReserve, "sn": list(s.SN),
            "version": list(s.version), "bandwidth": s.bandWidth,
            "imu": {"quaternion": list(s.imu.quaternion), "gyroscope": list(s.imu.gyroscope),
                    "accelerometer": list(s.imu.accelerometer), "rpy": list(s.imu.rpy),
                    "temperature": s.imu.temperature},
            "motors": [{"mode": m.mode, "q": m.q, "dq": m.dq, "ddq": m.ddq, "tau_est": m.tauEst, "q_raw": m.q_raw,
                        "dq_raw": m.dq_raw, "ddq_raw": m.ddq_raw, "temperature": m.temperature,
                        "reserve": list(m.reserve)} for m in s.motorState],
            "bms": {"version_h": b.version_h, "version_l": b.version_l, "bms_status": b.bms_status, "soc": b.SOC,
                    "current": b.current, "cycle": b.cycle, "bq_ntc": list(b.BQ_NTC), "mcu_ntc": list(b.MCU_NTC),
                    "cell_vol": [v / 32 for v in b.cell_vol]},
            "foot_force": list(s.footForce), "foot_force_est": list(s.footForceEst), "tick": s.tick,
            "wireless_remote": list(s.wirelessRemote), "reserve": s.reserve}


def field_differences(layout, wanted, got):
    """Leaves whose values differ (floats as float32, fixed-point ones as on the wire)."""
    diffs = []
    for (p, spec, v), (_, _, g) in zip(wire.leaves(layout, wanted), wire.leaves(layout, got)):
        n, fmt, scale = wire.parse_leaf(spec)
        exp = wire.norm(spec, v)
        have = [g] if not n else list(g)
        have = [x * scale for x in have] if scale else have
        have = [f32(x) if fmt == "f" else int(x) if x == int(x) else x for x in have]
        if wire.bits(exp) != wire.bits(have):
            diffs.append("%s: sent %r, the vendor decoded %r" % (p, exp, have))
    return diffs


def wait_recv(udp, deadline_s=10.0):
    """The vendor's Recv is non-blocking (-1: nothing there): its answer once a datagram came."""
    until = time.monotonic() + deadline_s
    while time.monotonic() < until:
        r = udp.Recv()
        if r != -1:
            return r
        time.sleep(0.001)
    return None


def go1(seed, n, out):
    rng, errors = random.Random(seed), []
    peer = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    peer.bind(("127.0.0.1", 0))   # the robot's side: loopback only
    probe = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    probe.bind(("127.0.0.1", 0))
    local_port = probe.getsockname()[1]   # a free port for the vendor's socket
    probe.close()
    udp = ri.UDP(0xFF, local_port, "127.0.0.1", peer.getsockname()[1])   # 0xFF: low level
    commands, states, refused = [], [], 0
    for k in range(n):
        cmd, fields = random_go1_command(rng, udp)
        udp.SetSend(cmd)
        udp.Send()
        if not select.select([peer], [], [], 10)[0]:
            errors.append("command %d: nothing arrived within 10 s" % k)
            break
        data, source = peer.recvfrom(4096)
        if source != ("127.0.0.1", local_port):
            errors.append("command %d came from %s" % (k, source))
        errors += ["command %d: %s" % (k, e) for e in wire.check_record(
            {"kind": "go1_command", "fields": fields, "bytes": data.hex()})]
        commands.append(list(data))

        wanted = random_go1_state(rng)
        packet = wire.encode("go1_state", wanted)
        peer.sendto(packet, ("127.0.0.1", local_port))
        answer = wait_recv(udp)
        if answer != 0:
            errors.append("state %d: Recv answered %r" % (k, answer))
            continue
        state = ri.LowState()
        udp.GetRecv(state)
        errors += ["state %d: %s" % (k, e) for e in field_differences(GO1_STATE, wanted, vendor_fields(state))]
        states.append(list(packet))
        spoiled = bytearray(packet)
        spoiled[-1] ^= 0x01
        peer.sendto(bytes(spoiled), ("127.0.0.1", local_port))
        answer = wait_recv(udp)
        if answer is None or answer >= 0:
            errors.append("state %d with its CRC spoiled: Recv answered %r" % (k, answer))
        else:
            refused += 1
    json.dump({"commands": commands, "states_accepted": states, "spoiled_refused": refused, "errors": errors}, out)
    return 1 if errors else 0


if __name__ == "__main__":
    mode, args = sys.argv[1], sys.argv[2:]
    with open(args[-1], "w") as out:
        if mode == "limits":
            limits(int(args[0]), int(args[1]), out)
        elif mode == "fixed-points":
            fixed_points(args[0], out)
        elif mode == "power":
            power(int(args[0]), int(args[1]), out)
        elif mode == "go1":
            sys.exit(go1(int(args[0]), int(args[1]), out))
        else:
            sys.exit(__doc__)
