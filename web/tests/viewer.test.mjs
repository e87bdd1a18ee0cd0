// The viewer in headless Chromium against a real divitor-scp serving a rendered phantom
// exam (started by tests/web/viewer_browser_test.cpp, which passes what it made in the
// environment). Exits 1 naming every failed check. Environment:
//   DIVITOR_URL  DIVITOR_EXAM  DIVITOR_KEY_A (the exam's clinic)  DIVITOR_KEY_B (another
//   clinic)  DIVITOR_KEY_LAB  DIVITOR_SCREENSHOT (PNG to write)  DIVITOR_WORK (a temp folder)
//   DIVITOR_CLI (the divitor command line: its `cut` checks the viewer's cuts)
//   DIVITOR_SCREENSHOT_CUT (PNG of the virtual cut to write)
import { createHash } from 'node:crypto';
import { execFileSync } from 'node:child_process';
import { readFileSync, writeFileSync } from 'node:fs';
import { join } from 'node:path';
import { parsePly } from '../src/ply.js';
import { capTriangles } from '../src/cut.js';
import { env, openBrowser, openExam, signIn } from './harness.mjs';

const url = env('DIVITOR_URL'), exam = env('DIVITOR_EXAM');
const keyA = env('DIVITOR_KEY_A'), keyB = env('DIVITOR_KEY_B'), keyLab = env('DIVITOR_KEY_LAB');
const work = env('DIVITOR_WORK'), screenshotPath = env('DIVITOR_SCREENSHOT');
const cli = env('DIVITOR_CLI'), cutScreenshotPath = env('DIVITOR_SCREENSHOT_CUT');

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

// --- the virtual cut's independent references ---

