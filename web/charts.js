// Charts drawn in SVG by hand (no library): line charts with markers over
// numeric or categorical x, and a scatter plot. Elements are made through
// the DOM, never from markup, so the page's Content-Security-Policy holds.

const SVG = 'http://www.w3.org/2000/svg';

/** An SVG element with attributes and children. */
export function svg(name, attrs = {}, ...children) {
  const e = document.createElementNS(SVG, name);
  for (const [k, v] of Object.entries(attrs)) if (v != null) e.setAttribute(k, String(v));
  for (const c of children) e.append(c);
  return e;
}

/** About five round tick values covering [lo, hi]. */
function ticks(lo, hi) {
  const span = hi - lo || 1;
  const step0 = span / 5;
  const mag = 10 ** Math.floor(Math.log10(step0));
  const step = [1, 2, 2.5, 5, 10].map((m) => m * mag).find((s) => s >= step0);
  const out = [];
  for (let v = Math.ceil(lo / step) * step; v <= hi + step * 1e-9; v += step) out.push(+v.toPrecision(12));
  return out;
}

/** [lo, hi] of the finite values, padded; [0, 1] if there are none. */
function extent(values, pad = 0.05) {
  const finite = values.filter((v) => Number.isFinite(v));
  if (finite.length === 0) return [0, 1];
  let lo = Math.min(...finite);
  let hi = Math.max(...finite);
  if (lo === hi) { lo -= 0.5 * (Math.abs(lo) || 1); hi += 0.5 * (Math.abs(hi) || 1); }
  const d = (hi - lo) * pad;
  return [lo - d, hi + d];
}

const fmt = (v) => (Math.abs(v) >= 1000 || (Math.abs(v) < 0.01 && v !== 0) ? v.toExponential(1) : String(+v.toPrecision(3)));

function frame(width, height, m, xs, ys, xScale, yScale, opts) {
  const g = svg('g', { class: 'axes' });
  g.append(svg('rect', { x: m.l, y: m.t, width: width - m.l - m.r, height: height - m.t - m.b, class: 'plot-area' }));
  for (const v of ys) {
    const y = yScale(v);
    g.append(svg('line', { x1: m.l, x2: width - m.r, y1: y, y2: y, class: 'grid' }));
    g.append(svg('text', { x: m.l - 6, y: y + 4, 'text-anchor': 'end' }, fmt(v)));
  }
  for (const { at, label } of xs) {
    const x = xScale(at);
    g.append(svg('line', { x1: x, x2: x, y1: height - m.b, y2: height - m.b + 4, class: 'tick' }));
    g.append(svg('text', { x, y: height - m.b + 16, 'text-anchor': 'middle' }, label));
  }
  if (opts.xLabel) g.append(svg('text', { x: (m.l + width - m.r) / 2, y: height - 4, 'text-anchor': 'middle', class: 'axis-label' }, opts.xLabel));
  if (opts.yLabel) {
    g.append(svg('text', { x: 12, y: (m.t + height - m.b) / 2, 'text-anchor': 'middle', class: 'axis-label',
      transform: `rotate(-90 12 ${(m.t + height - m.b) / 2})` }, opts.yLabel));
  }
  if (opts.title) g.append(svg('text', { x: m.l, y: 14, class: 'chart-title' }, opts.title));
  return g;
}

/** The series the legend names (`legend: false` leaves one out). */
const named = (series) => series.filter((s) => s.legend !== false);

/** The width a legend entry takes, px. */
const entryWidth = (s) => 28 + 7 * s.name.length;

/**
 * The legend's rows: on the title's line, right-aligned, when it fits
 * beside `title`; else in rows of at most `room` px under it.
 */
function legendRows(series, title, room) {
  const entries = named(series);
  const total = entries.reduce((w, s) => w + entryWidth(s), 0);
  if (total <= room - 7 * (title ?? '').length - 16) return { inline: true, rows: [entries] };
  const rows = [[]];
  let used = 0;
  for (const s of entries) {
    if (used + entryWidth(s) > room && rows[rows.length - 1].length) { rows.push([]); used = 0; }
    rows[rows.length - 1].push(s);
    used += entryWidth(s);
  }
  return { inline: false, rows };
}

/** The legend's rows drawn: inline right-aligned at `right`, else from `left` down. */
function legend({ inline, rows }, left, right) {
  const g = svg('g', { class: 'legend' });
  rows.forEach((row, r) => {
    let at = inline ? right - row.reduce((w, s) => w + entryWidth(s), 0) : left;
    const y = inline ? 14 : 30 + 14 * r;
    for (const s of row) {
      g.append(svg('line', { x1: at, x2: at + 16, y1: y, y2: y, stroke: s.color, 'stroke-width': 2.5, class: s.dashed ? 'series dashed' : null }));
      g.append(svg('text', { x: at + 20, y: y + 4 }, s.name));
      at += entryWidth(s);
    }
  });
  return g;
}

