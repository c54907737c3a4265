"""First use of the module from several threads at once, in a fresh interpreter.

With pybind11 2.10 the first numpy conversion of two threads at the same time deadlocked (the
module now fills pybind11's numpy table at import). Before that fix this script hung in 4 of 4
tries; it must finish, every time, within the timeout."""

import os
import subprocess
import sys

SCRIPT = """
import threading
import rovbench as rb                     # numpy not imported yet: the first conversion imports it
barrier = threading.Barrier(4)
out = []
def work(k):
    barrier.wait()                        # all four convert their first arrays at the same moment
    out.append(rb.simulate(voltages=[0.5 * k] * 6, duration_s=1.0)["states"].shape)
threads = [threading.Thread(target=work, args=(k,)) for k in range(4)]
for t in threads: t.start()
for t in threads: t.join()
print(sorted(out))
"""


def test_concurrent_first_use_does_not_deadlock():
    for _ in range(3):
        # A deadlock shows as the timeout (TimeoutExpired fails the test); a run takes ~0.5 s.
        r = subprocess.run([sys.executable, "-c", SCRIPT], capture_output=True, text=True, timeout=60,
                           env=dict(os.environ))
        assert r.returncode == 0, r.stderr
        assert r.stdout.strip() == "[(11, 12), (11, 12), (11, 12), (11, 12)]"
