// spatula-monitor's page: one card per robot, redrawn from the server's event stream
// (/events, one "robot" event per changed card). No library, nothing from outside.
"use strict";

const SVG = "http://www.w3.org/2000/svg";
// Object colours, as `spatula plan --svg` has them (Tableau 10), and the ink.
const PALETTE = ["#4e79a7", "#f28e2b", "#59a14f", "#e15759", "#b07aa1", "#76b7b2",
  "#edc948", "#9c755f", "#ff9da7", "#bab0ac"];
const INK = "#1a1a1a";
const PANEL_W = 340, PANEL_H = 260, PAD = 18;

const config = { allow_goals: false, units_per_metre: 100 };
const cards = new Map();

function el(tag, attrs, text) {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs || {})) e.setAttribute(k, v);
  if (text !== undefined) e.textContent = text;
  return e;
}

function svg(tag, attrs, text) {
  const e = document.createElementNS(SVG, tag);
  for (const [k, v] of Object.entries(attrs || {})) e.setAttribute(k, v);
  if (text !== undefined) e.textContent = text;
  return e;
}

function darker(hex, k) {
  const v = parseInt(hex.slice(1), 16);
  const ch = (s) => Math.round(((v >> s) & 255) * k).toString(16).padStart(2, "0");
  return "#" + ch(16) + ch(8) + ch(0);
}

function fmt(v, digits) {
  return typeof v === "number" ? v.toFixed(digits) : "–";
}

function ms(us) {
  return typeof us === "number" ? (us / 1000).toFixed(1) + " ms" : "–";
}

function clock(at) {
  return at ? new Date(at).toLocaleTimeString() : "";
}

// One colour per object name, stable for the card (sorted names).
function colours(card) {
  const names = new Set();
  for (const t of Object.values(card.tables || {})) for (const o of t.objects || []) names.add(o.name);
  for (const p of (card.plan && card.plan.placements) || []) if (p.object) names.add(p.object);
  const sorted = [...names].sort();
  const map = new Map();
  sorted.forEach((n, i) => map.set(n, PALETTE[i % PALETTE.length]));
  return (n) => map.get(n) || "#a0a0a0";
}

// The supports to draw: observed or placed on, by name.
function supports(card) {
  const s = new Set(Object.keys(card.tables || {}));
  for (const p of (card.plan && card.plan.placements) || []) s.add(p.support);
  return [...s].sort();
}

