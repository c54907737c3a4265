#!/usr/bin/env node
// A PD controller speaking rovbench's exec protocol, version 1 (docs/exec-protocol.md), for
// Node.js 18 or later with its standard library only (readline). The same law and gains as
// pd_controller.py:
//
//   tau = KP * e_body - KD * nu  [N, N m],  e = eta_d - eta (angles wrapped), e_body = R^T e_pos
//
// Run it with: build/release/rovbench control --exec "node examples/exec/pd_controller.js"
'use strict';

const readline = require('readline');

const KP = [40, 40, 40, 20, 20, 20];     // [N/m, N m/rad]
const KD = [120, 120, 120, 20, 20, 20];  // [N s/m, N m s/rad]

function wrap(a) {
  // Only angles outside [-pi, pi] are folded, as in pd_controller.py (JS has no IEEE remainder).
  if (a > Math.PI || a < -Math.PI) return a - 2 * Math.PI * Math.round(a / (2 * Math.PI));
  return a;
}

function wrench(state, etaD) {
  const eta = state.slice(0, 6);
  const nu = state.slice(6, 12);
  const e = eta.map((v, i) => etaD[i] - v);
  for (let i = 3; i < 6; i++) e[i] = wrap(e[i]);
  const cf = Math.cos(eta[3]), sf = Math.sin(eta[3]);
  const ct = Math.cos(eta[4]), st = Math.sin(eta[4]);
  const cp = Math.cos(eta[5]), sp = Math.sin(eta[5]);
  const r = [
    [cp * ct, -sp * cf + cp * st * sf, sp * sf + cp * cf * st],
    [sp * ct, cp * cf + sf * st * sp, -cp * sf + st * sp * cf],
    [-st, ct * sf, ct * cf],
  ];
  const eb = [0, 1, 2].map((j) => r[0][j] * e[0] + r[1][j] * e[1] + r[2][j] * e[2]).concat(e.slice(3, 6));
  return eb.map((v, i) => KP[i] * v - KD[i] * nu[i]);
}

function send(obj) {
  // One line per message; process.stdout writes to a pipe asynchronously but in order.
  process.stdout.write(JSON.stringify(obj) + '\n');
}

const rl = readline.createInterface({input: process.stdin, terminal: false});
rl.on('line', (line) => {
  const msg = JSON.parse(line);
  if (msg.type === 'start') {
    if (msg.protocol !== 1) {
      send({type: 'error', message: `speaks protocol 1, not ${msg.protocol}`});
      process.exit(1);
    }
    process.stderr.write(`pd_controller.js: ${msg.vehicle.name}, Ts = ${msg.control_period_s} s\n`);
    send({type: 'ready', output: 'wrench'});
  } else if (msg.type === 'step') {
    try {
      send({wrench: wrench(msg.state, msg.reference.eta)});
    } catch (e) {
      send({type: 'error', message: String(e)});
      process.exit(1);
    }
  } else if (msg.type === 'stop') {
    rl.close();
  }
  // Other types (a later protocol's) are ignored.
});
