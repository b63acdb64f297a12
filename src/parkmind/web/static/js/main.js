// The parkmind page: open or draw a scene, have the server validate it, plan it in a server
// worker with live progress, then play the maneuver and download the files. Everything the
// page offers (scenes, planners, deciders, vehicles, defaults) comes from GET /api/options and
// GET /api/scenes; every check is the server's (docs/web.md).

import { ApiError, getJSON, getText, postBlob, postJSON } from "./api.js";
import { Editor } from "./editor.js";
import { Renderer } from "./render.js";
import { View } from "./view.js";
import { bounds } from "./geometry.js";

const $ = (id) => document.getElementById(id);
const DRAFT_KEY = "parkmind.scene.v1";
const DEG = Math.PI / 180;

const state = {
  options: null,
  scene: null,
  selection: { kind: null },
  draft: null,
  revision: 0,
  validation: { revision: -1, ok: false, pending: false, error: null, hits: null, summary: null },
  undo: [],
  redo: [],
  run: null,
  live: null,
  result: null,
  resultText: null,
  resultScene: null,
  time: null,
  playing: false,
  show: { footprints: true, regions: true, sim: true },
};

const view = new View();
const renderer = new Renderer($("canvas"));
let validateTimer = null;

// -- app interface used by the editor -----------------------------------------------------------------
const app = {
  state,
  view,
  redraw,
  snapshot: () => JSON.stringify(state.scene),
  select(sel) { state.selection = { kind: null, index: null, vertex: null, ...sel }; redraw(); },
  changed({ commit, before }) {
    state.revision += 1;
    if (commit) {
      if (before !== undefined && before !== JSON.stringify(state.scene)) { state.undo.push(before); state.redo = []; }
      saveDraft();
      scheduleValidation();
    }
    syncSceneForm();
    redraw();
  },
  undo() { restore(state.undo, state.redo); },
  redo() { restore(state.redo, state.undo); },
  fit,
  togglePlay,
  cursor([x, y]) { $("cursor").textContent = `x ${x.toFixed(2)} m  y ${y.toFixed(2)} m`; },
  hint(text) { $("hint").textContent = text || ""; },
  tooltip,
  toolChanged(tool) { document.querySelectorAll(".tool").forEach((b) => b.classList.toggle("active", b.dataset.tool === tool)); },
};
const editor = new Editor($("canvas"), app);

function restore(from, to) {
  if (!from.length) return;
  to.push(JSON.stringify(state.scene));
  state.scene = JSON.parse(from.pop());
  state.selection = { kind: null };
  state.revision += 1;
  saveDraft();
  syncSceneForm();
  scheduleValidation();
  redraw();
}

function vehicleOf(scene) {
  if (!scene) return null;
  if (typeof scene.vehicle === "string") return state.options.vehicles[scene.vehicle] || null;
  return scene.vehicle;
}

function redraw() {
  const wrap = $("canvas-wrap");
  view.resize(wrap.clientWidth, wrap.clientHeight);
  const vehicle = vehicleOf(state.scene);
  if (!vehicle) { $("canvas").replaceChildren(); return; }
  const fresh = state.validation.revision === state.revision;
  renderer.draw({
    scene: state.scene, vehicle, view, selection: state.selection, draft: state.draft,
    hits: fresh && !state.validation.ok ? state.validation.hits : null,
    result: state.result, live: state.live, time: state.time, show: state.show, stale: resultIsStale(),
  });
  $("stale-note").hidden = !resultIsStale();
}

function resultIsStale() {
  // the result belongs to the scene as it was planned; an edit since makes it history
  return !!(state.result && state.resultScene && JSON.stringify(state.resultScene) !== JSON.stringify(state.scene));
}

function fit() {
  if (!state.scene) return;
  view.resize($("canvas-wrap").clientWidth, $("canvas-wrap").clientHeight);
  view.fit(bounds(state.scene.workspace));
  redraw();
}

// -- scenes ---------------------------------------------------------------------------------------------
function setScene(scene, { keepView = false } = {}) {
  state.scene = JSON.parse(JSON.stringify(scene));
  state.selection = { kind: null };
  state.undo = [];
  state.redo = [];
  state.revision += 1;
  clearResult();
  saveDraft();
  syncSceneForm();
  if (!keepView) fit();
  validateNow();
}