/**
 * A line chart. `x`: the x values; `xTicks`: [{at, label}] (default: round
 * ticks of x); `series`: [{name, color, values, dashed, legend}] with null
 * for a gap (drawn as a cross on the axis when `markers` is set: an
 * infeasible point); `legend: false` leaves a series out of the legend.
 */
export function lineChart({ title, x, xTicks, series, xLabel, yLabel, markers = false, width = 640, height = 190, yRange }) {
  const m = { l: 58, r: 12, t: 24, b: xLabel ? 38 : 26 };
  const rows = legendRows(series, title, width - m.l - m.r);
  if (!rows.inline) m.t += 14 * rows.rows.length;
  const [x0, x1] = x.length > 1 ? [Math.min(...x), Math.max(...x)] : [x[0] - 1, x[0] + 1];
  const padX = markers ? (x1 - x0) / Math.max(x.length - 1, 1) / 2 : 0;
  const [y0, y1] = yRange ?? extent(series.flatMap((s) => s.values));
  const xScale = (v) => m.l + ((v - x0 + padX) / (x1 - x0 + 2 * padX || 1)) * (width - m.l - m.r);
  const yScale = (v) => height - m.b - ((v - y0) / (y1 - y0)) * (height - m.t - m.b);
  const root = svg('svg', { viewBox: `0 0 ${width} ${height}`, class: 'chart-svg', role: 'img', 'aria-label': title ?? 'chart' });
  const xt = xTicks ?? ticks(x0, x1).map((v) => ({ at: v, label: fmt(v) }));
  root.append(frame(width, height, m, xt, ticks(y0, y1).filter((v) => v >= y0 && v <= y1), xScale, yScale, { title, xLabel, yLabel }));
  for (const s of series) {
    let d = '';
    let pen = false;
    s.values.forEach((v, i) => {
      if (!Number.isFinite(v)) { pen = false; return; }
      d += `${pen ? 'L' : 'M'}${xScale(x[i]).toFixed(1)},${yScale(v).toFixed(1)}`;
      pen = true;
    });
    // A legend-only entry (no values) draws no path.
    if (d) root.append(svg('path', { d, class: s.dashed ? 'series dashed' : 'series', stroke: s.color, 'data-series': s.name }));
    if (!markers) continue;
    s.values.forEach((v, i) => {
      const cx = xScale(x[i]);
      if (Number.isFinite(v)) {
        const dot = svg('circle', { cx, cy: yScale(v), r: s.dashed ? 4.5 : 3, fill: s.color, stroke: s.color, class: s.dashed ? 'marker hollow' : 'marker' });
        dot.append(svg('title', {}, `${s.name} at ${xt[i]?.label ?? x[i]}: ${v.toFixed(4)}`));
        root.append(dot);
      } else {
        const cy = height - m.b - 6;
        const cross = svg('path', { d: `M${cx - 4},${cy - 4}L${cx + 4},${cy + 4}M${cx - 4},${cy + 4}L${cx + 4},${cy - 4}`, stroke: s.color, class: 'infeasible' });
        cross.append(svg('title', {}, `${s.name} at ${xt[i]?.label ?? x[i]}: infeasible`));
        root.append(cross);
      }
    });
  }
  root.append(legend(rows, m.l, width - m.r));
  return root;
}

/**
 * A scatter plot of `points` [{x, y, size, front, label}]: the front drawn
 * filled and joined in x order, the others as grey rings.
 */
export function scatter({ title, points, xLabel, yLabel, width = 420, height = 300 }) {
  const m = { l: 58, r: 12, t: 24, b: 38 };
  const [x0, x1] = extent(points.map((p) => p.x));
  const [y0, y1] = extent(points.map((p) => p.y));
  const xScale = (v) => m.l + ((v - x0) / (x1 - x0)) * (width - m.l - m.r);
  const yScale = (v) => height - m.b - ((v - y0) / (y1 - y0)) * (height - m.t - m.b);
  const root = svg('svg', { viewBox: `0 0 ${width} ${height}`, class: 'chart-svg', role: 'img', 'aria-label': title ?? 'scatter' });
  const xt = ticks(x0, x1).filter((v) => v >= x0 && v <= x1).map((v) => ({ at: v, label: fmt(v) }));
  root.append(frame(width, height, m, xt, ticks(y0, y1).filter((v) => v >= y0 && v <= y1), xScale, yScale, { title, xLabel, yLabel }));
  for (const p of [...points].sort((a, b) => a.front - b.front)) {
    const dot = svg('circle', { cx: xScale(p.x), cy: yScale(p.y), r: 2.5 + 5 * Math.max(0, Math.min(1, p.size ?? 0.5)),
      class: p.front ? 'front' : 'dominated' });
    dot.append(svg('title', {}, p.label));
    root.append(dot);
  }
  return root;
}
