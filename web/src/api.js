// Talking to the rovbench server: the JSON routes and the checks on what they return.
//
// Every failure becomes an ApiError whose message is meant for the user as it stands: the server
// already names the file and line of a malformed result, so its text is passed on untouched.

export class ApiError extends Error {
  constructor(message, { status = 0, path = '' } = {}) {
    super(message);
    this.name = 'ApiError';
    this.status = status;
    this.path = path;
  }
}

export async function getJson(path) {
  let response;
  try {
    response = await fetch(path, { headers: { Accept: 'application/json' }, cache: 'no-store' });
  } catch (err) {
    throw new ApiError(`Cannot reach the rovbench server (GET ${path}): ${err.message}`, { path });
  }
  const text = await response.text();
  let body = null;
  try {
    body = text ? JSON.parse(text) : null;
  } catch {
    // Fall through: a non-JSON error body is still worth showing below.
  }
  if (!response.ok) {
    const detail = body && typeof body.error === 'string' ? body.error : text.trim() || response.statusText;
    throw new ApiError(detail, { status: response.status, path });
  }
  if (body === null) throw new ApiError(`GET ${path}: the server sent no JSON`, { status: response.status, path });
  return body;
}

const isNumberArray = (a, n) => Array.isArray(a) && a.length === n;

// A result that got past the server's parser but not into the shape the page draws would
// otherwise fail deep inside three.js or uPlot; name what is wrong instead.
export function checkResult(result) {
  const fail = (why) => {
    throw new ApiError(`The server's result is not usable: ${why}`);
  };
  if (!result || !Array.isArray(result.t)) fail('no time vector "t"');
  const n = result.t.length;
  if (n < 1) fail('the result has no samples');
  for (const key of ['eta', 'nu']) {
    if (!Array.isArray(result[key]) || result[key].length !== 6) fail(`"${key}" must hold 6 series`);
    result[key].forEach((s, i) => isNumberArray(s, n) || fail(`"${key}[${i}]" does not have ${n} samples`));
  }
  for (const key of ['u', 'thrust']) {
    if (result[key] == null) result[key] = [];
    if (!Array.isArray(result[key])) fail(`"${key}" must be a list of series`);
    result[key].forEach((s, i) => isNumberArray(s, n) || fail(`"${key}[${i}]" does not have ${n} samples`));
  }
  if (result.reference != null) {
    if (!Array.isArray(result.reference) || result.reference.length !== 6) fail('"reference" must hold 6 series or be null');
    result.reference.forEach((s, i) => isNumberArray(s, n) || fail(`"reference[${i}]" does not have ${n} samples`));
  }
  if (result.tether != null) {
    // Per sample the same K >= 1 nodes, each [x, y, z] (NED, m): the line's buffer is sized once.
    const t = result.tether;
    if (!Array.isArray(t) || t.length !== n) fail(`"tether" must hold ${n} samples or be absent`);
    const k = Array.isArray(t[0]) ? t[0].length : 0;
    if (k < 1) fail('"tether[0]" has no nodes');
    t.forEach((nodes, i) => {
      if (!Array.isArray(nodes) || nodes.length !== k) fail(`"tether[${i}]" does not have ${k} nodes`);
      nodes.forEach((p, j) => isNumberArray(p, 3) || fail(`"tether[${i}][${j}]" is not a point [x, y, z]`));
    });
  } else {
    result.tether = null;
  }
  if (!Array.isArray(result.targets)) result.targets = [];
  for (let i = 1; i < n; i++) if (!(result.t[i] >= result.t[i - 1])) fail(`time goes backwards at sample ${i}`);
  return result;
}
