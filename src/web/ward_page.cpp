#include "web/ward_page.h"

namespace breathcam::web {

// One tile per bed, in the order the ward sends them (alarms first). Alarm
// colours after IEC 60601-1-8: high priority red, flashing at about 2 Hz
// (apnea); medium yellow, flashing at about 0.6 Hz (signal_lost,
// camera_lost); low cyan, steady (motion). Offline beds are grey with the
// time they went quiet. Each tile is kept and updated in place; the page
// asks for the next version as soon as it has drawn this one (at most four
// times a second).
const std::string& ward_page() {
  static const std::string page = R"HTML(<!doctype html>
<html lang="en">
<head>
<meta charset="utf-8">
<meta name="viewport" content="width=device-width, initial-scale=1">
<title>breathcam — ward</title>
<style>
  :root { --bg:#0f1419; --panel:#182029; --fg:#e6edf3; --dim:#8b98a5; --high:#d32f2f; --medium:#f9a825; --low:#00bcd4; --line:#58a6ff; }
  * { box-sizing: border-box; }
  body { margin:0; font-family: system-ui, sans-serif; background:var(--bg); color:var(--fg); }
  header { display:flex; gap:18px; align-items:center; padding:10px 18px; background:var(--panel); }
  header h1 { font-size:18px; margin:0; font-weight:600; flex:1; }
  header span { font-size:13px; color:var(--dim); }
  #conn.live::before { content:"● "; color:#2ea043; } #conn.down::before { content:"● "; color:var(--high); }
  #beds { display:grid; grid-template-columns: repeat(auto-fill, minmax(230px, 1fr)); gap:10px; padding:12px 18px; }
  /* Each tile laid out and painted on its own: a change in one does not lay out the ward again. */
  .tile { background:var(--panel); border-radius:8px; padding:8px 10px; border:3px solid transparent; height:168px; contain:strict; }
  .tile .top { display:flex; justify-content:space-between; align-items:baseline; }
  .tile .name { font-size:18px; font-weight:700; }
  .tile .status { font-size:12px; color:var(--dim); max-width:110px; overflow:hidden; text-overflow:ellipsis; white-space:nowrap; }
  /* The thoraco-abdominal phase angle, when the bed's monitor has regions: paradoxical stands out. */
  .tile .taa { font-size:12px; color:var(--dim); white-space:nowrap; font-variant-numeric: tabular-nums; }
  .tile .taa.asynchronous { color:var(--fg); } .tile .taa.paradoxical { color:var(--medium); font-weight:700; }
  .tile .nums { display:grid; grid-template-columns: repeat(3, 1fr); margin-top:4px; font-variant-numeric: tabular-nums; }
  .tile .nums b { font-size:26px; display:block; } .tile .nums small { color:var(--dim); font-size:11px; }
  .tile canvas { display:block; width:100%; height:44px; margin-top:4px; }
  .tile .alarm { min-height:20px; font-size:14px; font-weight:700; margin-top:4px; }
  .tile.alarm-high { border-color:var(--high); background:#3a1414; animation: flash-high 0.5s steps(1) infinite; }
  .tile.alarm-high .alarm { color:#ff8a80; }
  .tile.alarm-medium { border-color:var(--medium); background:#3a3010; animation: flash-medium 1.6s steps(1) infinite; }
  .tile.alarm-medium .alarm { color:var(--medium); }
  .tile.alarm-low { border-color:var(--low); } .tile.alarm-low .alarm { color:var(--low); }
  @keyframes flash-high { 50% { border-color:transparent; } }
  @keyframes flash-medium { 50% { border-color:transparent; } }
  .tile.offline { filter: grayscale(1); opacity:0.45; animation:none; border-color:#444; }
  .tile.offline .alarm { color:var(--dim); }
</style>
</head>
<body>
<header><h1>breathcam — ward</h1><span id="count">no bed yet</span><span id="malformed"></span><span id="conn" class="down">connecting…</span></header>
<div id="beds"></div>
<script>
const tiles = new Map();  // bed → its tile
const beds = new Map();   // bed → its latest data (each answer carries the beds changed since the last)
const curves = new Map(); // bed → its curve, [t_s, mL] …: each answer brings the new points
// Read once: reading a style or a size after the page changed forces the
// browser to lay it out again, for every tile.
const LINE = getComputedStyle(document.documentElement).getPropertyValue("--line").trim() || "#58a6ff";
const fmt = (v, d) => (v === null || v === undefined) ? "–" : Number(v).toFixed(d);
const clock = (utc) => utc ? new Date(utc).toLocaleTimeString([], {hour12:false}) : "?";
const worst = (alarms) => {
  const order = {high:0, medium:1, low:2};
  let w = null;
  for (const a of alarms) if (w === null || order[a.priority] < order[w.priority]) w = a;
  return w;
};
function makeTile(bed) {
  const t = document.createElement("div");
  t.className = "tile";
  t.dataset.bed = bed;
  t.innerHTML = '<div class="top"><span class="name"></span><span class="taa"></span><span class="status"></span></div>' +
    '<div class="nums"><div><b class="rr">–</b><small>RR /min</small></div>' +
    '<div><b class="vt">–</b><small>Vt mL</small></div><div><b class="it">–</b><small>IT s</small></div></div>' +
    '<canvas></canvas><div class="alarm"></div>';
  t.querySelector(".name").textContent = bed;
  tiles.set(bed, t);
  return t;
}
function drawCurve(canvas, curve, size) {
  const [w, h] = size;
  if (canvas.width !== w) canvas.width = w;
  if (canvas.height !== h) canvas.height = h;
  const g = canvas.getContext("2d");
  g.clearRect(0, 0, w, h);
  if (curve.length < 2) return;
  let lo = Infinity, hi = -Infinity;
  for (const p of curve) { lo = Math.min(lo, p[1]); hi = Math.max(hi, p[1]); }
  const t0 = curve[0][0], t1 = curve[curve.length - 1][0], span = Math.max(hi - lo, 1e-6);
  g.strokeStyle = LINE;
  g.lineWidth = 1.5;
  g.beginPath();
  curve.forEach((p, i) => {
    const x = (p[0] - t0) / Math.max(t1 - t0, 1e-6) * (w - 2) + 1, y = h - 2 - (p[1] - lo) / span * (h - 4);
    i ? g.lineTo(x, y) : g.moveTo(x, y);
  });
  g.stroke();
}
function update(t, b, size) {
  const f = b.figures || {};
  t.querySelector(".rr").textContent = fmt(f.rr_bpm, 1);
  t.querySelector(".vt").textContent = fmt(f.vt_ml, 0);
  t.querySelector(".it").textContent = fmt(f.it_s, 2);
  const taa = t.querySelector(".taa"), none = f.taa_deg === null || f.taa_deg === undefined;
  const relation = none ? "" : (f.phase_relation || "");
  taa.textContent = none ? "" : "TAA " + fmt(f.taa_deg, 0) + "°";
  if (taa.className !== "taa " + relation) taa.className = "taa " + relation;
  taa.title = none ? "" : `thoraco-abdominal phase angle, last minute: ${relation}; thorax ${fmt(f.thorax_share_pct, 0)} % ` +
    `and left side ${fmt(f.left_share_pct, 0)} % of Vt`;
  t.dataset.relation = relation;
  t.querySelector(".status").textContent = b.status;
  const w = b.online ? worst(b.alarms) : null;
  t.classList.toggle("offline", !b.online);
  for (const p of ["high", "medium", "low"]) t.classList.toggle("alarm-" + p, !!w && w.priority === p);
  t.dataset.online = b.online;
  t.dataset.alarm = w ? w.alarm : "";
  t.dataset.priority = w ? w.priority : "";
  t.dataset.alarmTime = b.alarm_time;
  // When this page first showed the latest raise (the browser's clock), for the tests' latency figures.
  if (w && t.dataset.shownFor !== b.alarm_time) { t.dataset.shownFor = b.alarm_time; t.dataset.shownAt = Date.now(); }
  const text = !b.online ? "offline since " + clock(b.quiet_since)
             : b.alarms.map(a => a.alarm.replace("_", " ").toUpperCase()).join(" · ");
  t.querySelector(".alarm").textContent = text;
  drawCurve(t.querySelector("canvas"), b.curve, size);
}
// The bed's curve with the answer's points: appended (or, curve_full, in
// place of what the page had) and trimmed to the ward's span.
function mergeCurve(b, span) {
  let c = b.curve_full || !curves.has(b.bed) ? b.curve : curves.get(b.bed).concat(b.curve);
  if (c.length) {
    const from = c[c.length - 1][0] - span;
    let i = 0;
    while (i < c.length && c[i][0] < from) ++i;
    if (i) c = c.slice(i);
  }
  curves.set(b.bed, c);
  return c;
}
function render(ward) {
  const box = document.getElementById("beds");
  for (const b of ward.beds) {
    b.curve = mergeCurve(b, ward.curve_s || 20);
    beds.set(b.bed, b);
    if (!tiles.has(b.bed)) box.appendChild(makeTile(b.bed));
  }
  const first = box.querySelector("canvas");
  const size = first ? [first.clientWidth, first.clientHeight] : [0, 0];  // one layout, before any change
  for (const b of ward.beds) update(tiles.get(b.bed), b, size);
  ward.order.forEach((id, i) => {
    const t = tiles.get(id);
    if (t && box.children[i] !== t) box.insertBefore(t, box.children[i] || null);
  });
  let online = 0;
  for (const b of beds.values()) online += b.online ? 1 : 0;
  document.getElementById("count").textContent = beds.size + " beds, " + online + " online";
  document.getElementById("malformed").textContent = ward.malformed ? ward.malformed + " malformed messages ignored" : "";
  document.body.dataset.version = ward.version;
}
let version = 0, drawn = false;
async function poll() {
  const conn = document.getElementById("conn");
  const started = Date.now();
  try {
    const r = await fetch("ward.json?since=" + version + location.search.replace("?", "&"));
    if (!r.ok) throw new Error(r.status);
    const ward = await r.json();
    conn.className = "live"; conn.textContent = "live";
    if (ward.version < version) version = 0;  // the ward restarted: ask for every bed again
    else if (!drawn || ward.version !== version) { version = ward.version; drawn = true; render(ward); }
  } catch (e) {
    conn.className = "down"; conn.textContent = "ward unreachable, retrying";
    await new Promise(ok => setTimeout(ok, 1000));
  }
  setTimeout(poll, Math.max(0, 250 - (Date.now() - started)));
}
poll();
</script>
</body>
</html>
)HTML";
  return page;
}

}  // namespace breathcam::web
