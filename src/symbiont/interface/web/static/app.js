// The Presenter/Interpreter in the browser: the run's bus messages in, the person's actions out.
// The page's state is built from the messages alone (the same JSON as the event log), so a
// reload or a late browser shows the same thing. No framework, nothing fetched from elsewhere.
"use strict";

const $ = (id) => document.getElementById(id);
const el = (tag, attrs = {}, ...children) => {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs)) {
    if (k === "text") e.textContent = v;
    else if (k === "class") e.className = v;
    else if (k.startsWith("data-") || k === "role" || k.startsWith("aria-")) e.setAttribute(k, v);
    else e[k] = v;
  }
  for (const c of children) e.append(c);
  return e;
};
const fmt = (s) => (typeof s === "number" ? s.toFixed(1) : "–");
const BENCH = new URLSearchParams(location.search).has("bench");

const S = {
  config: {}, control: { you: false }, state: "connecting", job: "",
  steps: [],            // [{n, action, emt, subtask}] of the current plan, numbered
  subtasks: [],         // [{id, name, elements, first}] in plan order
  assignments: {},      // subtask id -> assignment
  done: new Set(), current: null, started: {}, bars: [],
  world: new Set(), changed: null,
  pending: {},          // correlation id -> request (ApprovalRequested, HumanDecisionRequested)
  discrepancy: {},      // subtask id -> the last Discrepancy
  incidents: [], t: 0, t0: null, expected: null, finished: false, overrides: {},
  stepBase: 0, summary: null, files: {}, names: {},
  readings: null,       // the latest "readings" frame: each sensor's latest, throttled by the server
};

// -- the connection -----------------------------------------------------------------------

let ws = null;
function connect() {
  ws = new WebSocket((location.protocol === "https:" ? "wss://" : "ws://") + location.host + "/ws");
  ws.onmessage = (ev) => { for (const m of JSON.parse(ev.data)) receive(m); scheduleRender(); };
  ws.onclose = () => {
    if (S.finished) { notice("the run has ended and its server has stopped"); return; }
    setState("disconnected"); render(); setTimeout(reconnect, 1000);
  };
}
function reconnect() { if (ws.readyState === WebSocket.CLOSED) { reset(); connect(); } }
function reset() {
  Object.assign(S, { steps: [], subtasks: [], assignments: {}, done: new Set(), current: null,
    started: {}, bars: [], world: new Set(), changed: null, pending: {}, discrepancy: {},
    incidents: [], stepBase: 0, names: {}, readings: null });
  $("plan").replaceChildren(); $("incidents").replaceChildren();
}
function send(action) {
  if (!S.control.you) { notice("this browser is read-only"); return; }
  ws.send(JSON.stringify(action));
}

// -- messages in --------------------------------------------------------------------------

let dirty = { plan: false, status: false, world: false, gantt: false, incidents: false };
let frame = 0, acks = [];
function scheduleRender() { if (!frame) frame = requestAnimationFrame(() => { frame = 0; render(); }); }

function receive(m) {
  if (m.ui) return interfaceFrame(m);
  if (typeof m.time_s === "number") S.t = Math.max(S.t, m.time_s);
  const h = HANDLERS[m.type];
  if (h) h(m);
  if (BENCH && typeof m.seq === "number") acks.push(m.seq);
}

function interfaceFrame(m) {
  if (m.ui === "hello") {
    S.config = m.config; S.control = m.control; S.job = m.config.job || "";
    if (m.files) S.files = m.files;
  } else if (m.ui === "control") {
    const had = S.control.you; S.control = m.control;
    notice(m.control.you ? "this browser now controls the run"
      : (had ? "another browser took control: this one is read-only now" : ""));
  } else if (m.ui === "notice") notice(m.text);
  else if (m.ui === "summary") { S.summary = m.summary; S.files = m.files; S.finished = true; }
  else if (m.ui === "readings") {
    if (S.readings && m.received < S.readings.received) return;   // an older frame overtaken
    S.readings = m; S.t = Math.max(S.t, m.now_s);
  }
}

