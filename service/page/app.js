// The interactive page of `elbow serve`: sliders drive the /v1 endpoints, the answers and
// the table's surfaces are drawn on canvases. No libraries: the page must work offline.
'use strict';

const $ = (id) => document.getElementById(id);
const SLIDERS = ['alpha_b', 'alpha_t', 'force_N', 'theta_deg'];
// Which inputs each scenario reads (the solved one is hidden).
const INPUTS = {
  forward: ['alpha_b', 'alpha_t', 'force_N'],
  inverse: ['theta_deg', 'force_N'],  // plus the other muscle's activation
  state: ['theta_deg', 'alpha_b', 'alpha_t'],
};
const CURVE_THETA = Array.from({length: 141}, (_, i) => 10 + i);

const state = {tables: [], surfaces: {}, busy: false, pending: false, answer: null, curve: null, roots: []};

async function api(method, path, body) {
  const res = await fetch(path, {method, headers: {'Content-Type': 'application/json'},
                                 body: body === undefined ? undefined : JSON.stringify(body)});
  const json = await res.json();
  return {status: res.status, json};
}

function value(id) { return Number($(id).value); }
function fmt(x, digits = 4) { return x === null || x === undefined ? '–' : Number(x).toFixed(digits); }

function inputsOf(scenario) {
  const keys = INPUTS[scenario].slice();
  if (scenario === 'inverse') keys.push($('muscle').value === 'biceps' ? 'alpha_t' : 'alpha_b');
  return keys;
}

function currentQuery() {
  const scenario = $('scenario').value;
  const q = {method: $('method').value, table: $('table').value};
  for (const k of inputsOf(scenario)) q[k] = value(k);
  if (scenario === 'inverse') q.muscle = $('muscle').value;
  return {scenario, q};
}

function showInputs() {
  const scenario = $('scenario').value;
  const shown = inputsOf(scenario);
  for (const k of SLIDERS) $('row-' + k).style.display = shown.includes(k) ? '' : 'none';
  $('muscle-row').style.display = scenario === 'inverse' ? '' : 'none';
  for (const k of SLIDERS) $(k + '-value').textContent = fmt(value(k), k === 'force_N' || k === 'theta_deg' ? 1 : 4);
}

// The answer's own values become the state every plot marks.
function equilibriumState(a) {
  return {theta: a.theta_deg, alpha_b: a.alpha_b, alpha_t: a.alpha_t, force_N: a.force_N};
}

function showAnswer(status, body) {
  const a = status === 422 ? body.answer : body;
  $('error').textContent = status === 200 ? '' : (body.error || ('HTTP ' + status));
  if (!a || Array.isArray(a)) { state.answer = null; return; }
  state.answer = a;
  const solved = a.scenario === 'inverse' ? 'alpha' : a.scenario === 'state' ? 'force_N' : 'theta_deg';
  $('solved-name').textContent = {alpha: 'α_' + (a.muscle === 'biceps' ? 'B' : 'T'), force_N: 'F (N)', theta_deg: 'θ (°)'}[solved];
  $('solved-value').textContent = fmt(a[solved], 6);
  $('theta').textContent = fmt(a.theta_deg, 6);
  $('iterations').textContent = a.iterations;
  $('trust').textContent = a.trusted ? 'trusted' : 'UNTRUSTED';
  $('trust').className = a.trusted ? 'trusted' : 'untrusted';
  $('error-estimate').textContent = Number(a.error_estimate).toExponential(2);
  $('source').textContent = a.source;
  $('wall').textContent = (a.wall_s * 1e6).toFixed(1) + ' µs';
}

// M(θ) of docs/model.md §1 is linear in F: M(θ; F) = (F − F_eq(θ)) · l_F(θ), with F_eq the
// force-from-state answer at θ; one batch of state queries gives the whole curve.
async function refreshCurve(s) {
  const queries = CURVE_THETA.map((t) => ({theta_deg: t, alpha_b: s.alpha_b, alpha_t: s.alpha_t,
                                           allow_untrusted: true, table: $('table').value}));
  const r = await api('POST', '/v1/state', queries);
  if (r.status !== 200) return;
  state.curve = r.json.map((a) => ({theta: a.theta_deg, M: (s.force_N - a.force_N) * a.lever_arms_mm.force,
                                    lb: a.lever_arms_mm.biceps, lt: a.lever_arms_mm.triceps}));
  const roots = await api('POST', '/v1/forward', {alpha_b: s.alpha_b, alpha_t: s.alpha_t, force_N: s.force_N,
                                                  method: 'interp', allow_untrusted: true, table: $('table').value});
  state.roots = roots.status === 200 ? roots.json.roots : [];
}

