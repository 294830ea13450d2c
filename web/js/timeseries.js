// Rolling time series over the vendored uPlot (web/vendor/uplot, MIT). x is seconds since the
// first sample the view saw (dataset time, not wall time).
const MAX_SAMPLES = 3000;

export class TimeSeries {
  constructor(container, series) {
    this.container = container;
    this.x = [];
    this.ys = series.map(() => []);
    this.pending = false;
    const opts = {
      width: Math.max(container.clientWidth, 200),
      height: 160,
      scales: { x: { time: false } },
      legend: { show: true },
      cursor: { drag: { x: false, y: false } },
      axes: [
        { stroke: '#8a94a6', grid: { stroke: '#2a3242' }, label: 't [s]', labelSize: 16, size: 30 },
        { stroke: '#8a94a6', grid: { stroke: '#2a3242' }, size: 40 },
      ],
      series: [{ label: 't [s]', value: (u, v) => (v === null ? '—' : v.toFixed(1)) }]
        .concat(series.map((s) => ({ label: s.label, stroke: s.stroke, width: 2, points: { show: false } }))),
    };
    this.plot = new window.uPlot(opts, [this.x].concat(this.ys), container);
    new ResizeObserver(() => {
      const w = container.clientWidth;
      if (w > 0 && w !== this.plot.width) this.plot.setSize({ width: w, height: 160 });
    }).observe(container);
  }

  get length() { return this.x.length; }

  push(t, values) {
    if (this.x.length && t < this.x[this.x.length - 1]) {  // replay looped or restarted: start over
      this.x.length = 0;
      this.ys.forEach((y) => { y.length = 0; });
    }
    this.x.push(t);
    values.forEach((v, i) => this.ys[i].push(v));
    if (this.x.length > MAX_SAMPLES) {
      this.x.splice(0, this.x.length - MAX_SAMPLES);
      this.ys.forEach((y) => y.splice(0, y.length - MAX_SAMPLES));
    }
    this.container.dataset.samples = String(this.x.length);
    if (this.pending) return;
    this.pending = true;
    requestAnimationFrame(() => { this.pending = false; this.plot.setData([this.x].concat(this.ys)); });
  }
}
