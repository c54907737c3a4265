#!/usr/bin/env bash
# Writes the seed inputs of the fuzz targets that read files the project makes rather than ships
# (results, records, MAT files, scorecards, patches) into tests/fuzz/corpus/TARGET/seed_*, with the
# given rovbench command line. Run once when a format changes:  tests/fuzz/make_seeds.sh build/release/rovbench
# The inputs are short runs, so that each seed is a few kilobytes.
set -euo pipefail
rovbench=$(realpath "${1:?usage: make_seeds.sh ROVBENCH}")
cd "$(dirname "$0")"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
seed() { mkdir -p "corpus/$1"; cp "$2" "corpus/$1/seed_$3"; }

"$rovbench" simulate --voltages 2,2,1,1,0,0 --duration 1 --sample-time 0.1 --out "$tmp/run.csv" --quiet
"$rovbench" simulate --voltages 2,2,1,1,0,0 --duration 1 --sample-time 0.1 --out "$tmp/run.mat" --quiet
seed result_csv "$tmp/run.csv" simulate.csv
seed result_mat "$tmp/run.mat" simulate.mat
"$rovbench" control --controller pid-p --duration 0.1 --out "$tmp/control.csv" --quiet
seed result_csv "$tmp/control.csv" control.csv
"$rovbench" vehicle show --out "$tmp/vehicle.mat"
seed vehicle_mat "$tmp/vehicle.mat" benchmark.mat
"$rovbench" experiment heave --duration 0.2 --out "$tmp/heave.csv" --quiet
seed identification_csv "$tmp/heave.csv" heave.csv
"$rovbench" experiment free-decay --dof r --duration 0.2 --out "$tmp/decay.csv" --quiet
seed identification_csv "$tmp/decay.csv" decay_r.csv
printf '# surge drag, Fig. 3.9\nspeed_m_s,force_N\n0.2,4.8562\n0.4,18.1364\n0.6,39.81\n' > "$tmp/u.csv"
printf 'speed_rad_s,moment_N_m\n0.1,0.2\n-0.3,-1.5\n' > "$tmp/r.csv"
seed drag_table "$tmp/u.csv" surge.csv
seed drag_table "$tmp/r.csv" yaw.csv
"$rovbench" identify drag --quiet --dof u --data "$tmp/u.csv" --out "$tmp/patch.yaml"
seed vehicle_yaml "$tmp/patch.yaml" patch.yaml
"$rovbench" suite run --controller pid-p --scenarios depth_step \
  --no-baseline --out "$tmp/suite" > /dev/null
seed scorecard "$tmp/suite/scorecard.json" scorecard.json
printf '{"type":"ready","protocol":1}\n{"wrench":[1,2,3,0,0,0.5]}\n{"type":"error","message":"x"}\n' > "$tmp/exec"
seed exec_reply "$tmp/exec" wrench.txt
printf '{"type":"ready","output":"commands"}\n{"commands":[0,0,1,1,0,0]}\n\n{"wrench":[0,0,0,0,0,0]}\n' > "$tmp/exec2"
seed exec_reply "$tmp/exec2" commands.txt
for m in '{"type":"axes","axes":[0.5,0,0,0,0,-0.2]}' '{"type":"thrusters","volts":[1,1,0,0,0,0]}' \
         '{"type":"setpoint","eta":[1,2,0,0,0,0.5]}' '{"type":"reset"}'; do
  printf '%s\n' "$m" >> "$tmp/live"
done
seed live_message "$tmp/live" messages.txt
seed server_ws "$tmp/live" messages.txt
printf 'GET / HTTP/1.1\r\nHost: 127.0.0.1:@PORT@\r\n\r\nHEAD /assets/app.js HTTP/1.1\r\nHost: localhost:@PORT@\r\n\r\nGET /api/fail HTTP/1.1\r\nHost: 127.0.0.1:@PORT@\r\nConnection: close\r\n\r\n' > "$tmp/http"
seed server_http "$tmp/http" pipelined.txt
printf 'GET /ws HTTP/1.1\r\nHost: 127.0.0.1:@PORT@\r\nOrigin: http://127.0.0.1:@PORT@\r\nUpgrade: websocket\r\nConnection: Upgrade\r\nSec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\nSec-WebSocket-Version: 13\r\n\r\n\x81\x92\x00\x00\x00\x00{"type":"reset"}' > "$tmp/ws"
seed server_http "$tmp/ws" upgrade.txt
echo "seeds written under $(pwd)/corpus"