function setState(s) { S.state = s; }

const HANDLERS = {
  RunStarted(m) { S.job = m.job; setState("planning"); },
  PlanRequested() { setState("planning"); },
  PlanReady(m) { setPlan(m.plan, withContinuing(m), m.task_tree, 0); },
  PlanFailed(m) { setState("aborted"); addIncident({ kind: "no plan", text: m.reason }); },
  AllocationRequested(m) { for (const st of m.task_tree.subtasks) S.names[st.id] = st.elements.join(" + "); },
  AllocationProposed(m) {
    for (const a of m.assignments) S.assignments[a.subtask_id] = a;
    if (S.expected === null) S.expected = m.expected_makespan_s;
  },
  ApprovalRequested(m) { S.pending[m.correlation_id] = m; S.overrides = {}; setState("awaiting approval"); },
  AllocationApproved(m) { delete S.pending[m.correlation_id]; setState("running"); if (S.t0 === null) S.t0 = m.time_s; },
  AllocationRejected(m) { delete S.pending[m.correlation_id]; },
  HumanDecisionRequested(m) { S.pending[m.correlation_id] = m; setState("waiting for the human"); },
  HumanDecision(m) {
    const q = S.pending[m.correlation_id]; delete S.pending[m.correlation_id];
    setState("running");
    const inc = [...S.incidents].reverse().find((i) => q && i.subtask === q.subtask_id && !i.decision);
    if (inc) { inc.decision = m.decision; dirty.incidents = true; }
  },
  Dispatch(m) {
    S.current = { id: m.subtask_id, resource: m.resource, expected: m.expected_s, elements: m.elements,
      attempt: m.attempt, since: m.time_s };
    if (!Object.keys(S.pending).length) setState("running");
    dirty.status = true;
  },
  SubtaskStarted(m) { S.started[m.subtask_id] = { resource: m.resource, t: m.time_s }; },
  SubtaskCompleted(m) {
    const st = S.started[m.subtask_id];
    if (st) S.bars.push({ id: m.subtask_id, resource: m.resource, start: st.t, end: m.time_s, outcome: m.outcome });
    delete S.started[m.subtask_id]; dirty.gantt = true;
  },
  SubtaskFailed(m) {
    const st = S.started[m.subtask_id];
    if (st) S.bars.push({ id: m.subtask_id, resource: m.resource, start: st.t, end: m.time_s, outcome: "failed" });
    delete S.started[m.subtask_id]; dirty.gantt = true;
    if (S.current && S.current.id === m.subtask_id) S.current = null;
    addIncident({ kind: "failed", subtask: m.subtask_id, t: m.time_s, text: `subtask ${m.subtask_id} failed on ${m.resource}: ${m.reason}` });
  },
  SubtaskInterrupted(m) {
    const st = S.started[m.subtask_id];
    if (st) S.bars.push({ id: m.subtask_id, resource: m.resource, start: st.t, end: m.time_s, outcome: "interrupted" });
    delete S.started[m.subtask_id]; dirty.gantt = true;
    if (S.current && S.current.id === m.subtask_id) S.current = null;
  },
  WorldModelUpdated(m) {
    for (const d of m.deleted) deleteMatching(d);
    for (const a of m.added) S.world.add(a);
    if (m.subtask_id !== null && m.subtask_id !== undefined) {
      S.done.add(m.subtask_id);
      if (S.current && S.current.id === m.subtask_id) S.current = null;
      dirty.status = true;
    }
    if (m.sender !== "executive" || m.subtask_id !== null) S.changed = { added: m.added, deleted: m.deleted, subtask: m.subtask_id };
    dirty.world = true;
  },
  Discrepancy(m) {
    S.discrepancy[m.subtask_id] = m;
    addIncident({ kind: m.check, subtask: m.subtask_id, t: m.time_s,
      text: `${m.check} condition ${m.condition} does not hold in subtask ${m.subtask_id} (${m.resource})` +
        (m.suspects.length ? `; suspect sensors ${m.suspects.join(", ")}` : "") });
  },
  Overrun(m) {
    addIncident({ kind: "time", subtask: m.subtask_id, t: m.time_s,
      text: `subtask ${m.subtask_id} (${m.resource}): ${fmt(m.elapsed_s)} s elapsed, ${fmt(m.expected_s)} s expected` });
  },
  PlanRevised(m) {
    const inc = [...S.incidents].reverse().find((i) => !i.recovery);
    if (inc) { inc.recovery = revisionText(m.kind, m.reason); dirty.incidents = true; }
    const old = S.steps.filter((s) => !S.done.has(s.subtask)).map((s) => s.action);
    const base = S.steps.filter((s) => S.done.has(s.subtask));
    for (const a of m.assignments) S.assignments[a.subtask_id] = a;
    setPlan(m.plan, withContinuing(m), m.task_tree, base.length, base);
    showDiff(m.kind, m.reason, old, m.plan);
  },
  JobCompleted(m) { setState("completed"); S.current = null; },
  JobAborted(m) { setState("aborted"); S.current = null; addIncident({ kind: "aborted", t: m.time_s, text: m.reason }); },
  OperatorAction(m) {},
};