function drawTable(card, support, colourOf) {
  const upm = config.units_per_metre;
  const table = (card.tables || {})[support];
  const objects = (table && table.objects) || [];
  const progress = card.progress || {};
  const placements = ((card.plan && card.plan.placements) || [])
    .filter((p) => p.support === support)
    .map((p) => ({ ...p, mx1: p.x1 / upm, mx2: p.x2 / upm, my1: p.y1 / upm, my2: p.y2 / upm }));
  // The support's extent is not on the wire: from its origin to what stands or goes on it.
  let xmin = 0, ymin = 0, xmax = 0.1, ymax = 0.1;
  for (const o of objects) {
    xmin = Math.min(xmin, o.x1); ymin = Math.min(ymin, o.y1);
    xmax = Math.max(xmax, o.x2); ymax = Math.max(ymax, o.y2);
  }
  for (const p of placements) {
    xmin = Math.min(xmin, p.mx1); ymin = Math.min(ymin, p.my1);
    xmax = Math.max(xmax, p.mx2); ymax = Math.max(ymax, p.my2);
  }
  xmax += 0.04; ymax += 0.04;
  const s = Math.min(PANEL_W / (xmax - xmin), PANEL_H / (ymax - ymin));
  const w = (xmax - xmin) * s + 2 * PAD, h = (ymax - ymin) * s + 2 * PAD;
  const X = (x) => PAD + (x - xmin) * s;
  const Y = (y) => PAD + (ymax - y) * s; // y up
  const root = svg("svg", { width: w.toFixed(0), height: h.toFixed(0), viewBox: `0 0 ${w.toFixed(1)} ${h.toFixed(1)}`,
    class: "table", "data-support": support, "font-size": "10" });
  const defs = svg("defs");
  const marker = svg("marker", { id: `arrow-${card.name}-${support}`, viewBox: "0 0 10 10", refX: "9", refY: "5",
    markerWidth: "7", markerHeight: "7", orient: "auto-start-reverse" });
  marker.appendChild(svg("path", { d: "M0,0 L10,5 L0,10 z", fill: INK }));
  defs.appendChild(marker);
  root.appendChild(defs);
  root.appendChild(svg("rect", { x: X(xmin), y: Y(ymax), width: (xmax - xmin) * s, height: (ymax - ymin) * s,
    fill: "#f4f1ea", stroke: "#8a8a8a", "stroke-width": "1" }));
  // A 10 cm grid.
  for (let gx = Math.ceil(xmin * 10) / 10; gx <= xmax; gx += 0.1) {
    root.appendChild(svg("line", { x1: X(gx), x2: X(gx), y1: Y(ymin), y2: Y(ymax), stroke: "#e2ddd2" }));
  }
  for (let gy = Math.ceil(ymin * 10) / 10; gy <= ymax; gy += 0.1) {
    root.appendChild(svg("line", { x1: X(xmin), x2: X(xmax), y1: Y(gy), y2: Y(gy), stroke: "#e2ddd2" }));
  }
  root.appendChild(svg("text", { x: X(xmin), y: h - 4, fill: "#777" }, "0"));
  root.appendChild(svg("text", { x: X(xmax), y: h - 4, fill: "#777", "text-anchor": "end" },
    `${(xmax * 100).toFixed(0)} cm`));
  const moves = new Map(); // object → its placement not yet done
  for (const p of placements) {
    const done = progress[p.action] === "succeeded";
    if (!done && p.object) moves.set(p.object, p);
    const c = colourOf(p.object);
    const g = svg("g", { class: done ? "placement done" : "placement", "data-object": p.object || "",
      "data-action": p.action, "data-x1": p.mx1.toFixed(3), "data-x2": p.mx2.toFixed(3),
      "data-y1": p.my1.toFixed(3), "data-y2": p.my2.toFixed(3) });
    g.appendChild(svg("title", {}, `${p.object}: the plan puts it here (${p.action}), x [${p.x1}, ${p.x2}], y [${p.y1}, ${p.y2}]`));
    g.appendChild(svg("rect", { x: X(p.mx1), y: Y(p.my2), width: (p.mx2 - p.mx1) * s, height: (p.my2 - p.my1) * s,
      fill: c, "fill-opacity": "0.15", stroke: darker(c, 0.7), "stroke-width": "1.3", "stroke-dasharray": "4 3" }));
    root.appendChild(g);
  }
  const planned = new Set(placements.map((p) => p.object));
  for (const o of objects) {
    const c = colourOf(o.name);
    const moved = planned.has(o.name);
    const g = svg("g", { class: moved ? "object moved" : "object", "data-object": o.name,
      "data-x1": o.x1.toFixed(3), "data-x2": o.x2.toFixed(3), "data-y1": o.y1.toFixed(3), "data-y2": o.y2.toFixed(3) });
    g.appendChild(svg("title", {}, `${o.name} (${o.concept}) seen at x [${fmt(o.x1 * 100, 1)}, ${fmt(o.x2 * 100, 1)}] cm, ` +
      `y [${fmt(o.y1 * 100, 1)}, ${fmt(o.y2 * 100, 1)}] cm${moved ? " (moved by the plan)" : ""}`));
    g.appendChild(svg("rect", { x: X(o.x1), y: Y(o.y2), width: Math.max(1, (o.x2 - o.x1) * s),
      height: Math.max(1, (o.y2 - o.y1) * s), rx: "1.5", fill: c, "fill-opacity": "0.85",
      stroke: moved ? INK : darker(c, 0.6), "stroke-width": moved ? "2.5" : "1" }));
    const label = svg("text", { x: X((o.x1 + o.x2) / 2), y: Y((o.y1 + o.y2) / 2), "text-anchor": "middle",
      "dominant-baseline": "middle", "font-weight": "bold", fill: INK }, o.name);
    if ((o.y2 - o.y1) > (o.x2 - o.x1) * 1.5) {
      label.setAttribute("transform", `rotate(-90 ${X((o.x1 + o.x2) / 2)} ${Y((o.y1 + o.y2) / 2)})`);
    }
    g.appendChild(label);
    root.appendChild(g);
    const p = moves.get(o.name);
    if (p) {
      const cx = (o.x1 + o.x2) / 2, cy = (o.y1 + o.y2) / 2;
      const tx = (p.mx1 + p.mx2) / 2, ty = (p.my1 + p.my2) / 2;
      if (Math.hypot(tx - cx, ty - cy) > 0.01) {
        root.appendChild(svg("line", { class: "move", "data-object": o.name, x1: X(cx), y1: Y(cy), x2: X(tx), y2: Y(ty),
          stroke: INK, "stroke-width": "1.2", "marker-end": `url(#arrow-${card.name}-${support})` }));
      }
    }
  }
  const fig = el("figure");
  fig.appendChild(root);
  fig.appendChild(el("figcaption", {}, `${support}` + (table ? ` · observation ${table.seq}` : " · not observed yet")));
  return fig;
}

