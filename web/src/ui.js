// Small pieces of page chrome shared by both modes: the pose readout, the message banner and the
// full-page error view that replaces a blank page when there is nothing to show.
import { RAD2DEG } from './frames.js';

const num = (v, digits, width) => (Number.isFinite(v) ? v.toFixed(digits) : '–').padStart(width);

export function showPose(t, pose) {
  const [x, y, z, phi, theta, psi] = pose;
  document.getElementById('pose').textContent =
    `t     ${num(t, 3, 9)} s\n` +
    `x     ${num(x, 3, 9)} m    phi   ${num(phi * RAD2DEG, 2, 8)}°\n` +
    `y     ${num(y, 3, 9)} m    theta ${num(theta * RAD2DEG, 2, 8)}°\n` +
    `z     ${num(z, 3, 9)} m    psi   ${num(psi * RAD2DEG, 2, 8)}°`;
}

let bannerTimer = null;
/** A non-blocking notice over the page; it goes after a while or when clicked. */
export function showMessage(text, { error = true, seconds = 8 } = {}) {
  const banner = document.getElementById('message');
  banner.textContent = text;
  banner.classList.toggle('error', error);
  banner.hidden = false;
  banner.onclick = () => (banner.hidden = true);
  clearTimeout(bannerTimer);
  bannerTimer = setTimeout(() => (banner.hidden = true), seconds * 1000);
}

export function showErrorView(message, heading = 'Cannot show this result') {
  document.getElementById('app').hidden = true;
  document.getElementById('bar').hidden = true;
  document.getElementById('error')?.remove();
  const view = document.createElement('section');
  view.id = 'error';
  view.setAttribute('role', 'alert');
  const h = document.createElement('h2');
  h.textContent = heading;
  const text = document.createElement('pre');
  text.textContent = message; // textContent: the message quotes file contents, never markup
  const hint = document.createElement('p');
  hint.textContent = 'Fix the file and reload the page, or start rovbench with another file.';
  view.append(h, text, hint);
  document.body.append(view);
}

/** The #camera button: toggles between orbiting a fixed centre and following the ROV. */
export function bindCameraButton(world) {
  const button = document.getElementById('camera');
  const label = () => (button.textContent = `Camera: ${world.follow ? 'follow' : 'orbit'}`);
  button.addEventListener('click', () => {
    world.toggleFollow();
    label();
  });
  label();
}
