#!/usr/bin/env bash
# docs/leaderboard.md from real runs: every built-in controller type, with its default preset, scored on
# suites/rovbench-v1.yaml, then ranked by `rovbench suite compare`. The scorecards and reports stay in
# OUT (default results/leaderboard); the page goes to MD (default docs/leaderboard.md). The test
# leaderboard_script reruns it into a temporary directory and compares the page with the committed one.
# Usage: scripts/leaderboard.sh [ROVBENCH [OUT [MD]]]
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
rovbench=${1:-$here/build/release/rovbench}
out=${2:-$here/results/leaderboard}
md=${3:-$here/docs/leaderboard.md}
threads=$(nproc)
mkdir -p "$out"
dirs=()
for c in pid-p pd-gravity backstepping backstepping-book mpc mpc-central fuzzy; do
  echo "leaderboard: $c" >&2
  "$rovbench" suite run --controller "$c" --threads "$threads" --quiet --out "$out/$c"
  dirs+=("$out/$c")
done
{
  cat <<'MD'
# Leaderboard: the built-in controllers on rovbench v1

Every built-in controller type with its default gains, scored on `suites/rovbench-v1.yaml`
([suite.md](suite.md) defines the scenarios, metrics and score). Written by
`scripts/leaderboard.sh` from real runs; a scenario's cell is its score (0-100), or `fail` when the
run failed or missed a success criterion (the scorecards in `results/leaderboard/*/scorecard.md`
say which and why). The reference values of v1 are the tuned PID-P's metrics, so PID-P scores
near 50 per metric by construction.

MD
  "$rovbench" suite compare "${dirs[@]}" --format markdown
} > "$md.tmp"
mv "$md.tmp" "$md"
echo "wrote $md" >&2