function drawTimeline(card) {
  const plan = card.plan;
  const box = el("div", { class: "timeline" });
  if (!plan) {
    box.appendChild(el("h3", {}, "No plan yet"));
    return box;
  }
  const actions = plan.actions || [];
  const progress = card.progress || {};
  const done = actions.filter((a) => progress[a.id] === "succeeded").length;
  // (The incarnation is a 64-bit number, more than a JS number holds exactly: not shown.)
  box.appendChild(el("h3", {}, `Plan ${plan.plan_id} (from observation ${plan.observation_seq}): ` +
    `${actions.length} action${actions.length === 1 ? "" : "s"}, ${done} done`));
  const sched = plan.schedule || {};
  let end = 1;
  for (const a of actions) if (sched[a.id]) end = Math.max(end, sched[a.id].end);
  const LABEL = 230, W = 720, ROW = 20;
  const width = W - LABEL - 10;
  const root = svg("svg", { width: W, height: actions.length * ROW + 22, class: "plan", "font-size": "11" });
  actions.forEach((a, i) => {
    const st = progress[a.id];
    const state = st === "succeeded" ? "done" : st === "failed" ? "failed" : a.id === card.running ? "running" : "todo";
    const g = svg("g", { class: `action ${state}`, "data-id": a.id, "data-state": state });
    const y = i * ROW + 4;
    const slot = sched[a.id] || { start: 0, end: 0 };
    const x1 = LABEL + (slot.start / end) * width, x2 = LABEL + (slot.end / end) * width;
    const mark = state === "done" ? "✓" : state === "failed" ? "✗" : state === "running" ? "▶" : "·";
    g.appendChild(svg("text", { x: 2, y: y + 12, class: "mark", fill: state === "done" ? "#2e7d32" : state === "failed" ? "#c62828" : state === "running" ? "#e8871e" : "#999",
      "font-weight": "bold" }, mark));
    g.appendChild(svg("text", { x: 16, y: y + 12, fill: INK, "font-weight": state === "running" ? "bold" : "normal" },
      `${a.id} ${a.name}(${(a.args || []).join(", ")})`));
    g.appendChild(svg("rect", { x: x1, y: y, width: Math.max(2, x2 - x1), height: ROW - 6, rx: "2",
      fill: state === "done" ? "#a5d6a7" : state === "running" ? "#e8871e" : state === "failed" ? "#ef9a9a" : "#cfd8dc",
      stroke: state === "running" ? "#a35400" : "#78909c", "stroke-width": state === "running" ? "2" : "0.8" }));
    root.appendChild(g);
  });
  const axisY = actions.length * ROW + 16;
  root.appendChild(svg("text", { x: LABEL, y: axisY, fill: "#777" }, "t = 0"));
  root.appendChild(svg("text", { x: LABEL + width, y: axisY, fill: "#777", "text-anchor": "end" }, `t = ${end}`));
  box.appendChild(root);
  return box;
}

