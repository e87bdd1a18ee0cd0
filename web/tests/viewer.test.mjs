// The viewer in headless Chromium against a real divitor-scp serving a rendered phantom
// exam (started by tests/web/viewer_browser_test.cpp, which passes what it made in the
// environment). Exits 1 naming every failed check. Environment:
//   DIVITOR_URL  DIVITOR_EXAM  DIVITOR_KEY_A (the exam's clinic)  DIVITOR_KEY_B (another
//   clinic)  DIVITOR_KEY_LAB  DIVITOR_SCREENSHOT (PNG to write)  DIVITOR_WORK (a temp folder)
//   DIVITOR_CUT_LENGTH (cuts.xml's maxillary mid-sagittal section length, mm)
import { createHash } from 'node:crypto';
import { execFileSync } from 'node:child_process';
import { readFileSync, writeFileSync } from 'node:fs';
import { join } from 'node:path';
import { parsePly } from '../src/ply.js';
import { env, openBrowser, openExam, signIn } from './harness.mjs';

const url = env('DIVITOR_URL'), exam = env('DIVITOR_EXAM');
const keyA = env('DIVITOR_KEY_A'), keyB = env('DIVITOR_KEY_B'), keyLab = env('DIVITOR_KEY_LAB');
const work = env('DIVITOR_WORK'), screenshotPath = env('DIVITOR_SCREENSHOT');

const failures = [];
function check(ok, what) {
  console.log(`${ok ? 'ok  ' : 'FAIL'} ${what}`);
  if (!ok) failures.push(what);
}
const get = (path, key, headers = {}) =>
  fetch(url + path, { headers: { ...(key ? { Authorization: 'Bearer ' + key } : {}), ...headers } });
const sha256 = (bytes) => createHash('sha256').update(bytes).digest('hex');

// Pixels of the 3D canvas unlike its background: how many, their bounding box, a hash.
async function picture(page) {
  return page.evaluate(() => {
    window.divitorTest.render();
    const gl = document.querySelector('#view');
    const c = document.createElement('canvas');
    c.width = gl.width;
    c.height = gl.height;
    const g = c.getContext('2d', { willReadFrequently: true });
    g.drawImage(gl, 0, 0);
    const d = g.getImageData(0, 0, c.width, c.height).data;
    let count = 0, x0 = c.width, y0 = c.height, x1 = -1, y1 = -1, hash = 2166136261, red = 0;
    for (let y = 0; y < c.height; ++y) for (let x = 0; x < c.width; ++x) {
      const i = 4 * (y * c.width + x);
      const r = d[i], gr = d[i + 1], b = d[i + 2];
      if (Math.abs(r - 0xf4) + Math.abs(gr - 0xf4) + Math.abs(b - 0xf0) > 24) {
        ++count;
        if (x < x0) x0 = x; if (x > x1) x1 = x; if (y < y0) y0 = y; if (y > y1) y1 = y;
      }
      if (r > 180 && gr < 60 && b < 60) ++red;
      if ((x & 3) === 0 && (y & 3) === 0) hash = Math.imul(hash ^ ((r >> 3) << 10 | (gr >> 3) << 5 | (b >> 3)), 16777619) >>> 0;
    }
    const rect = gl.getBoundingClientRect();
    return { count, box: [x0, y0, x1, y1], hash, red, width: c.width, height: c.height, left: rect.left, top: rect.top };
  });
}

// The client-pixel bounding box of these vertices (an arch's file frame) as the page projects them.
async function projectedBox(page, arch, positions) {
  return page.evaluate(({ arch, positions }) => {
    let x0 = Infinity, y0 = Infinity, x1 = -Infinity, y1 = -Infinity;
    for (let i = 0; i < positions.length; i += 3) {
      const p = window.divitorTest.project(arch, positions[i], positions[i + 1], positions[i + 2]);
      x0 = Math.min(x0, p.x); x1 = Math.max(x1, p.x); y0 = Math.min(y0, p.y); y1 = Math.max(y1, p.y);
    }
    return [x0, y0, x1, y1];
  }, { arch, positions: Array.from(positions) });
}