async function update() {
  if (state.busy) { state.pending = true; return; }
  state.busy = true;
  document.body.dataset.idle = '0';  // for the browser test: the plots are being redrawn
  try {
    do {
      state.pending = false;
      showInputs();
      const {scenario, q} = currentQuery();
      const r = await api('POST', '/v1/' + scenario, q);
      showAnswer(r.status, r.json);
      if (state.answer) await refreshCurve(equilibriumState(state.answer));
      draw();
    } while (state.pending);
  } finally {
    state.busy = false;
    document.body.dataset.idle = '1';
  }
}

async function solveLive() {
  const {scenario, q} = currentQuery();
  $('live-result').textContent = 'solving on the FE model…';
  const table = state.answer;
  const r = await api('POST', '/v1/' + scenario, Object.assign({}, q, {live: true}));
  const live = r.status === 422 ? r.json.answer : r.json;
  if (r.status !== 200 && r.status !== 422) { $('live-result').textContent = r.json.error; return; }
  const rows = [['θ (°)', 'theta_deg', 6], ['α_B', 'alpha_b', 5], ['α_T', 'alpha_t', 5], ['F (N)', 'force_N', 4],
                ['B (N)', 'biceps_force_N', 3], ['T (N)', 'triceps_force_N', 3], ['iterations', 'iterations', 0],
                ['FE solves', 'fe_solves', 0], ['wall (s)', 'wall_s', 3]];
  let html = '<table class="compare"><tr><th></th><th>table</th><th>live FE</th></tr>';
  for (const [name, key, d] of rows)
    html += `<tr><th>${name}</th><td>${table ? fmt(table[key], d) : '–'}</td><td>${fmt(live[key], d)}</td></tr>`;
  $('live-result').innerHTML = html + '</table>' + (r.status === 422 ? r.json.error : '');
}

function parseCsv(text) {
  const lines = text.trim().split(/\r?\n/);
  const head = lines[0].split(',').map((s) => s.trim());
  for (const k of ['t', 'alpha_b', 'alpha_t', 'force_N'])
    if (!head.includes(k)) throw new Error('the CSV needs a column ' + k);
  return lines.slice(1).filter((l) => l.trim()).map((l) => {
    const cells = l.split(',');
    const step = {};
    for (const k of ['t', 'alpha_b', 'alpha_t', 'force_N']) step[k] = Number(cells[head.indexOf(k)]);
    return step;
  });
}

async function solveSeries() {
  let steps;
  try { steps = parseCsv($('series-csv').value); } catch (e) { $('series-table').textContent = e.message; return; }
  const r = await api('POST', '/v1/series', {steps, method: $('method').value, table: $('table').value});
  const answers = r.status === 200 ? r.json : r.status === 422 ? r.json.answer : null;
  if (!answers) { $('series-table').textContent = r.json.error; return; }
  state.series = answers;
  let html = '<table class="compare"><tr><th>t</th><th>θ (°)</th><th>iterations</th><th>trusted</th></tr>';
  for (const a of answers) html += `<tr><td>${a.t}</td><td>${fmt(a.theta_deg, 6)}</td><td>${a.iterations}</td><td>${a.trusted}</td></tr>`;
  $('series-table').innerHTML = html + '</table>' + (r.status === 422 ? r.json.error : '');
  draw();
}

// ---- drawing ---------------------------------------------------------------------------

