"""Fails when a library layer includes a header of a layer above it (docs/architecture.md), or when
the umbrella header rovbench/rovbench.h misses a public header.

Usage: check_layers.py SOURCE_DIR. Reads include/rovbench/<layer>/ and src/<layer>/; a layer may
include only itself and the layers below it.
"""
import glob
import os
import re
import sys

ORDER = [["common"], ["model"], ["analysis"], ["control"], ["navigation"], ["sim"], ["identification", "study", "bridge"], ["suite", "learn"], ["io"],
         ["report", "web", "app"]]
RANK = {layer: i for i, group in enumerate(ORDER) for layer in group}

root = sys.argv[1]
bad = []
for layer in RANK:
    for base in ("include/rovbench", "src"):
        for path in glob.glob(os.path.join(root, base, layer, "**", "*.*"), recursive=True):
            with open(path, encoding="utf-8") as f:
                for n, line in enumerate(f, 1):
                    m = re.match(r'\s*#include "rovbench/([a-z_]+)/', line)
                    if m and m.group(1) in RANK and m.group(1) != layer and RANK[m.group(1)] >= RANK[layer]:
                        bad.append(f"{os.path.relpath(path, root)}:{n}: {layer} includes {m.group(1)}")
missing = [layer for layer in RANK if not os.path.isdir(os.path.join(root, "src", layer))]
with open(os.path.join(root, "include", "rovbench", "rovbench.h"), encoding="utf-8") as f:
    umbrella = set(re.findall(r'#include "(rovbench/[a-z_]+/[a-z_]+\.h)"', f.read()))
for path in sorted(glob.glob(os.path.join(root, "include", "rovbench", "*", "*.h"))):
    header = os.path.relpath(path, os.path.join(root, "include"))
    if header not in umbrella:
        bad.append(f"include/rovbench/rovbench.h: does not include {header}")
for line in bad:
    print(line)
if missing:
    print("layers without a src/ folder:", ", ".join(missing))
print(f"{len(RANK)} layers, {len(umbrella)} headers in the umbrella, {len(bad)} problems")
sys.exit(1 if bad or missing else 0)