function withContinuing(m) {
  // the EMT's CONTINUING CONDITIONS travel as spans of rows (1-based, inclusive), newest first
  const spans = (m.continuing_spans || []).slice().sort((a, b) => b.first - a.first);
  return m.emt.map((row, i) => ({ ...row, continuing: row.continuing ||
    spans.filter((sp) => sp.first <= i + 1 && i + 1 <= sp.last).map((sp) => sp.condition) }));
}

function deleteMatching(pattern) {
  // a DELETE list entry may carry "-" for any argument (Inserted(Casing1,-))
  if (S.world.has(pattern)) { S.world.delete(pattern); return; }
  if (!pattern.includes("-")) return;
  const [name, rest] = [pattern.split("(")[0], pattern.slice(pattern.indexOf("(") + 1, -1)];
  const args = rest.split(",");
  for (const c of [...S.world]) {
    if (c.split("(")[0] !== name || !c.includes("(")) continue;
    const cargs = c.slice(c.indexOf("(") + 1, -1).split(",");
    if (cargs.length === args.length && args.every((a, i) => a === "-" || a === cargs[i])) S.world.delete(c);
  }
}

function setPlan(plan, emt, tree, base, kept = []) {
  S.stepBase = base;
  const steps = kept.slice();
  let i = 0;
  S.subtasks = kept.length ? S.subtasks.filter((s) => S.done.has(s.id)) : [];
  for (const st of tree.subtasks) {
    S.subtasks.push({ id: st.id, name: st.name, elements: st.elements, first: base + i + 1 });
    for (const e of st.elements) { steps.push({ n: base + i + 1, action: e, emt: emt[i], subtask: st.id }); i++; }
  }
  S.steps = steps; dirty.plan = true;
}

// A revision's reason often begins with its kind already ("kernel: dropped(Lever): ..."):
// said once, not "kernel: kernel: ...".
function revisionText(kind, reason) {
  return reason.startsWith(`${kind}:`) ? reason : `${kind}: ${reason}`;
}

function showDiff(kind, reason, old, now) {
  const ul = $("revision-diff"); ul.replaceChildren();
  const a = new Set(now), b = new Set(old);
  for (const s of now) if (!b.has(s)) ul.append(el("li", { class: "add", text: "+ " + s }));
  for (const s of old) if (!a.has(s)) ul.append(el("li", { class: "del", text: "− " + s }));
  if (!ul.children.length) ul.append(el("li", { text: "the same steps, allocated anew" }));
  $("revision-note").textContent = revisionText(kind, reason);
  $("revision").hidden = false;
}

