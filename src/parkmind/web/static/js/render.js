// SVG drawing of the scene, the edit handles, the run in progress and the result, to scale.
// Geometry is drawn in world metres inside one transformed group (strokes do not scale);
// text is drawn in screen pixels on top.

import { bounds, centre, direction, footprint, polygonCentroid, sampleAt } from "./geometry.js";

const NS = "http://www.w3.org/2000/svg";
const FOOTPRINTS = 16; // sampled footprints along a trajectory (plus every gear change), as parkmind.viz

function el(tag, attrs, parent) {
  const node = document.createElementNS(NS, tag);
  for (const [k, v] of Object.entries(attrs || {})) if (v !== undefined && v !== null) node.setAttribute(k, v);
  if (parent) parent.appendChild(node);
  return node;
}

const pts = (points) => points.map(([x, y]) => `${x},${y}`).join(" ");

function niceStep(target) {
  const p = Math.pow(10, Math.floor(Math.log10(target)));
  for (const m of [1, 2, 5, 10]) if (m * p >= target) return m * p;
  return 10 * p;
}

export class Renderer {
  constructor(svg) {
    this.svg = svg;
  }

  draw(m) {
    const svg = this.svg, view = m.view;
    svg.replaceChildren();
    const defs = el("defs", {}, svg);
    const world = el("g", { id: "world", transform: view.matrix() }, svg);
    const screen = el("g", { id: "screen" }, svg);
    if (!m.scene) return;
    const sc = m.scene;

    // workspace, grid (clipped to it), obstacles
    const clip = el("clipPath", { id: "ws-clip" }, defs);
    el("polygon", { points: pts(sc.workspace) }, clip);
    el("polygon", { points: pts(sc.workspace), class: "ws" + (m.selection.kind === "workspace" ? " selected" : ""),
                    "stroke-width": m.selection.kind === "workspace" ? 2.5 : 1.5, "data-kind": "workspace" }, world);
    this.grid(world, m);
    const hitObstacles = m.hits ? m.hits.obstacles : new Set();
    sc.obstacles.forEach((poly, i) => {
      const sel = m.selection.kind === "obstacle" && m.selection.index === i;
      el("polygon", { points: pts(poly), class: "obstacle" + (sel ? " selected" : "") + (hitObstacles.has(i) ? " hit" : ""),
                      "stroke-width": sel ? 2.5 : 1, "data-kind": "obstacle", "data-index": i }, world);
    });

    // result under the cars, live progress above it
    if (m.result) this.result(m.stale ? el("g", { class: "stale" }, world) : world, screen, m);
    if (m.live) this.live(world, m);

    // start and goal
    for (const label of ["start", "goal"]) this.car(world, screen, m, label);

    // edit handles and the draft of a new obstacle
    this.handles(world, m);
    if (m.draft) this.draftShape(world, m);

    // labels: obstacle numbers (the index the language model and the messages use)
    sc.obstacles.forEach((poly, i) => {
      const b = bounds(poly);
      if ((b[2] - b[0]) * view.scale < 14 || (b[3] - b[1]) * view.scale < 12) return;
      const [sx, sy] = view.toScreen(polygonCentroid(poly));
      el("text", { x: sx, y: sy + 4, "text-anchor": "middle", class: "label obstacle-label" }, screen).textContent = String(i);
    });
    this.scaleBar(screen, m);
  }

  grid(world, m) {
    const view = m.view;
    const [x0, y0] = view.toWorld([0, view.height]);
    const [x1, y1] = view.toWorld([view.width, 0]);
    const major = niceStep(90 / view.scale), minor = major / 5;
    const g = el("g", { "clip-path": "url(#ws-clip)", "pointer-events": "none" }, world);
    for (const [step, cls, width] of [[minor, "grid-minor", 0.6], [major, "grid-major", 0.8]]) {
      if (step * view.scale < 6) continue;
      let d = "";
      for (let x = Math.ceil(x0 / step) * step; x <= x1; x += step) d += `M${x},${y0}V${y1}`;
      for (let y = Math.ceil(y0 / step) * step; y <= y1; y += step) d += `M${x0},${y}H${x1}`;
      el("path", { d, class: cls, "stroke-width": width, fill: "none" }, g);
    }
  }