// The arch's file vertices in the occlusion frame (occlusion.xml's rows), as doubles.
function placed(ply, rows) {
  const p = ply.positions, out = new Float64Array(p.length);
  for (let i = 0; i < p.length; i += 3)
    for (let r = 0; r < 3; ++r) out[i + r] = rows[r][0] * p[i] + rows[r][1] * p[i + 1] + rows[r][2] * p[i + 2] + rows[r][3];
  return out;
}
function writePly(path, vertices, index) {
  const head = Buffer.from(`ply\nformat binary_little_endian 1.0\nelement vertex ${vertices.length / 3}\nproperty float x\nproperty float y\n` +
    `property float z\nelement face ${index.length / 3}\nproperty list uchar int vertex_indices\nend_header\n`, 'latin1');
  const body = Buffer.alloc(4 * vertices.length + 13 * (index.length / 3));
  vertices.forEach((v, i) => body.writeFloatLE(v, 4 * i));
  for (let f = 0, at = 4 * vertices.length; f < index.length / 3; ++f, at += 13) {
    body.writeUInt8(3, at);
    for (let c = 0; c < 3; ++c) body.writeInt32LE(index[3 * f + c], at + 1 + 4 * c);
  }
  writeFileSync(path, Buffer.concat([head, body]));
}
// `divitor cut` (core/mesh/plane_cut.cpp, core/ortho/section_contacts.cpp) of the arches in
// occlusion by the page's plane: each arch's sections (length, closed) and their area seen
// from the normal, and the contacts and closest approach of the maxillary against the mandible.
const num = '(-?[\\d.]+)', triple = `\\(${num}, ${num}, ${num}\\)`;
function cliCut(plane) {
  const out = {};
  for (const [arch, other] of [['maxillary', 'mandible'], ['mandible', 'maxillary']]) {
    const csv = join(work, `${arch}-sections.csv`);
    const text = execFileSync(cli, ['cut', join(work, `${arch}-occlusion.ply`), '-o', join(work, 'cut.stl'), '--open',
      '--plane', [...plane.point, ...plane.normal].join(','), '--sections', csv,
      ...(arch === 'maxillary' ? ['--against', join(work, `${other}-occlusion.ply`)] : [])]).toString();
    const sections = [...text.matchAll(/section \d+: (closed|open), (\d+) points, length ([\d.]+) mm/g)]
      .map((m) => ({ closed: m[1] === 'closed', points: Number(m[2]), length: Number(m[3]) }));
    // The signed area of every loop seen from the normal: holes run the other way round.
    const loops = new Map();
    for (const line of readFileSync(csv, 'utf8').trim().split('\n').slice(1)) {
      const [section, , , x, y, z] = line.split(',');
      if (!loops.has(section)) loops.set(section, []);
      loops.get(section).push([Number(x), Number(y), Number(z)]);
    }
    let area = 0;
    for (const loop of loops.values())
      for (let i = 0; i < loop.length; ++i) {
        const a = loop[i], b = loop[(i + 1) % loop.length], n = plane.normal;
        area += 0.5 * ((a[1] * b[2] - a[2] * b[1]) * n[0] + (a[2] * b[0] - a[0] * b[2]) * n[1] + (a[0] * b[1] - a[1] * b[0]) * n[2]);
      }
    out[arch] = { sections, area: Math.abs(area) };
    if (arch === 'maxillary') {
      out.contacts = [...text.matchAll(new RegExp(`contact: ${num} mm apart over ${num} mm, at ${triple} / ${triple}`, 'g'))]
        .map((m) => ({ distance: Number(m[1]), length: Number(m[2]), maxillary: m.slice(3, 6).map(Number), mandible: m.slice(6, 9).map(Number) }));
      const c = text.match(new RegExp(`closest approach: ${num} mm, at ${triple}`));
      out.closest = c ? { distance: Number(c[1]), maxillary: c.slice(2, 5).map(Number) } : null;
    }
  }
  return out;
}
const dist3 = (a, b) => Math.hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]);
const lengths = (sections) => (sections || []).map((x) => x.length).sort((p, q) => p - q);
const sameLengths = (a, b, tol) => a.length === b.length && a.every((x, i) => Math.abs(x - b[i]) <= tol);
const fmt = (v) => v.map((x) => x.toFixed(3)).join(' ');
// The page's cut against `divitor cut` for the same plane: sections, contacts, closest.
function compareWithCli(r, what) {
  const c = cliCut({ point: r.point, normal: r.normal });
  for (const arch of ['maxillary', 'mandible']) {
    const page = lengths(r.sections[arch]), ref = lengths(c[arch].sections);
    check(page.length > 0 && sameLengths(page, ref, 0.002), `${what}: the ${arch} section is ${page.map((x) => x.toFixed(3)).join(' + ')} mm ` +
      `long, divitor cut's ${ref.map((x) => x.toFixed(3)).join(' + ')} mm (within 0.002 mm)`);
    check(Math.abs(r.capArea[arch] - c[arch].area) <= 0.002 * c[arch].area + 0.01,
      `${what}: the ${arch} cap's area ${r.capArea[arch].toFixed(2)} mm² is the section's ${c[arch].area.toFixed(2)} mm²`);
  }
  const matched = r.contacts.length === c.contacts.length && r.contacts.every((k) => c.contacts.some((x) =>
    Math.abs(x.distance - k.distance) <= 0.001 && Math.abs(x.length - k.length) <= 0.002 && dist3(x.maxillary, k.maxillary) <= 0.002));
  check(matched, `${what}: ${r.contacts.length} contact(s) (${r.contacts.map((k) => `${k.distance.toFixed(3)} mm over ${k.length.toFixed(3)} mm at ${fmt(k.maxillary)}`).join('; ')}), ` +
    `as divitor cut's ${c.contacts.length} (${c.contacts.map((k) => `${k.distance.toFixed(3)} mm over ${k.length.toFixed(3)} mm at ${fmt(k.maxillary)}`).join('; ')})`);
  check(c.closest && r.closest && Math.abs(c.closest.distance - r.closest.distance) <= 0.001,
    `${what}: the closest approach ${r.closest?.distance.toFixed(3)} mm is divitor cut's ${c.closest?.distance.toFixed(3)} mm`);
  return c;
}
// Pixels of a canvas near an RGB colour (within 6 a channel), and their box.
async function colourPixels(page, selector, colours) {
  return page.evaluate(({ selector, colours }) => {
    if (selector === '#view') window.divitorTest.render();
    const src = document.querySelector(selector);
    const c = document.createElement('canvas');
    c.width = src.width;
    c.height = src.height;
    const g = c.getContext('2d', { willReadFrequently: true });
    g.drawImage(src, 0, 0);
    const d = g.getImageData(0, 0, c.width, c.height).data;
    const counts = colours.map(() => 0);
    for (let i = 0; i < d.length; i += 4)
      colours.forEach(([r, gr, b], k) => {
        if (Math.abs(d[i] - r) <= 6 && Math.abs(d[i + 1] - gr) <= 6 && Math.abs(d[i + 2] - b) <= 6) ++counts[k];
      });
    return counts;
  }, { selector, colours });
}
const CAP_RGB = [[0x8e, 0x5b, 0xd0], [0x1f, 0x9e, 0x89]];  // cut.js CAP_COLOURS: maxillary, mandible
const cutReport = (page) => page.evaluate(() => { window.divitorTest.render(); return window.divitorTest.cut(); });
async function setCutPosition(page, mm) {
  await page.locator('#cut-position').fill(String(mm));
  return cutReport(page);
}

