// The monitor's pages: HTML and a script that follows /api/events (Server-Sent Events) and plots
// with Chart.js, served by the monitor itself as /chart.js (no other network).
#include "busride/monitor/monitor.hpp"

namespace busride::monitor {
namespace {

// Shared by the pages: the style, number formatting and the table helpers.
const char* const common_head = R"HTML(<meta charset="utf-8">
<meta name="viewport" content="width=device-width, initial-scale=1">
<script src="/chart.js"></script>
<style>
body { font-family: sans-serif; margin: 1em 2em; color: #222; }
h1 { font-size: 1.4em; } h2 { font-size: 1.1em; margin-top: 1.2em; }
table { border-collapse: collapse; font-size: 0.9em; }
td, th { border: 1px solid #ccc; padding: 2px 8px; text-align: right; }
th { background: #f2f2f2; } td.name { text-align: left; }
.status-running { color: #1a6fb0; } .status-complete { color: #1a9850; }
.status-failed { color: #d73027; } .status-starting { color: #888; }
.charts { display: flex; flex-wrap: wrap; gap: 1em; }
.chart { width: 560px; height: 260px; }
.facts span { font-weight: bold; }
</style>
<script>
function fmt(v, digits) {
  if (v === null || v === undefined || !isFinite(v)) return '–';
  return Number(v).toPrecision(digits || 4);
}
function el(tag, attrs, text) {
  const e = document.createElement(tag);
  for (const k in (attrs || {})) e.setAttribute(k, attrs[k]);
  if (text !== undefined) e.textContent = text;
  return e;
}
function setText(id, text) { const e = document.getElementById(id); if (e) e.textContent = text; }
function setStatus(s) {
  const e = document.getElementById('status');
  e.textContent = s; e.className = 'status-' + s;
}
</script>)HTML";

std::string page(const std::string& title, const std::string& body) {
  return "<!doctype html>\n<html><head><title>" + title + "</title>\n" + common_head +
         "</head><body>\n" + body + "\n</body></html>\n";
}

const char* const run_body = R"HTML(
<h1>busride run <span id="run"></span> <span id="scenario"></span>: <span id="status" class="status-starting">starting</span></h1>
<p class="facts">step <span id="step">0</span> of <span id="steps">0</span>
 · plotted to step <span id="plotted-step">-1</span> (t = <span id="plotted-time">0</span> s)
 · frames <span id="frames">0</span> · dropped frames <span id="dropped-frames">0</span>
 · real time <span id="realtime">off</span></p>
<p id="error" style="color:#d73027"></p>
<h2>Floor and body, last 10 s</h2>
<div id="charts" class="charts"></div>
<h2>Running ratings (ISO 2631-1; a_w in the comfort band's colour)</h2>
<table id="metrics"><thead><tr><th>seat</th><th>point</th><th>a_w m/s²</th><th>VDV m/s^1.75</th></tr></thead><tbody></tbody></table>
<h2>Grant-to-completion latency</h2>
<p class="facts">p50 <span id="latency-p50">–</span> µs · p99 <span id="latency-p99">–</span> µs
 · max <span id="latency-max">–</span> µs · overruns <span id="overruns">0</span>
 · worst lateness <span id="worst-lateness">–</span> ms</p>
<div class="chart"><canvas id="latency-chart"></canvas></div>
<h2>Sensors</h2>
<table id="sensors"><thead><tr><th>sensor</th><th>input age p50 µs</th><th>p99 µs</th><th>max µs</th><th>lines</th><th>garbled</th><th>held</th><th>late</th></tr></thead><tbody></tbody></table>
<p id="no-sensors">no live sensors in this run</p>
<div id="final" hidden>
<h2>Final metrics (metrics.csv)</h2>
<table id="final-metrics"><thead><tr><th>seat</th><th>point</th><th>metric</th><th>value</th></tr></thead><tbody></tbody></table>
</div>
<script>
const palette = ['#1f77b4', '#d62728', '#2ca02c', '#9467bd', '#ff7f0e', '#8c564b', '#e377c2', '#17becf'];
let names = [], windowS = 10, charts = {}, columns = [], lastT = null, stepS = 0.001;
let latencyChart = null;
function setupCharts(seriesNames) {
  names = seriesNames;
  const box = document.getElementById('charts');
  box.innerHTML = '';
  charts = {}; columns = [];
  names.forEach((n, i) => {
    const dot = n.indexOf('.');
    const seat = n.substring(0, dot);
    if (!charts[seat]) {
      const div = el('div', {class: 'chart'});
      const canvas = el('canvas', {id: 'chart-' + seat});
      div.appendChild(canvas); box.appendChild(div);
      charts[seat] = new Chart(canvas, {type: 'line', data: {datasets: []},
        options: {animation: false, parsing: false, normalized: true, responsive: true,
          maintainAspectRatio: false, elements: {point: {radius: 0}, line: {borderWidth: 1}},
          plugins: {title: {display: true, text: seat + ': acceleration, m/s²'}},
          scales: {x: {type: 'linear', title: {display: true, text: 't, s'}}}}});
    }
    const c = charts[seat];
    const ds = {label: n.substring(dot + 1), data: [], borderColor: palette[c.data.datasets.length % palette.length]};
    c.data.datasets.push(ds);
    columns.push(ds);
  });
}
function addRows(rows) {
  if (!rows.length) return;
  for (const r of rows) {
    for (let i = 0; i < columns.length && i + 1 < r.length; ++i)
      columns[i].data.push({x: r[0], y: r[i + 1]});
    lastT = r[0];
  }
  for (const ds of columns) {
    let cut = 0;
    while (cut < ds.data.length && ds.data[cut].x < lastT - windowS) ++cut;
    if (cut) ds.data.splice(0, cut);
  }
  for (const seat in charts) charts[seat].update('none');
  setText('plotted-time', lastT.toFixed(3));
  setText('plotted-step', String(Math.round(lastT / stepS)));
}
function showMetrics(metrics) {
  const body = document.querySelector('#metrics tbody');
  const byKey = {};
  for (const m of metrics) {
    const key = m.seat + '|' + m.point;
    if (!byKey[key]) byKey[key] = {seat: m.seat, point: m.point};
    if (m.metric === 'a_w' || m.metric === 'a_wz') { byKey[key].a_w = m.value; byKey[key].colour = m.colour; }
    if (m.metric === 'vdv') byKey[key].vdv = m.value;
  }
  body.innerHTML = '';
  for (const key in byKey) {
    const r = byKey[key];
    if (r.a_w === undefined && r.vdv === undefined) continue;
    const tr = el('tr', {'data-seat': r.seat, 'data-point': r.point});
    tr.appendChild(el('td', {class: 'name'}, r.seat));
    tr.appendChild(el('td', {class: 'name'}, r.point));
    const aw = el('td', {class: 'a_w'}, fmt(r.a_w));
    if (r.colour) aw.style.background = r.colour;
    tr.appendChild(aw);
    tr.appendChild(el('td', {class: 'vdv'}, fmt(r.vdv)));
    body.appendChild(tr);
  }
}
function showFinal(metrics) {
  const body = document.querySelector('#final-metrics tbody');
  body.innerHTML = '';
  for (const m of metrics) {
    const tr = el('tr', {class: 'final', 'data-seat': m.seat, 'data-point': m.point,
                         'data-metric': m.metric, 'data-value': String(m.value)});
    tr.appendChild(el('td', {class: 'name'}, m.seat));
    tr.appendChild(el('td', {class: 'name'}, m.point));
    tr.appendChild(el('td', {class: 'name'}, m.metric));
    tr.appendChild(el('td', {}, String(m.value)));
    body.appendChild(tr);
  }
  document.getElementById('final').hidden = false;
}
function showLatency(l, s) {
  setText('latency-p50', fmt(l.p50_us)); setText('latency-p99', fmt(l.p99_us));
  setText('latency-max', fmt(l.max_us)); setText('overruns', String(s.overruns || 0));
  setText('worst-lateness', s.worst_lateness_ms === undefined ? '–' : fmt(s.worst_lateness_ms));
  const h = l.histogram || [];
  const labels = h.map(b => '< ' + b.upper_us + ' µs'), counts = h.map(b => b.count);
  if (!latencyChart) {
    latencyChart = new Chart(document.getElementById('latency-chart'), {type: 'bar',
      data: {labels: labels, datasets: [{label: 'grants', data: counts, backgroundColor: '#1a6fb0'}]},
      options: {animation: false, responsive: true, maintainAspectRatio: false,
        scales: {y: {type: 'logarithmic', title: {display: true, text: 'grants'}}}}});
  } else {
    latencyChart.data.labels = labels; latencyChart.data.datasets[0].data = counts;
    latencyChart.update('none');
  }
}
function showSensors(list) {
  const body = document.querySelector('#sensors tbody');
  body.innerHTML = '';
  document.getElementById('no-sensors').hidden = list.length > 0;
  document.getElementById('sensors').hidden = list.length === 0;
  for (const s of list) {
    const tr = el('tr', {'data-sensor': s.component});
    tr.appendChild(el('td', {class: 'name'}, s.component));
    for (const v of [s.input_age_p50_us, s.input_age_p99_us, s.input_age_max_us])
      tr.appendChild(el('td', {}, fmt(v)));
    for (const v of [s.lines, s.garbled, s.held, s.late]) tr.appendChild(el('td', {}, String(v)));
    body.appendChild(tr);
  }
}
function show(s, dropped, version) {
  setStatus(s.status || 'starting');
  setText('run', s.run || ''); setText('scenario', s.scenario ? '(' + s.scenario + ')' : '');
  setText('step', String(s.step)); setText('steps', String(s.steps));
  setText('frames', String(version)); setText('dropped-frames', String(dropped));
  setText('realtime', s.realtime_factor > 0 ? '×' + s.realtime_factor : 'off');
  setText('error', s.error || '');
  if (s.step_s) stepS = s.step_s;
  showMetrics(s.metrics || []);
  if (s.latency) showLatency(s.latency, s);
  showSensors(s.sensors || []);
  if (s.status === 'complete') showFinal(s.metrics || []);
}
const events = new EventSource('/api/events');
events.onmessage = (e) => {
  const f = JSON.parse(e.data);
  if (f.series) { setupCharts(f.series); windowS = f.window_s || 10; }
  show(f.state, f.dropped_frames, f.version);
  addRows(f.rows || []);
};
events.onerror = () => { if (document.getElementById('status').textContent !== 'complete')
  setText('error', 'the monitor is gone (the run ended or was stopped)'); events.close(); };
</script>)HTML";

const char* const sweep_body = R"HTML(
<h1>busride sweep <span id="study"></span>: <span id="status" class="status-starting">starting</span></h1>
<p class="facts">scenarios <span id="scenarios-done">0</span> done of <span id="scenarios-total">0</span>
 · running <span id="scenarios-running">0</span> · failed <span id="scenarios-failed">0</span>
 · elapsed <span id="elapsed">0</span> s · ETA <span id="eta">–</span>
 · frames <span id="frames">0</span> · dropped frames <span id="dropped-frames">0</span></p>
<p id="error" style="color:#d73027"></p>
<h2>Workers</h2>
<table id="workers"><thead><tr><th>worker</th><th>scenarios done</th><th>scenarios per minute</th><th>running</th></tr></thead><tbody></tbody></table>
<h2>Comfort map (a_w at each seat, mean over the finished scenarios, in its comfort band's colour)</h2>
<div class="chart" style="width:700px;height:320px"><canvas id="map-chart"></canvas></div>
<h2>Comfort table (a_w, m/s², in the comfort band's colour)</h2>
<table id="comfort"><thead><tr><th>scenario</th><th>seat</th><th>point</th><th>a_w</th></tr></thead><tbody></tbody></table>
<h2>Finished scenarios</h2>
<ul id="scenarios"></ul>
<script>
let mapChart = null;
function show(s, dropped, version) {
  setStatus(s.status || 'starting');
  setText('study', s.study || '');
  setText('scenarios-done', String(s.scenarios_done)); setText('scenarios-total', String(s.scenarios_total));
  setText('scenarios-running', String(s.scenarios_running)); setText('scenarios-failed', String(s.scenarios_failed));
  setText('elapsed', fmt(s.elapsed_s, 3)); setText('eta', s.eta_s >= 0 ? fmt(s.eta_s, 3) + ' s' : '–');
  setText('frames', String(version)); setText('dropped-frames', String(dropped));
  setText('error', (s.failures || []).join('\n'));
  const wb = document.querySelector('#workers tbody'); wb.innerHTML = '';
  for (const w of (s.workers || [])) {
    const tr = el('tr', {'data-worker': w.worker});
    tr.appendChild(el('td', {}, String(w.worker))); tr.appendChild(el('td', {}, String(w.done)));
    tr.appendChild(el('td', {}, fmt(w.per_minute, 3))); tr.appendChild(el('td', {class: 'name'}, w.running || ''));
    wb.appendChild(tr);
  }
  const rows = s.results || [];
  const cb = document.querySelector('#comfort tbody'); cb.innerHTML = '';
  for (const r of rows) {
    if (r.metric !== 'a_w') continue;
    const tr = el('tr', {class: 'result', 'data-scenario': r.scenario, 'data-seat': r.seat,
                         'data-point': r.point, 'data-value': String(r.value)});
    for (const t of [r.scenario, r.seat, r.point]) tr.appendChild(el('td', {class: 'name'}, t));
    const td = el('td', {}, fmt(r.value)); td.style.background = r.colour; tr.appendChild(td);
    cb.appendChild(tr);
  }
  const points = (s.comfort_map || []).map(m => ({x: m.x_m, y: m.y_m, colour: m.colour,
    label: m.seat + ' ' + s.map_point + ': ' + fmt(m.a_w, 3) + ' m/s² (' + m.scenarios + ' scenarios)'}));
  const data = {datasets: [{label: 'seats', data: points, pointRadius: 9,
    backgroundColor: points.map(p => p.colour)}]};
  if (!mapChart) {
    mapChart = new Chart(document.getElementById('map-chart'), {type: 'scatter', data: data,
      options: {animation: false, responsive: true, maintainAspectRatio: false,
        plugins: {legend: {display: false}, tooltip: {callbacks: {label: c => c.raw.label}}},
        scales: {x: {title: {display: true, text: 'x, m (from the front axle)'}},
                 y: {title: {display: true, text: 'y, m (left +)'}}}}});
  } else { mapChart.data = data; mapChart.update('none'); }
  const list = document.getElementById('scenarios'); list.innerHTML = '';
  for (const id of (s.finished || [])) {
    const li = el('li'); li.appendChild(el('a', {href: '/scenario?id=' + encodeURIComponent(id), class: 'scenario-link'}, id));
    list.appendChild(li);
  }
}
const events = new EventSource('/api/events');
events.onmessage = (e) => { const f = JSON.parse(e.data); show(f.state, f.dropped_frames, f.version); };
events.onerror = () => { if (document.getElementById('status').textContent !== 'complete')
  setText('error', 'the monitor is gone (the sweep ended or was stopped)'); events.close(); };
</script>)HTML";

const char* const scenario_body = R"HTML(
<h1>Scenario <span id="scenario-id"></span></h1>
<p><a href="/">back to the sweep</a></p>
<p id="error" style="color:#d73027"></p>
<div id="charts" class="charts"></div>
<h2>Metrics</h2>
<table id="scenario-metrics"><thead><tr><th>seat</th><th>point</th><th>metric</th><th>value</th><th>unit</th></tr></thead><tbody></tbody></table>
<script>
const id = new URLSearchParams(location.search).get('id') || '';
setText('scenario-id', id);
const base = '/files/scenarios/' + encodeURIComponent(id) + '/';
function csv(text) { return text.trim().split('\n').map(l => l.split(',')); }
fetch(base + 'metrics.csv').then(r => { if (!r.ok) throw new Error('no metrics.csv for ' + id); return r.text(); })
  .then(t => { const body = document.querySelector('#scenario-metrics tbody');
    for (const f of csv(t).slice(1)) { const tr = el('tr');
      f.forEach((v, i) => tr.appendChild(el('td', {class: i < 3 || i == 4 ? 'name' : ''}, v))); body.appendChild(tr); } })
  .catch(e => setText('error', e.message));
fetch(base + 'timeseries.csv').then(r => r.ok ? r.text() : null).then(t => {
  if (t === null) { setText('error', 'this scenario kept no time series (the report keeps those it plots)'); return; }
  const rows = csv(t), head = rows[0], box = document.getElementById('charts');
  const step = Math.max(1, Math.floor(rows.length / 2000));
  const bySeat = {};
  head.forEach((n, i) => { if (i === 0 || !n.endsWith('.acc_z')) return;
    const seat = n.substring(0, n.indexOf('.')); (bySeat[seat] = bySeat[seat] || []).push(i); });
  for (const seat in bySeat) {
    const div = el('div', {class: 'chart'}), canvas = el('canvas'); div.appendChild(canvas); box.appendChild(div);
    const datasets = bySeat[seat].map((i, k) => { const d = [];
      for (let r = 1; r < rows.length; r += step) d.push({x: +rows[r][0], y: +rows[r][i]});
      return {label: head[i].substring(seat.length + 1), data: d, borderWidth: 1, pointRadius: 0}; });
    new Chart(canvas, {type: 'line', data: {datasets: datasets}, options: {animation: false, parsing: false,
      maintainAspectRatio: false, plugins: {title: {display: true, text: seat + ': acceleration, m/s²'}},
      scales: {x: {type: 'linear', title: {display: true, text: 't, s'}}}}});
  }
});
</script>)HTML";

}  // namespace

const std::string& run_page() {
  static const std::string p = page("busride run monitor", run_body);
  return p;
}

const std::string& sweep_page() {
  static const std::string p = page("busride sweep monitor", sweep_body);
  return p;
}

const std::string& scenario_page() {
  static const std::string p = page("busride scenario", scenario_body);
  return p;
}

}  // namespace busride::monitor