  car(world, screen, m, label) {
    const sc = m.scene, view = m.view, pose = sc[label];
    const collide = m.hits && m.hits[label];
    const g = el("g", { class: `car ${label}` + (collide ? " collide" : ""), "data-kind": label }, world);
    el("polygon", { points: pts(footprint(pose, m.vehicle)), class: "body", "stroke-width": 2, "data-kind": label }, g);
    const c = centre(pose, m.vehicle);
    const reach = m.vehicle.length / 2 + px(m, 22);
    const tip = [c[0] + reach * Math.cos(pose[2]), c[1] + reach * Math.sin(pose[2])];
    el("line", { x1: c[0], y1: c[1], x2: tip[0], y2: tip[1], class: "arrow", "data-kind": label }, g);
    el("circle", { cx: pose[0], cy: pose[1], r: px(m, 3), class: "arrow", fill: "currentColor", "data-kind": label }, g);
    el("circle", { cx: tip[0], cy: tip[1], r: px(m, 6), class: "rot", "data-kind": label + "-heading" }, g);
    const [sx, sy] = view.toScreen(tip);
    el("text", { x: sx + 9, y: sy + 4, class: "label" }, screen).textContent = label;
  }

  handles(world, m) {
    const sel = m.selection;
    let poly = null, owner = null;
    if (sel.kind === "obstacle" && m.scene.obstacles[sel.index]) { poly = m.scene.obstacles[sel.index]; owner = "obstacle"; }
    if (sel.kind === "workspace") { poly = m.scene.workspace; owner = "workspace"; }
    if (!poly) return;
    const r = px(m, 5);
    poly.forEach((p, j) => {
      const a = p, b = poly[(j + 1) % poly.length];
      el("circle", { cx: (a[0] + b[0]) / 2, cy: (a[1] + b[1]) / 2, r: r * 0.8, class: "handle mid", "stroke-width": 1,
                     "data-kind": "mid", "data-owner": owner, "data-index": sel.index ?? "", "data-vertex": j }, world);
    });
    poly.forEach((p, j) => {
      el("circle", { cx: p[0], cy: p[1], r, class: "handle" + (sel.vertex === j ? " selected" : ""), "stroke-width": 1.5,
                     "data-kind": "vertex", "data-owner": owner, "data-index": sel.index ?? "", "data-vertex": j }, world);
    });
  }

  draftShape(world, m) {
    const d = m.draft;
    if (d.kind === "polygon" && d.points.length) {
      const chain = d.cursor ? [...d.points, d.cursor] : d.points;
      el("polygon", { points: pts(chain), class: "draft", "stroke-width": 1.5 }, world);
      d.points.forEach((p, j) => el("circle", { cx: p[0], cy: p[1], r: px(m, j === 0 ? 6 : 4), class: "handle", "stroke-width": 1.5 }, world));
    }
    if (d.kind === "rectangle" && d.from && d.to) {
      const [a, b] = [d.from, d.to];
      el("polygon", { points: pts([[a[0], a[1]], [b[0], a[1]], [b[0], b[1]], [a[0], b[1]]]), class: "draft", "stroke-width": 1.5 }, world);
    }
  }

  // -- the result -----------------------------------------------------------------------------------
  result(world, screen, m) {
    const res = m.result, view = m.view, show = m.show;
    const grounding = res.grounding || [];
    if (show.regions) {
      grounding.forEach((g) => {
        const [ax, ay, th] = g.anchor;
        el("circle", { cx: ax, cy: ay, r: Math.max(g.radius, px(m, 2)), class: "region", "stroke-width": 1 }, world);
        const len = Math.max(1.2, px(m, 26));
        for (const s of [-1, 1]) {
          const a = th + s * g.heading_tol;
          el("line", { x1: ax, y1: ay, x2: ax + len * Math.cos(a), y2: ay + len * Math.sin(a), class: "region-tol", "stroke-width": 1 }, world);
        }
      });
    }
    const traj = res.trajectory;
    if (traj && traj.t.length > 1) {
      this.path(world, traj, grounding, 2.6);
      if (show.footprints) this.footprints(world, traj, grounding, m.vehicle);
    }
    // anchors with their rationales (hover)
    grounding.forEach((g, i) => {
      el("polygon", { points: pts(footprint(g.anchor, m.vehicle)), class: "anchor", "stroke-width": 1.3, "data-kind": "anchor",
                      "data-index": i }, world);
      const [sx, sy] = view.toScreen(centre(g.anchor, m.vehicle));
      el("text", { x: sx, y: sy + 4, "text-anchor": "middle", class: "label anchor-label" }, screen).textContent = `A${i}`;
    });
    const sim = show.sim && res.simulation ? res.simulation : null;
    if (sim && sim.trajectory && sim.trajectory.t.length > 1) {
      const st = sim.trajectory;
      el("polyline", { points: pts(st.x.map((x, k) => [x, st.y[k]])), class: "path-executed", "stroke-width": 1.8,
                       "data-testid": "executed-path" }, world);
      if (sim.collision) {
        const [cx, cy] = sim.collision.pose, r = px(m, 7);
        el("path", { d: `M${cx - r},${cy - r}L${cx + r},${cy + r}M${cx - r},${cy + r}L${cx + r},${cy - r}`,
                     stroke: "var(--collision)", "stroke-width": 3 }, world);
      }
    }
    // the car at the slider's time
    if (traj && traj.t.length && m.time !== null) {
      const s = sampleAt(traj, m.time);
      const dir = direction(traj, grounding, Math.min(s.k, traj.t.length - 2));
      el("polygon", { points: pts(footprint(s.pose, m.vehicle)), class: "moving " + (dir < 0 ? "reverse" : "forward"),
                      "data-testid": "moving-car" }, world);
      if (sim && sim.trajectory && sim.trajectory.t.length) {
        const e = sampleAt(sim.trajectory, m.time);
        el("polygon", { points: pts(footprint(e.pose, m.vehicle)), class: "moving-sim", "data-testid": "moving-sim" }, world);
      }
    }
  }

