"""Runs a Python controller class in a worker process of the command line's exec protocol:

    /usr/bin/python3 -m rovbench.exec_shim FILE CLASS
    /usr/bin/python3 -m rovbench.exec_shim --check FILE CLASS

FILE is imported as a module (its directory first on sys.path, so it can import its neighbours) and
CLASS is a controller class as for rovbench.Controller (update(self, t, dt, state, reference), with
optional reset(self) and start(self, info), and the class attribute output = "wrench" | "commands").

The protocol is JSON lines. The harness sends {"type": "start", "scenario", "control_period_s",
"thrusters", "vehicle"}, then one {"type": "step", "t", "dt", "state": [12], "reference": {"eta",
"eta_dot", "eta_ddot"}} per sample, and {"type": "stop"} at the end; keys it adds later are ignored.
The shim answers start with {"type": "ready", "output": "wrench" | "commands"} once it has made an
instance and called reset() and start(info), and each step with exactly one {"wrench": [6]} or
{"commands": [n]} line. A non-finite value goes out as null (strict JSON has no NaN), which the
harness rejects as it rejects a non-finite value from any controller. An exception in the user's code
prints its traceback to stderr, sends {"type": "error", "message": TRACEBACK} and exits with status 1.

The user's code writes to stderr when it prints: stdout carries the protocol only.

--check imports FILE and looks up CLASS without starting anything: exit status 0 when CLASS exists
and has a callable update, else one line on stderr ("FILE: ...") and status 2.
"""

import importlib.util
import json
import math
import os
import sys
import traceback

import numpy as np

from .controller import Reference

USAGE = "usage: python3 -m rovbench.exec_shim [--check] FILE CLASS"
UPDATE_SIGNATURE = "update(self, t, dt, state, reference)"


class ProtocolError(Exception):
    """A message the protocol does not allow (the harness's fault, not the controller's)."""


def load_class(path, class_name):
    """The class CLASS of FILE; raises ImportError (with the file's name) or LookupError."""
    if not os.path.isfile(path):
        raise FileNotFoundError(f"{path}: no such file")
    directory = os.path.dirname(os.path.abspath(path))
    if directory not in sys.path:
        sys.path.insert(0, directory)
    module_name = os.path.splitext(os.path.basename(path))[0]
    spec = importlib.util.spec_from_file_location(module_name, path)
    if spec is None or spec.loader is None:
        raise ImportError(f"{path}: not a Python source file")
    module = importlib.util.module_from_spec(spec)
    # Registered before it runs, as `import` does, so that dataclasses and pickling in the file can
    # find their own module.
    sys.modules[module_name] = module
    spec.loader.exec_module(module)
    if not hasattr(module, class_name):
        raise LookupError(f"{path}: no class {class_name}")
    cls = getattr(module, class_name)
    if not callable(getattr(cls, "update", None)):
        raise LookupError(f"{path}: class {class_name} lacks {UPDATE_SIGNATURE}")
    return cls


def check(path, class_name):
    try:
        load_class(path, class_name)
    except (FileNotFoundError, LookupError) as e:
        print(e, file=sys.stderr)
        return 2
    except Exception as e:  # noqa: BLE001  (whatever the user's module raises while importing)
        detail = traceback.format_exception_only(type(e), e)[-1].strip()
        print(f"{path}: cannot import: {detail}", file=sys.stderr)
        return 2
    return 0


def finite_or_none(values, what, expected):
    """The values as JSON numbers, None for a non-finite one; TypeError/ValueError when `values` is
    not a flat sequence of `expected` numbers."""
    if isinstance(values, (str, bytes)) or not hasattr(values, "__len__"):
        raise TypeError(f"{what} returned {values!r}, expected a sequence of {expected} numbers")
    out = []
    for i, v in enumerate(values):
        try:
            x = float(v)
        except (TypeError, ValueError):
            raise TypeError(f"{what} returned a non-number at index {i}: {v!r}") from None
        out.append(x if math.isfinite(x) else None)
    if len(out) != expected:
        raise ValueError(f"{what} returned {len(out)} values, expected {expected}")
    return out


class Session:
    """One run of the protocol: `proto` is where its lines go (the real stdout)."""

    def __init__(self, cls, proto):
        self.cls = cls
        self.proto = proto
        self.controller = None
        self.key = "wrench"
        self.expected = 6
        self.label = getattr(cls, "__name__", repr(cls))

    def send(self, message):
        self.proto.write(json.dumps(message, allow_nan=False) + "\n")
        self.proto.flush()

    def start(self, msg):
        c = self.cls()
        output = getattr(c, "output", "wrench")
        if output not in ("wrench", "commands"):
            raise ValueError(f"{self.label}.output must be 'wrench' or 'commands', got {output!r}")
        self.key = output
        self.expected = 6 if output == "wrench" else int(msg.get("thrusters", 0))
        if callable(getattr(c, "reset", None)):
            c.reset()
        if callable(getattr(c, "start", None)):
            info = {
                "scenario": msg.get("scenario", ""),
                "control_period_s": msg.get("control_period_s", 0.0),
                "thrusters": msg.get("thrusters", 0),
            }
            if "vehicle" in msg:
                info["vehicle"] = msg["vehicle"]
            c.start(info)
        self.controller = c
        self.send({"type": "ready", "output": output})

    def step(self, msg):
        if self.controller is None:
            raise ProtocolError("a step before start")
        try:
            t, dt = float(msg["t"]), float(msg["dt"])
            state = np.array(msg["state"], dtype=np.float64)
            r = msg["reference"]
            ref = Reference(r["eta"], r["eta_dot"], r["eta_ddot"])
        except (KeyError, TypeError, ValueError) as e:
            raise ProtocolError(f"a malformed step: {e!r}") from None
        u = self.controller.update(t, dt, state, ref)
        values = finite_or_none(u, f"{self.label}.update at t = {t:.6g} s", self.expected)
        self.send({self.key: values})


def serve(cls, stdin, proto):
    """Answers the harness until stop or the end of stdin; returns the exit status."""
    session = Session(cls, proto)
    for line in stdin:
        if not line.strip():
            continue
        try:
            msg = json.loads(line)
            kind = msg.get("type") if isinstance(msg, dict) else None
        except json.JSONDecodeError as e:
            raise ProtocolError(f"not JSON: {e}") from None
        if kind == "start":
            session.start(msg)
        elif kind == "step":
            session.step(msg)
        elif kind == "stop":
            return 0
        else:
            # Ignoring it would leave the harness waiting for an answer that never comes.
            raise ProtocolError(f"unknown message type {kind!r}")
    return 0


def main(argv):
    checking = bool(argv) and argv[0] == "--check"
    args = argv[1:] if checking else argv
    if len(args) != 2:
        print(USAGE, file=sys.stderr)
        return 2
    path, class_name = args
    if checking:
        return check(path, class_name)
    # The protocol owns stdout: whatever the user's code prints goes to stderr instead.
    proto = sys.stdout
    sys.stdout = sys.stderr
    try:
        return serve(load_class(path, class_name), sys.stdin, proto)
    except ProtocolError as e:
        message = f"rovbench.exec_shim: protocol error: {e}"  # the shim's own traceback would not help
        sys.stderr.write(message + "\n")
    except Exception as e:  # noqa: BLE001  (the user's code may raise anything)
        message = "".join(traceback.format_exception(type(e), e, e.__traceback__))
        sys.stderr.write(message)
    sys.stderr.flush()
    try:
        proto.write(json.dumps({"type": "error", "message": message}) + "\n")
        proto.flush()
    except OSError:
        pass  # the harness has gone; stderr has the message
    return 1


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
