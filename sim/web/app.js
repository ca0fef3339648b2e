// ribbonlap serve: the page. Plain JavaScript and canvas drawing, no libraries, nothing from the network.
// Every change goes to POST /api/lap (one request in flight; changes made meanwhile are merged into the
// next one); the answer is drawn with the previous lap as a grey ghost.
'use strict';

const $ = (id) => document.getElementById(id);
const S = {
  state: null, track: null, lap: null, ghost: null,
  queue: [], busy: false, timings: [], drag: null, view: null, section: 0, optTimer: null, optJob: -1,
  gesture: null,
};

// A gesture (dragging the line, holding a slider) is one change for the ghost: it stays the lap before it.
function gestureStart() { S.gesture = { captured: false }; }
function gestureEnd() { S.gesture = null; }
const LEVEL_NAMES = ['Level 0 (no jerk limits)', 'Level 1 (longitudinal jerk)', 'Level 2 (full lateral coupling)'];
const LIMIT_COLOURS = {
  none: '#cbd5e1', grip: '#2563eb', engine: '#16a34a', wheelie: '#d97706', stoppie: '#dc2626',
  jerk: '#9333ea', top_speed: '#0f766e', contact: '#111827',
};

// ---- the API ----

async function api(method, url, body, times) {
  const opt = { method, headers: {} };
  if (body !== undefined) {
    opt.headers['Content-Type'] = 'application/json';
    opt.body = JSON.stringify(body);
  }
  const r = await fetch(url, opt);
  if (times) times.headers = performance.now();
  const j = await r.json();
  if (!r.ok) {
    const e = new Error(j.error || r.statusText);
    e.status = r.status;
    e.field = j.field;
    throw e;
  }
  return j;
}

const nextFrame = () => new Promise((resolve) => requestAnimationFrame(() => resolve()));

// Queue a request that answers with a lap; resolves with its timing once the lap is drawn. Parameter
// changes and drags made while one is in flight are merged into the next request.
function submit(url, body) {
  return new Promise((resolve, reject) => {
    const last = S.queue[S.queue.length - 1];
    const mergeable = (b) => b && Object.keys(b).every((k) => k === 'params' || k === 'drag');
    if (last && last.url === url && url === '/api/lap' && mergeable(last.body) && mergeable(body)) {
      if (body.params) last.body.params = Object.assign(last.body.params || {}, body.params);
      if (body.drag) last.body.drag = body.drag;
      last.waiters.push({ resolve, reject });
    } else {
      S.queue.push({ url, body, t0: performance.now(), waiters: [{ resolve, reject }] });
    }
    pump();
  });
}
const change = (body) => submit('/api/lap', body);

async function pump() {
  if (S.busy || !S.queue.length) return;
  S.busy = true;
  const item = S.queue.shift();
  try {
    const times = {};
    const lap = await api('POST', item.url, item.body, times);
    const t1 = performance.now();
    await acceptLap(lap);
    const t2 = performance.now();
    await nextFrame();
    const t3 = performance.now();
    const rec = {
      total: t3 - item.t0, drawn: t2 - item.t0, request: t1 - item.t0, answer: times.headers - item.t0,
      parse: t1 - times.headers, draw: t2 - t1, frame: t3 - t2, server: lap.server_ms, revision: lap.revision,
    };
    S.timings.push(rec);
    $('timing').textContent = `updated in ${rec.drawn.toFixed(1)} ms (server ${rec.server.toFixed(1)} ms, ` +
      `request + parse ${rec.request.toFixed(1)} ms, drawing ${rec.draw.toFixed(1)} ms; on screen after ${rec.total.toFixed(1)} ms)`;
    $('error').textContent = '';
    item.waiters.forEach((w) => w.resolve(rec));
  } catch (e) {
    $('error').textContent = e.message;
    await refreshState();
    item.waiters.forEach((w) => w.reject(e));
  }
  S.busy = false;
  pump();
}

async function acceptLap(lap) {
  if (!S.track || S.track.track_revision !== lap.track_revision) S.track = await api('GET', '/api/track');
  // the path's channels come only when the path changed: keep the last ones (or fetch them if they are stale)
  if (!lap.channels.x) {
    if (S.lap && S.lap.line_revision === lap.line_revision) {
      for (const k of ['n', 'x', 'y']) lap.channels[k] = S.lap.channels[k];
    } else {
      const full = await api('GET', '/api/lap');
      if (full.revision === lap.revision) lap = full;
      else for (const k of ['n', 'x', 'y']) lap.channels[k] = full.channels[k];
    }
  }
  // the ghost is the previous lap; during a gesture (a drag, a slider held) the lap before it began
  if (S.lap && S.lap.revision !== lap.revision && !(S.gesture && S.gesture.captured)) {
    S.ghost = S.lap;
    if (S.gesture) S.gesture.captured = true;
  }
  S.lap = lap;
  updateLineControls();
  showSummary();
  drawAll();
}