function addIncident(i) { S.incidents.push(i); dirty.incidents = true; }

// -- rendering ----------------------------------------------------------------------------

const STATE_MARK = { planning: "…", "awaiting approval": "?", running: "▶", "waiting for the human": "?",
  completed: "✓", aborted: "✗", disconnected: "!", connecting: "…" };

function render() {
  $("job").textContent = S.job || "Symbiont";
  document.title = `${S.state} · ${S.job || "Symbiont"}`;
  const badge = $("job-state");
  badge.textContent = S.state;
  badge.dataset.mark = STATE_MARK[S.state] || "";
  badge.className = "badge s-" + S.state.replace(/ /g, "-");
  const elapsed = S.t0 === null ? 0 : S.t - S.t0;
  $("elapsed").textContent = fmt(elapsed);
  $("expected").textContent = fmt(S.expected);
  $("done-count").textContent = S.done.size;
  $("subtask-count").textContent = new Set(S.steps.map((s) => s.subtask)).size;
  const total = S.steps.length ? new Set(S.steps.map((s) => s.subtask)).size : 1;
  $("progress").value = S.state === "completed" ? 1 : Math.min(1, S.done.size / total);
  renderControl();
  renderApproval();
  renderQuestion();
  renderWork();
  for (const [flag, part] of [["plan", renderPlan], ["status", renderStatus], ["gantt", renderGantt],
    ["world", renderWorld], ["incidents", renderIncidents], [null, renderSensors], [null, renderSummary]]) {
    if (flag === "status" && dirty.plan) continue;
    if (flag && !dirty[flag]) continue;
    try { part(); } catch (e) { console.error(e); }   // one part's failure leaves the others live
  }
  dirty = { plan: false, status: false, world: false, gantt: false, incidents: false };
  if (acks.length) { ws.send(JSON.stringify({ action: "_ack", seqs: acks })); acks = []; }
  const ro = !S.control.you;
  for (const b of document.querySelectorAll("button[data-control], select[data-control]")) if (b.disabled !== ro) b.disabled = ro;
}

function renderControl() {
  const box = $("control");
  if (S.control.you) { box.replaceChildren(el("span", { text: "● You control this run" })); box.className = "control you"; return; }
  const take = el("button", { type: "button", text: "Take control", "data-testid": "take-control" });
  take.onclick = () => ws.send(JSON.stringify({ action: "take-control" }));
  box.replaceChildren(el("span", { text: "Read-only: another browser controls this run. " }), take);
  box.className = "control readonly";
}

let approvalShown = null;
function renderApproval() {
  const req = Object.values(S.pending).find((r) => r.type === "ApprovalRequested");
  $("approval").hidden = !req;
  if (!req) { approvalShown = null; return; }
  if (approvalShown === req.correlation_id) return;
  approvalShown = req.correlation_id;
  const rows = $("approval-rows"); rows.replaceChildren();
  const names = S.names;
  for (const a of req.assignments) {
    const sel = el("select", { "data-testid": `override-${a.subtask_id}`, "data-control": "1", "aria-label": `resource of subtask ${a.subtask_id}` });
    const choices = [a.resource, ...(a.alternative ? [a.alternative] : [])];
    for (const r of choices) sel.append(el("option", { value: r, text: r === a.resource ? `${r} (proposed)` : r }));
    sel.onchange = () => {
      if (sel.value === a.resource) delete S.overrides[a.subtask_id]; else S.overrides[a.subtask_id] = sel.value;
      tr.classList.toggle("overridden", sel.value !== a.resource);
      mark.textContent = sel.value !== a.resource ? " overridden" : "";
    };
    const mark = el("span", { class: "mark" });
    const tr = el("tr", {}, el("td", { text: a.subtask_id }), el("td", { text: names[a.subtask_id] || "" }),
      el("td", {}, sel, mark), el("td", { text: fmt(a.expected_s) }),
      el("td", { text: a.alternative ? `${a.alternative} ${fmt(a.alternative_s)}` : "none can" }), el("td", { text: a.reason }));
    rows.append(tr);
  }
  $("approval-note").textContent = `${req.assignments.length} subtasks, expected makespan ${fmt(req.expected_makespan_s)} s` +
    (req.sender === "automated_monitor" ? " (the revised plan)" : "") + ". Change a resource, then approve.";
}

