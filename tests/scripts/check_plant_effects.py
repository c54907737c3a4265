"""CTest plant_effects_script: scripts/plant_effects.py runs end to end on a short task and writes
its five figures and a table whose every figure is a finite number, one row per run.

Usage: check_plant_effects.py SOURCE_DIR ROVBENCH_CLI
"""
import math
import os
import subprocess
import sys
import tempfile

src, cli = sys.argv[1], sys.argv[2]
with tempfile.TemporaryDirectory() as out:
    subprocess.run(["/usr/bin/python3", os.path.join(src, "scripts", "plant_effects.py"), cli, out,
                    "--duration", "40"], check=True)
    for name in ["thrusters", "fault", "current", "tether", "navigation"]:
        with open(os.path.join(out, f"plant_{name}.png"), "rb") as f:
            assert f.read(8) == b"\x89PNG\r\n\x1a\n", f"plant_{name}.png is not a PNG"
    with open(os.path.join(out, "plant_effects.md"), encoding="utf-8") as f:
        rows = [ln for ln in f.read().splitlines() if ln.startswith("| ") and not ln.startswith("| effect")]
    assert len(rows) == 11, f"expected 11 runs in the table, got {len(rows)}"
    runs = {}
    for row in rows:
        cells = [c.strip() for c in row.strip("|").split("|")]
        values = [float(c) for c in cells[2:] if c]
        assert values and all(math.isfinite(v) for v in values), row
        runs[cells[1]] = values
    # The fault acts at 20 s: the runs with thruster 5 lost differ from the run without.
    assert runs["T5 lost, fault-aware"] != runs["no fault"], "the fault changed nothing"
print("plant_effects.py: figures and table written")
