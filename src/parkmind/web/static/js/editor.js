// Editing the scene with the pointer: drag poses (body: move, round handle: heading), obstacles
// and vertices; insert a vertex on an edge midpoint; draw polygons and rectangles; pan and zoom.
// Every finished edit is one undo step and triggers the server's validation (app.changed).

const SNAP_DEG = 15; // heading snap with Shift
const CLOSE_PX = 10; // a click this close to the first vertex closes a polygon

export class Editor {
  constructor(svg, app) {
    this.svg = svg;
    this.app = app;
    this.drag = null;
    this.tool = "select";
    svg.addEventListener("pointerdown", (e) => this.down(e));
    svg.addEventListener("pointermove", (e) => this.move(e));
    svg.addEventListener("pointerup", (e) => this.up(e));
    svg.addEventListener("pointercancel", (e) => this.up(e));
    svg.addEventListener("dblclick", (e) => { if (this.tool === "polygon") { e.preventDefault(); this.closePolygon(); } });
    svg.addEventListener("wheel", (e) => this.wheel(e), { passive: false });
    svg.addEventListener("pointerleave", () => this.app.tooltip(null));
    window.addEventListener("keydown", (e) => this.key(e));
  }

  setTool(tool) {
    this.tool = tool;
    this.app.state.draft = tool === "polygon" ? { kind: "polygon", points: [], cursor: null } : null;
    this.svg.classList.toggle("draw", tool !== "select");
    this.app.hint({
      select: "drag the cars, their round heading handle, obstacles and vertices; click an obstacle or the lot to edit its vertices",
      polygon: "click to add vertices; click the first vertex, double-click or press Enter to close; Esc cancels",
      rectangle: "drag to draw a rectangular obstacle",
    }[tool]);
    this.app.toolChanged(tool);
    this.app.redraw();
  }

  point(e) {
    const r = this.svg.getBoundingClientRect();
    return [e.clientX - r.left, e.clientY - r.top];
  }

  world(e) { return this.app.view.toWorld(this.point(e)); }

  target(e) {
    const node = e.target.closest ? e.target.closest("[data-kind]") : null;
    if (!node) return { kind: null };
    const num = (v) => (v === undefined || v === "" ? null : Number(v));
    return { kind: node.dataset.kind, owner: node.dataset.owner, index: num(node.dataset.index), vertex: num(node.dataset.vertex) };
  }

  polygonOf(owner, index) {
    const sc = this.app.state.scene;
    return owner === "workspace" ? sc.workspace : sc.obstacles[index];
  }

  down(e) {
    const app = this.app, st = app.state;
    if (!st.scene) return;
    this.svg.setPointerCapture(e.pointerId);
    const p = this.world(e), screen = this.point(e);
    if (e.button === 1 || (e.button === 0 && e.altKey)) { this.startPan(screen); return; }
    if (e.button !== 0) return;
    if (this.tool === "polygon") { this.addPolygonPoint(p, screen); return; }
    if (this.tool === "rectangle") {
      st.draft = { kind: "rectangle", from: p, to: p };
      this.drag = { kind: "rectangle" };
      return;
    }
    const t = this.target(e);
    const before = app.snapshot();
    if (t.kind === "vertex") {
      app.select({ kind: t.owner, index: t.index, vertex: t.vertex });
      this.drag = { kind: "vertex", owner: t.owner, index: t.index, vertex: t.vertex, before, moved: false };
    } else if (t.kind === "mid") {
      const poly = this.polygonOf(t.owner, t.index);
      const a = poly[t.vertex], b = poly[(t.vertex + 1) % poly.length];
      poly.splice(t.vertex + 1, 0, [(a[0] + b[0]) / 2, (a[1] + b[1]) / 2]);
      app.select({ kind: t.owner, index: t.index, vertex: t.vertex + 1 });
      this.drag = { kind: "vertex", owner: t.owner, index: t.index, vertex: t.vertex + 1, before, moved: true };
    } else if (t.kind === "obstacle") {
      app.select({ kind: "obstacle", index: t.index, vertex: null });
      this.drag = { kind: "polygon", index: t.index, from: p, original: st.scene.obstacles[t.index].map((v) => [...v]),
                    before, moved: false };
    } else if (t.kind === "start" || t.kind === "goal") {
      app.select({ kind: t.kind, index: null, vertex: null });
      const pose = st.scene[t.kind];
      this.drag = { kind: "pose", label: t.kind, offset: [pose[0] - p[0], pose[1] - p[1]], before, moved: false };
    } else if (t.kind === "start-heading" || t.kind === "goal-heading") {
      const label = t.kind.replace("-heading", "");
      app.select({ kind: label, index: null, vertex: null });
      this.drag = { kind: "heading", label, before, moved: false };
    } else {
      app.select(t.kind === "workspace" ? { kind: "workspace", index: null, vertex: null } : { kind: null });
      this.startPan(screen);
    }
  }

  startPan(screen) {
    this.drag = { kind: "pan", last: screen };
    this.svg.classList.add("panning");
  }

