#!/usr/bin/env bash
# The install tree as another project meets it: `cmake --install` into a temporary prefix, then
# examples/cpp configured against it with CMAKE_PREFIX_PATH (find_package(rovbench CONFIG)), built and
# run; the installed command line and the installed Python package run with no build tree in sight.
# Usage: install_test.sh BUILD_DIR SOURCE_DIR PYTHON
set -euo pipefail
build=$1 src=$2 python=$3
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
prefix=$work/prefix

cmake --install "$build" --prefix "$prefix" > "$work/install.log"
for f in bin/rovbench include/rovbench/rovbench.h include/rovbench/version.h include/rovbench/sim/plant.h \
         lib/cmake/rovbench/rovbenchConfig.cmake lib/cmake/rovbench/rovbenchTargets.cmake \
         lib/librovbench_model.a share/rovbench/fuzzy/surge.fll share/rovbench/web/index.html \
         share/rovbench/suites/rovbench-v1.yaml include/rovbench/bridge/plugin.h; do
  [ -e "$prefix/$f" ] || { echo "missing from the install tree: $f"; exit 1; }
done

# The example project, configured only against the prefix (the build tree is not on any path).
cmake -S "$src/examples/cpp" -B "$work/example" -G Ninja -DCMAKE_BUILD_TYPE=Release \
  -DCMAKE_PREFIX_PATH="$prefix" > "$work/configure.log"
cmake --build "$work/example" > "$work/build.log"
out=$("$work/example/book_runs")
echo "$out"
# The book's Sect. 2.7 run sinks at w = 0.1109 m/s; the PID-P settles on x = y = 2 m.
grep -q "open loop: t = 300.0 s, .* w = 0.1109 m/s" <<< "$out"
grep -Eq "pid-p: x = 2.0000 m, y = 2.0000 m" <<< "$out"
"$work/example/model_only" | grep -q "heave thrust"

# The installed command line, run from elsewhere, finds its page and its fuzzy rule bases.
cd "$work"
"$prefix/bin/rovbench" --version | grep -q "rovbench [0-9]"
"$prefix/bin/rovbench" control --controller fuzzy --duration 2 --quiet --out "$work/fuzzy.csv"
[ -s "$work/fuzzy.csv" ]

# The installed Python package: typed (py.typed, .pyi) and importable from its site directory alone.
site=$(find "$prefix" -type d -name site-packages | head -n 1)
[ -n "$site" ] || { echo "no site-packages directory in the install tree"; exit 1; }
# lib/pythonX.Y/site-packages, where the interpreter of that version and the CLI's --python look.
[[ "$site" =~ /lib/python3\.[0-9]+/site-packages$ ]] || { echo "site directory misnamed: $site"; exit 1; }
[ -e "$site/rovbench/py.typed" ] && [ -e "$site/rovbench/_rovbench.pyi" ]
env -u ROVBENCH_FUZZY_DIR PYTHONPATH="$site" "$python" -c "
import rovbench, os
assert rovbench.__file__.startswith('$site'), rovbench.__file__
r = rovbench.run_closed_loop(controller='fuzzy', duration_s=2.0)
assert r['t'][-1] > 1.9
print('python: rovbench from', os.path.dirname(rovbench.__file__))
"
# A C++ plugin built out of tree against the prefix, loaded by the installed command line and scored
# on part of the installed suite, which the installed program finds beside itself.
cmake -S "$src/examples/plugin" -B "$work/plugin" -G Ninja -DCMAKE_BUILD_TYPE=Release \
  -DCMAKE_PREFIX_PATH="$prefix" > "$work/plugin-configure.log"
cmake --build "$work/plugin" > "$work/plugin-build.log"
plugin=$work/plugin/libexample_controllers.so
"$prefix/bin/rovbench" suite list | grep -q "$prefix/share/rovbench/suites/rovbench-v1.yaml"
"$prefix/bin/rovbench" suite run --plugin "$plugin" --controller example-sliding-mode \
  --scenarios book_task,depth_step --threads 2 --quiet --out "$work/suite-plugin"
"$python" - "$work/suite-plugin/scorecard.json" "$plugin" <<'PY'
import json, sys
card = json.load(open(sys.argv[1]))
assert card["controller"]["kind"] == "plugin", card["controller"]
assert card["controller"]["origin"] == sys.argv[2], card["controller"]
assert [s["name"] for s in card["scenarios"]] == ["book_task", "depth_step"], card["scenarios"]
assert all(s["success"] for s in card["scenarios"]), card["scenarios"]
assert 0 < card["score"] <= 100, card["score"]
print("plugin: example-sliding-mode scored", round(card["score"], 1))
PY
[ -s "$work/suite-plugin/report.html" ]
# The plugin's type is a name like any other for compare, presets included.
"$prefix/bin/rovbench" compare --plugin "$plugin" --controllers pid-p,example-sliding-mode --duration 20 \
  --format csv --quiet --out "$work/compare.csv"
grep -q "example-sliding-mode" "$work/compare.csv"
# The installed command line runs a Python controller class through the installed package.
"$prefix/bin/rovbench" control --python "$src/examples/python/pid_controller.py:EarthPid" --duration 5 \
  --quiet --out "$work/python.csv"
[ -s "$work/python.csv" ]

echo "install tree: ok"