function saveDraft() {
  try { localStorage.setItem(DRAFT_KEY, JSON.stringify(state.scene)); } catch { /* private mode: no draft */ }
}

function newScene() {
  $("builtin-select").value = "";
  $("tpcap-select").value = "";
  setScene({
    name: "my-lot", family: "custom", description: "drawn in parkmind serve", vehicle: state.options.defaults_vehicle || Object.keys(state.options.vehicles)[0],
    workspace: [[0, 0], [30, 0], [30, 16], [0, 16]], obstacles: [[[12, 0], [16.5, 0], [16.5, 5], [12, 5]], [[19.5, 0], [24, 0], [24, 5], [19.5, 5]]],
    start: [3, 10, 0], goal: [18, 1.2, Math.PI / 2], params: {},
  });
}

async function openBuiltin(name) {
  if (!name) return;
  try {
    setScene((await getJSON(`/api/scenes/builtin/${encodeURIComponent(name)}`)).scene);
    $("builtin-select").value = name;
    $("tpcap-select").value = "";
  } catch (err) { showValidation(err.message, "error"); }
}

async function openTpcap(name) {
  if (!name) return;
  try {
    setScene((await getJSON(`/api/scenes/tpcap/${encodeURIComponent(name)}`)).scene);
    $("tpcap-select").value = name;
    $("builtin-select").value = "";
  } catch (err) { showValidation(err.message, "error"); }
}

async function openFile(file) {
  if (!file) return;
  const text = await file.text();
  $("builtin-select").value = "";
  $("tpcap-select").value = "";
  try {
    setScene((await postJSON("/api/scenes/parse", { filename: file.name, text })).scene);
  } catch (err) {
    if (err instanceof ApiError && err.body.scene) { setScene(err.body.scene); return; } // poses collide: edit it
    showValidation(err.message, "error");
  }
}

// -- validation (the server's checks, the CLI's messages) -----------------------------------------------
function scheduleValidation() {
  clearTimeout(validateTimer);
  state.validation = { ...state.validation, pending: true };
  showValidation("checking…", "pending");
  updatePlanButton();
  validateTimer = setTimeout(validateNow, 200);
}

async function validateNow() {
  clearTimeout(validateTimer);
  const revision = state.revision;
  state.validation = { ...state.validation, pending: true };
  updatePlanButton();
  try {
    const answer = await postJSON("/api/scenes/validate", { scene: state.scene });
    if (revision !== state.revision) return;
    state.validation = { revision, ok: true, pending: false, error: null, hits: null, summary: answer.summary };
    showValidation(`✓ scene valid: ${describeSummary(answer.summary)}`, "ok");
  } catch (err) {
    if (revision !== state.revision) return;
    state.validation = { revision, ok: false, pending: false, error: err.message, hits: hitsOf(err.body || {}), summary: null };
    showValidation(`✗ ${err.message}`, "error");
  }
  $("scene-summary").textContent = state.validation.summary ? summaryText(state.validation.summary) : "";
  updatePlanButton();
  redraw();
}

function hitsOf(body) {
  // what to paint red: a pose in collision and what it hits (the pose summary's nearest
  // obstacle when the clearance is <= 0), or the obstacle a field error names
  const hits = { start: false, goal: false, obstacles: new Set() };
  for (const label of ["start", "goal"]) {
    const p = body.poses && body.poses[label];
    if (!p || !p.problems || !p.problems.length) continue;
    hits[label] = true;
    if (p.clearance_kind === "obstacle" && p.clearance_index !== null && (p.clearance_m === null || p.clearance_m <= 0)) hits.obstacles.add(p.clearance_index);
  }
  const m = /^obstacles\[(\d+)\]/.exec(body.field || "");
  if (m) hits.obstacles.add(Number(m[1]));
  return hits;
}

function describeSummary(s) {
  const c = (p) => (p.clearance_m === null ? "–" : `${p.clearance_m.toFixed(2)} m`);
  return `clearance start ${c(s.start)}, goal ${c(s.goal)}; ρ goal ${s.goal.rho_m.toFixed(2)} m`;
}

function summaryText(s) {
  const ws = s.workspace, v = s.vehicle;
  return `${v.name} ${v.length_m.toFixed(2)} × ${v.width_m.toFixed(2)} m; lot ${ws.width_m.toFixed(1)} × ${ws.height_m.toFixed(1)} m, ` +
         `free ${ws.free_area_m2.toFixed(0)} m², ${s.obstacle_count} obstacle(s)`;
}