  move(e) {
    const app = this.app, st = app.state;
    if (!st.scene) return;
    const p = this.world(e);
    app.cursor(p);
    const d = this.drag;
    if (!d) {
      if (this.tool === "polygon" && st.draft) { st.draft.cursor = p; app.redraw(); }
      const t = this.target(e);
      app.tooltip(t.kind === "anchor" || t.kind === "live-anchor" ? { ...t, at: this.point(e) } : null);
      return;
    }
    if (d.kind === "pan") {
      const s = this.point(e);
      app.view.pan(s[0] - d.last[0], s[1] - d.last[1]);
      d.last = s;
      app.redraw();
      return;
    }
    if (d.kind === "rectangle") { st.draft.to = p; app.redraw(); return; }
    d.moved = true;
    const sc = st.scene;
    if (d.kind === "vertex") {
      this.polygonOf(d.owner, d.index)[d.vertex] = p;
    } else if (d.kind === "polygon") {
      const dx = p[0] - d.from[0], dy = p[1] - d.from[1];
      sc.obstacles[d.index] = d.original.map(([x, y]) => [x + dx, y + dy]);
    } else if (d.kind === "pose") {
      const pose = sc[d.label];
      sc[d.label] = [p[0] + d.offset[0], p[1] + d.offset[1], pose[2]];
    } else if (d.kind === "heading") {
      const pose = sc[d.label];
      let th = Math.atan2(p[1] - pose[1], p[0] - pose[0]);
      if (e.shiftKey) { const step = (SNAP_DEG * Math.PI) / 180; th = Math.round(th / step) * step; }
      sc[d.label] = [pose[0], pose[1], th];
    }
    app.changed({ commit: false });
  }

  up(e) {
    const d = this.drag, app = this.app, st = app.state;
    this.drag = null;
    this.svg.classList.remove("panning");
    if (this.svg.hasPointerCapture(e.pointerId)) this.svg.releasePointerCapture(e.pointerId);
    if (!d) return;
    if (d.kind === "rectangle") {
      const [a, b] = [st.draft.from, st.draft.to];
      st.draft = null;
      const minPx = 6 / app.view.scale;
      if (Math.abs(a[0] - b[0]) > minPx && Math.abs(a[1] - b[1]) > minPx) {
        const before = app.snapshot();
        const [x0, x1] = [Math.min(a[0], b[0]), Math.max(a[0], b[0])], [y0, y1] = [Math.min(a[1], b[1]), Math.max(a[1], b[1])];
        st.scene.obstacles.push([[x0, y0], [x1, y0], [x1, y1], [x0, y1]]);
        app.select({ kind: "obstacle", index: st.scene.obstacles.length - 1, vertex: null });
        app.changed({ commit: true, before });
      } else app.redraw();
      return;
    }
    if (d.moved && d.before) app.changed({ commit: true, before: d.before });
  }

  addPolygonPoint(p, screen) {
    const app = this.app, draft = app.state.draft;
    if (draft.points.length >= 3) {
      const first = app.view.toScreen(draft.points[0]);
      if (Math.hypot(first[0] - screen[0], first[1] - screen[1]) <= CLOSE_PX) { this.closePolygon(); return; }
    }
    draft.points.push(p);
    app.redraw();
  }

  closePolygon() {
    const app = this.app, draft = app.state.draft;
    if (!draft || draft.kind !== "polygon") return;
    // a double-click adds its point twice: drop repeated vertices
    const points = draft.points.filter((q, j, all) => j === 0 || Math.hypot(q[0] - all[j - 1][0], q[1] - all[j - 1][1]) > 1e-6);
    if (points.length < 3) { app.hint("an obstacle needs at least 3 vertices"); return; }
    const before = app.snapshot();
    app.state.scene.obstacles.push(points);
    app.state.draft = { kind: "polygon", points: [], cursor: null };
    app.select({ kind: "obstacle", index: app.state.scene.obstacles.length - 1, vertex: null });
    app.changed({ commit: true, before });
  }

  deleteSelection() {
    const app = this.app, sel = app.state.selection, sc = app.state.scene;
    if (!sc) return;
    const before = app.snapshot();
    if ((sel.kind === "obstacle" || sel.kind === "workspace") && sel.vertex !== null && sel.vertex !== undefined) {
      const poly = this.polygonOf(sel.kind, sel.index);
      if (poly.length <= 3) { app.hint("a polygon keeps at least 3 vertices; delete the obstacle instead"); return; }
      poly.splice(sel.vertex, 1);
      app.select({ ...sel, vertex: null });
    } else if (sel.kind === "obstacle") {
      sc.obstacles.splice(sel.index, 1);
      app.select({ kind: null });
    } else {
      app.hint("select an obstacle, or a vertex of an obstacle or of the lot, to delete it");
      return;
    }
    app.changed({ commit: true, before });
  }

  wheel(e) {
    e.preventDefault();
    this.app.view.zoomAt(this.point(e), Math.exp(-e.deltaY * 0.0015));
    this.app.redraw();
  }

  key(e) {
    const tag = (e.target && e.target.tagName) || "";
    if (["INPUT", "SELECT", "TEXTAREA"].includes(tag)) return;
    const app = this.app;
    if ((e.ctrlKey || e.metaKey) && e.key.toLowerCase() === "z") { e.preventDefault(); e.shiftKey ? app.redo() : app.undo(); return; }
    if (e.ctrlKey || e.metaKey || e.altKey) return;
    if (e.key === "Delete" || e.key === "Backspace") { e.preventDefault(); this.deleteSelection(); }
    else if (e.key === "Escape") { if (this.tool !== "select") this.setTool("select"); else app.select({ kind: null }); }
    else if (e.key === "Enter" && this.tool === "polygon") this.closePolygon();
    else if (e.key === "s") this.setTool("select");
    else if (e.key === "p") this.setTool("polygon");
    else if (e.key === "r") this.setTool("rectangle");
    else if (e.key === "f") app.fit();
    else if (e.key === " ") { e.preventDefault(); app.togglePlay(); }
  }
}