async function refreshState() {
  S.state = await api('GET', '/api/state');
  showState();
}

// ---- formatting ----

const fmt = (x, d) => (x === null || x === undefined || !isFinite(x) ? '–' : x.toFixed(d));
function fmtDelta(d, digits) {
  if (d === null || !isFinite(d)) return '';
  const s = d.toFixed(digits);
  return (d > 0 && Number(s) !== 0 ? '+' : '') + s;
}
function deltaClass(el, d) {
  el.classList.toggle('faster', d < -5e-4);
  el.classList.toggle('slower', d > 5e-4);
}

// ---- the state: controls and labels ----

function showState() {
  const st = S.state;
  const road = st.roads[st.road];
  $('subtitle').textContent = `${st.vehicle.name} (${st.vehicle.kind}) on ${road.label}, ${(road.length_m / 1000).toFixed(3)} km`;
  $('method').textContent = `numbers: station-grid integrator, ${LEVEL_NAMES[st.level]}, ${st.geometry} geometry, ${st.step_m} m stations`;
  $('jerk').value = st.jerk;
  $('geometry').value = st.geometry;
  const sel = $('road');
  if (sel.options.length !== st.roads.length) {
    sel.innerHTML = '';
    st.roads.forEach((r, k) => sel.add(new Option(`${r.label} (${(r.length_m / 1000).toFixed(3)} km)`, String(k))));
  }
  sel.value = String(st.road);
  buildParams();
  showReproduce();
}

function buildParams() {
  const box = $('params');
  if (!box.children.length) {
    for (const p of S.state.params) {
      const row = document.createElement('div');
      row.className = 'param';
      row.dataset.name = p.name;
      const step = (p.hi - p.lo) / 200;
      row.innerHTML = `<span class="name" title="${p.name} in the vehicle file (file value ${p.file_value} ${p.unit})">${p.label} [${p.unit}]</span>` +
        `<input type="range" min="${p.lo}" max="${p.hi}" step="${step}">` +
        `<input type="number" step="any" aria-label="${p.name}" id="param-${p.name}">`;
      box.appendChild(row);
      const [range, num] = row.querySelectorAll('input');
      range.addEventListener('input', () => {
        num.value = range.value;
        change({ params: { [p.name]: Number(range.value) } }).then(refreshState, () => {});
        markChanged();
      });
      num.addEventListener('change', () => {
        if (num.value === '' || !isFinite(Number(num.value))) return;
        range.value = num.value;
        change({ params: { [p.name]: Number(num.value) } }).then(refreshState, () => {});
      });
    }
  }
  for (const p of S.state.params) {
    const row = box.querySelector(`[data-name="${p.name}"]`);
    const [range, num] = row.querySelectorAll('input');
    if (document.activeElement !== num) num.value = String(p.value);
    if (document.activeElement !== range) range.value = String(p.value);
    row.classList.toggle('changed', p.value !== p.file_value);
  }
}

function markChanged() {
  // the rows whose value differs from the file (the state answers after each accepted change)
  if (!S.state) return;
  for (const row of $('params').children) {
    const p = S.state.params.find((q) => q.name === row.dataset.name);
    const v = Number(row.querySelector('input[type=number]').value);
    row.classList.toggle('changed', p && v !== p.file_value);
  }
}

function showReproduce() {
  const st = S.state;
  const edits = st.params.filter((p) => p.value !== p.file_value)
    .map((p) => `  ${p.name}: ${p.value}   (file: ${p.file_value})`);
  const road = st.roads[st.road].file;
  let cmd = `ribbonlap lap --road ${road} \\\n  --vehicle ${edits.length ? 'EDITED.yaml' : st.vehicle.file} \\\n` +
    `  --path line.csv --jerk ${st.jerk} --integrator grid`;
  if (st.geometry !== 'paper') cmd += ` --geometry ${st.geometry}`;
  if (st.step_m !== 1) cmd += ` --step ${st.step_m}`;
  if (edits.length) cmd += `\n\nEDITED.yaml: ${st.vehicle.file} with\n${edits.join('\n')}`;
  $('reproduce').textContent = cmd + '\n\nline.csv: the download above (the current line).';
}

// ---- the summary ----

