// HTTP access to skygvins-server: session login, JSON requests, images and the Server-Sent
// Events stream.
//
// Token choice: a browser EventSource cannot send an Authorization header, nor can an <img>.
// Rather than putting the token in a URL (it would land in logs and the browser history), the
// dashboard uses the server's browser session: the operator's token is sent once in the body of
// POST /v1/session, the server answers with an HttpOnly, SameSite=Strict session cookie, and the
// token itself is not kept by the page (page scripts cannot read the cookie either). Every later
// request, the event stream included, is authenticated by that cookie. The stream is read with
// fetch() (a ReadableStream parsed as text/event-stream below) instead of EventSource so the page
// sees HTTP status codes (401: log in again; 429: too many streams, back off). Sky images are
// fetched and shown as data: URLs, which the server's Content-Security-Policy (img-src 'self'
// data:) allows. A token may also come in the URL fragment (#token=..., never sent to a server,
// removed from the address bar at once), for links and the browser test.

export class ApiError extends Error {
  constructor(status, code, message) {
    super(message);
    this.status = status;
    this.code = code;
  }
}

// The token from the URL fragment, removed from the address bar; '' when there is none.
export function takeTokenFromFragment() {
  const m = /(?:^#|[#&])token=([^&]*)/.exec(window.location.hash);
  if (!m) return '';
  const rest = window.location.hash.replace(/[#&]?token=[^&]*/, '').replace(/^&/, '');
  const hash = rest && rest !== '#' ? (rest.startsWith('#') ? rest : '#' + rest) : '#/';
  history.replaceState(null, '', window.location.pathname + window.location.search + hash);
  return decodeURIComponent(m[1]);
}

async function errorFrom(resp) {
  let code = String(resp.status);
  let message = resp.statusText || 'HTTP ' + resp.status;
  try {
    const body = await resp.json();
    const e = body && (body.error || body);
    if (e && typeof e === 'object') {
      if (e.code !== undefined) code = String(e.code);
      if (e.message) message = e.message;
    }
  } catch (_) { /* not JSON: keep the status text */ }
  return new ApiError(resp.status, code, message);
}

const opts = (accept, signal) => ({ headers: { Accept: accept }, credentials: 'same-origin', cache: 'no-store', signal });

// Exchanges the token for the session cookie (POST /v1/session). Throws ApiError (401) on a bad token.
export async function login(token) {
  const resp = await fetch('/v1/session', {
    method: 'POST', credentials: 'same-origin', cache: 'no-store',
    headers: { 'Content-Type': 'application/json', Accept: 'application/json' },
    body: JSON.stringify({ token }),
  });
  if (!resp.ok) throw await errorFrom(resp);
  return resp.json();
}

export async function logout() {
  await fetch('/v1/session', { method: 'DELETE', credentials: 'same-origin', cache: 'no-store' }).catch(() => {});
}

export async function getJson(path, signal) {
  const resp = await fetch(path, opts('application/json', signal));
  if (!resp.ok) throw await errorFrom(resp);
  return resp.json();
}

// The image as a data: URL, or null when the server has none yet (404).
export async function getImageDataUrl(path, signal) {
  const resp = await fetch(path, opts('image/png', signal));
  if (resp.status === 404) return null;
  if (!resp.ok) throw await errorFrom(resp);
  const blob = await resp.blob();
  return new Promise((resolve, reject) => {
    const r = new FileReader();
    r.onload = () => resolve(r.result);
    r.onerror = () => reject(r.error);
    r.readAsDataURL(blob);
  });
}

// Parses text/event-stream chunks (WHATWG HTML "server-sent events" interpretation rules).
export class SseParser {
  constructor(onEvent) {
    this.onEvent = onEvent;
    this.buf = '';
    this.reset();
  }
  reset() { this.type = ''; this.data = []; this.id = null; }
  push(text) {
    this.buf += text;
    let idx;
    while ((idx = this.buf.search(/\r\n|\r|\n/)) >= 0) {
      const line = this.buf.slice(0, idx);
      const nl = this.buf[idx] === '\r' && this.buf[idx + 1] === '\n' ? 2 : 1;
      if (this.buf[idx] === '\r' && idx + 1 === this.buf.length) break;  // wait for a possible \n
      this.buf = this.buf.slice(idx + nl);
      this.line(line);
    }
  }
  line(line) {
    if (line === '') {
      if (this.data.length) this.onEvent({ type: this.type || 'message', data: this.data.join('\n'), id: this.id });
      this.reset();
      return;
    }
    if (line.startsWith(':')) return;  // comment / keep-alive
    const c = line.indexOf(':');
    const field = c < 0 ? line : line.slice(0, c);
    let value = c < 0 ? '' : line.slice(c + 1);
    if (value.startsWith(' ')) value = value.slice(1);
    if (field === 'event') this.type = value;
    else if (field === 'data') this.data.push(value);
    else if (field === 'id') this.id = value;
  }
}

// Keeps one authenticated event stream open, reconnecting with capped, jittered backoff.
// handlers: {onEvent({type, data}), onState('connecting'|'open'|'closed'|'unauthorized', detail)}
export class EventStream {
  constructor(path, handlers) {
    this.path = path;
    this.h = handlers;
    this.stopped = false;
    this.backoffMs = 500;
    this.controller = null;
  }
  start() { this.loop(); return this; }
  stop() {
    this.stopped = true;
    if (this.controller) this.controller.abort();
  }
  async loop() {
    while (!this.stopped) {
      this.controller = new AbortController();
      this.h.onState('connecting');
      try {
        const resp = await fetch(this.path, opts('text/event-stream', this.controller.signal));
        if (resp.status === 401) {
          this.h.onState('unauthorized', await errorFrom(resp));
          return;
        }
        if (resp.status === 429) {  // too many open streams: wait as told, at least 5 s
          const retry = Number(resp.headers.get('Retry-After')) || 5;
          this.backoffMs = Math.max(this.backoffMs, retry * 2000);  // the wait below is 0.5..1.5x
        }
        if (!resp.ok || !resp.body) throw await errorFrom(resp);
        this.h.onState('open');
        this.backoffMs = 500;
        const parser = new SseParser((ev) => this.h.onEvent(ev));
        const reader = resp.body.pipeThrough(new TextDecoderStream()).getReader();
        for (;;) {
          const { value, done } = await reader.read();
          if (done) break;
          parser.push(value);
        }
        this.h.onState('closed', 'stream ended');
      } catch (e) {
        if (this.stopped) return;
        this.h.onState('closed', e && e.message ? e.message : String(e));
      }
      if (this.stopped) return;
      const wait = this.backoffMs * (0.5 + Math.random());
      this.backoffMs = Math.min(this.backoffMs * 2, 10000);
      await new Promise((r) => setTimeout(r, wait));
    }
  }
}