function showValidation(text, kind) {
  const box = $("validation");
  box.textContent = text;
  box.className = `validation ${kind}`;
}

function updatePlanButton() {
  const v = state.validation;
  const ready = v.ok && !v.pending && v.revision === state.revision;
  const running = state.run && !["done", "failed", "cancelled", "interrupted"].includes(state.run.state);
  $("plan-button").disabled = !ready || running;
  $("cancel-button").disabled = !running;
}

// -- the scene form --------------------------------------------------------------------------------------
function syncSceneForm() {
  const sc = state.scene;
  if (!sc) return;
  const select = $("vehicle-select");
  const names = Object.keys(state.options.vehicles);
  const custom = typeof sc.vehicle !== "string";
  select.replaceChildren(...names.map((n) => new Option(n, n)), ...(custom ? [new Option(`custom (${sc.vehicle.name || "from file"})`, "")] : []));
  select.value = custom ? "" : sc.vehicle;
  for (const label of ["start", "goal"]) {
    const [x, y, th] = sc[label];
    setIfIdle(`${label}-x`, x.toFixed(3));
    setIfIdle(`${label}-y`, y.toFixed(3));
    setIfIdle(`${label}-t`, (th / DEG).toFixed(1));
  }
  setIfIdle("scene-name", sc.name);
}

function setIfIdle(id, value) {
  const input = $(id);
  if (document.activeElement !== input) input.value = value;
}

function poseInputChanged(label) {
  const x = parseFloat($(`${label}-x`).value), y = parseFloat($(`${label}-y`).value), t = parseFloat($(`${label}-t`).value);
  if (![x, y, t].every(Number.isFinite)) return;
  const before = app.snapshot();
  state.scene[label] = [x, y, t * DEG];
  app.changed({ commit: true, before });
}

// -- plan options from GET /api/options ------------------------------------------------------------------
function buildPlanForm() {
  const o = state.options, d = o.defaults;
  $("planner-select").replaceChildren(...o.planners.map((p) => new Option(p, p)));
  $("planner-select").value = o.default_planner;
  $("decider-select").replaceChildren(...o.deciders.map((dd) => new Option(dd.name, dd.name)));
  $("decider-select").value = d.decider;
  $("budget-input").value = d.budget;
  $("attempts-input").value = d.attempts;
  $("knowledge-select").replaceChildren(...o.knowledge.map((k) => new Option(k, k)));
  $("knowledge-select").value = d.knowledge;
  $("feedback-check").checked = d.feedback;
  $("soft-check").checked = d.soft_constraints;
  $("simulate-check").checked = true; // the page shows the closed loop beside the plan
  buildDeciderFields();
  plannerChanged();
}

function deciderSpec() {
  return state.options.deciders.find((d) => d.name === $("decider-select").value) || { fields: [] };
}

function buildDeciderFields() {
  const box = $("decider-fields");
  box.replaceChildren();
  for (const f of deciderSpec().fields) {
    const label = document.createElement("label");
    label.textContent = f.label || f.name;
    label.htmlFor = `decider-${f.name}`;
    let input;
    if (f.type === "bool") { input = document.createElement("input"); input.type = "checkbox"; input.checked = f.default !== false; }
    else if (f.type === "file") { input = document.createElement("input"); input.type = "file"; if (f.accept) input.accept = f.accept; }
    else { input = document.createElement("input"); input.type = "text"; input.placeholder = f.placeholder || ""; input.spellcheck = false; }
    input.id = `decider-${f.name}`;
    input.dataset.field = f.name;
    input.dataset.type = f.type;
    box.append(label, input);
    if (f.help) { const help = document.createElement("div"); help.className = "help"; help.textContent = f.help; box.append(help); }
  }
}

function plannerChanged() {
  const online = $("planner-select").value === "se-llm-ocp";
  document.querySelector(".panel").classList.toggle("hidden-online", !online);
}