function showSummary() {
  const lap = S.lap, g = S.ghost;
  const lt = $('lap-time');
  lt.textContent = `${fmt(lap.lap_time_s, 3)} s`;
  lt.dataset.lapTime = String(lap.lap_time_s);
  const d = g ? lap.lap_time_s - g.lap_time_s : null;
  const ld = $('lap-delta');
  ld.textContent = g ? `${fmtDelta(d, 3)} s vs previous` : '';
  ld.dataset.delta = g ? String(d) : '';
  deltaClass(ld, d || 0);
  $('lap-method').textContent = `station grid, ${LEVEL_NAMES[lap.level]}, ${lap.geometry} geometry; line: ${lap.line_source}`;
  for (let k = 0; k < 3; ++k) {
    $(`sec${k + 1}`).textContent = fmt(lap.sector_times_s[k], 3);
    const dd = g ? lap.sector_times_s[k] - g.sector_times_s[k] : null;
    const el = $(`dsec${k + 1}`);
    el.textContent = g ? fmtDelta(dd, 3) : '';
    deltaClass(el, dd || 0);
  }
  $('lap-extra').textContent = `speed ${fmt(lap.v_min_mps * 3.6, 1)} to ${fmt(lap.v_max_mps * 3.6, 1)} km/h; ` +
    `${lap.count} stations; sectors at ${fmt(lap.sector_bounds_m[0], 0)} m and ${fmt(lap.sector_bounds_m[1], 0)} m`;
  const w = Object.entries(lap.warnings).map(([k, v]) => `${k} at ${v.count} stations (first at s = ${v.first_s_m.toFixed(0)} m)`);
  $('warnings').textContent = w.length ? `warnings: ${w.join('; ')}` : '';
  $('line-source').textContent = `line: ${lap.line_source}`;
}

// ---- canvases ----

function setupCanvas(c) {
  const dpr = window.devicePixelRatio || 1;
  const w = c.clientWidth, h = c.clientHeight;
  if (c.width !== Math.round(w * dpr) || c.height !== Math.round(h * dpr)) {
    c.width = Math.round(w * dpr);
    c.height = Math.round(h * dpr);
  }
  const ctx = c.getContext('2d');
  ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
  ctx.clearRect(0, 0, w, h);
  return { ctx, w, h };
}

// A colour for t in [0, 1]: blue (slow) - cyan - yellow - red (fast).
function speedColour(t) {
  const stops = [[49, 54, 149], [69, 117, 180], [116, 173, 209], [171, 217, 233], [254, 224, 144], [253, 174, 97], [244, 109, 67], [215, 48, 39]];
  const x = Math.min(Math.max(t, 0), 1) * (stops.length - 1), i = Math.min(Math.floor(x), stops.length - 2), f = x - i;
  const c = stops[i].map((a, k) => Math.round(a + f * (stops[i + 1][k] - a)));
  return `rgb(${c[0]},${c[1]},${c[2]})`;
}

function niceTicks(lo, hi, n) {
  const span = hi - lo, raw = span / n, mag = Math.pow(10, Math.floor(Math.log10(raw)));
  const step = [1, 2, 5, 10].map((m) => m * mag).find((s) => s >= raw) || raw;
  const out = [];
  for (let v = Math.ceil(lo / step) * step; v <= hi + 1e-9; v += step) out.push(v);
  return out;
}

// The road (surface and edges) and the view that fits it, drawn once per track and canvas size.
function mapBackground(w, h) {
  const tr = S.track, dpr = window.devicePixelRatio || 1, key = `${tr.track_revision}:${w}x${h}@${dpr}`;
  if (S.mapBg && S.mapBg.key === key) return S.mapBg;
  const N = tr.count;
  const lx = new Float64Array(N), ly = new Float64Array(N), rx = new Float64Array(N), ry = new Float64Array(N);
  let x0 = Infinity, x1 = -Infinity, y0 = Infinity, y1 = -Infinity;
  for (let i = 0; i < N; ++i) {
    lx[i] = tr.x[i] + tr.w_left[i] * tr.nx[i];
    ly[i] = tr.y[i] + tr.w_left[i] * tr.ny[i];
    rx[i] = tr.x[i] - tr.w_right[i] * tr.nx[i];
    ry[i] = tr.y[i] - tr.w_right[i] * tr.ny[i];
    x0 = Math.min(x0, lx[i], rx[i]); x1 = Math.max(x1, lx[i], rx[i]);
    y0 = Math.min(y0, ly[i], ry[i]); y1 = Math.max(y1, ly[i], ry[i]);
  }
  const pad = 14, legend = 60;
  const k = Math.min((w - 2 * pad - legend) / (x1 - x0), (h - 2 * pad) / (y1 - y0));
  const ox = pad + ((w - 2 * pad - legend) - k * (x1 - x0)) / 2, oy = pad + ((h - 2 * pad) - k * (y1 - y0)) / 2;
  const V = { k, px: (x) => ox + (x - x0) * k, py: (y) => h - oy - (y - y0) * k, x0, y0, ox, oy, h, legend, pad };
  const canvas = document.createElement('canvas');
  canvas.width = Math.round(w * dpr);
  canvas.height = Math.round(h * dpr);
  const ctx = canvas.getContext('2d');
  ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
  // the road surface between the edges (a ring on a circuit), and the edges
  ctx.beginPath();
  for (let i = 0; i < N; ++i) (i ? ctx.lineTo : ctx.moveTo).call(ctx, V.px(lx[i]), V.py(ly[i]));
  if (tr.closed) {
    ctx.closePath();
    for (let i = 0; i < N; ++i) (i ? ctx.lineTo : ctx.moveTo).call(ctx, V.px(rx[i]), V.py(ry[i]));
    ctx.closePath();
  } else {
    for (let i = N - 1; i >= 0; --i) ctx.lineTo(V.px(rx[i]), V.py(ry[i]));
    ctx.closePath();
  }
  ctx.fillStyle = '#e2e8f0';
  ctx.fill('evenodd');
  ctx.strokeStyle = '#64748b';
  ctx.lineWidth = 1;
  ctx.stroke();
  S.mapBg = { key, canvas, V };
  return S.mapBg;
}