function drawStatus(card) {
  const s = card.status, b = card.bridge || {};
  const box = el("div", { class: "status-box" });
  box.appendChild(el("h3", {}, "Planner status"));
  const dl = el("dl", { class: "status" });
  const row = (field, label, value) => {
    dl.appendChild(el("dt", {}, label));
    dl.appendChild(el("dd", { "data-field": field }, value === undefined || value === null ? "–" : String(value)));
  };
  const v = (k) => (s ? s[k] : undefined);
  row("plans", "plans (current)", v("plan_id"));
  row("replans", "replans", v("replans"));
  row("kept", "kept", v("plans_kept"));
  row("observations", "observations", v("observations"));
  row("rejected", "rejected (planner)", v("rejected"));
  row("out_of_order", "out of order", v("out_of_order"));
  row("dropped", "dropped in transport", v("dropped"));
  row("bridge_rejected", "refused by the bridge", b.rejected);
  row("running", "running action", runningText(card));
  row("p50", "obs→plan p50", ms(v("latency_p50_us")));
  row("p99", "obs→plan p99", ms(v("latency_p99_us")));
  row("search", "search share", s ? `${(s.search_permille / 10).toFixed(1)} % of ${s.latency_plans} plans` : "–");
  box.appendChild(dl);
  if (s && s.last_reason) box.appendChild(el("p", { class: "reason" }, `last: ${s.last_reason}`));
  return box;
}

function runningText(card) {
  if (!card.running || !card.plan) return "none";
  const a = (card.plan.actions || []).find((x) => x.id === card.running);
  return a ? `${a.id} ${a.name}(${(a.args || []).join(", ")})` : card.running;
}

function goalForm(name) {
  const form = el("form", { class: "goal-form", "data-robot": name });
  form.appendChild(el("strong", {}, "Goal:"));
  const op = el("select", { name: "op" });
  op.appendChild(el("option", { value: "add" }, "add"));
  op.appendChild(el("option", { value: "withdraw" }, "withdraw"));
  form.appendChild(op);
  form.appendChild(el("label", {}, "id "));
  form.appendChild(el("input", { name: "id", type: "number", min: "0", value: "100", required: "" }));
  form.appendChild(el("input", { name: "predicate", placeholder: "predicate, e.g. on", size: "10" }));
  form.appendChild(el("input", { name: "args", placeholder: "arguments, e.g. cup1 table1", size: "22" }));
  form.appendChild(el("button", { type: "submit" }, "Send"));
  const result = el("p", { class: "goal-result" });
  form.addEventListener("submit", async (ev) => {
    ev.preventDefault();
    const f = new FormData(form);
    const body = { robot: name, op: f.get("op"), id: Number(f.get("id")) };
    if (body.op === "add") {
      body.predicate = String(f.get("predicate") || "").trim();
      body.args = String(f.get("args") || "").split(/[\s,]+/).filter((x) => x);
    }
    result.className = "goal-result";
    result.textContent = "sending…";
    try {
      const r = await fetch("/api/goal", { method: "POST", headers: { "Content-Type": "application/json" }, body: JSON.stringify(body) });
      const j = await r.json().catch(() => ({}));
      if (r.ok) {
        result.textContent = `sent on ${j.key}: ${JSON.stringify(j.sent)} — the bridge checks it; a refusal shows below`;
      } else {
        result.className = "goal-result bad";
        result.textContent = `not sent (${r.status}): ${j.error || r.statusText}`;
      }
    } catch (e) {
      result.className = "goal-result bad";
      result.textContent = `not sent: ${e}`;
    }
  });
  const box = el("div", { class: "goals" });
  box.appendChild(form);
  box.appendChild(result);
  return box;
}

