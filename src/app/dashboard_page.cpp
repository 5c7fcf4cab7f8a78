#include "app/dashboard_page.h"

namespace breathcam::app {

// Plain HTML and script: nothing to fetch, so the bedside page works with no
// network but the monitor's own. Updates arrive by Server-Sent Events
// (EventSource reconnects by itself; each connection starts from a snapshot).
const std::string& dashboard_page() {
  static const std::string page = R"HTML(<!doctype html>
<html lang="en">
<head>
<meta charset="utf-8">
<meta name="viewport" content="width=device-width, initial-scale=1">
<title>breathcam — live</title>
<style>
  :root { --bg:#0f1419; --panel:#182029; --fg:#e6edf3; --dim:#8b98a5; --ok:#2ea043; --bad:#da3633; --warn:#d29922; --line:#58a6ff; }
  * { box-sizing: border-box; }
  body { margin:0; font-family: system-ui, sans-serif; background:var(--bg); color:var(--fg); }
  header { display:flex; justify-content:space-between; align-items:center; padding:10px 18px; background:var(--panel); }
  header h1 { font-size:18px; margin:0; font-weight:600; }
  #conn { font-size:13px; color:var(--dim); }
  #conn.live::before { content:"● "; color:var(--ok); }
  #conn.down::before { content:"● "; color:var(--bad); }
  #alarm { margin:12px 18px; padding:14px 18px; border-radius:8px; font-size:20px; font-weight:600; background:var(--ok); }
  #alarm.active { background:var(--bad); animation: pulse 1s infinite alternate; }
  #alarm.motion { background:var(--warn); }
  @keyframes pulse { from { opacity:1; } to { opacity:0.75; } }
  .numbers { display:grid; grid-template-columns: repeat(3, 1fr); gap:12px; margin:0 18px; }
  .num { background:var(--panel); border-radius:8px; padding:12px 16px; }
  .num .label { color:var(--dim); font-size:14px; }
  .num .value { font-size:56px; font-weight:700; font-variant-numeric: tabular-nums; }
  .num .unit { font-size:18px; color:var(--dim); margin-left:6px; }
  .num .last { color:var(--dim); font-size:14px; }
  .small { display:grid; grid-template-columns: repeat(3, 1fr); gap:12px; margin:8px 18px 0; font-size:20px; font-variant-numeric: tabular-nums; }
  .small > div { background:var(--panel); border-radius:8px; padding:8px 16px; }
  .small .label { color:var(--dim); font-size:14px; margin-right:6px; }
  .regions { display:flex; align-items:center; gap:18px; margin:8px 18px 0; background:var(--panel); border-radius:8px; padding:6px 16px; font-size:18px; font-variant-numeric: tabular-nums; }
  .regions .label { color:var(--dim); font-size:14px; margin-right:6px; }
  .regions.none #taa-needle { visibility:hidden; }
  .regions.none .figures { color:var(--dim); }
  #taa-rel.paradoxical { color:#ff7b72; font-weight:600; } #taa-rel.asynchronous { color:var(--warn); } #taa-rel.synchronous { color:#7ee787; }
  #plot { display:block; width:calc(100% - 36px); height:260px; margin:12px 18px; background:var(--panel); border-radius:8px; }
  #log { margin:0 18px 18px; background:var(--panel); border-radius:8px; padding:8px 14px; font-size:14px; max-height:220px; overflow:auto; }
  #log div { padding:2px 0; border-bottom:1px solid #222b35; font-variant-numeric: tabular-nums; }
  #network { margin:0 18px 6px; color:var(--dim); font-size:13px; } #network .lost { color:var(--warn); }
  #log .alarm_raised { color:#ff7b72; } #log .alarm_cleared { color:#7ee787; } #log .warning { color:var(--warn); }
</style>
</head>
<body>
<header><h1>breathcam — live breathing</h1><span id="status">starting</span><span id="conn" class="down">connecting…</span></header>
<div id="alarm">No alarm</div>
<div class="numbers">
  <div class="num"><div class="label">Respiratory rate (last minute)</div><span class="value" id="rr">–</span><span class="unit">/min</span><div class="last" id="rr-last"></div></div>
  <div class="num"><div class="label">Tidal volume (last minute)</div><span class="value" id="vt">–</span><span class="unit">mL</span><div class="last" id="vt-last"></div></div>
  <div class="num"><div class="label">Inspiratory time (last minute)</div><span class="value" id="it">–</span><span class="unit">s</span><div class="last" id="it-last"></div></div>
</div>
<div class="small">
  <div><span class="label">Expiratory time</span> <span id="te">–</span> s</div>
  <div><span class="label">I:E</span> <span id="ie">–</span></div>
  <div><span class="label">Minute volume</span> <span id="mv">–</span> L/min</div>
</div>
<div class="regions none" id="regions">
  <svg id="taa-dial" viewBox="0 0 120 68" width="132" height="75" role="img" aria-label="thoraco-abdominal phase angle, 0 to 180 degrees"><path d="M10.00,60.00 A50,50 0 0,1 14.68,38.87" stroke="#2ea043" stroke-width="10" fill="none"/><path d="M14.68,38.87 A50,50 0 0,1 60.00,10.00" stroke="#d29922" stroke-width="10" fill="none"/><path d="M60.00,10.00 A50,50 0 0,1 110.00,60.00" stroke="#da3633" stroke-width="10" fill="none"/><text x="4" y="67" font-size="9" fill="#8b98a5">0°</text><text x="96" y="67" font-size="9" fill="#8b98a5">180°</text><line id="taa-needle" x1="60" y1="60" x2="16" y2="60" stroke="#e6edf3" stroke-width="3" stroke-linecap="round"/><circle cx="60" cy="60" r="4" fill="#e6edf3"/></svg>
  <div class="figures"><div><span class="label">Thoraco-abdominal phase (last minute)</span> <span id="taa">–</span>° <span id="taa-rel"></span></div>
  <div><span class="label">Thorax share of Vt</span> <span id="thorax">–</span> % <span class="label" style="margin-left:14px">Left side</span> <span id="left">–</span> %</div>
  <div class="label" id="regions-note">regions: once the thorax–abdomen line is found (the first minute)</div></div>
</div>
<canvas id="plot"></canvas>
<div id="network"></div>
<div id="log"></div>
<div style="margin:0 18px 12px;color:var(--dim);font-size:13px">breaths in the last minute: <span id="breaths">0</span></div>
<script>
"use strict";
let span = 30, curve = [], marks = [], alarms = {}, links = {};
const $ = id => document.getElementById(id);
const fmt = (v, d) => (v === null || v === undefined) ? "–" : Number(v).toFixed(d);

function showFigures(f) {
  if (!f) return;
  $("rr").textContent = fmt(f.rr_bpm, 1);
  $("vt").textContent = fmt(f.vt_ml, 1);
  $("it").textContent = fmt(f.it_s, 2);
  $("te").textContent = fmt(f.te_s, 2);
  $("ie").textContent = f.ie_ratio ? "1:" + fmt(1 / f.ie_ratio, 1) : "–";
  $("mv").textContent = fmt(f.minute_volume_l_min, 2);
  $("rr-last").textContent = f.last_rr_bpm != null ? "last breath " + fmt(f.last_rr_bpm, 1) : "";
  $("vt-last").textContent = f.last_vt_ml != null ? "last breath " + fmt(f.last_vt_ml, 1) : "";
  $("it-last").textContent = f.last_it_s != null ? "last breath " + fmt(f.last_it_s, 2) : "";
  $("breaths").textContent = f.breaths;
  showRegions(f);
}
// The thoraco-abdominal phase on a dial (0° in step, left; 180° paradoxical,
// right; green / amber / red at the labels' thresholds, 25° and 90°) and the
// regions' shares; dimmed, with a note, until the monitor has regional curves.
function showRegions(f) {
  const taa = f.taa_deg, none = (taa === null || taa === undefined) &&
    (f.thorax_share_pct === null || f.thorax_share_pct === undefined);
  $("regions").className = "regions" + (none ? " none" : "");
  $("regions-note").style.display = none ? "" : "none";
  $("taa").textContent = fmt(taa, 0);
  $("taa-rel").textContent = f.phase_relation || "";
  $("taa-rel").className = f.phase_relation || "";
  $("thorax").textContent = fmt(f.thorax_share_pct, 0);
  $("left").textContent = fmt(f.left_share_pct, 0);
  if (taa !== null && taa !== undefined) {
    const a = Math.max(0, Math.min(180, taa)) * Math.PI / 180;
    $("taa-needle").setAttribute("x2", (60 - 44 * Math.cos(a)).toFixed(2));
    $("taa-needle").setAttribute("y2", (60 - 44 * Math.sin(a)).toFixed(2));
  }
}
function showAlarms() {
  const el = $("alarm"), names = Object.keys(alarms);
  if (names.length === 0) { el.className = ""; el.textContent = "No alarm"; return; }
  // Red for the patient (apnea, signal lost); amber where only the measurement suffers.
  el.className = "active" + (names.every(n => n === "motion" || n === "camera_lost") ? " motion" : "");
  el.textContent = names.map(n => n.toUpperCase().replace("_", " ") + " since " + alarms[n].wall_time +
    " (t = " + fmt(alarms[n].t_s, 1) + " s): " + (alarms[n].message || "")).join("  ·  ");
}
// Each capture agent's link (monitor --subscribe): frames lost, restarts, clock offset;
// by camera name, not in the order the links were first heard from.
function showNetwork() {
  const el = $("network");
  el.textContent = "";
  for (const l of Object.values(links).sort((a, b) => a.camera < b.camera ? -1 : a.camera > b.camera ? 1 : 0)) {
    const item = document.createElement("span");
    if (l.lost > 0 || l.runs > 1) item.className = "lost";
    item.textContent = l.camera + ": " + l.lost + " frame" + (l.lost === 1 ? "" : "s") + " lost" +
      (l.runs > 1 ? ", " + l.runs + " agent runs" : "") +
      (l.clock ? ", clock " + (l.clock.offset_s >= 0 ? "+" : "") + fmt(l.clock.offset_s, 4) + " s ± " +
        fmt(1e3 * l.clock.uncertainty_s, 2) + " ms" : "") + "   ";
    el.appendChild(item);
  }
}
function logEvent(e) {
  if (e.type === "network") { links[e.camera] = e; showNetwork(); return; }
  if (e.type === "breath") marks.push(e.breath);
  const div = document.createElement("div");
  div.className = e.type;
  let text = "t " + fmt(e.t_s, 1) + " s  ";
  if (e.type === "breath") text += "breath: Vt " + fmt(e.breath.vt_ml, 1) + " mL, IT " + fmt(e.breath.it_s, 2) + " s";
  else text += (e.type === "alarm_raised" ? "ALARM " : e.type === "alarm_cleared" ? "cleared " : "") + (e.alarm ? e.alarm + ": " : "") + (e.message || e.type);
  div.textContent = (e.wall_time ? e.wall_time + "  " : "") + text;
  const log = $("log");
  log.insertBefore(div, log.firstChild);
  while (log.childNodes.length > 40) log.removeChild(log.lastChild);
}
function handle(e) {
  if (e.figures) showFigures(e.figures);
  if (e.type === "alarm_raised") alarms[e.alarm] = e;
  if (e.type === "alarm_cleared") delete alarms[e.alarm];
  showAlarms();
  logEvent(e);
}
function connect() {
  const es = new EventSource("events" + location.search);
  es.onopen = () => { $("conn").className = "live"; $("conn").textContent = "live"; };
  es.onerror = () => { $("conn").className = "down"; $("conn").textContent = "reconnecting…"; };
  es.addEventListener("snapshot", m => {
    const s = JSON.parse(m.data);
    span = s.curve_s; curve = s.curve; marks = []; alarms = s.alarms || {}; links = {};
    $("log").textContent = "";
    $("status").textContent = s.status;
    for (const e of s.events) logEvent(e);
    showFigures(s.figures); showAlarms();
  });
  es.addEventListener("sample", m => {
    curve.push(JSON.parse(m.data));
    const t = curve[curve.length - 1][0];
    while (curve.length && curve[0][0] < t - span) curve.shift();
  });
  es.addEventListener("monitor", m => handle(JSON.parse(m.data)));
  es.addEventListener("status", m => { $("status").textContent = JSON.parse(m.data).status; });
}
function draw() {
  const c = $("plot"), dpr = window.devicePixelRatio || 1;
  const w = c.clientWidth, h = c.clientHeight;
  if (c.width !== w * dpr) { c.width = w * dpr; c.height = h * dpr; }
  const g = c.getContext("2d");
  g.setTransform(dpr, 0, 0, dpr, 0, 0);
  g.clearRect(0, 0, w, h);
  if (curve.length > 1) {
    const t1 = curve[curve.length - 1][0], t0 = t1 - span;
    let lo = Infinity, hi = -Infinity;
    for (const [, v] of curve) { lo = Math.min(lo, v); hi = Math.max(hi, v); }
    const pad = Math.max(2, 0.1 * (hi - lo)); lo -= pad; hi += pad;
    const X = t => 50 + (w - 60) * (t - t0) / span, Y = v => h - 24 - (h - 40) * (v - lo) / (hi - lo);
    g.strokeStyle = "#2d3743"; g.fillStyle = "#8b98a5"; g.font = "12px system-ui"; g.lineWidth = 1;
    for (let k = 0; k <= 4; ++k) {
      const v = lo + (hi - lo) * k / 4, y = Y(v);
      g.beginPath(); g.moveTo(50, y); g.lineTo(w - 10, y); g.stroke();
      g.fillText(v.toFixed(0), 4, y + 4);
    }
    g.fillText("volume, mL — last " + span + " s", 56, 14);
    g.strokeStyle = "#58a6ff"; g.lineWidth = 2; g.beginPath();
    curve.forEach(([t, v], i) => i ? g.lineTo(X(t), Y(v)) : g.moveTo(X(t), Y(v)));
    g.stroke();
    marks = marks.filter(b => b.t_end_s >= t0);
    const at = t => { // the curve's value near t, for the markers
      let best = curve[0]; for (const p of curve) if (Math.abs(p[0] - t) < Math.abs(best[0] - t)) best = p; return best[1]; };
    for (const b of marks) {
      g.fillStyle = "#ff7b72"; g.beginPath(); g.arc(X(b.t_peak_s), Y(at(b.t_peak_s)), 4, 0, 7); g.fill();
      if (b.t_start_s >= t0) { g.fillStyle = "#7ee787"; g.beginPath(); g.arc(X(b.t_start_s), Y(at(b.t_start_s)), 4, 0, 7); g.fill(); }
    }
  }
  requestAnimationFrame(draw);
}
connect();
requestAnimationFrame(draw);
</script>
</body>
</html>
)HTML";
  return page;
}

}  // namespace breathcam::app