function drawMap() {
  const { ctx, w, h } = setupCanvas($('map'));
  const tr = S.track, lap = S.lap;
  if (!tr || !lap) return;
  const N = tr.count;
  const bg = mapBackground(w, h), V = bg.V;
  S.view = V;
  ctx.drawImage(bg.canvas, 0, 0, w, h);
  const pad = V.pad, legend = V.legend;
  // the previous lap's line, grey
  const g = S.ghost;
  if (g && g.track_revision === lap.track_revision) {
    ctx.beginPath();
    for (let i = 0; i < g.count; ++i) (i ? ctx.lineTo : ctx.moveTo).call(ctx, V.px(g.channels.x[i]), V.py(g.channels.y[i]));
    if (tr.closed) ctx.closePath();
    ctx.strokeStyle = 'rgba(100,100,100,0.55)';
    ctx.lineWidth = 2;
    ctx.stroke();
  }
  // the line coloured by speed, in 24 colour bins: runs of one bin are one subpath, one path per colour
  const c = lap.channels, vmin = lap.v_min_mps, vmax = lap.v_max_mps, bins = 24;
  const paths = Array.from({ length: bins }, () => new Path2D());
  const segs = tr.closed ? N : N - 1;
  let run = -1;
  for (let i = 0; i < segs; ++i) {
    const j = (i + 1) % N;
    const t = (0.5 * (c.v[i] + c.v[j]) - vmin) / Math.max(vmax - vmin, 1e-9);
    const b = Math.min(bins - 1, Math.max(0, Math.floor(t * bins)));
    if (b !== run) paths[b].moveTo(V.px(c.x[i]), V.py(c.y[i]));
    paths[b].lineTo(V.px(c.x[j]), V.py(c.y[j]));
    run = b;
  }
  ctx.lineWidth = 3;
  ctx.lineCap = 'butt';
  ctx.lineJoin = 'round';
  paths.forEach((p, b) => { ctx.strokeStyle = speedColour((b + 0.5) / bins); ctx.stroke(p); });
  // start, sector boundaries, and the chosen section
  const mark = (i, colour, r) => {
    ctx.beginPath();
    ctx.arc(V.px(c.x[i]), V.py(c.y[i]), r, 0, 2 * Math.PI);
    ctx.fillStyle = colour;
    ctx.fill();
  };
  mark(0, '#111827', 5);
  lap.sector_bounds_m.forEach((s) => mark(Math.min(N - 1, Math.round(s / tr.ds_m)), '#475569', 4));
  mark(S.section, S.drag ? '#f59e0b' : '#ea580c', S.drag ? 7 : 5);
  // the speed legend
  const lgx = w - legend + 14, lgy = pad + 20, lgh = Math.min(220, h - 2 * pad - 40);
  for (let y = 0; y < lgh; ++y) {
    ctx.fillStyle = speedColour(1 - y / lgh);
    ctx.fillRect(lgx, lgy + y, 12, 1);
  }
  ctx.fillStyle = '#1d2330';
  ctx.font = '11px system-ui, sans-serif';
  ctx.fillText('km/h', lgx - 4, lgy - 8);
  ctx.fillText(fmt(vmax * 3.6, 0), lgx + 15, lgy + 8);
  ctx.fillText(fmt(vmin * 3.6, 0), lgx + 15, lgy + lgh);
}