function cardFor(name) {
  let c = cards.get(name);
  if (c) return c;
  const section = el("section", { class: "card", id: `robot-${name}`, "data-robot": name });
  const parts = {};
  for (const k of ["head", "tables", "timeline", "status", "errors"]) {
    parts[k] = el(k === "errors" ? "ul" : "div", { class: k });
    section.appendChild(parts[k]);
  }
  if (config.allow_goals) {
    section.appendChild(goalForm(name));
    parts.refusals = el("ul", { class: "refusals" });
    section.appendChild(parts.refusals);
  }
  c = { section, parts };
  cards.set(name, c);
  const main = document.getElementById("fleet");
  const empty = document.getElementById("empty");
  if (empty) empty.remove();
  // Cards in name order.
  const after = [...cards.keys()].sort().find((n) => n > name);
  main.insertBefore(section, after ? cards.get(after).section : null);
  return c;
}

function render(card) {
  const { section, parts } = cardFor(card.name);
  section.classList.toggle("gone", !card.alive);
  section.dataset.alive = String(card.alive);
  section.dataset.version = String(card.version);
  const head = el("div", { class: "head" });
  head.appendChild(el("h2", {}, card.name));
  const state = card.status ? card.status.state : "no status";
  head.appendChild(el("span", { class: `badge ${state}`, "data-field": "state" }, state));
  head.appendChild(el("span", { class: "liveliness liveness" },
    card.alive ? "bridge up" : `gone since ${clock(card.gone_at_ms)} — last state kept`));
  parts.head.replaceWith(head);
  parts.head = head;

  const colourOf = colours(card);
  const tables = el("div", { class: "tables" });
  for (const s of supports(card)) tables.appendChild(drawTable(card, s, colourOf));
  if (!tables.childElementCount) tables.appendChild(el("p", { class: "reason" }, "No observation yet"));
  parts.tables.replaceWith(tables);
  parts.tables = tables;

  const timeline = drawTimeline(card);
  parts.timeline.replaceWith(timeline);
  parts.timeline = timeline;

  const status = drawStatus(card);
  parts.status.replaceWith(status);
  parts.status = status;

  const errors = el("ul", { class: "errors" });
  for (const e of card.errors || []) errors.appendChild(el("li", {}, `${clock(e.at_ms)} ${e.what}`));
  if (card.error_count > (card.errors || []).length) {
    errors.appendChild(el("li", {}, `(${card.error_count} errors in all; the latest shown)`));
  }
  section.classList.toggle("has-errors", (card.error_count || 0) > 0);
  parts.errors.replaceWith(errors);
  parts.errors = errors;

  if (parts.refusals) {
    const refusals = el("ul", { class: "refusals" });
    for (const r of card.goal_refusals || []) {
      refusals.appendChild(el("li", {}, `goal ${r.id === undefined ? "?" : r.id} refused by the bridge: ${r.reason || JSON.stringify(r)}`));
    }
    const b = card.bridge || {};
    if (b.goals_refused !== undefined) {
      refusals.appendChild(el("li", { class: "counts" }, `bridge: ${b.goals || 0} goals handed to the planner, ${b.goals_refused} refused (at its last state answer)`));
    }
    // A robot that is gone takes no goal.
    const form = section.querySelector("form.goal-form");
    if (form) {
      for (const x of form.elements) x.disabled = !card.alive;
    }
    parts.refusals.replaceWith(refusals);
    parts.refusals = refusals;
  }
}

function connect() {
  const conn = document.getElementById("conn");
  const events = new EventSource("/events");
  events.onopen = () => { conn.textContent = "live"; conn.className = "conn live"; };
  events.onerror = () => { conn.textContent = "monitor unreachable, retrying…"; conn.className = "conn down"; };
  events.addEventListener("robot", (ev) => {
    try {
      render(JSON.parse(ev.data));
    } catch (e) {
      console.error("bad card", e);
    }
  });
}

fetch("/api/config")
  .then((r) => r.json())
  .then((c) => Object.assign(config, c))
  .catch(() => {})
  .finally(() => {
    document.getElementById("mode").textContent = config.allow_goals ? "goals allowed" : "read-only";
    connect();
  });