async function collectRequest() {
  const options = { planner: $("planner-select").value, budget: Number($("budget-input").value),
                    simulate: $("simulate-check").checked };
  const body = { scene: state.scene, options };
  if (options.planner === "se-llm-ocp") {
    Object.assign(options, { decider: $("decider-select").value, attempts: Number($("attempts-input").value),
                             feedback: $("feedback-check").checked, soft_constraints: $("soft-check").checked,
                             knowledge: $("knowledge-select").value });
    for (const input of $("decider-fields").querySelectorAll("input")) {
      const name = input.dataset.field;
      if (input.dataset.type === "bool") options[name] = input.checked;
      else if (input.dataset.type === "file") { if (input.files[0]) body[name] = await input.files[0].text(); }
      else if (input.value.trim()) options[name] = input.value.trim();
    }
  }
  return body;
}

// -- planning runs ------------------------------------------------------------------------------------------
async function plan() {
  const v = state.validation;
  if (!(v.ok && v.revision === state.revision)) { showValidation(`✗ ${v.error || "the scene is not checked yet"}`, "error"); return; }
  let run;
  try { run = await postJSON("/api/plan", await collectRequest()); }
  catch (err) { setRunState(`✗ ${err.message}`); return; }
  clearResult();
  state.resultScene = JSON.parse(JSON.stringify(state.scene));
  state.run = { id: run.id, state: run.state, lastSeq: -1, source: null, links: run.links };
  state.live = { plan: null, segments: [] };
  $("progress").replaceChildren();
  setRunState(`run ${run.id}: ${run.state}`);
  updatePlanButton();
  follow(state.run);
}

function follow(run) {
  const source = new EventSource(run.links.events);
  run.source = source;
  source.onmessage = (message) => {
    const event = JSON.parse(message.data);
    if (event.seq <= run.lastSeq || state.run !== run) return;
    run.lastSeq = event.seq;
    onEvent(run, event);
  };
  source.onerror = () => { if (["done", "failed", "cancelled", "interrupted"].includes(run.state)) source.close(); };
}

async function cancel() {
  if (!state.run) return;
  try { await postJSON(`/api/runs/${state.run.id}/cancel`, {}); }
  catch (err) { setRunState(`✗ ${err.message}`); }
}

function setRunState(text) { $("run-state").textContent = text; }

function logItem(html, cls) {
  const li = document.createElement("li");
  if (cls) li.className = cls;
  li.innerHTML = html;
  $("progress").append(li);
  li.scrollIntoView({ block: "nearest" });
  return li;
}