// The cap's nesting (what the phantom's sections never need): a washer with an island in
// its hole, a square apart and an open chain (not capped).
{
  const square = (c, r, ccw = true) => {
    const p = [[c - r, c - r], [c + r, c - r], [c + r, c + r], [c - r, c + r]];
    return { uv: Float64Array.from((ccw ? p : p.reverse()).flat()), closed: true };
  };
  const { area } = capTriangles([square(0, 6, false), square(0, 2), square(0, 10), square(30, 3),
    { uv: Float64Array.from([40, 0, 41, 0, 41, 1]), closed: false }]);
  check(Math.abs(area - (400 - 144 + 16 + 36)) < 1e-9, `a cap of nested loops covers the outer loops less their holes (${area} mm², 308 expected)`);
}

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

  // --- the virtual cut: checked against the night's cuts.xml and `divitor cut` ---
  await page.click('fieldset[data-arch="mandible"] [data-home]');
  await page.click('#reset');
  await page.click('[data-view="occlusal"]');
  const uncut = await picture(page);
  const occlusionXml = await (await get(`/v1/exams/${exam}/files/occlusion.xml`, keyA)).text();
  const rowsOf = (arch) => occlusionXml.match(new RegExp(`<${arch}-transform rows="([^"]+)"`))[1].split(';').map((r) => r.trim().split(/\s+/).map(Number));
  const placedArch = { maxillary: placed(maxillary, rowsOf('maxillary')), mandible: placed(mandible, rowsOf('mandible')) };
  writePly(join(work, 'maxillary-occlusion.ply'), placedArch.maxillary, maxillary.index);
  writePly(join(work, 'mandible-occlusion.ply'), placedArch.mandible, mandible.index);
  await page.click('#cut');
  await page.waitForSelector('#cut-panel:not([hidden])');
  let r = await cutReport(page);
  check(r.on && r.preset === 'sagittal', 'the Cut button opens the cut panel on the sagittal (midline) plane');

  // The midline plane is the night's occluded mid-sagittal cut: the same plane, sections and closest approach.
  const cutsXml = await (await get(`/v1/exams/${exam}/files/cuts/cuts.xml`, keyA)).text();
  const nightCut = cutsXml.match(/<cut name="occluded-midsagittal"[^>]*point="([^"]+)" normal="([^"]+)"[^>]*>([\s\S]*?)<\/cut>/);
  const nightPoint = nightCut[1].split(' ').map(Number), nightNormal = nightCut[2].split(' ').map(Number);
  const nightLengths = [...nightCut[3].matchAll(/<section length-mm="([^"]+)"/g)].map((m) => Number(m[1])).sort((p, q) => p - q);
  const nightCount = Number(nightCut[3].match(/<contacts [^>]*count="(\d+)"/)[1]);
  const nightClosest = nightCut[3].match(/<closest distance-mm="([^"]+)" maxillary="([^"]+)"/);
  const pageLengths = [...lengths(r.sections.maxillary), ...lengths(r.sections.mandible)].sort((p, q) => p - q);
  check(Math.abs(r.point[0] - nightPoint[0]) <= 0.001 && dist3(r.normal, nightNormal) < 1e-9,
    `the midline plane is cuts.xml's occluded mid-sagittal plane (x = ${r.point[0].toFixed(4)} vs ${nightPoint[0].toFixed(4)} mm, normal ${fmt(r.normal)})`);
  check(sameLengths(pageLengths, nightLengths, 0.002), `the midline sections are ${pageLengths.map((x) => x.toFixed(3)).join(' + ')} mm long, ` +
    `as cuts.xml's ${nightLengths.map((x) => x.toFixed(3)).join(' + ')} mm (within 0.002 mm)`);
  check(r.contacts.length === nightCount && nightClosest && Math.abs(r.closest.distance - Number(nightClosest[1])) <= 0.001 &&
    dist3(r.closest.maxillary, nightClosest[2].split(' ').map(Number)) <= 0.002,
    `the midline: ${r.contacts.length} contacts (cuts.xml ${nightCount}), closest approach ${r.closest.distance.toFixed(4)} mm ` +
    `(cuts.xml ${Number(nightClosest?.[1]).toFixed(4)} mm) at the same place`);
  const midline = compareWithCli(r, 'midline');

  // The cap: facing the cut, each arch's cap colour covers its section's area.
  await page.click('#cut-face');
  const mmpp = await page.evaluate(() => window.divitorTest.mmPerPixel());
  const capped = await colourPixels(page, '#view', CAP_RGB);
  ['maxillary', 'mandible'].forEach((arch, k) => {
    const expected = midline[arch].area / (mmpp * mmpp);
    check(Math.abs(capped[k] - expected) < 0.05 * expected,
      `facing the cut, the ${arch} cap colour covers ${capped[k]} px, its section's area ${midline[arch].area.toFixed(1)} mm² is ${expected.toFixed(0)} px`);
  });
  await page.locator('#cut-cap').uncheck();
  const open = await colourPixels(page, '#view', CAP_RGB);
  check(open[0] < 0.02 * capped[0] && open[1] < 0.02 * capped[1], `without the cap no cap colour is drawn (${open.join(', ')} px)`);
  await page.locator('#cut-cap').check();
  await page.screenshot({ path: cutScreenshotPath });

  // The 2D panel: both outlines and the scale bar as long as its label says.
  const outlines = await colourPixels(page, '#section', CAP_RGB);
  check(outlines[0] > 100 && outlines[1] > 100, `the 2D panel draws both arches' section outlines (${outlines.join(', ')} px)`);
  const bar = await page.evaluate(() => {
    const c = document.querySelector('#section'), d = c.getContext('2d').getImageData(0, c.height - 12, c.width, 1).data;
    let run = 0, best = 0;
    for (let x = 0; x < c.width; ++x) {
      run = d[4 * x] < 40 && d[4 * x + 1] < 40 && d[4 * x + 2] < 40 ? run + 1 : 0;
      best = Math.max(best, run);
    }
    return { px: best, mm: Number(c.dataset.scaleMm), pxPerMm: Number(c.dataset.pxPerMm), label: c.dataset.scaleMm };
  });
  check(Math.abs(bar.px - bar.mm * bar.pxPerMm) <= 1.5 && r.panel.pxPerMm === bar.pxPerMm,
    `the 2D panel's scale bar is ${bar.px} px for ${bar.mm} mm at ${bar.pxPerMm.toFixed(3)} px/mm`);

  // Where the arches touch (their closest vertices, found here from the meshes): a frontal
  // plane through it shows contacts there, as divitor cut does; 3 mm further on, none.
  let touch = { distance: Infinity };
  const upperLowest = Math.min(...placedArch.maxillary.filter((_, i) => i % 3 === 2)), lowerHighest = Math.max(...placedArch.mandible.filter((_, i) => i % 3 === 2));
  const near = (w, keep) => Array.from({ length: w.length / 3 }, (_, i) => [w[3 * i], w[3 * i + 1], w[3 * i + 2]]).filter(keep);
  const upperLow = near(placedArch.maxillary, (p) => p[2] < lowerHighest + 1), lowerHigh = near(placedArch.mandible, (p) => p[2] > upperLowest - 1);
  for (const a of upperLow) for (const b of lowerHigh) {
    const d = dist3(a, b);
    if (d < touch.distance) touch = { distance: d, at: a.map((x, k) => (x + b[k]) / 2) };
  }
  check(touch.distance < 0.3, `the phantom's arches touch: closest vertices ${touch.distance.toFixed(3)} mm apart at ${fmt(touch.at)}`);
  await page.click('[data-plane="frontal"]');
  r = await cutReport(page);
  const along = (p, q) => (p[0] - q[0]) * r.normal[0] + (p[1] - q[1]) * r.normal[1] + (p[2] - q[2]) * r.normal[2];
  const centre = r.point.map((x, k) => x - r.position * r.normal[k]);
  r = await setCutPosition(page, along(touch.at, centre).toFixed(1));
  check(r.contacts.length >= 1 && r.contacts.every((k) => dist3(k.maxillary, touch.at) < 2),
    `the frontal plane through the touching point shows ${r.contacts.length} contact(s), each within 2 mm of it`);
  compareWithCli(r, 'frontal plane through the contact');
  const dots = await page.evaluate((points) => {
    const c = document.querySelector('#section'), d = c.getContext('2d').getImageData(0, 0, c.width, c.height);
    return points.map(([x, y]) => {
      let red = 0;
      for (let dy = -4; dy <= 4; ++dy) for (let dx = -4; dx <= 4; ++dx) {
        const i = 4 * (Math.round(y + dy) * d.width + Math.round(x + dx));
        if (d.data[i] > 200 && d.data[i + 1] < 60 && d.data[i + 2] < 60) ++red;
      }
      return red;
    });
  }, r.panel.toPanel);
  check(dots.length === r.contacts.length && dots.every((n) => n > 20), `the 2D panel marks each contact with a red dot (${dots.join(', ')} red px)`);
  const atContact = r;
  r = await setCutPosition(page, (atContact.position + 3).toFixed(1));
  check(r.contacts.length === 0 && r.closest.distance > 1, `3 mm further on the frontal plane shows no contact (closest approach ${r.closest.distance.toFixed(2)} mm)`);
  compareWithCli(r, 'frontal plane 3 mm from the contact');
  r = await setCutPosition(page, atContact.position);
  await page.locator('fieldset[data-arch="mandible"] [data-open]').fill('3');
  r = await cutReport(page);
  check(r.contacts.length === 0 && r.closest.distance > 2.5, `the mandible opened 3 mm: no contact in that plane (closest approach ${r.closest.distance.toFixed(2)} mm)`);
  await page.click('fieldset[data-arch="mandible"] [data-home]');
  r = await cutReport(page);
  check(r.contacts.length === atContact.contacts.length, `put back, the contacts are there again (${r.contacts.length})`);

  // Dragging the plane by its frame: seen from above, the frontal plane is a line across
  // the view and follows the mouse along its normal; Shift drags it from anywhere.
  await page.click('[data-view="occlusal"]');
  r = await cutReport(page);
  const beforeDrag = r, panelBefore = await page.evaluate(() => document.querySelector('#section').toDataURL());
  const grab = { x: (r.frame[0].x + r.frame[1].x) / 2, y: (r.frame[0].y + r.frame[1].y) / 2 };
  await page.mouse.move(grab.x, grab.y);
  await page.mouse.down();
  await page.mouse.move(grab.x, grab.y - 60, { steps: 6 });
  await page.mouse.up();
  r = await cutReport(page);
  const mmpp2 = await page.evaluate(() => window.divitorTest.mmPerPixel());
  const moved = r.position - beforeDrag.position;
  check(Math.abs(Math.abs(moved) - 60 * mmpp2) <= 0.05 + 0.02 * 60 * mmpp2,
    `dragging the plane's frame 60 px moves the plane ${moved.toFixed(2)} mm (60 px are ${(60 * mmpp2).toFixed(2)} mm)`);
  check(!sameLengths(lengths(r.sections.maxillary), lengths(beforeDrag.sections.maxillary), 0.01) &&
    panelBefore !== (await page.evaluate(() => document.querySelector('#section').toDataURL())),
    `the dragged plane has another section (maxillary ${lengths(beforeDrag.sections.maxillary).map((x) => x.toFixed(1)).join(' + ')} → ` +
    `${lengths(r.sections.maxillary).map((x) => x.toFixed(1)).join(' + ')} mm) and the 2D panel changes`);
  check(dist3(r.normal, beforeDrag.normal) < 1e-12, 'the drag moved the plane, it did not turn the view or the plane');
  const afterFrame = r;
  const mid = { x: box.x + box.width / 3, y: box.y + box.height / 2 };
  await page.keyboard.down('Shift');
  await page.mouse.move(mid.x, mid.y);
  await page.mouse.down();
  await page.mouse.move(mid.x, mid.y + 30, { steps: 3 });
  await page.mouse.up();
  await page.keyboard.up('Shift');
  r = await cutReport(page);
  check(Math.abs(r.position - afterFrame.position) > 0.5 * 30 * mmpp2, `Shift + drag moves the plane from anywhere (${(r.position - afterFrame.position).toFixed(2)} mm)`);
  console.log(`cut compute per drag frame (ms): ${JSON.stringify(Object.fromEntries(Object.entries(r.ms).map(([k, v]) => [k, Number(v.toFixed(1))])))}`);

  // A free plane (turned and tilted), the occlusal plane and a tooth's buccolingual plane.
  await page.locator('#cut-turn').fill('30');
  await page.locator('#cut-tilt').fill('20');
  r = await cutReport(page);
  check(Math.abs(r.normal[2]) > 0.2 && Math.abs(r.normal[0]) > 0.1, `Turn 30° and Tilt 20° make a free plane (normal ${fmt(r.normal)})`);
  compareWithCli(r, 'free plane');
  await page.click('[data-plane="occlusal"]');
  r = await cutReport(page);
  check(r.normal[2] === 1 && r.contacts.length >= 1, `the occlusal plane between the arches (z = ${r.point[2].toFixed(2)} mm) finds the contact`);
  compareWithCli(r, 'occlusal plane');
  const tooth = await page.evaluate(() => document.querySelector('#cut-tooth option:nth-child(2)')?.value);
  check(!!tooth, `the tooth list offers buccolingual planes (first ${tooth})`);
  await page.selectOption('#cut-tooth', tooth);
  r = await cutReport(page);
  const [toothArch, toothFdi] = tooth.split(':');
  // Across the tooth's mesiodistal width (measurements.xml's landmarks), through its middle, upright.
  const mXml = await (await get(`/v1/exams/${exam}/files/measurements.xml`, keyA)).text();
  const archXml = mXml.match(new RegExp(`<arch name="${toothArch}"[\\s\\S]*?</arch>`))[0];
  const md = archXml.match(new RegExp(`<measurement name="mesiodistal-width" tooth="${toothFdi}"[\\s\\S]*?</measurement>`))[0];
  const landmark = (name) => {
    const m = md.match(new RegExp(`<landmark name="${name}"[^>]* x="([^"]+)" y="([^"]+)" z="([^"]+)"`)).slice(1).map(Number);
    const rows = rowsOf(toothArch);
    return rows.map((row) => row[0] * m[0] + row[1] * m[1] + row[2] * m[2] + row[3]);
  };
  const [mesial, distal] = [landmark('mesial-contact'), landmark('distal-contact')];
  const across = [distal[0] - mesial[0], distal[1] - mesial[1], 0], acrossLength = Math.hypot(...across);
  const middle = mesial.map((x, k) => (x + distal[k]) / 2);
  check(r.preset === `tooth:${tooth}` && dist3(r.normal, across.map((x) => x / acrossLength)) < 1e-6 &&
    Math.abs(along(middle, r.point)) < 1e-6 && r.sections[toothArch].length > 0,
    `tooth ${toothFdi}'s buccolingual plane is upright across its mesiodistal landmarks through their middle (normal ${fmt(r.normal)})`);
  compareWithCli(r, `tooth ${toothFdi} buccolingual plane`);

  // Off again: the model as it was.
  await page.click('#cut');
  await page.click('[data-view="occlusal"]');
  check((await picture(page)).hash === uncut.hash && await page.isHidden('#cut-panel'), 'closing the cut gives the uncut picture again');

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
