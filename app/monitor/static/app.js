// rowpilot's live page: plain JavaScript, no build step. The server pushes the
// state 10 times a second over server-sent events (/events).
"use strict";

const token = new URLSearchParams(location.search).get("token");
const $ = (id) => document.getElementById(id);
let tree = null, field = null, trail = [], expanded = new Set(), last = null, treeVersion = null;
let keys = { states: [], used: [] };  // the running mission's (GET /keys): its state keys, every key it uses

function esc(s) { return String(s).replace(/[&<>"]/g, (c) => ({ "&": "&amp;", "<": "&lt;", ">": "&gt;", '"': "&quot;" })[c]); }

function control(body) {
  return fetch("/control", { method: "POST", headers: { "Content-Type": "application/json" },
                             body: JSON.stringify({ token: token || "", ...body }) })
    .then((r) => r.json().then((j) => ({ status: r.status, body: j })));
}

// -- the tree: each node's status; branches not visited this tick collapsed --
function renderTree(state) {
  const visited = new Set(state.visited);
  const html = (n) => {
    const st = visited.has(n.id) ? (state.statuses[n.id] || "-") : "-";
    const kids = n.children || [];
    const open = kids.length && (expanded.has(n.id) || kids.some((c) => visited.has(c.id)));
    const why = state.feedback[n.id] ? `<span class="why">${esc(state.feedback[n.id])}</span>` : "";
    const kind = n.subtree ? `subtree ${n.subtree}` : n.kind;
    const cls = `node ${st} ${visited.has(n.id) ? "" : "idle"} ${kids.length && !open ? "collapsed" : ""}`;
    let out = `<li><div class="${cls}" data-id="${n.id}" data-status="${st}"><span class="st">${st}</span>` +
              `<span class="name ${kids.length ? "toggle" : ""}">${esc(n.name)}</span><span class="kind">${esc(kind)}</span>${why}</div>`;
    if (open) out += "<ul>" + kids.map(html).join("") + "</ul>";
    return out + "</li>";
  };
  $("tree").innerHTML = "<ul>" + html(tree) + "</ul>";
}

$("tree").addEventListener("click", (e) => {
  const div = e.target.closest(".node");
  if (!div || !e.target.classList.contains("toggle")) return;
  const id = Number(div.dataset.id);
  expanded.has(id) ? expanded.delete(id) : expanded.add(id);
  if (last) renderTree(last);
});

// -- values, flags, timeline --
function renderValues(state) {
  const bb = state.blackboard;
  const shown = ["/module", ...keys.states, ...keys.used.filter((k) => k !== "/module" && !keys.states.includes(k))];
  $("values").innerHTML = shown.filter((k) => k in bb)
    .map((k) => `<tr><td>${esc(k)}</td><td>${esc(JSON.stringify(bb[k]))}</td></tr>`).join("");
  $("tick").textContent = `tick ${state.tick}` + (state.clock != null ? `  t ${state.clock.toFixed(2)} s` : "");
  $("module").textContent = bb["/module"] || "–";
  $("states").textContent = keys.states.filter((k) => k in bb).map((k) => `${k.slice(1)}: ${bb[k]}`).join("  ");
  // The buttons are made once and then only restyled: rebuilt at every update (10 a second) they never
  // stayed in the page long enough for a tap (or a browser test's click) on a busy phone.
  const flags = new Set(state.flags), bar = $("flags");
  if (bar.dataset.names !== state.flag_names.join(" ")) {
    bar.innerHTML = state.flag_names.map((f) =>
      `<button class="flag" data-flag="${f}" ${token ? "" : "disabled"}>${f}</button>`).join("");
    bar.dataset.names = state.flag_names.join(" ");
  }
  for (const b of bar.querySelectorAll("button")) b.classList.toggle("on", flags.has(b.dataset.flag));
  const stop = $("stop");
  stop.textContent = state.held ? "RELEASE" : "STOP";
  stop.classList.toggle("held", state.held);
  stop.disabled = !token;
  $("timeline").innerHTML = state.timeline.slice().reverse().map((e) => {
    const what = Object.entries(e).filter(([k]) => k !== "tick" && k !== "clock").map(([k, v]) => `${k.slice(1)}=${v}`).join(" ");
    return `<li>${e.clock != null ? e.clock.toFixed(1) + " s" : "tick " + e.tick}: ${esc(what)}</li>`;
  }).join("");
}

$("flags").addEventListener("click", (e) => {
  const flag = e.target.dataset && e.target.dataset.flag;
  if (flag) control({ flag });
});
$("stop").addEventListener("click", () => control({ stop: !(last && last.held) }));

// -- a call for help (/mission/help): a banner, and "resolved" for the operator (with the token) --
function renderHelp(state) {
  const call = state.help, banner = $("help");
  banner.hidden = !call;
  if (!call) return;
  const where = call.x == null ? "position unknown" :
    `${call.x.toFixed(1)} m along, ${call.y.toFixed(1)} m across` + (call.aisle == null ? "" : `, aisle ${call.aisle}`);
  const since = call.since == null ? "" : ` since ${call.since.toFixed(0)} s`;
  $("help-text").textContent = `${call.reason} (${where})${since}`;
  $("resolved").disabled = !token || !state.can_resolve;
}
$("resolved").addEventListener("click", () => control({ help: "resolved" }));

// -- the scan around the robot (0 deg ahead = up, counter-clockwise) --
function renderScan(state) {
  const c = $("scan"), g = c.getContext("2d"), r = c.width / 2, scale = r / 3000;
  g.clearRect(0, 0, c.width, c.height);
  g.strokeStyle = "#ddd";
  for (const m of [1000, 2000, 3000]) { g.beginPath(); g.arc(r, r, m * scale, 0, 2 * Math.PI); g.stroke(); }
  g.fillStyle = "#2a7";
  (state.scan || []).forEach((d, a) => {
    if (d <= 0 || d >= 3000) return;
    const t = (a * Math.PI) / 180;
    g.fillRect(r - Math.sin(t) * d * scale - 1.5, r - Math.cos(t) * d * scale - 1.5, 3, 3);
  });
  g.fillStyle = "#333"; g.beginPath(); g.moveTo(r, r - 8); g.lineTo(r - 5, r + 5); g.lineTo(r + 5, r + 5); g.fill();
}

// -- in sim: the field, the trail and the robot --
function renderMap(state) {
  if (!field) return;
  const c = $("map"), g = c.getContext("2d");
  const [x0, y0, x1, y1] = field.bounds, s = Math.min(c.width / (x1 - x0), c.height / (y1 - y0));
  const X = (x) => (x - x0) * s, Y = (y) => c.height - (y - y0) * s;
  g.clearRect(0, 0, c.width, c.height);
  g.strokeStyle = "#3a3"; g.lineWidth = 2;
  for (const [a, b, cc, d] of field.segments) { g.beginPath(); g.moveTo(X(a), Y(b)); g.lineTo(X(cc), Y(d)); g.stroke(); }
  g.fillStyle = "#3a3";
  for (const [x, y, r] of field.circles) { g.beginPath(); g.arc(X(x), Y(y), Math.max(r * s, 1.5), 0, 2 * Math.PI); g.fill(); }
  g.fillStyle = "#c60"; g.fillRect(X(field.home[0]) - 4, Y(field.home[1]) - 4, 8, 8);
  trail = trail.concat(state.trail);
  g.strokeStyle = "#36c"; g.lineWidth = 1; g.beginPath();
  trail.forEach(([x, y], i) => (i ? g.lineTo(X(x), Y(y)) : g.moveTo(X(x), Y(y)))); g.stroke();
  if (state.pose) {
    const [x, y, h] = state.pose;
    g.fillStyle = "#000"; g.beginPath();
    g.moveTo(X(x + 0.4 * Math.cos(h)), Y(y + 0.4 * Math.sin(h)));
    g.lineTo(X(x + 0.25 * Math.cos(h + 2.5)), Y(y + 0.25 * Math.sin(h + 2.5)));
    g.lineTo(X(x + 0.25 * Math.cos(h - 2.5)), Y(y + 0.25 * Math.sin(h - 2.5)));
    g.fill();
  }
}

async function start() {
  tree = await (await fetch("/tree")).json();
  keys = await (await fetch("/keys")).json();
  field = await (await fetch("/field")).json();
  if (!field) $("map-panel").style.display = "none";
  if (token) $("mode").textContent = "controls enabled";
  const events = new EventSource("/events");
  events.onopen = () => { $("conn").textContent = "live"; $("conn").className = "pill ok"; };
  events.onerror = () => { $("conn").textContent = "disconnected"; $("conn").className = "pill bad"; };
  events.onmessage = async (e) => {
    const state = JSON.parse(e.data);
    if (state.tick === undefined) return;  // nothing ticked yet
    if (treeVersion !== null && state.tree_version !== treeVersion) {
      tree = await (await fetch("/tree")).json();
      keys = await (await fetch("/keys")).json();
    }
    treeVersion = state.tree_version;
    last = state;
    document.body.dataset.tick = state.tick;
    renderTree(state); renderValues(state); renderHelp(state); renderScan(state); renderMap(state);
  };
}
start();