const esc = (s) => String(s ?? "").replace(/[&<>"]/g, (c) => ({ "&": "&amp;", "<": "&lt;", ">": "&gt;", '"': "&quot;" })[c]);
const sec = (t) => (typeof t === "number" ? `${t.toFixed(2)} s` : "");

function onEvent(run, ev) {
  const live = state.live;
  switch (ev.event) {
    case "planning":
      run.state = "running";
      setRunState(`run ${run.id}: planning with ${ev.planner}${ev.decider ? ` (${ev.decider})` : ""}, budget ${ev.budget} s`);
      logItem(`planning with <b>${esc(ev.planner)}</b>${ev.decider ? ` and the <b>${esc(ev.decider)}</b> decider` : ""}`);
      break;
    case "attempt_started":
      live.plan = null; live.segments = [];
      logItem(`attempt ${ev.attempt + 1} of ${ev.max_attempts}`, "attempt");
      break;
    case "proposal":
      if (ev.plan) {
        live.plan = ev.plan;
        const items = ev.plan.segments.map((s, i) => `<span class="rationale"><b>A${i}</b> ${esc(s.mode)}: ${esc(s.rationale)}</span>`).join("");
        logItem(`proposal: ${ev.plan.segments.length} segment(s) (${sec(ev.decide_time)})${items}`);
      } else logItem(`no plan: ${esc(ev.error)}`, "fail");
      break;
    case "segment_solved":
      live.segments[ev.segment] = ev.trajectory;
      logItem(`segment ${ev.segment + 1}/${ev.segments}: ${esc(ev.status)}, ${ev.iterations} it, ${sec(ev.solve_time)}` +
              (ev.success ? "" : `<span class="rationale">${esc(ev.summary)}</span>`), ev.success ? "ok" : "fail");
      break;
    case "attempt_finished":
      logItem(`attempt ${ev.attempt + 1}: ${ev.success ? "validated" : esc(ev.status)} – ${esc(ev.message)}` +
              (ev.feedback ? `<span class="rationale">feedback: ${esc(ev.feedback)}</span>` : ""), ev.success ? "ok" : "fail");
      break;
    case "planned":
      logItem(`planning ${ev.success ? "validated" : "failed"}: ${esc(ev.message)}`, ev.success ? "ok" : "fail");
      break;
    case "simulating":
      logItem("closed loop: Stanley–PID tracking…");
      break;
    case "simulated":
      logItem(`closed loop: ${esc(ev.status || "not run")} – ${esc(ev.message)}`, ev.success ? "ok" : "fail");
      break;
    case "simulation_error":
      logItem(`closed loop not run: ${esc(ev.error)}`, "fail");
      break;
    case "finished":
      run.state = ev.state;
      if (run.source) run.source.close();
      setRunState(`run ${run.id}: ${ev.state}${ev.error ? ` – ${ev.error}` : ""}`);
      if (ev.state !== "done") logItem(`${esc(ev.state)}: ${esc(ev.error)}`, "fail");
      if (ev.state === "done") loadResult(run);
      else { state.live = null; }
      updatePlanButton();
      break;
    default:
      logItem(esc(ev.event));
  }
  redraw();
}

async function loadResult(run) {
  try {
    const text = await getText(`/api/runs/${run.id}/result`);
    const info = await getJSON(`/api/runs/${run.id}`);
    state.resultText = text;
    state.result = JSON.parse(text);
    state.live = null;
    $("dl-transcript").hidden = !info.has_transcript;
    showResult();
  } catch (err) { setRunState(`✗ ${err.message}`); }
}

// -- the result ---------------------------------------------------------------------------------------------
function clearResult() {
  stopPlay();
  state.result = null; state.resultText = null; state.live = null; state.time = null;
  $("result").innerHTML = '<div id="stale-note" hidden></div><span class="muted">no result yet</span>';
  for (const id of ["dl-result", "dl-png", "dl-gif"]) $(id).disabled = true;
  $("dl-transcript").hidden = true;
  $("play-button").disabled = true;
  $("time-slider").disabled = true;
  $("time-slider").value = "0";
  $("time-label").textContent = "t = –";
}

function duration() {
  const r = state.result;
  let t = 0;
  if (r && r.trajectory && r.trajectory.t.length) t = r.trajectory.t[r.trajectory.t.length - 1];
  if (r && r.simulation && r.simulation.trajectory && r.simulation.trajectory.t.length)
    t = Math.max(t, r.simulation.trajectory.t[r.simulation.trajectory.t.length - 1]);
  return t;
}

function row(k, v) { return `<tr><td>${esc(k)}</td><td>${v}</td></tr>`; }
const num = (v, d, unit = "") => (v === null || v === undefined ? "–" : `${Number(v).toFixed(d)}${unit}`);

function showResult() {
  const r = state.result;
  const badge = r.success ? '<span class="badge ok">validated</span>' : `<span class="badge fail">${esc(r.status)}</span>`;
  let html = `<div data-testid="result-status">${badge} ${esc(r.message)}</div><table class="kv">`;
  html += row("planner", esc(r.planner) + (r.decider ? ` / ${esc(r.decider.name)}` : ""));
  if (r.attempts && r.attempts.length) html += row("attempts", String(r.attempts.length));
  html += row("planning time", num(r.timing && r.timing.total, 2, " s"));
  const m = r.metrics;
  if (m) {
    html += row("path length", num(m.path_length, 2, " m")) + row("duration", num(m.duration, 1, " s")) +
            row("gear shifts", String(m.gear_shifts)) + row("mean |κ|", num(m.mean_abs_curvature, 3, " 1/m")) +
            row("max |dκ/ds|", num(m.max_abs_dcurvature_ds, 3, " 1/m²")) +
            row("terminal error", `${num(m.terminal_position_error, 4, " m")}, ${num(m.terminal_heading_error_deg, 3, "°")}`);
  }
  html += "</table>";
  const errors = (r.validation && r.validation.errors) || [];
  if (errors.length) html += `<h4>validation errors</h4><ul class="errors" data-testid="validation-errors">${errors.map((e) => `<li>${esc(e.kind)} (segment ${e.segment}): ${esc(e.message)}</li>`).join("")}</ul>`;
  else if (r.validation) html += '<div class="muted">the independent validator found no error</div>';
  const s = r.simulation;
  if (s) {
    html += `<h4>closed loop ${s.success ? '<span class="badge ok">success</span>' : `<span class="badge fail">${esc(s.status)}</span>`}</h4><table class="kv">`;
    html += row("outcome", esc(s.message)) + row("final error", `${num(s.final_position_error, 3, " m")}, ${num(s.final_heading_error_deg, 2, "°")}`) +
            row("lateral error", `max ${num(s.max_lateral_error, 3, " m")}, rms ${num(s.rms_lateral_error, 3, " m")}`) +
            row("heading error", `max ${num(s.max_heading_error_deg, 2, "°")}, rms ${num(s.rms_heading_error_deg, 2, "°")}`);
    if (s.collision) html += row("collision", `${esc(s.collision.kind)} ${s.collision.obstacle ?? ""} at ${num(s.collision.time, 2, " s")}`);
    html += "</table>";
  }
  $("result").innerHTML = '<div id="stale-note" class="stale-note" hidden>the scene was edited since this plan: plan again</div>' + html;
  $("dl-result").disabled = false;
  const hasTraj = !!(r.trajectory && r.trajectory.t.length > 1);
  $("dl-png").disabled = !hasTraj;
  $("dl-gif").disabled = !hasTraj;
  const T = duration();
  $("time-slider").max = String(T);
  $("time-slider").step = String(Math.max(T / 1000, 0.01));
  $("time-slider").disabled = !hasTraj;
  $("play-button").disabled = !hasTraj;
  setTime(0);
}

// -- time slider and play -------------------------------------------------------------------------------------
let lastFrame = null;

function setTime(t) {
  state.time = t;
  $("time-slider").value = String(t);
  $("time-label").textContent = `t = ${t.toFixed(1)} / ${duration().toFixed(1)} s`;
  redraw();
}

function togglePlay() {
  if ($("play-button").disabled) return;
  if (state.playing) { stopPlay(); return; }
  if (state.time >= duration() - 1e-6) setTime(0);
  state.playing = true;
  $("play-button").textContent = "❚❚ pause";
  lastFrame = null;
  requestAnimationFrame(frame);
}

function stopPlay() {
  state.playing = false;
  $("play-button").textContent = "▶ play";
}

function frame(now) {
  if (!state.playing) return;
  if (lastFrame !== null) {
    const t = Math.min(duration(), state.time + ((now - lastFrame) / 1000) * Number($("speed-select").value));
    setTime(t);
    if (t >= duration()) { stopPlay(); return; }
  }
  lastFrame = now;
  requestAnimationFrame(frame);
}

// -- tooltip over anchors -------------------------------------------------------------------------------------
function tooltip(target) {
  const tip = $("tooltip");
  if (!target) { tip.hidden = true; return; }
  let html = null;
  if (target.kind === "anchor" && state.result && state.result.grounding) {
    const g = state.result.grounding[target.index];
    if (g) html = `<b>A${target.index}</b> · ${esc(g.mode)} · terminal region r = ${g.radius.toFixed(3)} m, ±${(g.heading_tol / DEG).toFixed(1)}°<br>${esc(g.rationale)}`;
  } else if (target.kind === "live-anchor" && state.live && state.live.plan) {
    const s = state.live.plan.segments[target.index];
    if (s) html = `<b>A${target.index}</b> · ${esc(s.mode)} (proposed)<br>${esc(s.rationale)}`;
  }
  if (!html) { tip.hidden = true; return; }
  tip.innerHTML = html;
  tip.hidden = false;
  const [x, y] = target.at;
  const wrap = $("canvas-wrap");
  tip.style.left = `${Math.min(x + 14, wrap.clientWidth - 370)}px`;
  tip.style.top = `${Math.min(y + 14, wrap.clientHeight - 80)}px`;
}

// -- downloads --------------------------------------------------------------------------------------------------
function save(blob, filename) {
  const a = document.createElement("a");
  a.href = URL.createObjectURL(blob);
  a.download = filename;
  document.body.append(a);
  a.click();
  setTimeout(() => { URL.revokeObjectURL(a.href); a.remove(); }, 1000);
}

async function picture(kind) {
  const status = $("download-status");
  status.textContent = `drawing the ${kind.toUpperCase()}…`;
  try {
    const blob = await postBlob(`/api/render/${kind}`, { scene: state.resultScene, result: state.result });
    save(blob, `${state.resultScene.name}.${kind}`);
    status.textContent = "";
  } catch (err) { status.textContent = `✗ ${err.message}`; }
}

// -- wiring ---------------------------------------------------------------------------------------------------------
function wire() {
  $("builtin-select").addEventListener("change", (e) => openBuiltin(e.target.value));
  $("tpcap-select").addEventListener("change", (e) => openTpcap(e.target.value));
  $("file-input").addEventListener("change", (e) => { openFile(e.target.files[0]); e.target.value = ""; });
  $("new-scene").addEventListener("click", newScene);
  $("scene-name").addEventListener("change", (e) => {
    const before = app.snapshot();
    state.scene.name = e.target.value.trim();
    app.changed({ commit: true, before });
  });
  $("vehicle-select").addEventListener("change", (e) => {
    if (!e.target.value) return;
    const before = app.snapshot();
    state.scene.vehicle = e.target.value;
    app.changed({ commit: true, before });
  });
  for (const label of ["start", "goal"]) for (const c of ["x", "y", "t"]) $(`${label}-${c}`).addEventListener("change", () => poseInputChanged(label));
  document.querySelectorAll(".tool").forEach((b) => b.addEventListener("click", () => editor.setTool(b.dataset.tool)));
  $("delete-button").addEventListener("click", () => editor.deleteSelection());
  $("undo-button").addEventListener("click", () => app.undo());
  $("redo-button").addEventListener("click", () => app.redo());
  $("fit-button").addEventListener("click", fit);
  $("planner-select").addEventListener("change", plannerChanged);
  $("decider-select").addEventListener("change", buildDeciderFields);
  $("plan-button").addEventListener("click", plan);
  $("cancel-button").addEventListener("click", cancel);
  $("play-button").addEventListener("click", togglePlay);
  $("time-slider").addEventListener("input", (e) => { stopPlay(); setTime(Number(e.target.value)); });
  for (const [id, key] of [["show-footprints", "footprints"], ["show-regions", "regions"], ["show-sim", "sim"]])
    $(id).addEventListener("change", (e) => { state.show[key] = e.target.checked; redraw(); });
  $("dl-scene").addEventListener("click", () => state.scene && save(new Blob([JSON.stringify(state.scene, null, 1) + "\n"], { type: "application/json" }), `${state.scene.name}.json`));
  $("dl-result").addEventListener("click", () => state.resultText && save(new Blob([state.resultText], { type: "application/json" }), `${state.resultScene.name}-result.json`));
  $("dl-png").addEventListener("click", () => picture("png"));
  $("dl-gif").addEventListener("click", () => picture("gif"));
  $("dl-transcript").addEventListener("click", async () => {
    try { save(new Blob([await getText(`/api/runs/${state.run.id}/transcript`)]), `${state.resultScene.name}-transcript.jsonl`); }
    catch (err) { $("download-status").textContent = `✗ ${err.message}`; }
  });
  new ResizeObserver(() => redraw()).observe($("canvas-wrap"));
}

async function start() {
  wire();
  try {
    const [options, scenes, health] = await Promise.all([getJSON("/api/options"), getJSON("/api/scenes"), getJSON("/api/health")]);
    state.options = options;
    $("server-status").textContent = `parkmind ${health.version} · ${health.workers} worker(s)`;
    const byFamily = {};
    for (const s of scenes.builtin) (byFamily[s.family] ||= []).push(s);
    for (const [family, list] of Object.entries(byFamily)) {
      const group = document.createElement("optgroup");
      group.label = family;
      for (const s of list) { const o = new Option(s.name, s.name); o.title = s.description; group.append(o); }
      $("builtin-select").append(group);
    }
    if (scenes.tpcap.length) {
      $("tpcap-label").hidden = false;
      for (const name of scenes.tpcap) $("tpcap-select").append(new Option(name, name));
    }
    buildPlanForm();
    editor.setTool("select");
    let draft = null;
    try { draft = JSON.parse(localStorage.getItem(DRAFT_KEY) || "null"); } catch { draft = null; }
    if (draft && draft.workspace) setScene(draft);
    else if (options.default_scene) await openBuiltin(options.default_scene);
    document.body.dataset.ready = "true";
  } catch (err) {
    showValidation(`✗ cannot reach the parkmind server: ${err.message}`, "error");
  }
}

start();
