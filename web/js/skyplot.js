// Azimuth/elevation polar plot (north up, azimuth clockwise, zenith at the centre, horizon at the
// rim) as SVG: one <g class="sat"> per satellite with data-verdict / data-used attributes, so the
// browser test can count what is drawn. Filled marker = used in the solution, ring = not used.

const NS = 'http://www.w3.org/2000/svg';
const R = 100;  // plot radius in SVG units (viewBox is -120..120)

function el(name, attrs, parent) {
  const e = document.createElementNS(NS, name);
  for (const [k, v] of Object.entries(attrs || {})) e.setAttribute(k, String(v));
  if (parent) parent.appendChild(e);
  return e;
}

// Azimuth (deg, from north, clockwise) and elevation (deg) to SVG x, y (y down).
export function project(azDeg, elDeg) {
  const r = R * (90 - Math.max(0, Math.min(90, elDeg))) / 90;
  const a = azDeg * Math.PI / 180;
  return [r * Math.sin(a), -r * Math.cos(a)];
}

export class SkyPlot {
  constructor(container) {
    this.svg = el('svg', { viewBox: '-120 -120 240 240', class: 'skyplot', role: 'img', 'aria-label': 'sky plot' }, container);
    const grid = el('g', { class: 'grid' }, this.svg);
    for (const e of [0, 30, 60]) el('circle', { cx: 0, cy: 0, r: R * (90 - e) / 90 }, grid);
    for (let az = 0; az < 360; az += 30) {
      const [x, y] = project(az, 0);
      el('line', { x1: 0, y1: 0, x2: x, y2: y }, grid);
    }
    for (const [t, az] of [['N', 0], ['E', 90], ['S', 180], ['W', 270]]) {
      const [x, y] = project(az, -12);
      el('text', { x, y, class: 'compass', 'text-anchor': 'middle', 'dominant-baseline': 'central' }, grid).textContent = t;
    }
    for (const e of [30, 60]) {
      const [x, y] = project(0, e);
      el('text', { x: x + 2, y: y - 2, class: 'elev' }, grid).textContent = e + '°';
    }
    this.layer = el('g', { class: 'sats' }, this.svg);
  }

  // sats: [{id, azDeg, elDeg, verdict, used, reason, cn0}]; tNs: epoch time shown (data-t-ns).
  update(sats, tNs) {
    this.layer.replaceChildren();
    const counts = { LOS: 0, NLOS: 0, OUT_OF_VIEW: 0, UNKNOWN: 0 };
    for (const s of sats) {
      if (s.azDeg === null || s.elDeg === null) continue;
      counts[s.verdict] += 1;
      const [x, y] = project(s.azDeg, s.elDeg);
      const g = el('g', {
        class: `sat v-${s.verdict} ${s.used ? 'used' : 'unused'}`,
        'data-id': s.id, 'data-verdict': s.verdict, 'data-used': s.used ? '1' : '0',
        transform: `translate(${x.toFixed(2)},${y.toFixed(2)})`,
      }, this.layer);
      el('circle', { r: 6 }, g);
      el('text', { y: -9, 'text-anchor': 'middle' }, g).textContent = s.id;
      const tip = [`${s.id} ${s.verdict}${s.used ? ' used' : ' not used'}`,
        `az ${s.azDeg.toFixed(1)}° el ${s.elDeg.toFixed(1)}°`];
      if (s.cn0 !== null) tip.push(`C/N0 ${s.cn0.toFixed(1)} dB-Hz`);
      if (s.reason) tip.push(s.reason);
      el('title', {}, g).textContent = tip.join('\n');
    }
    this.svg.setAttribute('data-t-ns', tNs === null || tNs === undefined ? '' : String(tNs));
    for (const [v, n] of Object.entries(counts)) this.svg.setAttribute('data-' + v.toLowerCase().replace(/_/g, '-'), String(n));
    return counts;
  }
}
