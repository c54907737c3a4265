#!/usr/bin/env python3
"""A PD controller speaking rovbench's exec protocol, version 1 (docs/exec-protocol.md).

Standalone: the Python 3 standard library only, no `import rovbench`. The harness starts it once
per run and writes one JSON object per line to its stdin; it answers each line it must answer with
one JSON line on stdout (flushed: a pipe is block-buffered). Run it with

    build/release/rovbench control --exec "python3 examples/exec/pd_controller.py"

The law, on the pose error e = eta_d - eta (angles wrapped to [-pi, pi]) with the position error
turned into the body frame (R(phi, theta, psi)^T) and the angle errors used as they are:

    tau = KP * e_body - KD * nu     [N, N m], element by element

with fixed gains for the 75 kg benchmark ROV. tests/bridge/exec_controller_test.cc reimplements this
in C++, operation for operation, and expects the same run to the last bit: keep the two in step.
"""

import json
import math
import sys

KP = [40.0, 40.0, 40.0, 20.0, 20.0, 20.0]  # [N/m, N/m, N/m, N m/rad, N m/rad, N m/rad]
KD = [120.0, 120.0, 120.0, 20.0, 20.0, 20.0]  # [N s/m, ..., N m s/rad]


def wrap(a):
    # The same branch as the C++ reimplementation: only angles outside [-pi, pi] are folded.
    if a > math.pi or a < -math.pi:
        return math.remainder(a, 2.0 * math.pi)
    return a


def wrench(state, eta_d):
    eta, nu = state[0:6], state[6:12]
    e = [eta_d[i] - eta[i] for i in range(6)]
    for i in range(3, 6):
        e[i] = wrap(e[i])
    cf, sf = math.cos(eta[3]), math.sin(eta[3])
    ct, st = math.cos(eta[4]), math.sin(eta[4])
    cp, sp = math.cos(eta[5]), math.sin(eta[5])
    # R (body to earth), zyx convention; the body-frame error is R^T e_p.
    r = [
        [cp * ct, -sp * cf + cp * st * sf, sp * sf + cp * cf * st],
        [sp * ct, cp * cf + sf * st * sp, -cp * sf + st * sp * cf],
        [-st, ct * sf, ct * cf],
    ]
    eb = [r[0][j] * e[0] + r[1][j] * e[1] + r[2][j] * e[2] for j in range(3)] + e[3:6]
    return [KP[i] * eb[i] - KD[i] * nu[i] for i in range(6)]


def send(obj):
    sys.stdout.write(json.dumps(obj) + "\n")
    sys.stdout.flush()


def main():
    for line in iter(sys.stdin.readline, ""):
        msg = json.loads(line)
        kind = msg.get("type")
        if kind == "start":
            if msg.get("protocol") != 1:
                send({"type": "error", "message": f"speaks protocol 1, not {msg.get('protocol')}"})
                return 1
            # Diagnostics go to stderr: the harness shows its last lines when the run fails.
            print(f"pd_controller.py: {msg['vehicle']['name']}, Ts = {msg['control_period_s']} s",
                  file=sys.stderr)
            send({"type": "ready", "output": "wrench"})
        elif kind == "step":
            try:
                send({"wrench": wrench(msg["state"], msg["reference"]["eta"])})
            except Exception as e:  # a reply is owed for every step: say why there is none
                send({"type": "error", "message": f"{type(e).__name__}: {e}"})
                return 1
        elif kind == "stop":
            return 0
        # Other types (a later protocol's) are ignored, as the protocol asks.
    return 0


if __name__ == "__main__":
    sys.exit(main())