// Axes with ticks into the plot rectangle r = {x, y, w, h}; xoff moves the x labels down (room for a strip
// under the plot). Returns the maps.
function axes(ctx, r, xr, yr, xlabel, ylabel, xoff) {
  const X = (v) => r.x + (v - xr[0]) / (xr[1] - xr[0]) * r.w;
  const Y = (v) => r.y + r.h - (v - yr[0]) / (yr[1] - yr[0]) * r.h;
  const label = (v, ticks) => {
    const step = ticks.length > 1 ? ticks[1] - ticks[0] : 1;
    const x = Math.abs(v) < 1e-6 * step ? 0 : v; // no "-0.0"
    return x.toFixed(Math.max(0, Math.min(4, -Math.floor(Math.log10(step) + 1e-9))));
  };
  const dy = xoff || 0;
  ctx.font = '11px system-ui, sans-serif';
  ctx.strokeStyle = '#e2e8f0';
  ctx.fillStyle = '#4a5568';
  ctx.lineWidth = 1;
  const xt = niceTicks(xr[0], xr[1], 8), yt = niceTicks(yr[0], yr[1], 5);
  for (const v of xt) {
    ctx.beginPath(); ctx.moveTo(X(v), r.y); ctx.lineTo(X(v), r.y + r.h); ctx.stroke();
    const text = label(v, xt);
    ctx.fillText(text, X(v) - ctx.measureText(text).width / 2, r.y + r.h + 13 + dy);
  }
  for (const v of yt) {
    ctx.beginPath(); ctx.moveTo(r.x, Y(v)); ctx.lineTo(r.x + r.w, Y(v)); ctx.stroke();
    const text = label(v, yt);
    ctx.fillText(text, r.x - 5 - ctx.measureText(text).width, Y(v) + 4);
  }
  ctx.strokeStyle = '#94a3b8';
  ctx.strokeRect(r.x, r.y, r.w, r.h);
  ctx.fillStyle = '#1d2330';
  ctx.fillText(xlabel, r.x + r.w - ctx.measureText(xlabel).width, r.y + r.h + 26 + dy);
  ctx.fillText(ylabel, r.x, r.y - 5);
  return { X, Y };
}

// A polyline of n points (xs(i), ys(i)) through the maps X, Y, reduced to the first, lowest, highest and
// last point in each pixel column: the same picture with a few points per column, so that a 5000-station
// trace costs the rasteriser little (the canvas draws at the next frame, not when called).
function polyline(ctx, xs, ys, n, X, Y) {
  ctx.beginPath();
  let col = NaN, first = 0, lo = 0, hi = 0, last = 0, started = false;
  const flush = () => {
    const pts = [first, lo, hi, last].filter((v, k, a) => a.indexOf(v) === k).sort((a, b) => a - b);
    for (const i of pts) {
      if (started) ctx.lineTo(X(xs(i)), Y(ys(i)));
      else { ctx.moveTo(X(xs(i)), Y(ys(i))); started = true; }
    }
  };
  for (let i = 0; i < n; ++i) {
    const c = Math.round(X(xs(i))), y = ys(i);
    if (c !== col) {
      if (i) flush();
      col = c; first = lo = hi = last = i;
    } else {
      if (y < ys(lo)) lo = i;
      if (y > ys(hi)) hi = i;
      last = i;
    }
  }
  if (n) flush();
  ctx.stroke();
}

