// East/North trajectory on a canvas, equal scale on both axes, fitted to the data with a
// "nice" grid step. Series: the estimate (blue) and ground truth when the API provides it (grey).

const MAX_POINTS = 20000;

function niceStep(span) {
  const raw = span / 5;
  const p = Math.pow(10, Math.floor(Math.log10(raw)));
  for (const m of [1, 2, 5, 10]) if (m * p >= raw) return m * p;
  return 10 * p;
}

export class TrajectoryPlot {
  constructor(container) {
    this.canvas = document.createElement('canvas');
    this.canvas.className = 'trajectory';
    container.appendChild(this.canvas);
    this.est = [];
    this.gt = [];
    this.pending = false;
    new ResizeObserver(() => this.schedule()).observe(container);
  }

  clear() { this.est = []; this.gt = []; this.schedule(); }

  add(enu, gtEnu) {
    if (enu && enu[0] !== null && enu[1] !== null) this.est.push([enu[0], enu[1]]);
    if (gtEnu && gtEnu[0] !== null && gtEnu[1] !== null) this.gt.push([gtEnu[0], gtEnu[1]]);
    if (this.est.length > MAX_POINTS) this.est.splice(0, this.est.length - MAX_POINTS);
    if (this.gt.length > MAX_POINTS) this.gt.splice(0, this.gt.length - MAX_POINTS);
    this.schedule();
  }

  // Replaces the ground-truth series (ENU points of the estimate's frame).
  setTruth(enuPoints) {
    this.gt = enuPoints.slice(-MAX_POINTS).map((p) => [p[0], p[1]]);
    this.schedule();
  }

  get count() { return this.est.length; }

  schedule() {
    if (this.pending) return;
    this.pending = true;
    requestAnimationFrame(() => { this.pending = false; this.draw(); });
  }

  draw() {
    const c = this.canvas;
    const dpr = window.devicePixelRatio || 1;
    const w = c.clientWidth, h = c.clientHeight;
    if (w === 0 || h === 0) return;
    c.width = Math.round(w * dpr);
    c.height = Math.round(h * dpr);
    const g = c.getContext('2d');
    g.setTransform(dpr, 0, 0, dpr, 0, 0);
    g.clearRect(0, 0, w, h);
    const all = this.est.concat(this.gt);
    c.dataset.points = String(this.est.length);
    c.dataset.gtPoints = String(this.gt.length);
    g.font = '11px sans-serif';
    g.fillStyle = '#8a94a6';
    if (all.length === 0) {
      g.fillText('waiting for poses…', 12, 20);
      return;
    }
    let minE = Infinity, maxE = -Infinity, minN = Infinity, maxN = -Infinity;
    for (const [e, n] of all) {
      minE = Math.min(minE, e); maxE = Math.max(maxE, e);
      minN = Math.min(minN, n); maxN = Math.max(maxN, n);
    }
    const pad = 30;
    const span = Math.max(maxE - minE, maxN - minN, 1);
    const scale = Math.min((w - 2 * pad) / Math.max(maxE - minE, span * 0.2, 1),
                           (h - 2 * pad) / Math.max(maxN - minN, span * 0.2, 1));
    const cE = (minE + maxE) / 2, cN = (minN + maxN) / 2;
    const X = (e) => w / 2 + (e - cE) * scale;
    const Y = (n) => h / 2 - (n - cN) * scale;
    // Grid.
    const step = niceStep(Math.max(w, h) / scale);
    g.strokeStyle = '#2a3242';
    g.lineWidth = 1;
    const e0 = Math.floor((cE - w / 2 / scale) / step) * step;
    const n0 = Math.floor((cN - h / 2 / scale) / step) * step;
    for (let e = e0; X(e) <= w; e += step) { g.beginPath(); g.moveTo(X(e), 0); g.lineTo(X(e), h); g.stroke(); }
    for (let n = n0; Y(n) >= 0; n += step) { g.beginPath(); g.moveTo(0, Y(n)); g.lineTo(w, Y(n)); g.stroke(); }
    g.fillText(`grid ${step} m · E →, N ↑`, 8, h - 8);
    const line = (pts, color, dash) => {
      if (pts.length === 0) return;
      g.strokeStyle = color; g.lineWidth = 2; g.setLineDash(dash);
      g.beginPath();
      pts.forEach(([e, n], i) => (i ? g.lineTo(X(e), Y(n)) : g.moveTo(X(e), Y(n))));
      g.stroke(); g.setLineDash([]);
    };
    line(this.gt, '#9aa4b5', [5, 4]);
    line(this.est, '#4aa3ff', []);
    const last = this.est[this.est.length - 1];
    if (last) {
      g.fillStyle = '#4aa3ff';
      g.beginPath(); g.arc(X(last[0]), Y(last[1]), 4, 0, 2 * Math.PI); g.fill();
    }
  }
}
