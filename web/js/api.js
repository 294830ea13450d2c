// HTTP access to skygvins-server: bearer token, JSON requests, authenticated images and the
// Server-Sent Events stream.
//
// Token choice: a browser EventSource cannot send an Authorization header, and an <img src>
// cannot either. Instead of putting the token in a URL (it would land in server logs, proxy logs
// and the browser history) or in a cookie (it would need CSRF protection), the dashboard sends
// every request, the stream included, with fetch() and `Authorization: Bearer <token>`: the event
// stream is read from the fetch body (ReadableStream) and parsed as text/event-stream here, and
// images are fetched as blobs and shown through object URLs. The token comes from the login form
// or from the URL fragment `#token=...` (a fragment is never sent to a server); it is kept in
// sessionStorage (this tab only, gone when the tab closes) and removed from the address bar.

const TOKEN_KEY = 'skygvins.token';

export class ApiError extends Error {
  constructor(status, code, message) {
    super(message);
    this.status = status;
    this.code = code;
  }
}

export function takeTokenFromFragment() {
  const m = /(?:^#|[#&])token=([^&]*)/.exec(window.location.hash);
  if (!m) return;
  sessionStorage.setItem(TOKEN_KEY, decodeURIComponent(m[1]));
  const rest = window.location.hash.replace(/[#&]?token=[^&]*/, '').replace(/^&/, '');
  const hash = rest && rest !== '#' ? (rest.startsWith('#') ? rest : '#' + rest) : '#/';
  history.replaceState(null, '', window.location.pathname + window.location.search + hash);
}

export function getToken() { return sessionStorage.getItem(TOKEN_KEY) || ''; }
export function setToken(t) { sessionStorage.setItem(TOKEN_KEY, t); }
export function clearToken() { sessionStorage.removeItem(TOKEN_KEY); }

function headers(extra) {
  const h = Object.assign({}, extra);
  const t = getToken();
  if (t) h.Authorization = 'Bearer ' + t;
  return h;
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

export async function getJson(path, signal) {
  const resp = await fetch(path, { headers: headers({ Accept: 'application/json' }), signal, cache: 'no-store' });
  if (!resp.ok) throw await errorFrom(resp);
  return resp.json();
}

// Returns an object URL for an authenticated image, or null when the server has none (404).
export async function getImageUrl(path, signal) {
  const resp = await fetch(path, { headers: headers({ Accept: 'image/png' }), signal, cache: 'no-store' });
  if (resp.status === 404) return null;
  if (!resp.ok) throw await errorFrom(resp);
  return URL.createObjectURL(await resp.blob());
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
        const resp = await fetch(this.path, {
          headers: headers({ Accept: 'text/event-stream' }),
          signal: this.controller.signal,
          cache: 'no-store',
        });
        if (resp.status === 401) {
          this.h.onState('unauthorized', await errorFrom(resp));
          return;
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