function drawSpeed() {
  const { ctx, w, h } = setupCanvas($('speed'));
  const tr = S.track, lap = S.lap;
  if (!tr || !lap) return;
  const N = lap.count, c = lap.channels, g = S.ghost;
  const strip = 14;
  const r = { x: 42, y: 16, w: w - 56, h: h - 16 - 34 - strip - 4 };
  const vtop = Math.ceil(lap.v_max_mps * 3.6 * 1.12 / 20) * 20;
  const { X, Y } = axes(ctx, r, [0, tr.length_m], [0, vtop], 'spine s [m]', 'speed [km/h]', strip + 3);
  ctx.save();
  ctx.beginPath(); ctx.rect(r.x, r.y, r.w, r.h); ctx.clip();
  // sector boundaries and the chosen section
  ctx.strokeStyle = '#94a3b8';
  ctx.setLineDash([3, 3]);
  for (const s of lap.sector_bounds_m) { ctx.beginPath(); ctx.moveTo(X(s), r.y); ctx.lineTo(X(s), r.y + r.h); ctx.stroke(); }
  ctx.strokeStyle = '#ea580c';
  ctx.beginPath(); ctx.moveTo(X(tr.s[S.section]), r.y); ctx.lineTo(X(tr.s[S.section]), r.y + r.h); ctx.stroke();
  // V_lim, the ghost, the speed
  ctx.setLineDash([]);
  ctx.strokeStyle = 'rgba(245,158,11,0.8)';
  ctx.lineWidth = 1;
  polyline(ctx, (i) => tr.s[i], (i) => Math.min(c.v_lim[i] * 3.6, vtop * 1.5), N, X, Y);
  if (g && g.track_revision === lap.track_revision) {
    ctx.strokeStyle = 'rgba(100,100,100,0.7)';
    ctx.lineWidth = 2;
    polyline(ctx, (i) => tr.s[i], (i) => g.channels.v[i] * 3.6, g.count, X, Y);
  }
  ctx.strokeStyle = '#1d4ed8';
  ctx.lineWidth = 1.5;
  polyline(ctx, (i) => tr.s[i], (i) => c.v[i] * 3.6, N, X, Y);
  ctx.restore();
  // the active limit as a strip of colour runs under the plot
  const sy = r.y + r.h + 2;
  let i0 = 0;
  for (let i = 1; i <= N; ++i) {
    if (i < N && c.limit[i] === c.limit[i0]) continue;
    ctx.fillStyle = LIMIT_COLOURS[lap.limit_names[c.limit[i0]]] || '#999';
    ctx.fillRect(X(tr.s[i0]), sy, Math.max(1, X(tr.s[Math.min(i, N - 1)]) - X(tr.s[i0])), strip);
    i0 = i;
  }
  // legend: lines and limits
  ctx.font = '11px system-ui, sans-serif';
  let lx = r.x + 170;
  const item = (colour, text, box) => {
    ctx.fillStyle = colour;
    if (box) ctx.fillRect(lx, 4, 10, 9); else ctx.fillRect(lx, 8, 14, 2);
    ctx.fillStyle = '#1d2330';
    ctx.fillText(text, lx + (box ? 13 : 17), 12);
    lx += ctx.measureText(text).width + (box ? 22 : 26);
  };
  item('#1d4ed8', 'speed');
  item('#f59e0b', 'V_lim');
  if (g) item('rgba(100,100,100,0.7)', 'previous');
  const used = new Set(c.limit);
  lap.limit_names.forEach((name, k) => { if (used.has(k)) item(LIMIT_COLOURS[name] || '#999', name, true); });
}

function drawGG() {
  const { ctx, w, h } = setupCanvas($('gg'));
  const lap = S.lap;
  if (!lap) return;
  const side = Math.min(w - 50, h - 50);
  const r = { x: 40 + (w - 50 - side) / 2, y: 16, w: side, h: side };
  const lim = 2;
  const { X, Y } = axes(ctx, r, [-lim, lim], [-lim, lim], 'ay~ / g (left +)', 'ax~ / g');
  ctx.strokeStyle = '#cbd5e1';
  ctx.beginPath(); ctx.arc(X(0), Y(0), (X(1) - X(0)), 0, 2 * Math.PI); ctx.stroke();
  // the points as pixels in an image (10 000 canvas rectangles would cost the rasteriser ~10 ms per frame)
  const dpr = window.devicePixelRatio || 1, W = Math.round(w * dpr), H = Math.round(h * dpr);
  if (!S.ggLayer || S.ggLayer.width !== W || S.ggLayer.height !== H) {
    // one image and layer canvas, reused while the size stays
    S.ggLayer = document.createElement('canvas');
    S.ggLayer.width = W;
    S.ggLayer.height = H;
    S.ggImage = ctx.createImageData(W, H);
  }
  const img = S.ggImage, px = img.data;
  px.fill(0);
  const dots = (ch, n, rgba) => {
    for (let i = 0; i < n; ++i) {
      const x0 = Math.round(X(ch.ay_g[i]) * dpr), y0 = Math.round(Y(ch.ax_g[i]) * dpr);
      for (let dy = -1; dy < 1; ++dy) {
        for (let dx = -1; dx < 1; ++dx) {
          const x = x0 + dx, y = y0 + dy;
          if (x < 0 || y < 0 || x >= W || y >= H) continue;
          const o = 4 * (y * W + x);
          px[o] = rgba[0]; px[o + 1] = rgba[1]; px[o + 2] = rgba[2]; px[o + 3] = rgba[3];
        }
      }
    }
  };
  if (S.ghost) dots(S.ghost.channels, S.ghost.count, [150, 150, 150, 140]);
  dots(lap.channels, lap.count, [29, 78, 216, 200]);
  S.ggLayer.getContext('2d').putImageData(img, 0, 0);
  ctx.drawImage(S.ggLayer, 0, 0, w, h);
}

// t(s) of a lap at spine fraction f (linear between stations)
function timeAtFraction(lap, f) {
  const x = f * (lap.count - 1), i = Math.min(Math.floor(x), lap.count - 2), u = x - i;
  return (1 - u) * lap.channels.t[i] + u * lap.channels.t[i + 1];
}