function renderQuestion() {
  const q = Object.values(S.pending).find((r) => r.type === "HumanDecisionRequested");
  $("question").hidden = !q;
  if (!q) return;
  $("question-problem").textContent = q.problem;
  const facts = $("question-facts"); facts.replaceChildren();
  const step = S.subtasks.find((s) => s.id === q.subtask_id);
  const add = (k, v) => { facts.append(el("dt", { text: k }), el("dd", { text: v })); };
  const name = q.name || (step ? step.elements.join(" + ") : "");
  add("subtask", `${q.label || q.subtask_id}${name ? " " + name : ""} (${q.resource})`);
  if (q.condition) add(q.check ? `${q.check} condition` : "condition", q.condition);
  add("at", `${fmt(q.time_s)} s`);
  if (q.expected_s) add("time", `${fmt(q.elapsed_s || 0)} s of ${fmt(q.expected_s)} s expected`);
  const box = $("question-readings"); box.replaceChildren();
  const head = (...names) => el("thead", {}, el("tr", {}, ...names.map((n) => el("th", { text: n }))));
  if (q.readings && q.readings.length) {   // the Monitor's own account (issue 10)
    const tb = el("tbody");
    for (const r of q.readings)
      tb.append(el("tr", { class: r.agrees ? "" : "disagrees" }, el("td", { text: r.sensor }),
        el("td", { text: r.expected }), el("td", { text: r.actual }),
        el("td", { text: r.agrees ? "agrees" : "✗ disagrees" })));
    box.append(el("p", { text: "Sensor readings:" }), el("table", {}, head("sensor", "expected", "actual", ""), tb));
  } else {
    const d = S.discrepancy[q.subtask_id];
    if (d && (!q.condition || d.condition === q.condition)) {
      const tb = el("tbody");
      for (const r of d.actual) {
        const valid = d.expected.map((set) => (set.find((e) => e.sensor === r.sensor) || { expected: "–" }).expected).join(" or ");
        tb.append(el("tr", {}, el("td", { text: r.sensor }), el("td", { text: Array.isArray(r.value) ? r.value.join(", ") : String(r.value) }), el("td", { text: valid })));
      }
      box.append(el("p", { text: "Sensor readings:" }), el("table", {}, head("sensor", "reading", "valid readings (any one set)"), tb));
    }
  }
  const offered = q.options || ["ignore", "reallocate", "replan"];
  const said = Object.fromEntries((q.choices || []).map((c) => [c.decision, c]));
  for (const b of document.querySelectorAll("#question button")) {
    const decision = b.dataset.decision;
    b.dataset.control = "1";
    b.hidden = !offered.includes(decision);
    b.closest("li").hidden = b.hidden;   // a choice that cannot act is not shown (issue 10)
    const c = said[decision], explain = $(`explain-${decision}`);
    if (!explain.dataset.general) explain.dataset.general = explain.textContent;
    let text = c ? c.effect : explain.dataset.general;
    if (c && c.to_resource && !text.includes(c.to_resource)) text += ` (to ${c.to_resource})`;
    if (c && c.steps && c.steps.length) text += `: ${c.steps.join(", ")}`;
    explain.textContent = text;
  }
}