  path(world, traj, grounding, width, cls) {
    // one polyline per run of intervals in the same gear
    const n = traj.t.length;
    let start = 0;
    const g = el("g", { "data-testid": cls ? undefined : "trajectory" }, world);
    for (let k = 0; k < n - 1; k++) {
      const dir = direction(traj, grounding, k);
      const next = k + 1 < n - 1 ? direction(traj, grounding, k + 1) : null;
      if (next !== dir) {
        const points = [];
        for (let j = start; j <= k + 1; j++) points.push([traj.x[j], traj.y[j]]);
        el("polyline", { points: pts(points), class: cls || (dir < 0 ? "path-reverse" : "path-forward"), "stroke-width": width,
                         "stroke-linejoin": "round", "stroke-linecap": "round", "data-dir": dir < 0 ? "reverse" : "forward" }, g);
        start = k + 1;
      }
    }
  }

  footprints(world, traj, grounding, vehicle) {
    const n = traj.t.length, every = Math.max(1, Math.ceil((n - 1) / FOOTPRINTS));
    const idx = new Set([0, n - 1]);
    for (let k = 0; k < n; k += every) idx.add(k);
    for (let k = 1; k < n - 1; k++) if (direction(traj, grounding, k - 1) !== direction(traj, grounding, k)) idx.add(k);
    const g = el("g", { "pointer-events": "none", "data-testid": "footprints" }, world);
    [...idx].sort((a, b) => a - b).forEach((k) => {
      const dir = direction(traj, grounding, Math.min(k, n - 2));
      el("polygon", { points: pts(footprint([traj.x[k], traj.y[k], traj.theta[k]], vehicle)),
                      class: "fp " + (dir < 0 ? "reverse" : "forward"), "stroke-width": 1 }, g);
    });
  }

  live(world, m) {
    const live = m.live;
    if (live.plan) {
      live.plan.segments.forEach((s, i) => el("polygon", { points: pts(footprint(s.anchor, m.vehicle)), class: "anchor",
                                                           "stroke-width": 1.3, "data-kind": "live-anchor", "data-index": i }, world));
    }
    for (const traj of live.segments) {
      if (traj && traj.t.length > 1) {
        el("polyline", { points: pts(traj.x.map((x, k) => [x, traj.y[k]])), class: "path-live", "stroke-width": 2 }, world);
      }
    }
  }

  scaleBar(screen, m) {
    const view = m.view;
    const len = niceStep(110 / view.scale);
    const x1 = view.width - 18, x0 = x1 - len * view.scale, y = view.height - 16;
    el("line", { x1: x0, y1: y, x2: x1, y2: y, class: "scalebar" }, screen);
    for (const x of [x0, x1]) el("line", { x1: x, y1: y - 4, x2: x, y2: y + 4, class: "scalebar" }, screen);
    el("text", { x: (x0 + x1) / 2, y: y - 7, "text-anchor": "middle", class: "label" }, screen).textContent = `${len} m`;
  }
}

function px(m, pixels) { return m.view.px(pixels); }