function drawDelta() {
  const { ctx, w, h } = setupCanvas($('delta'));
  const tr = S.track, lap = S.lap, g = S.ghost;
  if (!tr || !lap) return;
  const N = lap.count;
  const d = new Float64Array(N);
  let lo = -0.01, hi = 0.01;
  if (g) {
    for (let i = 0; i < N; ++i) {
      d[i] = lap.channels.t[i] - timeAtFraction(g, i / (N - 1));
      lo = Math.min(lo, d[i]); hi = Math.max(hi, d[i]);
    }
    const dl = lap.lap_time_s - g.lap_time_s;
    lo = Math.min(lo, dl); hi = Math.max(hi, dl);
  }
  const pad = 0.08 * (hi - lo);
  const r = { x: 50, y: 16, w: w - 64, h: h - 50 };
  const { X, Y } = axes(ctx, r, [0, tr.length_m], [lo - pad, hi + pad], 'spine s [m]', 'Δt [s] (> 0: slower than the previous lap)');
  ctx.strokeStyle = '#94a3b8';
  ctx.beginPath(); ctx.moveTo(r.x, Y(0)); ctx.lineTo(r.x + r.w, Y(0)); ctx.stroke();
  if (!g) {
    ctx.fillStyle = '#66707f';
    ctx.fillText('change something: the difference to the previous lap appears here', r.x + 10, r.y + 20);
    return;
  }
  ctx.strokeStyle = '#7c3aed';
  ctx.lineWidth = 1.5;
  polyline(ctx, (i) => tr.s[i], (i) => d[i], N, X, Y);
}

function drawOpt(status) {
  const { ctx, w, h } = setupCanvas($('opt-plot'));
  const hist = (status && status.history) || [];
  if (hist.length < 1) return;
  const ts = hist.map((p) => p[1]);
  const lo = Math.min(...ts), hi = Math.max(...ts), span = Math.max(hi - lo, 1e-3);
  const r = { x: 46, y: 14, w: w - 56, h: h - 44 };
  const { X, Y } = axes(ctx, r, [0, Math.max(hist[hist.length - 1][0], 1)], [lo - 0.05 * span, hi + 0.05 * span], 'iteration', 'lap [s]');
  ctx.strokeStyle = '#0f766e';
  ctx.lineWidth = 1.5;
  polyline(ctx, (i) => hist[i][0], (i) => hist[i][1], hist.length, X, Y);
}

function drawAll() {
  drawMap();
  drawSpeed();
  drawGG();
  drawDelta();
}

// ---- the line: drag on the map, or a section slider ----

function nSliderRange(i) {
  const tr = S.track, m = tr.margin_m;
  const el = $('sec-n');
  el.min = String(-(tr.w_right[i] - m));
  el.max = String(tr.w_left[i] - m);
}

function updateLineControls() {
  const tr = S.track, lap = S.lap;
  if (!tr || !lap) return;
  if (S.section >= tr.count) S.section = 0;
  const s = $('sec-s');
  s.max = String(tr.count - 1);
  s.value = String(S.section);
  $('sec-s-out').textContent = `${tr.s[S.section].toFixed(0)} m`;
  nSliderRange(S.section);
  $('sec-n').value = String(lap.channels.n[S.section]);
  $('sec-n-out').textContent = `${lap.channels.n[S.section].toFixed(2)} m`;
}

function moveLine(i, n) {
  const tr = S.track, m = tr.margin_m;
  n = Math.min(Math.max(n, -(tr.w_right[i] - m)), tr.w_left[i] - m);
  S.section = i;
  return change({ drag: { s: tr.s[i], n, width: Number($('bump').value) } }).catch(() => {});
}

function mapEventPoint(ev) {
  const rect = $('map').getBoundingClientRect();
  return [ev.clientX - rect.left, ev.clientY - rect.top];
}

function nearestStation(px, py) {
  const V = S.view, c = S.lap.channels;
  let best = -1, bd = Infinity;
  for (let i = 0; i < S.lap.count; ++i) {
    const dx = V.px(c.x[i]) - px, dy = V.py(c.y[i]) - py, d = dx * dx + dy * dy;
    if (d < bd) { bd = d; best = i; }
  }
  return { i: best, d: Math.sqrt(bd) };
}

function offsetAt(i, px, py) {
  // the world point under the pointer, projected on the lateral direction at station i
  const V = S.view, tr = S.track;
  const wx = V.x0 + (px - V.ox) / V.k, wy = V.y0 + (V.h - V.oy - py) / V.k;
  const nx = tr.nx[i], ny = tr.ny[i];
  return ((wx - tr.x[i]) * nx + (wy - tr.y[i]) * ny) / (nx * nx + ny * ny);
}