function manifestFiles(xml) {
  return [...xml.matchAll(/<file name="([^"]+)" size="(\d+)" sha256="([0-9a-f]{64})"/g)].map((m) => ({ name: m[1], size: Number(m[2]), sha256: m[3] }));
}
const manifestXml = async (key) => (await fetch(url + '/v1/xml', { method: 'POST', headers: { Authorization: 'Bearer ' + key },
  body: `<divitor-request version="1"><exam-manifest exam="${exam}"/></divitor-request>` })).text();

const browser = await openBrowser();
const { page } = browser;
const pageErrors = [], requestUrls = [];
page.on('pageerror', (e) => pageErrors.push(String(e)));
// The browser logs every refused call (the wrong key's 401, the clinic's 403) as a console
// error: those are expected answers, shown as messages; anything else is a fault.
page.on('console', (m) => {
  if (m.type() === 'error' && !/status of 40[13] /.test(m.text())) pageErrors.push(m.text());
});
page.on('request', (r) => requestUrls.push(r.url()));
try {
  // --- the page and its headers ---
  const response = await page.goto(url + '/');
  const h = response.headers();
  check(/script-src 'self'/.test(h['content-security-policy'] || '') && /frame-ancestors 'none'/.test(h['content-security-policy']),
    'the page has a strict Content-Security-Policy (script-src self, frame-ancestors none)');
  check(h['x-content-type-options'] === 'nosniff' && h['referrer-policy'] === 'no-referrer', 'nosniff and Referrer-Policy');

  // --- a wrong key gets the message ---
  await signIn(page, 'f'.repeat(64));
  await page.waitForSelector('#message.error:not([hidden])');
  check(/wrong or has been revoked/.test(await page.textContent('#message')), 'a wrong key: "The key was refused: it is wrong or has been revoked."');
  check(await page.isVisible('#sign-in'), 'a wrong key stays on the sign-in screen');

  // --- sign in, search ---
  await signIn(page, keyA);
  await page.waitForSelector(`#exam-table tr[data-exam="${exam}"]`);
  check(true, 'clinic A signs in and sees its exam in the list');
  check((await page.textContent(`#exam-table tr[data-exam="${exam}"]`)).includes('finished'), 'the list shows the exam state');
  await page.fill('#search [name=patient-id]', 'NO-SUCH-PATIENT');
  await page.click('#search button[type=submit]');
  await page.waitForFunction(() => document.querySelector('#page').textContent === 'no exam');
  check((await page.$$('#exam-table tbody tr')).length === 0, 'a search by an unknown patient id finds nothing');
  await page.fill('#search [name=patient-id]', '');
  await page.fill('#search [name=code]', exam);
  await page.selectOption('#search [name=state]', 'finished');
  await page.click('#search button[type=submit]');
  await page.waitForFunction(() => /of 1$/.test(document.querySelector('#page').textContent));
  check((await page.$$('#exam-table tbody tr')).length === 1, 'a search by exam code and state finds the one exam');

  // --- open the exam: the model in each standard view ---
  const opened = await openExam(page, exam);
  console.log(`first complete frame ${opened.pageMs} ms after the click (wall ${opened.wallMs} ms)`);
  const maxillary = parsePly(await (await get(`/v1/exams/${exam}/files/maxillary.ply`, keyA)).arrayBuffer(), 'maxillary.ply');
  const mandible = parsePly(await (await get(`/v1/exams/${exam}/files/mandible.ply`, keyA)).arrayBuffer(), 'mandible.ply');
  const views = {};
  for (const view of ['occlusal', 'frontal', 'left', 'right']) {
    await page.click(`[data-view="${view}"]`);
    const pic = await picture(page);
    views[view] = pic;
    const a = await projectedBox(page, 'maxillary', maxillary.positions), b = await projectedBox(page, 'mandible', mandible.positions);
    const expected = [Math.min(a[0], b[0]) - pic.left, Math.min(a[1], b[1]) - pic.top, Math.max(a[2], b[2]) - pic.left, Math.max(a[3], b[3]) - pic.top];
    const off = Math.max(...expected.map((e, i) => Math.abs(e - pic.box[i])));
    const boxArea = (expected[2] - expected[0]) * (expected[3] - expected[1]);
    check(off <= 3, `${view} view: the silhouette spans the model's projected box (worst edge ${off.toFixed(1)} px off)`);
    check(pic.count > 0.25 * boxArea && pic.count <= boxArea + 4 * (pic.box[2] - pic.box[0] + pic.box[3] - pic.box[1]),
      `${view} view: the silhouette covers ${(100 * pic.count / boxArea).toFixed(0)} % of that box`);
  }
  check(new Set(Object.values(views).map((v) => v.hash)).size === 4, 'the four standard views are four different pictures');

  // --- rotate with the mouse, then a standard view puts the picture back ---
  const box = await page.locator('#view').boundingBox();
  await page.click('[data-view="occlusal"]');
  await page.mouse.move(box.x + box.width / 2, box.y + box.height / 2);
  await page.mouse.down();
  await page.mouse.move(box.x + box.width / 2 + 120, box.y + box.height / 2 + 40, { steps: 8 });
  await page.mouse.up();
  const rotated = await picture(page);
  check(rotated.hash !== views.occlusal.hash, 'dragging the mouse rotates the model (the picture changes)');
  await page.click('[data-view="occlusal"]');
  check((await picture(page)).hash === views.occlusal.hash, 'the occlusal view button gives the occlusal picture again');
  await page.mouse.move(box.x + box.width / 2, box.y + box.height / 2);
  await page.mouse.wheel(0, -400);
  const zoomed = await picture(page);
  check(zoomed.count > views.occlusal.count * 1.2, 'the wheel zooms in (the model covers more pixels)');
  await page.click('#reset');

  // --- move the mandible and put it back; hide a tooth; opacity ---
  await page.click('[data-view="left"]');
  const before = await picture(page);
  await page.locator('fieldset[data-arch="mandible"] [data-open]').fill('10');
  const opened10 = await picture(page);
  check(opened10.hash !== before.hash && opened10.box[3] - opened10.box[1] > before.box[3] - before.box[1] + 5,
    'opening the bite by 10 mm moves the mandible down (the left view grows taller)');
  await page.click('fieldset[data-arch="mandible"] [data-home]');
  check((await picture(page)).hash === before.hash, '"Put back" puts the mandible back in occlusion');
  await page.click('[data-show="maxillary"]');
  await page.click('[data-view="occlusal"]');
  const upperAlone = await picture(page);
  const toothBox = page.locator('#teeth input[data-tooth="11"]');
  check(await toothBox.count() === 1, 'the teeth list has tooth 11');
  await toothBox.uncheck();
  check((await picture(page)).hash !== upperAlone.hash, 'hiding tooth 11 changes the picture');
  await toothBox.check();
  await page.locator('fieldset[data-arch="maxillary"] [data-opacity]').fill('0.3');
  const faint = await picture(page);
  check(faint.hash !== upperAlone.hash, 'the maxillary opacity changes the picture');
  await page.locator('fieldset[data-arch="maxillary"] [data-opacity]').fill('1');

  // --- the ruler between two vertices of the maxillary, seen from its teeth ---
  await page.click('[data-view="occlusal"]');
  const rows = (await (await get(`/v1/exams/${exam}/files/occlusion.xml`, keyA)).text()).match(/<maxillary-transform rows="([^"]+)"/)[1]
    .split(';').map((r) => r.trim().split(/\s+/).map(Number));
  const world = (i) => [0, 1, 2].map((r) => rows[r][0] * maxillary.positions[3 * i] + rows[r][1] * maxillary.positions[3 * i + 1] + rows[r][2] * maxillary.positions[3 * i + 2] + rows[r][3]);
  // The vertex nearest the camera (lowest, the camera looks up at the teeth) on each side.
  const lowest = (side) => {
    let best = -1, bestZ = Infinity;
    for (let i = 0; i < maxillary.positions.length / 3; ++i) {
      const w = world(i);
      if (side * w[0] > 12 && w[2] < bestZ) { bestZ = w[2]; best = i; }
    }
    return best;
  };
  const [i1, i2] = [lowest(1), lowest(-1)];
  const v = (i) => [maxillary.positions[3 * i], maxillary.positions[3 * i + 1], maxillary.positions[3 * i + 2]];
  const truth = Math.hypot(...v(i1).map((c, k) => c - v(i2)[k]));
  // Hovering a cusp tip names its tooth.
  const tip = await page.evaluate(([x, y, z]) => window.divitorTest.project('maxillary', x, y, z), v(i1));
  await page.mouse.move(tip.x, tip.y);
  await page.waitForSelector('#tooltip:not([hidden])', { timeout: 5000 }).catch(() => {});
  const tipText = await page.textContent('#tooltip');
  check(await page.isVisible('#tooltip') && /^tooth (1[1-8]|2[1-8])$/.test(tipText), `hovering the left cusp tip shows its tooth number ("${tipText}")`);
  await page.click('#ruler');
  for (const i of [i1, i2]) {
    const p = await page.evaluate(([x, y, z]) => window.divitorTest.project('maxillary', x, y, z), v(i));
    await page.mouse.click(p.x, p.y);
  }
  const measured = Number(await page.getAttribute('#ruler-out', 'data-mm'));
  check(Math.abs(measured - truth) <= 0.1, `the ruler reads ${measured.toFixed(3)} mm between two known vertices ${truth.toFixed(3)} mm apart (within 0.1 mm)`);
  await page.click('#ruler');

  // --- a measurement row highlights its landmarks ---
  await page.click('[data-show="both"]');
  await page.click('#measurements tbody tr:first-child');
  await page.waitForFunction(() => window.divitorTest.markers() > 0);
  const marked = await picture(page);
  check(await page.evaluate(() => window.divitorTest.markers()) === 2 && marked.red > 20,
    `the first measurement row marks its 2 landmarks in red on the model (${marked.red} red pixels)`);

  // --- the picture of the view ---
  const [download] = await Promise.all([page.waitForEvent('download'), page.click('#save-png')]);
  const pngPath = join(work, 'view.png');
  await download.saveAs(pngPath);
  const png = readFileSync(pngPath);
  const canvasSize = await page.evaluate(() => [document.querySelector('#view').width, document.querySelector('#view').height]);
  check(png.subarray(1, 4).toString() === 'PNG' && png.readUInt32BE(16) === canvasSize[0] && png.readUInt32BE(20) === canvasSize[1],
    `"Save PNG" downloads a ${canvasSize[0]} x ${canvasSize[1]} PNG of the view (${download.suggestedFilename()})`);
  check(download.suggestedFilename() === `${exam}-view.png`, 'the PNG is named after the exam');
  await page.waitForFunction(() => document.querySelectorAll('#gallery img').length > 0 && [...document.querySelectorAll('#gallery img')].every((i) => i.complete && i.naturalWidth > 0));
  check(true, `the night's snapshots show in the gallery (${await page.locator('#gallery img').count()} pictures)`);
  await page.click('#measurements tbody tr:nth-child(4)');
  await page.locator('fieldset[data-arch="mandible"] [data-open]').fill('8');
  await page.click('[data-view="frontal"]');
  await page.screenshot({ path: screenshotPath });

  // --- downloads: the ZIP through the page, then checked file by file ---
  const files = manifestFiles(await manifestXml(keyA));
  check(files.length > 10, `the manifest lists ${files.length} files`);
  const [zipDownload] = await Promise.all([page.waitForEvent('download'), page.click('#zip')]);
  const zipPath = join(work, 'exam.zip');
  await zipDownload.saveAs(zipPath);
  const listing = JSON.parse(execFileSync('/usr/bin/python3', ['-c', `
import hashlib, json, sys, zipfile
z = zipfile.ZipFile(sys.argv[1])
bad = z.testzip()
print(json.dumps({"bad": bad, "files": {i.filename: [i.file_size, hashlib.sha256(z.read(i)).hexdigest()] for i in z.infolist()}}))`, zipPath]).toString());
  check(listing.bad === null, 'python zipfile: every CRC-32 of the ZIP is right');
  const inZip = listing.files;
  const wrong = files.filter((f) => !inZip[`${exam}/${f.name}`] || inZip[`${exam}/${f.name}`][1] !== f.sha256 || inZip[`${exam}/${f.name}`][0] !== f.size);
  check(wrong.length === 0 && Object.keys(inZip).length === files.length,
    `the ZIP holds every manifest file with its size and SHA-256 (${Object.keys(inZip).length} entries${wrong.length ? '; wrong: ' + wrong.map((f) => f.name).join(', ') : ''})`);
  let unzipOk = true;
  try { execFileSync('unzip', ['-tq', zipPath]); } catch { unzipOk = false; }
  check(unzipOk, 'unzip -t accepts the ZIP');
  const whole = Buffer.from(await (await get(`/v1/exams/${exam}/zip`, keyA)).arrayBuffer());
  check(whole.equals(readFileSync(zipPath)), 'the ZIP is the same bytes on every request');
  const cut = Math.floor(whole.length * 0.37);
  const head = await get(`/v1/exams/${exam}/zip`, keyA, { Range: `bytes=0-${cut - 1}` });
  const rest = await get(`/v1/exams/${exam}/zip`, keyA, { Range: `bytes=${cut}-` });
  const resumed = Buffer.concat([Buffer.from(await head.arrayBuffer()), Buffer.from(await rest.arrayBuffer())]);
  check(head.status === 206 && rest.status === 206 && rest.headers.get('content-range') === `bytes ${cut}-${whole.length - 1}/${whole.length}` &&
    sha256(resumed) === sha256(whole), `a ZIP download resumed with Range at byte ${cut} gives the same ZIP`);
  const ply = files.find((f) => f.name === 'maxillary.ply');
  const gz = await fetch(url + `/v1/exams/${exam}/files/maxillary.ply`, { headers: { Authorization: 'Bearer ' + keyA, 'Accept-Encoding': 'gzip' } });
  const plyBytes = Buffer.from(await gz.arrayBuffer());
  check(gz.headers.get('content-encoding') === 'gzip' && sha256(plyBytes) === ply.sha256, 'a mesh comes gzip-encoded and decodes to the manifest\'s bytes');
  const cached = await get(`/v1/exams/${exam}/files/maxillary.ply`, keyA, { 'If-None-Match': `"${ply.sha256}"` });
  check(cached.status === 304, 'If-None-Match with the SHA-256 → 304 Not Modified');

  // --- a clinic key cannot set fields; a lab key can ---
  await page.fill('#set-field [name=name]', 'colour');
  await page.fill('#set-field [name=value]', 'blue');
  await page.click('#set-field button');
  await page.waitForSelector('#message.error:not([hidden])');
  check(/lab key/.test(await page.textContent('#message')), `a clinic key setting a field gets the server's message ("${await page.textContent('#message')}")`);

  // --- sign out; clinic B sees nothing of clinic A's exam ---
  await page.click('#sign-out');
  check(await page.evaluate(() => sessionStorage.length) === 0 && (await browser.context.cookies()).length === 0,
    'signing out forgets the key (sessionStorage empty, no cookie)');
  await signIn(page, keyB);
  await page.waitForSelector('#exams:not([hidden])');
  await page.waitForFunction(() => document.querySelector('#page').textContent !== '');
  check((await page.$$(`#exam-table tr[data-exam="${exam}"]`)).length === 0, 'clinic B does not see clinic A\'s exam in the list');
  for (const path of [`/v1/exams/${exam}/zip`, `/v1/exams/${exam}/files/maxillary.ply`]) {
    const r = await get(path, keyB);
    check(r.status === 404, `clinic B gets 404 for ${path}`);
  }
  check(!/<file /.test(await manifestXml(keyB)), 'clinic B gets no manifest of clinic A\'s exam');

  // --- the lab sees every clinic's exams and fills a field from the page ---
  await page.click('#sign-out');
  await signIn(page, keyLab);
  await page.waitForSelector(`#exam-table tr[data-exam="${exam}"]`);
  await openExam(page, exam);
  await page.fill('#set-field [name=name]', 'colour');
  await page.fill('#set-field [name=value]', 'blue');
  await page.click('#set-field button');
  await page.waitForFunction(() => /colour\s*blue/.test(document.querySelector('#fields').textContent));
  check(true, 'a lab key sets the field "colour" from the page and the exam shows it');

  check(!requestUrls.some((u) => [keyA, keyB, keyLab].some((k) => u.includes(k))), 'no request URL carries a key');
  check(pageErrors.length === 0, `no script error in the page${pageErrors.length ? ': ' + pageErrors.join(' | ') : ''}`);
} catch (e) {
  failures.push('the test stopped: ' + (e && e.stack ? e.stack : e));
  console.log('FAIL', e && e.stack ? e.stack : e);
  await page.screenshot({ path: join(work, 'failure.png') }).catch(() => {});
} finally {
  await browser.close();
}
if (failures.length) {
  console.log(`${failures.length} check(s) failed`);
  process.exit(1);
}
console.log('all checks passed');
