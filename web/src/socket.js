// The live WebSocket: connects to /ws on the page's own host, reconnects every second when the
// connection drops, and streams the pilot's axes. The server zeroes the axes when none arrive for
// 0.5 s (a dead-man), so they are repeated every 100 ms and not only sent on change.

const RECONNECT_MS = 1000;
const AXES_PERIOD_MS = 100;

export function createLiveLink({ onHello, onState, onServerError, onStatus }) {
  let socket = null;
  let axes = [0, 0, 0, 0, 0, 0];
  let repeat = null;

  const send = (message) => {
    if (socket && socket.readyState === WebSocket.OPEN) socket.send(JSON.stringify(message));
  };
  const sendAxes = () => send({ type: 'axes', axes });

  const connect = () => {
    const scheme = location.protocol === 'https:' ? 'wss' : 'ws';
    const ws = new WebSocket(`${scheme}://${location.host}/ws`);
    socket = ws;
    ws.addEventListener('open', () => {
      onStatus(true);
      sendAxes();
      repeat = setInterval(sendAxes, AXES_PERIOD_MS);
    });
    ws.addEventListener('message', (event) => {
      let msg;
      try {
        msg = JSON.parse(event.data);
      } catch {
        onServerError(`The server sent a message that is not JSON: ${String(event.data).slice(0, 80)}`);
        return;
      }
      if (msg.type === 'state') onState(msg);
      else if (msg.type === 'hello') onHello(msg);
      else if (msg.type === 'error') onServerError(String(msg.message ?? 'unknown error'));
    });
    // 'error' is always followed by 'close', which does the bookkeeping.
    ws.addEventListener('close', () => {
      clearInterval(repeat);
      repeat = null;
      if (socket !== ws) return;
      socket = null;
      onStatus(false);
      setTimeout(connect, RECONNECT_MS);
    });
  };
  connect();

  return {
    setAxes(next) {
      axes = next.slice();
      sendAxes();
    },
    reset: () => send({ type: 'reset' }),
  };
}
