// The page of `elbow serve` in a real browser (Debian's headless Chromium, driven by
// playwright-core): load it, read the displayed θ, move the α_B slider, and check that the
// page shows the θ the API answers for the same query. Any console error fails the test.
// Usage: node page_test.mjs ELBOW_BIN PAPER_CSV SCREENSHOT_PNG
import {spawn, execFileSync} from 'node:child_process';
import {mkdtempSync, rmSync} from 'node:fs';
import {tmpdir} from 'node:os';
import {join} from 'node:path';
import {chromium} from 'playwright-core';

const [elbow, paperCsv, screenshot] = process.argv.slice(2);
const scratch = mkdtempSync(join(tmpdir(), 'elbow_browser_'));
const failures = [];
const check = (ok, what) => { if (!ok) failures.push(what); };

function startServer(table) {
  return new Promise((resolve, reject) => {
    const server = spawn(elbow, ['serve', '--port', '0', '--table', table], {stdio: ['ignore', 'pipe', 'inherit']});
    let out = '';
    const timer = setTimeout(() => { server.kill('SIGKILL'); reject(new Error('no ready line from elbow serve')); }, 30000);
    server.stdout.on('data', (d) => {
      out += d;
      const m = out.match(/listening on (http:\/\/127\.0\.0\.1:\d+\/)/);
      if (m) { clearTimeout(timer); resolve({server, url: m[1]}); }
    });
    server.on('exit', (code) => reject(new Error('elbow serve exited with ' + code)));
  });
}

async function apiTheta(url, q) {
  const r = await fetch(url + 'v1/forward', {method: 'POST', body: JSON.stringify(q)});
  const a = await r.json();
  if (r.status !== 200) throw new Error('API answered ' + r.status + ': ' + JSON.stringify(a));
  return a.theta_deg.toFixed(6);
}

const table = join(scratch, 'paper.h5');
execFileSync(elbow, ['import-table', '--csv', paperCsv, '--out', table]);
const {server, url} = await startServer(table);
let browser = null;
try {
  // A fresh profile (--user-data-dir), which playwright takes as the persistent context's directory.
  browser = await chromium.launchPersistentContext(join(scratch, 'profile'), {
    executablePath: '/usr/bin/chromium',
    args: ['--headless', '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run',
           '--disable-background-networking', '--disable-component-update', '--disable-sync'],
    viewport: {width: 1350, height: 1000},
  });
  const page = await browser.newPage();
  page.on('console', (m) => { if (m.type() === 'error') failures.push('console error: ' + m.text()); });
  page.on('pageerror', (e) => failures.push('page error: ' + e.message));
  page.on('requestfailed', (r) => failures.push('request failed: ' + r.url()));
  await page.goto(url);
  await page.waitForSelector('body[data-ready="1"]', {timeout: 20000});
  const base = {alpha_b: 0.8858, alpha_t: 0.29, force_N: 44, method: 'newton'};
  const shown = await page.textContent('#theta');
  check(shown === await apiTheta(url, base), `initial θ ${shown} is not the API's`);
  // Move α_B: the page must follow with the API's equilibrium for the new value.
  await page.fill('#alpha_b', '0.65');
  const expected = await apiTheta(url, {...base, alpha_b: 0.65});
  await page.waitForFunction((t) => document.getElementById('theta').textContent === t, expected, {timeout: 5000})
      .catch(() => failures.push('after moving α_B the page shows ' + 'θ ≠ ' + expected));
  await page.waitForSelector('body[data-idle="1"]', {timeout: 5000});
  check((await page.textContent('#trust')) === 'trusted', 'the answer is not shown as trusted');
  check((await page.textContent('#source')) === 'table', 'the source is not the table');
  // The series box: the paper's Table 5 on the paper's table.
  await page.click('#series-run');
  await page.waitForSelector('#series-table table', {timeout: 5000});
  check((await page.locator('#series-table tr').count()) === 4, 'the series table does not have 3 steps');
  await page.screenshot({path: screenshot, fullPage: true});
} catch (e) {
  failures.push(String(e));
} finally {
  if (browser) await browser.close();
  server.kill('SIGTERM');  // whatever failed: no server is left behind
  rmSync(scratch, {recursive: true, force: true});
}
if (failures.length) {
  console.error(failures.join('\n'));
  process.exit(1);
}
console.log('page test passed; screenshot ' + screenshot);
