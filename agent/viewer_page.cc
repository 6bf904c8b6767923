// The viewer page around its data (see viewer_html.h): plain HTML, CSS and script, no
// external anything. The script only ever writes data through textContent, never as HTML.
#include "agent/viewer_html.h"

namespace agent {

const char* const kViewerPageHead = R"page(<!doctype html>
<html lang="en"><head><meta charset="utf-8">
<meta name="viewport" content="width=device-width, initial-scale=1">
<title>loadkit episode</title>
<style>
body{font:13px/1.35 system-ui,sans-serif;margin:8px 12px;color:#222;background:#fafafa}
h1{font-size:16px;margin:4px 0}h2{font-size:14px;margin:4px 0}
#bar{display:flex;gap:12px;align-items:center}#bar button{font:inherit}
#timeline{width:100%;height:90px;border:1px solid #ccc;background:#fff;cursor:pointer;display:block}
#runs{display:flex;gap:12px;margin-top:8px;align-items:flex-start}
.run{flex:1;min-width:0;background:#fff;border:1px solid #ccc;padding:6px}
.run.diverge{border:2px solid #d22}
.row{display:flex;gap:8px}.side{display:flex;flex-direction:column;gap:4px;font-size:11px}
canvas.frame{width:300px;height:300px;image-rendering:pixelated;border:1px solid #999}
img.ego{width:168px;height:168px;image-rendering:pixelated;border:1px solid #999}
img.after{width:120px;height:120px;border:1px solid #999}
.act{font-size:14px;margin:6px 0}.fail{color:#b00}.okay{color:#070}.succ{color:#070;font-weight:bold}
.patches{display:flex;flex-wrap:wrap;gap:4px;margin:6px 0}
.patch{width:76px;font-size:10px;text-align:center;border:1px solid #ddd;padding:2px}
.patch img{width:64px;height:64px;image-rendering:pixelated;display:block;margin:0 auto}
.patch.target{border:2px solid #06c}
table{border-collapse:collapse;font-size:12px}td,th{padding:1px 6px;text-align:left}
tr.chosen td{font-weight:bold;background:#e8f0ff}
ul.changes{margin:4px 0;padding-left:18px}li.mark{color:#d22;font-weight:bold}
pre.report{background:#fff4f4;border:1px solid #d22;padding:4px;white-space:pre-wrap;font-size:11px}
#summary{display:none}.muted{color:#777}
</style></head><body>
<div id="bar"><h1 id="title"></h1><button id="prev">&larr;</button><span id="pos"></span>
<button id="next">&rarr;</button><span class="muted">keys &larr; &rarr;, link a step with #step=N</span></div>
<canvas id="timeline"></canvas>
<div id="diverge"></div>
<div id="runs"></div>
<pre id="summary"></pre>
<div id="images" style="display:none"></div>
<script type="application/json" id="data">)page";

const char* const kViewerPageTail = R"page(</script>
<script>
"use strict";
const summary = {steps: 0, runs: 0, images: 0, images_decoded: 0, net_steps: 0, diverge_step: -1,
                 diverge_reported: null, step: null, errors: []};
function writeSummary() { document.getElementById("summary").textContent = JSON.stringify(summary); }
window.addEventListener("error", e => { summary.errors.push(String(e.message)); writeSummary(); });
function el(tag, cls, text) {
  const e = document.createElement(tag);
  if (cls) e.className = cls;
  if (text !== undefined) e.textContent = text;
  return e;
}
const D = JSON.parse(document.getElementById("data").textContent);
const holder = document.getElementById("images");
const imgs = D.images.map(b => {
  const im = new Image();
  im.src = "data:" + D.mime + ";base64," + b;
  holder.appendChild(im);
  return im;
});
const runs = D.runs;
const stepNumbers = [];
{
  const seen = new Set();
  for (const r of runs) for (const s of r.steps) if (!seen.has(s.step)) { seen.add(s.step); stepNumbers.push(s.step); }
  stepNumbers.sort((a, b) => a - b);
}
const byStep = runs.map(r => new Map(r.steps.map(s => [s.step, s])));
// the first step where the runs differ (as kitchen::diff_traces compares: action, data, observation)
function divergence() {
  if (runs.length < 2) return -1;
  const [a, b] = runs;
  if (a.initial_hash !== b.initial_hash && stepNumbers[0] === 1) return 0;
  for (const n of stepNumbers) {
    const x = byStep[0].get(n), y = byStep[1].get(n);
    if (!x || !y || x.hash !== y.hash) return n;
  }
  return -1;
}
let cur = 0;
function fmt(v, d) { return (v >= 0 ? "+" : "") + v.toFixed(d); }
function drawTimeline() {
  const c = document.getElementById("timeline");
  const w = c.clientWidth || 1000, h = 90;
  c.width = w; c.height = h;
  const g = c.getContext("2d");
  g.fillStyle = "#fff"; g.fillRect(0, 0, w, h);
  const n = stepNumbers.length;
  if (n === 0) return;
  const x = i => (i + 0.5) * w / n;
  const r0 = byStep[0];
  const qs = [];
  stepNumbers.forEach((k, i) => {
    const s = r0.get(k);
    if (!s) return;
    if (s.net) qs.push([i, s.net.q]);
    g.fillStyle = s.success ? "#0a0" : s.ok ? "#9bd" : "#e99";
    const bh = s.success ? 40 : s.ok ? 8 : 14;
    g.fillRect(x(i) - Math.max(1, w / n / 2), h - bh, Math.max(1, w / n), bh);
    if (s.reset) { g.fillStyle = "#888"; g.fillRect(x(i), 0, 1, h); }
  });
  if (qs.length > 1) {
    let lo = Infinity, hi = -Infinity;
    for (const [, q] of qs) { lo = Math.min(lo, q); hi = Math.max(hi, q); }
    const y = q => 6 + (hi > lo ? (hi - q) / (hi - lo) : 0.5) * (h - 50);
    g.strokeStyle = "#36c"; g.lineWidth = 1.5; g.beginPath();
    qs.forEach(([i, q], j) => j ? g.lineTo(x(i), y(q)) : g.moveTo(x(i), y(q)));
    g.stroke();
  }
  if (summary.diverge_step >= 0) {
    const i = stepNumbers.indexOf(Math.max(summary.diverge_step, stepNumbers[0]));
    if (i >= 0) { g.fillStyle = "#d22"; g.fillRect(x(i) - 1.5, 0, 3, h); }
  }
  g.fillStyle = "#000"; g.fillRect(x(cur) - 0.5, 0, 1, h);
}
function drawFrame(canvas, s) {
  const g = canvas.getContext("2d");
  const im = imgs[s.frame];
  g.clearRect(0, 0, 300, 300);
  if (im) g.drawImage(im, 0, 0);
  g.font = "11px sans-serif";
  s.objects.forEach((o, k) => {
    const [x0, y0, x1, y1] = o.box;
    const target = s.target && k === targetIndex(s);
    g.strokeStyle = target ? "#06f" : "#ff0";
    g.lineWidth = o.att !== undefined ? 1 + 5 * o.att : target ? 2.5 : 1.5;
    g.strokeRect(x0 + 0.5, y0 + 0.5, x1 - x0 - 1, y1 - y0 - 1);
    const t = o.label + (o.att !== undefined ? " " + (100 * o.att).toFixed(0) + "%" : "");
    const tw = g.measureText(t).width + 4;
    const ty = y0 > 13 ? y0 - 13 : y1;
    g.fillStyle = "rgba(0,0,0,0.65)"; g.fillRect(x0, ty, tw, 13);
    g.fillStyle = "#fff"; g.fillText(t, x0 + 2, ty + 10);
  });
}
function targetIndex(s) { return s.objects.findIndex(o => o.label === s.target); }
function stepPanel(r, s, n) {
  const p = el("div", "run");
  p.appendChild(el("h2", "", r.title));
  if (!s) { p.appendChild(el("div", "muted", "no step " + n + " in this run")); return p; }
  if (n === summary.diverge_step) p.classList.add("diverge");
  const row = el("div", "row");
  const cv = el("canvas", "frame"); cv.width = 300; cv.height = 300;
  drawFrame(cv, s);
  row.appendChild(cv);
  const side = el("div", "side");
  side.appendChild(el("span", "", "ego 84×84"));
  const ego = el("img", "ego"); ego.src = imgs[s.ego] ? imgs[s.ego].src : ""; side.appendChild(ego);
  side.appendChild(el("span", "", "after the step"));
  const af = el("img", "after"); af.src = imgs[s.after] ? imgs[s.after].src : ""; side.appendChild(af);
  row.appendChild(side);
  p.appendChild(row);
  const act = el("div", "act");
  act.appendChild(el("b", "", "step " + s.step + (s.reset ? " (new episode) " : " ")));
  act.appendChild(el("span", "", s.action + (s.target ? " " + s.target : "") + " "));
  act.appendChild(el("span", s.ok ? "okay" : "fail", s.ok ? "ok" : s.failure));
  act.appendChild(el("span", "", " · reward " + fmt(s.reward, 2) + " (step penalty " +
                               r.step_penalty.toFixed(2) + ")"));
  if (s.success) act.appendChild(el("span", "succ", " · task completed"));
  if (s.done && !s.success) act.appendChild(el("span", "muted", " · episode over"));
  p.appendChild(act);
  if (s.net) {
    const net = s.net;
    const d = el("div", "", "ε " + net.epsilon.toFixed(3) + " · " +
                  (net.random === 1 ? "random (ε draw)" : net.random === 0 ? "greedy" : "draw not logged") +
                  " · " + (net.greedy ? "the checkpoint's greedy choice" : "not the checkpoint's greedy choice") +
                  " · Q(action) " + net.q.toFixed(4));
    p.appendChild(d);
    const t = el("table");
    const hr = el("tr"); hr.appendChild(el("th", "", "top Q")); hr.appendChild(el("th", "", "action"));
    t.appendChild(hr);
    const chosen = s.action + (s.target ? " " + s.target : "");
    for (const [a, q] of net.top) {
      const tr = el("tr", a === chosen ? "chosen" : "");
      tr.appendChild(el("td", "", q.toFixed(4))); tr.appendChild(el("td", "", a));
      t.appendChild(tr);
    }
    p.appendChild(t);
  }
  const ps = el("div", "patches");
  const ti = targetIndex(s);
  s.objects.forEach((o, k) => {
    const b = el("div", "patch" + (k === ti ? " target" : ""));
    const im = el("img"); im.src = imgs[o.patch] ? imgs[o.patch].src : ""; b.appendChild(im);
    b.appendChild(el("div", "", o.label));
    if (o.att !== undefined) b.appendChild(el("div", "", "att " + (100 * o.att).toFixed(1) + "%"));
    if (o.sim !== undefined) b.appendChild(el("div", o.hit ? "okay" : "fail", "sim " + o.sim.toFixed(3)));
    ps.appendChild(b);
  });
  p.appendChild(ps);
  if (s.net && s.net.similarity)
    p.appendChild(el("div", "muted", "sim: cosine of the object model's predicted next encoding with the " +
                                  "next-step object it is labelled with (green: that object is also the nearest)"));
  p.appendChild(el("b", "", s.changes.length ? "state changes" : "no state change"));
  const ul = el("ul", "changes");
  for (const [field, text] of s.changes) {
    const li = el("li", D.diverge && n === D.diverge.step && field === D.diverge.field ? "mark" : "", text);
    li.title = field;
    ul.appendChild(li);
  }
  p.appendChild(ul);
  return p;
}
function show(i) {
  if (stepNumbers.length === 0) return;
  cur = Math.max(0, Math.min(stepNumbers.length - 1, i));
  const n = stepNumbers[cur];
  summary.step = n;
  document.getElementById("pos").textContent = "step " + n + " (" + (cur + 1) + " of " + stepNumbers.length + ")";
  const box = document.getElementById("runs");
  box.textContent = "";
  runs.forEach((r, k) => box.appendChild(stepPanel(r, byStep[k].get(n), n)));
  drawTimeline();
  writeSummary();
}
function fromHash() {
  const m = /^#step=(\d+)$/.exec(location.hash);
  if (!m) return false;
  const n = Number(m[1]);
  let i = stepNumbers.findIndex(k => k >= n);
  if (i < 0) i = stepNumbers.length - 1;
  show(i);
  return true;
}
function go(i) {
  const k = Math.max(0, Math.min(stepNumbers.length - 1, i));
  if (stepNumbers.length) location.hash = "step=" + stepNumbers[k];
}
window.addEventListener("load", () => {
  summary.runs = runs.length;
  summary.steps = stepNumbers.length;
  summary.net_steps = runs.length ? runs[0].steps.filter(s => s.net).length : 0;
  summary.images = imgs.length;
  summary.images_decoded = imgs.filter(im => im.complete && im.naturalWidth > 0).length;
  summary.diverge_step = divergence();
  summary.diverge_reported = D.diverge ? D.diverge.step : null;
  document.title = D.title;
  document.getElementById("title").textContent = D.title;
  if (D.diverge) {
    const d = document.getElementById("diverge");
    d.appendChild(el("b", "", "first divergent step " + D.diverge.step +
                              (D.diverge.field ? ", first differing field " + D.diverge.field : "")));
    d.appendChild(el("pre", "report", D.diverge.report));
  }
  document.getElementById("prev").onclick = () => go(cur - 1);
  document.getElementById("next").onclick = () => go(cur + 1);
  document.getElementById("timeline").addEventListener("click", e => {
    const c = e.currentTarget;
    go(Math.floor(e.offsetX / c.clientWidth * stepNumbers.length));
  });
  document.addEventListener("keydown", e => {
    if (e.key === "ArrowLeft") { go(cur - 1); e.preventDefault(); }
    if (e.key === "ArrowRight") { go(cur + 1); e.preventDefault(); }
    if (e.key === "Home") go(0);
    if (e.key === "End") go(stepNumbers.length - 1);
  });
  window.addEventListener("hashchange", fromHash);
  window.addEventListener("resize", drawTimeline);
  if (!fromHash()) show(0);
  writeSummary();
});
</script>
</body></html>
)page";

}  // namespace agent
