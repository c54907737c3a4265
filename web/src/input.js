// The pilot's six axes [surge, sway, heave, roll, pitch, yaw], each in [-1, 1], from the keyboard
// and a gamepad added together. Keys are matched by physical position (KeyboardEvent.code), so
// WASD sits under the left hand on any layout.

const KEYS = {
  KeyW: [0, 1], ArrowUp: [0, 1],
  KeyS: [0, -1], ArrowDown: [0, -1],
  KeyD: [1, 1], ArrowRight: [1, 1], // sway to starboard
  KeyA: [1, -1], ArrowLeft: [1, -1],
  KeyF: [2, 1], // heave down (z is down)
  KeyR: [2, -1],
  KeyE: [5, 1], // yaw to starboard
  KeyQ: [5, -1],
};
const DEAD_ZONE = 0.1;

const clip = (v) => Math.max(-1, Math.min(1, v));

/** A stick value with the dead zone cut out and the rest stretched back to [-1, 1]. */
function stick(v) {
  if (!Number.isFinite(v) || Math.abs(v) < DEAD_ZONE) return 0;
  return (Math.sign(v) * (Math.abs(v) - DEAD_ZONE)) / (1 - DEAD_ZONE);
}

function gamepadAxes() {
  const out = [0, 0, 0, 0, 0, 0];
  const pads = navigator.getGamepads ? navigator.getGamepads() : [];
  const pad = [...pads].find((p) => p && p.connected && p.axes.length >= 4);
  if (!pad) return out;
  out[0] = -stick(pad.axes[1]); // stick forward reads negative
  out[1] = stick(pad.axes[0]);
  out[2] = stick(pad.axes[3]); // right stick down = dive
  out[5] = stick(pad.axes[2]);
  return out;
}

const isEditable = (el) => el && (el.isContentEditable || ['INPUT', 'SELECT', 'TEXTAREA'].includes(el.tagName));

export function createPilotInput(onChange) {
  const held = new Set();
  let shift = false;
  let axes = [0, 0, 0, 0, 0, 0];

  const update = () => {
    const keys = [0, 0, 0, 0, 0, 0];
    for (const code of held) {
      const [axis, sign] = KEYS[code];
      keys[axis] += sign;
    }
    const scale = shift ? 0.5 : 1;
    const pad = gamepadAxes();
    const next = keys.map((k, i) => clip(clip(k) * scale + pad[i]));
    if (next.some((v, i) => v !== axes[i])) {
      axes = next;
      onChange(axes);
    }
  };

  const onKey = (down) => (e) => {
    // Presses that are shortcuts (Ctrl+R) or typing are not piloting; a release always counts,
    // or a key let go while Ctrl is down would stay held.
    if (down && (e.ctrlKey || e.metaKey || e.altKey || isEditable(e.target))) return;
    shift = e.shiftKey;
    if (e.code in KEYS) {
      e.preventDefault(); // arrows would scroll the page
      if (e.repeat) return;
      if (down) held.add(e.code);
      else held.delete(e.code);
    }
    update();
  };
  window.addEventListener('keydown', onKey(true));
  window.addEventListener('keyup', onKey(false));

  // A key released while the window had no focus never sends keyup: forget everything.
  const clear = () => {
    held.clear();
    shift = false;
    update();
  };
  window.addEventListener('blur', clear);
  document.addEventListener('visibilitychange', () => document.hidden && clear());

  return {
    get axes() {
      return axes;
    },
    /** Polls the gamepad; call once per animation frame (the Gamepad API has no events for sticks). */
    poll: update,
  };
}
