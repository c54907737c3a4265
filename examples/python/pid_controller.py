"""A controller written in Python for rovbench (docs/python.md, docs/suite.md): a PID law on the
earth-frame pose error, turned into a body wrench with J(eta)^T (Fossen 2011 Eq. 2.40).

    rovbench suite run --python examples/python/pid_controller.py:EarthPid --out results/earth-pid
    rovbench control --python examples/python/pid_controller.py:EarthPid

or from Python: rovbench.run_closed_loop(controller=EarthPid).
"""

import math

import numpy as np

import rovbench


def _wrap(a):
    return (a + math.pi) % (2.0 * math.pi) - math.pi


def _kinematics(eta):
    """J(eta), 6x6: body velocities to earth-frame rates (Euler angles, zyx)."""
    phi, theta, psi = eta[3], eta[4], eta[5]
    cf, sf, ct, st, cp, sp = (math.cos(phi), math.sin(phi), math.cos(theta), math.sin(theta),
                              math.cos(psi), math.sin(psi))
    r = np.array([[cp * ct, -sp * cf + cp * st * sf, sp * sf + cp * cf * st],
                  [sp * ct, cp * cf + sf * st * sp, -cp * sf + st * sp * cf],
                  [-st, ct * sf, ct * cf]])
    t = np.array([[1.0, sf * st / ct, cf * st / ct], [0.0, cf, -sf], [0.0, sf / ct, cf / ct]])
    j = np.zeros((6, 6))
    j[:3, :3] = r
    j[3:, 3:] = t
    return j


class EarthPid(rovbench.Controller):
    """tau = J' (Kp e + Ki int e + Kd (eta_dot_d - J nu)); gains per degree of freedom."""

    kp = np.array([40.0, 40.0, 60.0, 20.0, 20.0, 20.0])
    ki = np.array([2.0, 2.0, 3.0, 0.5, 0.5, 1.0])
    kd = np.array([120.0, 120.0, 180.0, 20.0, 30.0, 30.0])

    def reset(self):
        self.integral = np.zeros(6)

    def update(self, t, dt, state, reference):
        eta, nu = state[:6], state[6:]
        e = reference.eta - eta
        e[3:] = [_wrap(a) for a in e[3:]]
        self.integral += e * dt
        j = _kinematics(eta)
        force = self.kp * e + self.ki * self.integral + self.kd * (reference.eta_dot - j @ nu)
        return j.T @ force