function axes(ctx, box, xr, yr, xlabel, ylabel) {
  const [x0, y0, w, h] = box;
  ctx.strokeStyle = '#888'; ctx.fillStyle = '#444'; ctx.lineWidth = 1; ctx.font = '11px sans-serif';
  ctx.strokeRect(x0, y0, w, h);
  const X = (x) => x0 + (x - xr[0]) / (xr[1] - xr[0]) * w;
  const Y = (y) => y0 + h - (y - yr[0]) / (yr[1] - yr[0]) * h;
  for (let i = 0; i <= 4; ++i) {
    const xv = xr[0] + i * (xr[1] - xr[0]) / 4, yv = yr[0] + i * (yr[1] - yr[0]) / 4;
    ctx.fillText(xv.toPrecision(3), X(xv) - 10, y0 + h + 13);
    ctx.fillText(yv.toPrecision(3), 2, Y(yv) + 4);
  }
  ctx.fillText(xlabel, x0 + w / 2 - 10, y0 + h + 26);
  ctx.fillText(ylabel, x0 + 4, y0 - 4);
  return {X, Y};
}

function range(values) {
  let lo = Infinity, hi = -Infinity;
  for (const v of values) if (Number.isFinite(v)) { lo = Math.min(lo, v); hi = Math.max(hi, v); }
  if (!(hi > lo)) { lo -= 1; hi += 1; }
  return [lo, hi];
}

function line(ctx, pts, color) {
  ctx.strokeStyle = color; ctx.lineWidth = 1.5; ctx.beginPath();
  pts.forEach(([x, y], i) => (i ? ctx.lineTo(x, y) : ctx.moveTo(x, y)));
  ctx.stroke();
}

function drawMoment() {
  const c = $('moment-plot'), ctx = c.getContext('2d');
  ctx.clearRect(0, 0, c.width, c.height);
  if (!state.curve) return;
  const yr = range(state.curve.map((p) => p.M).concat([0]));
  const {X, Y} = axes(ctx, [55, 15, 400, 245], [10, 150], yr, 'θ (°)', 'M (N·mm)');
  line(ctx, [[X(10), Y(0)], [X(150), Y(0)]], '#bbb');
  line(ctx, state.curve.map((p) => [X(p.theta), Y(p.M)]), '#23395d');
  for (const r of state.roots) {
    ctx.beginPath(); ctx.arc(X(r.theta_deg), Y(0), 5, 0, 2 * Math.PI);
    ctx.strokeStyle = '#b00020'; ctx.fillStyle = '#b00020'; ctx.lineWidth = 2;
    r.stable ? ctx.fill() : ctx.stroke();
  }
  if (state.answer) line(ctx, [[X(state.answer.theta_deg), Y(yr[0])], [X(state.answer.theta_deg), Y(yr[1])]], '#e08000');
}

function drawLevers() {
  const c = $('lever-plot'), ctx = c.getContext('2d');
  ctx.clearRect(0, 0, c.width, c.height);
  if (!state.curve) return;
  const yr = range(state.curve.flatMap((p) => [p.lb, p.lt]));
  const {X, Y} = axes(ctx, [55, 15, 400, 245], [10, 150], yr, 'θ (°)', 'lever arm (mm): biceps blue, triceps red');
  line(ctx, state.curve.map((p) => [X(p.theta), Y(p.lb)]), '#1f5fbf');
  line(ctx, state.curve.map((p) => [X(p.theta), Y(p.lt)]), '#bf1f1f');
  if (state.answer) line(ctx, [[X(state.answer.theta_deg), Y(yr[0])], [X(state.answer.theta_deg), Y(yr[1])]], '#e08000');
}

// A perceptually ordered dark-blue → yellow ramp (viridis-like), t in [0, 1].
function colour(t) {
  const stops = [[68, 1, 84], [59, 82, 139], [33, 145, 140], [94, 201, 98], [253, 231, 37]];
  const s = Math.min(Math.max(t, 0), 1) * (stops.length - 1), i = Math.min(Math.floor(s), stops.length - 2), f = s - i;
  return stops[i].map((v, k) => Math.round(v + f * (stops[i + 1][k] - v)));
}