function setupDrag() {
  const map = $('map');
  map.addEventListener('pointerdown', (ev) => {
    if (!S.lap || !S.view) return;
    const [px, py] = mapEventPoint(ev);
    const hit = nearestStation(px, py);
    if (hit.d > 14) return;
    S.drag = { i: hit.i };
    S.section = hit.i;
    gestureStart();
    map.setPointerCapture(ev.pointerId);
    ev.preventDefault();
  });
  map.addEventListener('pointermove', (ev) => {
    if (!S.drag) return;
    const [px, py] = mapEventPoint(ev);
    moveLine(S.drag.i, offsetAt(S.drag.i, px, py));
  });
  const end = () => { if (S.drag) { S.drag = null; gestureEnd(); drawMap(); } };
  map.addEventListener('pointerup', end);
  map.addEventListener('pointercancel', end);
  $('sec-s').addEventListener('input', () => {
    S.section = Number($('sec-s').value);
    updateLineControls();
    drawMap();
    drawSpeed();
  });
  $('sec-n').addEventListener('input', () => {
    $('sec-n-out').textContent = `${Number($('sec-n').value).toFixed(2)} m`;
    moveLine(S.section, Number($('sec-n').value));
  });
  $('bump').addEventListener('input', () => { $('bump-out').textContent = `${$('bump').value} m`; });
  $('bump-out').textContent = `${$('bump').value} m`;
}

// ---- the other controls ----

function setupControls() {
  // a held slider is one gesture
  document.addEventListener('pointerdown', (ev) => { if (ev.target.type === 'range') gestureStart(); });
  document.addEventListener('pointerup', (ev) => { if (ev.target.type === 'range') gestureEnd(); });
  $('jerk').addEventListener('change', () => change({ jerk: $('jerk').value }).then(refreshState, () => {}));
  $('geometry').addEventListener('change', () => change({ geometry: $('geometry').value }).then(refreshState, () => {}));
  $('road').addEventListener('change', () => change({ road: Number($('road').value) }).then(refreshState, () => {}));
  $('line-initial').addEventListener('click', () => change({ line: 'initial' }).then(refreshState, () => {}));
  $('line-centre').addEventListener('click', () => change({ line: 'centre' }).then(refreshState, () => {}));
  $('reset-vehicle').addEventListener('click', () => {
    const params = {};
    S.state.params.forEach((p) => { params[p.name] = p.file_value; });
    change({ params }).then(refreshState, () => {});
  });
  $('opt-run').addEventListener('click', startOptimiser);
  window.addEventListener('resize', () => { drawAll(); });
}

async function startOptimiser() {
  try {
    const st = await api('POST', '/api/optimize', { init: $('opt-init').value, max_iterations: Number($('opt-iter').value) });
    S.optJob = st.job;
    $('opt-run').disabled = true;
    showOptimiser(st);
    pollOptimiser();
  } catch (e) {
    $('opt-status').textContent = e.message;
  }
}

function showOptimiser(st) {
  const last = st.history.length ? st.history[st.history.length - 1] : null;
  const level = ['none', 'long', 'full'].indexOf(st.jerk);
  let text = `${st.state}`;
  if (last) text += `: iteration ${last[0]}, ${last[1].toFixed(3)} s (objective: station grid, ${LEVEL_NAMES[level]}), ${st.seconds.toFixed(1)} s`;
  if (st.result) text += `; ${st.result.stop_reason}`;
  if (st.error) text += `: ${st.error}`;
  $('opt-status').textContent = text;
  drawOpt(st);
}

async function pollOptimiser() {
  clearTimeout(S.optTimer);
  let st;
  try {
    st = await api('GET', '/api/optimize');
  } catch (e) {
    $('opt-status').textContent = e.message;
    $('opt-run').disabled = false;
    return;
  }
  showOptimiser(st);
  if (st.state === 'running') {
    S.optTimer = setTimeout(pollOptimiser, 300);
    return;
  }
  $('opt-run').disabled = false;
  if (st.state === 'done' && st.job === S.optJob) {
    // load the optimised line (on the road it was optimised for)
    submit('/api/optimize/load', {}).then(() => {
      $('opt-status').textContent += `; loaded as a line through the path spline (what line.csv gives the CLI): ` +
        `${S.lap.lap_time_s.toFixed(3)} s (loaded)`;
      return refreshState();
    }, () => {});
  }
}

async function start() {
  setupControls();
  setupDrag();
  try {
    await refreshState();
    S.track = await api('GET', '/api/track');
    const lap = await api('GET', '/api/lap');
    await acceptLap(lap);
    const opt = await api('GET', '/api/optimize');
    if (opt.state === 'running') { S.optJob = opt.job; $('opt-run').disabled = true; pollOptimiser(); }
    document.body.dataset.ready = '1';
  } catch (e) {
    $('error').textContent = `could not load: ${e.message}`;
  }
}

window.rbl = { S, change, submit };
start();
