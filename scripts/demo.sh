#!/usr/bin/env bash
# The main job of `make demo`: the book's open-loop experiments on the built-in benchmark ROV.
# Writes CSV, MAT and PNG results into results/ and prints a short summary of each run.
set -euo pipefail
cd "$(dirname "$0")/.."
ROVBENCH=${1:-build/release/rovbench}
mkdir -p results

run() {
  local name=$1 title=$2
  shift 2
  echo "== ${title}"
  "$ROVBENCH" simulate "$@" --out "results/${name}.csv" --plot "results/${name}.png"
  "$ROVBENCH" simulate "$@" --out "results/${name}.mat" --quiet
  echo
}

run sect2_7_heave "Sect. 2.7 (Figs. 2.24-2.25): T3 = T4 = 2 V, 300 s; expect w -> 0.1109 m/s" \
  --scenario examples/scenarios/book_sect2_7_heave.yaml
run sect3_7_t1t2 "Sect. 3.7 (Figs. 3.30-3.31): T1 = T2 = 5 V, 300 s" \
  --scenario examples/scenarios/book_sect3_7_t1t2.yaml
echo "== Chapter 4: every controller on the book's task (x_d = y_d = 2 m) in a 0.2 m/s current"
"$ROVBENCH" compare --scenario scenarios/current_disturbance.yaml --out results/compare_current.md \
  --format markdown --plot results/compare_current.png
"$ROVBENCH" control --scenario scenarios/current_disturbance.yaml --controller mpc --quiet \
  --out results/control_mpc_current.csv
echo "== Monte Carlo: the tuned PID-P and backstepping over +-30 % uncertainty in added mass and damping"
"$ROVBENCH" montecarlo --samples 100 --controllers pid-p,backstepping --out results/montecarlo
echo
echo "Results in results/: CSV (t, 12 states, commands), MAT (t, eout, bout, u) and PNG plots; the"
echo "controller comparison as results/compare_current.md and .png; the Monte Carlo study in results/montecarlo/."
echo "Python: PYTHONPATH=$(dirname "$ROVBENCH")/python /usr/bin/python3 examples/python/book_figure.py results/"
echo "See a run in 3D in the browser:  $ROVBENCH view results/control_mpc_current.csv"
echo "Fly the ROV yourself:            $ROVBENCH live   (docs/viewer.md)"