function drawMap(muscle) {
  const c = $(muscle + '-map'), ctx = c.getContext('2d');
  ctx.clearRect(0, 0, c.width, c.height);
  const s = state.surfaces[muscle];
  if (!s) return;
  const [vlo, vhi] = range(s.values.flat());
  const th = s.theta_deg, al = s.alpha;
  const {X, Y} = axes(ctx, [55, 15, 400, 245], [th[0], th[th.length - 1]], [al[0], al[al.length - 1]], 'θ (°)',
                      'α  (' + vlo.toFixed(0) + '–' + vhi.toFixed(0) + ' N)');
  for (let i = 0; i < th.length; ++i)
    for (let j = 0; j < al.length; ++j) {
      const x0 = X(i ? (th[i - 1] + th[i]) / 2 : th[0]), x1 = X(i + 1 < th.length ? (th[i] + th[i + 1]) / 2 : th[i]);
      const y0 = Y(j ? (al[j - 1] + al[j]) / 2 : al[0]), y1 = Y(j + 1 < al.length ? (al[j] + al[j + 1]) / 2 : al[j]);
      const v = s.values[i][j];
      ctx.fillStyle = v === null || !s.converged[i][j] ? '#ccc' : `rgb(${colour((v - vlo) / (vhi - vlo)).join(',')})`;
      ctx.fillRect(x0, y1, x1 - x0 + 0.5, y0 - y1 + 0.5);
    }
  const a = state.answer;
  if (a) {
    const x = X(a.theta_deg), y = Y(muscle === 'biceps' ? a.alpha_b : a.alpha_t);
    ctx.strokeStyle = '#fff'; ctx.lineWidth = 3;
    line(ctx, [[x - 6, y - 6], [x + 6, y + 6]], '#e00'); line(ctx, [[x - 6, y + 6], [x + 6, y - 6]], '#e00');
  }
}

function drawSeries() {
  const c = $('series-plot'), ctx = c.getContext('2d');
  ctx.clearRect(0, 0, c.width, c.height);
  if (!state.series || !state.series.length) return;
  const ts = state.series.map((a) => a.t), thetas = state.series.map((a) => a.theta_deg);
  const {X, Y} = axes(ctx, [55, 15, 400, 245], range(ts), range(thetas), 't', 'θ (°)');
  line(ctx, state.series.map((a) => [X(a.t), Y(a.theta_deg)]), '#23395d');
  for (const a of state.series) { ctx.beginPath(); ctx.arc(X(a.t), Y(a.theta_deg), 3, 0, 2 * Math.PI); ctx.fill(); }
}

function draw() { drawMoment(); drawLevers(); drawMap('biceps'); drawMap('triceps'); drawSeries(); }

async function loadSurfaces() {
  for (const muscle of ['biceps', 'triceps']) {
    const r = await api('GET', `/v1/surface?muscle=${muscle}&field=force_N&table=${encodeURIComponent($('table').value)}`);
    state.surfaces[muscle] = r.status === 200 ? r.json : null;
  }
}

async function init() {
  const r = await api('GET', '/v1/tables');
  state.tables = r.json.tables;
  for (const t of state.tables) $('table').add(new Option(`${t.id} (${t.model_sha256.slice(0, 12)}…)`, t.id));
  const describe = () => {
    const t = state.tables.find((x) => x.id === $('table').value);
    $('table-info').textContent = `${t.path} — ${t.grid.theta_deg.n} θ × ${t.grid.alpha_biceps.n}/${t.grid.alpha_triceps.n} α, ` +
                                  `created ${t.created_utc}, live FE ${t.live_fe ? 'on' : 'off'}`;
    $('live').disabled = !t.live_fe;
  };
  describe();
  await loadSurfaces();
  for (const k of SLIDERS) $(k).addEventListener('input', () => requestAnimationFrame(update));
  for (const k of ['scenario', 'muscle', 'method']) $(k).addEventListener('change', update);
  $('table').addEventListener('change', async () => { describe(); await loadSurfaces(); update(); });
  $('live').addEventListener('click', solveLive);
  $('series-run').addEventListener('click', solveSeries);
  $('series-file').addEventListener('change', async (e) => {
    if (e.target.files.length) $('series-csv').value = await e.target.files[0].text();
  });
  await update();
  document.body.dataset.ready = '1';  // for the browser test
}

init();