function renderWork() {
  const c = S.current;
  const mine = S.config.human_web && c && c.resource === S.config.person && !S.done.has(c.id);
  $("work").hidden = !mine;
  if (!mine) return;
  $("work-title").textContent = `Subtask ${c.id}` + (c.attempt > 1 ? ` (attempt ${c.attempt})` : "");
  $("work-elements").replaceChildren(...c.elements.map((e) => el("li", { text: e })));
  $("work-expected").textContent = fmt(c.expected);
  $("work-elapsed").textContent = fmt(S.t - c.since);
  $("human-done").dataset.subtask = c.id; $("human-failed").dataset.subtask = c.id;
  $("human-done").dataset.control = "1"; $("human-failed").dataset.control = "1";
}

let groups = {};   // subtask id -> {li, status}
let shownNow = null;
function statusOf(id) { return S.done.has(id) ? "done" : (S.current && S.current.id === id ? "now" : "to do"); }
const STATUS_TEXT = { done: "✓ done", now: "▶ now", "to do": "· to do" };

function renderPlan() {
  const ol = $("plan"); ol.replaceChildren();
  groups = {};
  let group = null;
  for (const s of S.steps) {
    if (!group || group.id !== s.subtask) {
      const a = S.assignments[s.subtask];
      const st = S.subtasks.find((x) => x.id === s.subtask);
      const li = el("li", { class: "subtask" });
      const status = el("span", { class: "status" });
      li.append(el("div", { class: "subtask-head" }, status,
        el("span", { text: ` Subtask ${s.subtask}` + (st ? ` (${st.name})` : "") }),
        el("span", { class: "who", text: a ? ` — ${a.resource}, ${fmt(a.expected_s)} s` : "" })));
      group = { id: s.subtask, ol: el("ol", { class: "steps" }) };
      groups[s.subtask] = { li, status, shown: null };
      li.append(group.ol); ol.append(li);
    }
    const det = el("details", { "data-testid": `plan-step-${s.n}`, class: "step" });
    det.append(el("summary", { text: `${s.n}. ${s.action}` }));
    if (s.emt) {
      const dl = el("dl", { class: "emt" });
      for (const [k, v] of [["Preconditions", s.emt.preconditions], ["Continuing", s.emt.continuing], ["ADD", s.emt.add], ["DELETE", s.emt.delete]])
        dl.append(el("dt", { text: k }), el("dd", { text: v.length ? v.join(", ") : "—" }));
      det.append(dl);
    }
    group.ol.append(el("li", {}, det));
  }
  shownNow = null;
  renderStatus(true);
}

function renderStatus(all = false) {
  // only the subtasks whose status can have changed: all after a new plan, else the
  // current one, the one before it, and those just done
  const ids = all ? Object.keys(groups).map(Number)
    : [...new Set([shownNow, S.current && S.current.id, ...S.done].filter((x) => x !== null && x !== undefined))];
  for (const id of ids) {
    const g = groups[id];
    if (!g) continue;
    const st = statusOf(id);
    if (g.shown === st) continue;
    g.shown = st;
    g.li.className = "subtask " + st.replace(" ", "-");
    g.status.textContent = STATUS_TEXT[st];
    if (st === "now") g.li.setAttribute("aria-current", "step"); else g.li.removeAttribute("aria-current");
  }
  const now = S.current && groups[S.current.id];
  if (now && S.current.id !== shownNow && !S.finished) {
    const box = $("plan"), top = now.li.offsetTop - box.offsetTop;
    if (top < box.scrollTop || top > box.scrollTop + box.clientHeight - 40) box.scrollTop = Math.max(0, top - 40);
  }
  shownNow = S.current ? S.current.id : shownNow;
}

