"""Controllers written in Python: subclass :class:`Controller` and pass the class (or an instance)
wherever a controller name goes (``run_closed_loop``, ``montecarlo``), or run it from the command
line through ``python3 -m rovbench.exec_shim FILE CLASS`` (docs/python.md).
"""

import numpy as _np

__all__ = ["Controller", "Reference"]


class Reference:
    """The desired motion at one sample, in the earth frame: ``eta`` [m, rad] (x y z phi theta psi)
    and its first two time derivatives ``eta_dot``, ``eta_ddot``; numpy float64 arrays of 6."""

    __slots__ = ("eta", "eta_dot", "eta_ddot")

    def __init__(self, eta, eta_dot=None, eta_ddot=None):
        self.eta = _np.asarray(eta, dtype=_np.float64)
        self.eta_dot = _np.zeros(6) if eta_dot is None else _np.asarray(eta_dot, dtype=_np.float64)
        self.eta_ddot = _np.zeros(6) if eta_ddot is None else _np.asarray(eta_ddot, dtype=_np.float64)

    def __repr__(self):
        return f"Reference(eta={self.eta!r}, eta_dot={self.eta_dot!r}, eta_ddot={self.eta_ddot!r})"


class _ClassName:
    # A non-data descriptor: reading `name` gives the class's name until a subclass sets its own
    # class attribute or an instance assigns `self.name`, both of which take precedence over it.
    def __get__(self, obj, cls):
        return cls.__name__


class Controller:
    """Base class of a controller written in Python. The harness calls, per run:

    ``reset(self)``
        back to the state before the first update (integrators, filters); the default does nothing.
    ``start(self, info)``
        optional, once after ``reset``: ``info`` is a dict with ``scenario`` (its name, "" when it
        has none), ``control_period_s`` [s] and ``thrusters`` (n); the default does nothing.
    ``update(self, t, dt, state, reference)``
        required, at every sample: ``t`` [s], ``dt`` [s] since the previous update (0 at the first),
        ``state`` the 12 measured states [x y z phi theta psi u v w p q r] (numpy float64 [m, rad,
        m/s, rad/s]), ``reference`` a :class:`Reference`. Returns the body wrench, 6 numbers
        [N, N m] (X Y Z K M N) that the harness allocates to the thrusters; or, when the class sets
        ``output = "commands"``, the n thruster commands [V], which the harness only saturates.

    ``name`` labels the runs in results and messages; it defaults to the class's name.

    A fresh instance is made per run from the class (a Monte Carlo study makes one per sample and
    controller); an instance given to ``run_closed_loop`` is used as it is. A wrong return value (not
    a sequence of numbers, wrong length), a non-finite value or an exception ends the run with a
    ``rovbench.RunError`` naming the controller and the time, with the Python traceback.
    """

    output = "wrench"
    name = _ClassName()

    def reset(self):
        """Clears the controller's memory before a run; override when it keeps any."""

    def start(self, info):
        """Learns about the run (``info``: scenario, control_period_s, thrusters); optional."""
