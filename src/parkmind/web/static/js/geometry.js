// Drawing geometry in WORLD coordinates (metres, radians): vehicle footprints and sampling a
// trajectory at a time. Checks (collision, validation) are the server's; this only draws.

export function footprint(pose, vehicle) {
  // Rectangle from -rear_overhang to length - rear_overhang along the heading, +-width/2 across
  // (parkmind.scene.vehicle); corners counter-clockwise from rear right.
  const [x, y, th] = pose;
  const c = Math.cos(th), s = Math.sin(th);
  const back = -vehicle.rear_overhang, front = vehicle.length - vehicle.rear_overhang, w = vehicle.width / 2;
  return [[back, -w], [front, -w], [front, w], [back, w]].map(([u, v]) => [x + c * u - s * v, y + s * u + c * v]);
}

export function centre(pose, vehicle) {
  const off = vehicle.length / 2 - vehicle.rear_overhang;
  return [pose[0] + off * Math.cos(pose[2]), pose[1] + off * Math.sin(pose[2])];
}

export function wrapAngle(a) {
  return ((a + Math.PI) % (2 * Math.PI) + 2 * Math.PI) % (2 * Math.PI) - Math.PI;
}

export function sampleAt(traj, t) {
  // Pose at time t by linear interpolation between knots (heading along the shorter arc);
  // also the index k of the interval's first knot.
  const ts = traj.t, n = ts.length;
  if (n === 0) return null;
  if (t <= ts[0]) return { pose: [traj.x[0], traj.y[0], traj.theta[0]], k: 0 };
  if (t >= ts[n - 1]) return { pose: [traj.x[n - 1], traj.y[n - 1], traj.theta[n - 1]], k: n - 1 };
  let lo = 0, hi = n - 1;
  while (hi - lo > 1) { const mid = (lo + hi) >> 1; if (ts[mid] <= t) lo = mid; else hi = mid; }
  const f = (t - ts[lo]) / Math.max(ts[hi] - ts[lo], 1e-12);
  const dth = wrapAngle(traj.theta[hi] - traj.theta[lo]);
  return { pose: [traj.x[lo] + f * (traj.x[hi] - traj.x[lo]), traj.y[lo] + f * (traj.y[hi] - traj.y[lo]),
                  traj.theta[lo] + f * dth], k: lo };
}

export function bounds(points) {
  let x0 = Infinity, y0 = Infinity, x1 = -Infinity, y1 = -Infinity;
  for (const [x, y] of points) { x0 = Math.min(x0, x); y0 = Math.min(y0, y); x1 = Math.max(x1, x); y1 = Math.max(y1, y); }
  return [x0, y0, x1, y1];
}

export function polygonCentroid(points) {
  let a = 0, cx = 0, cy = 0;
  for (let i = 0; i < points.length; i++) {
    const [x0, y0] = points[i], [x1, y1] = points[(i + 1) % points.length];
    const cross = x0 * y1 - x1 * y0;
    a += cross; cx += (x0 + x1) * cross; cy += (y0 + y1) * cross;
  }
  if (Math.abs(a) < 1e-12) { const b = bounds(points); return [(b[0] + b[2]) / 2, (b[1] + b[3]) / 2]; }
  return [cx / (3 * a), cy / (3 * a)];
}

export function nearestOnSegment(p, a, b) {
  const dx = b[0] - a[0], dy = b[1] - a[1];
  const len2 = dx * dx + dy * dy;
  const f = len2 === 0 ? 0 : Math.max(0, Math.min(1, ((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / len2));
  return [a[0] + f * dx, a[1] + f * dy];
}

export function direction(traj, grounding, k) {
  // +1 forward / -1 reverse for the interval k -> k+1: the mode of the plan segment it belongs
  // to (a knot shared by two segments belongs to the later one), else the sign of the speed.
  const seg = traj.segment ? traj.segment[Math.min(k + 1, traj.segment.length - 1)] : null;
  if (grounding && seg !== null && grounding[seg]) return grounding[seg].mode === "reverse" ? -1 : 1;
  const v = traj.v[k] + traj.v[Math.min(k + 1, traj.v.length - 1)];
  return v < 0 ? -1 : 1;
}