const SVG = "http://www.w3.org/2000/svg";
const gantt = { svg: null, g: null, axis: null, lanes: [], drawn: 0, end: 1 };
const svgEl = (tag, attrs) => {
  const e = document.createElementNS(SVG, tag);
  for (const [k, v] of Object.entries(attrs)) e.setAttribute(k, v);
  return e;
};
function renderGantt() {
  // bars are drawn in job seconds inside a group scaled to the width: a new bar is one
  // element more, not a new chart
  const W = 600, H = 26, L = 60;
  const lanes = S.config.resources || [...new Set(S.bars.map((b) => b.resource))];
  if (!gantt.svg || gantt.lanes.join() !== lanes.join() || S.bars.length < gantt.drawn) {
    gantt.svg = svgEl("svg", { viewBox: `0 0 ${W} ${lanes.length * H + 20}`, role: "img" });
    lanes.forEach((r, i) => { const t = svgEl("text", { x: 0, y: i * H + 17 }); t.textContent = r; gantt.svg.append(t); });
    gantt.g = svgEl("g", {});
    gantt.axis = svgEl("text", { x: W, y: lanes.length * H + 16, "text-anchor": "end" });
    gantt.svg.append(gantt.g, gantt.axis);
    gantt.lanes = lanes; gantt.drawn = 0;
    $("gantt").replaceChildren(gantt.svg);
  }
  for (; gantt.drawn < S.bars.length; gantt.drawn++) {
    const b = S.bars[gantt.drawn], i = Math.max(0, lanes.indexOf(b.resource));
    const broken = b.outcome === "failed" || b.outcome === "interrupted";
    const r = svgEl("rect", { x: b.start, y: i * H + 4, width: Math.max(0.001, b.end - b.start), height: H - 8,
      class: `bar lane-${i}${broken ? " broken" : ""}`, "vector-effect": "non-scaling-stroke" });
    const title = svgEl("title", {});
    title.textContent = `subtask ${b.id} on ${b.resource}: ${fmt(b.start)}–${fmt(b.end)} s, ${b.outcome}`;
    r.append(title); gantt.g.append(r);
  }
  const end = Math.max(1, ...S.bars.slice(-1).map((b) => b.end));
  gantt.g.setAttribute("transform", `translate(${L} 0) scale(${(W - L) / end} 1)`);
  gantt.axis.textContent = `${fmt(end)} s`;
  gantt.svg.setAttribute("aria-label", `Gantt chart: ${S.bars.length} subtasks on ${lanes.join(", ")}, ${fmt(end)} s`);
}

function renderWorld() {
  const c = S.changed;
  const p = $("world-changed"); p.replaceChildren();
  if (c) {
    p.append(el("span", { text: c.subtask !== null && c.subtask !== undefined ? `Subtask ${c.subtask} changed: ` : "Corrected from the sensors: " }));
    for (const a of c.added) p.append(el("span", { class: "add", text: "+ " + a + " " }));
    for (const d of c.deleted) p.append(el("span", { class: "del", text: "− " + d + " " }));
  }
  $("world-count").textContent = S.world.size;
  if ($("world-all").open) $("world").replaceChildren(...[...S.world].sort().map((w) => el("li", { text: w })));
}

function renderIncidents() {
  const ol = $("incidents");
  if (!S.incidents.length) { ol.replaceChildren(el("li", { class: "none", text: "none so far" })); return; }
  ol.replaceChildren(...S.incidents.map((i) => el("li", { "data-testid": "incident", class: "incident" },
    el("span", { class: "when", text: i.t !== undefined ? `${fmt(i.t)} s ` : "" }),
    el("strong", { text: `[${i.kind}] ` }), el("span", { text: i.text }),
    el("span", { class: "then", text: (i.decision ? `; human: ${i.decision}` : "") + (i.recovery ? `; ${i.recovery}` : "") }))));
}

const reading = (v) => (Array.isArray(v) ? v.map((x) => x.toFixed(1)).join(", ")
  : typeof v === "number" && !Number.isInteger(v) ? v.toFixed(2) : String(v));
