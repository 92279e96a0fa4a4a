// A small 3-D view of a spatial scenario, drawn by hand on a canvas (no
// library): the object's box, every candidate's contact point coloured by
// its best MAG (grey rings: none feasible), and the contact frames of the
// best grasps as axis triads (x red, y green, z blue; z points into the
// object). An orthographic projection of the object frame, turned by
// dragging or by the arrow keys, zoomed by + and −.

/** R = Rz(yaw) Ry(pitch) Rx(roll), row-major 3 × 3. */
export function rotation([roll, pitch, yaw]) {
  const [cr, sr, cp, sp, cy, sy] = [Math.cos(roll), Math.sin(roll), Math.cos(pitch), Math.sin(pitch), Math.cos(yaw), Math.sin(yaw)];
  return [
    [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
    [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
    [-sp, cp * sr, cp * cr],
  ];
}

/** A colour for `v` in [0, 1]: dark blue through teal to yellow. */
function ramp(v) {
  const stops = [[68, 1, 84], [59, 82, 139], [33, 145, 140], [94, 201, 98], [253, 231, 37]];
  const x = Math.max(0, Math.min(1, v)) * (stops.length - 1);
  const i = Math.min(Math.floor(x), stops.length - 2);
  const f = x - i;
  const c = stops[i].map((a, k) => Math.round(a + f * (stops[i + 1][k] - a)));
  return `rgb(${c.join(',')})`;
}

/**
 * Draws into `canvas`: `box` ([lx, ly, lz] or null), `points` [{id, point,
 * value | null}], `frames` [{id, point, rpy, label}]. Returns the view's
 * state, which the keyboard and the pointer turn.
 */
export function view3d(canvas, { box, points, frames }) {
  const view = { yaw: -0.6, pitch: 0.45, zoom: 1 };
  const extent = Math.max(1e-3, ...(box ?? []).map((l) => l / 2),
    ...points.flatMap((p) => p.point.map(Math.abs)));
  const draw = () => {
    const ctx = canvas.getContext('2d');
    const { width, height } = canvas;
    ctx.clearRect(0, 0, width, height);
    const scale = (0.38 * Math.min(width, height) * view.zoom) / extent;
    const [cy, sy, cp, sp] = [Math.cos(view.yaw), Math.sin(view.yaw), Math.cos(view.pitch), Math.sin(view.pitch)];
    // Turn about z by yaw, then tip by pitch; screen x right, y up, depth toward the viewer.
    const project = ([x, y, z]) => {
      const u = cy * x - sy * y;
      const w = sy * x + cy * y;
      return { x: width / 2 + scale * u, y: height / 2 - scale * (cp * z + sp * w), depth: cp * w - sp * z };
    };
    const segment = (a, b, colour, lineWidth = 1) => {
      const [p, q] = [project(a), project(b)];
      ctx.strokeStyle = colour;
      ctx.lineWidth = lineWidth;
      ctx.beginPath();
      ctx.moveTo(p.x, p.y);
      ctx.lineTo(q.x, q.y);
      ctx.stroke();
    };
    // The object's axes at its CoM, then the box's twelve edges.
    for (const [axis, colour] of [[[1, 0, 0], '#c0392b'], [[0, 1, 0], '#27ae60'], [[0, 0, 1], '#2e6fd8']]) {
      segment([0, 0, 0], axis.map((v) => v * extent * 1.25), colour, 0.8);
    }
    if (box) {
      const h = box.map((l) => l / 2);
      const corner = (i) => [0, 1, 2].map((k) => ((i >> k) & 1 ? h[k] : -h[k]));
      for (let i = 0; i < 8; i++) {
        for (let k = 0; k < 3; k++) if (!((i >> k) & 1)) segment(corner(i), corner(i | (1 << k)), '#444', 1.3);
      }
    }
    // The candidates, the farthest first.
    const dots = points.map((p) => ({ ...p, at: project(p.point) })).sort((a, b) => b.at.depth - a.at.depth);
    for (const p of dots) {
      ctx.beginPath();
      ctx.arc(p.at.x, p.at.y, 4, 0, 2 * Math.PI);
      if (p.value == null) {
        ctx.strokeStyle = '#8a8f96';
        ctx.lineWidth = 1.2;
        ctx.stroke();
      } else {
        ctx.fillStyle = ramp(p.value);
        ctx.fill();
      }
    }
    // The best grasps' contact frames.
    const arm = extent * 0.35;
    ctx.font = '12px system-ui, sans-serif';
    for (const f of frames) {
      const r = rotation(f.rpy);
      [['#c0392b', 0], ['#27ae60', 1], ['#2e6fd8', 2]].forEach(([colour, k]) => {
        segment(f.point, f.point.map((v, i) => v + arm * r[i][k]), colour, 2.2);
      });
      const at = project(f.point);
      ctx.fillStyle = '#111';
      ctx.fillText(f.label, at.x + 6, at.y - 6);
    }
    ctx.fillStyle = '#555';
    ctx.fillText('object frame: x red, y green, z blue; drag or arrow keys to turn, + and − to zoom', 8, height - 8);
  };
  let drag = null;
  canvas.onpointerdown = (e) => { drag = { x: e.clientX, y: e.clientY }; canvas.setPointerCapture(e.pointerId); };
  canvas.onpointerup = () => { drag = null; };
  canvas.onpointermove = (e) => {
    if (!drag) return;
    turn((e.clientX - drag.x) * 0.01, (e.clientY - drag.y) * 0.01);
    drag = { x: e.clientX, y: e.clientY };
  };
  const turn = (dyaw, dpitch) => {
    view.yaw += dyaw;
    view.pitch = Math.max(-1.5, Math.min(1.5, view.pitch + dpitch));
    draw();
  };
  canvas.onkeydown = (e) => {
    const keys = { ArrowLeft: () => turn(-0.1, 0), ArrowRight: () => turn(0.1, 0), ArrowUp: () => turn(0, -0.1), ArrowDown: () => turn(0, 0.1),
      '+': () => { view.zoom *= 1.15; draw(); }, '=': () => { view.zoom *= 1.15; draw(); }, '-': () => { view.zoom /= 1.15; draw(); } };
    if (keys[e.key]) { e.preventDefault(); keys[e.key](); }
  };
  draw();
  return view;
}