let sensorsShown = null;
function renderSensors() {
  // the latest of each sensor as the server last sent them (at most 4 times a second), with
  // its age at that job time; older than the Monitor's staleness limit it is unknown to the
  // Monitor, and marked stale
  const r = S.readings;
  $("sensors").hidden = !r;
  if (!r || r === sensorsShown) return;
  sensorsShown = r;
  $("sensor-rows").replaceChildren(...r.sensors.map((s) =>
    el("tr", { "data-testid": `sensor-${s.sensor}`, class: s.stale ? "stale" : "" },
      el("th", { scope: "row", text: s.sensor }), el("td", { "data-testid": "sensor-value", text: reading(s.value) }),
      el("td", { "data-testid": "sensor-age", text: `${fmt(s.age_s)} s` + (s.stale ? " · stale" : "") }))));
  $("sensors-note").textContent = `${r.received} readings; stale after ${fmt(r.stale_s)} s of job time`;
}

let summaryShown = false;
function renderSummary() {
  $("summary").hidden = !S.summary;
  if (!S.summary || summaryShown) return;
  summaryShown = true;
  const s = S.summary, body = $("summary-body");
  body.append(el("p", { class: "big", text: s.completed ? `Completed in ${fmt(s.makespan_s)} s (expected ${fmt(s.expected_makespan_s)} s)` : `Aborted: ${s.reason}` }));
  const t = el("table", {}, el("thead", {}, el("tr", {}, el("th", { text: "resource" }), el("th", { text: "subtasks" }), el("th", { text: "busy s" }))));
  const tb = el("tbody");
  for (const [r, v] of Object.entries(s.per_resource)) tb.append(el("tr", {}, el("td", { text: r }), el("td", { text: v.subtasks }), el("td", { text: fmt(v.busy_s) })));
  t.append(tb); body.append(t);
  body.append(el("p", { text: `${s.handovers} handovers, ${s.messages} messages, seed ${s.seed}` }));
  if (s.learned && s.learned.length) {
    const ul = el("ul");
    for (const c of s.learned.slice(0, 12)) ul.append(el("li", { text: `${c.resource} ${c.action}: mean ${fmt(c.mean_before)} → ${fmt(c.mean_after)} s, p ${c.p_before.toFixed(3)} → ${c.p_after.toFixed(3)}` }));
    body.append(el("h3", { text: "Capability parameters learned" }), ul);
  }
  const links = el("p", { text: "Files: " });
  for (const [k, label] of [["report", "report (JSON)"], ["gantt", "Gantt chart (PNG)"], ["log", "event log (JSON Lines)"]])
    if (S.files[k]) links.append(el("a", { href: `files/${k}`, text: label }), " ");
  body.append(links);
  $("finish").dataset.control = "1";
}

let noticeTimer = null;
function notice(text) {
  if (!text) return;
  let n = $("notice");
  if (!n) { n = el("div", { id: "notice", role: "alert", class: "notice" }); document.body.append(n); }
  n.textContent = text;
  clearTimeout(noticeTimer); noticeTimer = setTimeout(() => n.remove(), 6000);
}


// -- actions out --------------------------------------------------------------------------

$("approve").dataset.control = "1"; $("reject").dataset.control = "1";
$("approve").onclick = () => {
  const req = Object.values(S.pending).find((r) => r.type === "ApprovalRequested");
  if (req) send({ action: "approve", overrides: S.overrides });
};
$("reject").onclick = () => send({ action: "reject" });
for (const b of document.querySelectorAll("#question button"))
  b.onclick = () => send({ action: "decide", decision: b.dataset.decision });
$("human-done").onclick = () => send({ action: "done", subtask: Number($("human-done").dataset.subtask) });
$("human-failed").onclick = () => send({ action: "failed", subtask: Number($("human-failed").dataset.subtask) });
$("finish").onclick = () => send({ action: "close" });

setInterval(() => { if (S.current && S.config.human_web) renderWork(); }, 500);
document.addEventListener("visibilitychange", scheduleRender);
$("world-all").addEventListener("toggle", () => { dirty.world = true; scheduleRender(); });
connect();
