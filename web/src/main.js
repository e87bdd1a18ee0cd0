// The clinic's viewer: sign-in, the exam list, one exam's 3D view, measurements, pictures
// and downloads, all through the query protocol (api.js). docs/viewer.md describes it.
import { ApiError, attrs, escapeAttr, fileBlob, fileBytes, fileText, request, session, zipBlob } from './api.js';
import { VirtualCut } from './cut.js';
import { parsePly } from './ply.js';
import { ARCHES, Scene3D, identityMatrix, matrixFromRows, toothColour } from './scene.js';

const $ = (selector) => document.querySelector(selector);
const PAGE = 20;
let scene = null;
let cut = null;  // the virtual cut of the scene (cut.js)
let current = null; // { code, files: Map(name → {size, sha256}), measurements }
let listOffset = 0;
let rulerOn = false, rulerPoints = [];

function show(message, kind = 'error') {
  const box = $('#message');
  box.textContent = message;
  box.className = kind;
  box.hidden = !message;
}
// Every failure ends here as a message, never as a blank page.
function failed(e) {
  if (e instanceof ApiError && e.status === 401) {
    session.signOut();
    screen('sign-in');
  }
  show(e instanceof ApiError ? e.message : 'Something went wrong: ' + (e && e.message ? e.message : e));
}
window.addEventListener('unhandledrejection', (event) => failed(event.reason));
window.addEventListener('error', (event) => failed(event.error || event.message));

function screen(name) {
  for (const id of ['sign-in', 'exams', 'exam']) $('#' + id).hidden = id !== name;
  $('#sign-out').hidden = name === 'sign-in';
  document.body.dataset.screen = name;
}

function element(tag, text, className) {
  const e = document.createElement(tag);
  if (text !== undefined) e.textContent = text;
  if (className) e.className = className;
  return e;
}

function saveBlob(blob, filename) {
  const url = URL.createObjectURL(blob);
  const a = element('a');
  a.href = url;
  a.download = filename;
  document.body.append(a);
  a.click();
  a.remove();
  setTimeout(() => URL.revokeObjectURL(url), 60000);
}

const ymd = (date) => (date ? date.replaceAll('-', '') : '');
const niceDate = (d) => (d && d.length === 8 ? `${d.slice(0, 4)}-${d.slice(4, 6)}-${d.slice(6)}` : d || '');
const patientName = (n) => (n || '').replaceAll('^', ' ').trim();

// --- sign-in ---

$('#sign-in-form').addEventListener('submit', async (event) => {
  event.preventDefault();
  session.signIn($('#key').value.trim());
  $('#key').value = '';
  listOffset = 0;
  try {
    await search();
    show('');
    screen('exams');
  } catch (e) {
    failed(e);
  }
});
$('#sign-out').addEventListener('click', () => {
  session.signOut();
  current = null;
  show('You are signed out.', 'info');
  screen('sign-in');
});

// --- exam list ---

function searchAttributes() {
  const f = new FormData($('#search'));
  return {
    code: f.get('code'), 'patient-id': f.get('patient-id'), 'patient-name': f.get('patient-name'),
    'date-from': ymd(f.get('date-from')), 'date-to': ymd(f.get('date-to')), state: f.get('state'),
  };
}

async function search() {
  const doc = await request(`<query-exams${attrs({ ...searchAttributes(), offset: listOffset, limit: PAGE })}/>`);
  const list = doc.querySelector('exams');
  if (!list) throw new ApiError(500, 'internal', 'The server answered without an exam list.');
  const body = $('#exam-table tbody');
  body.replaceChildren();
  for (const exam of list.querySelectorAll(':scope > exam')) {
    const receipt = exam.querySelector('receipt');
    const tr = element('tr');
    tr.dataset.exam = exam.getAttribute('code');
    const state = exam.getAttribute('state') + (exam.getAttribute('attention') ? ' ⚠' : '');
    const cells = [exam.getAttribute('code'), state, exam.getAttribute('patient-id'), patientName(exam.getAttribute('patient-name')),
      niceDate(exam.getAttribute('study-date')), exam.getAttribute('clinic'), niceDate(receipt?.getAttribute('due-date'))];
    for (const c of cells) tr.append(element('td', c || ''));
    if (exam.getAttribute('attention')) tr.title = 'attention: ' + exam.getAttribute('attention');
    tr.addEventListener('click', () => openExam(tr.dataset.exam).catch(failed));
    body.append(tr);
  }
  const total = Number(list.getAttribute('total'));
  $('#page').textContent = total === 0 ? 'no exam' : `${listOffset + 1}–${Math.min(listOffset + PAGE, total)} of ${total}`;
  $('#prev').disabled = listOffset === 0;
  $('#next').disabled = listOffset + PAGE >= total;
}
$('#search').addEventListener('submit', (event) => {
  event.preventDefault();
  listOffset = 0;
  search().then(() => show('')).catch(failed);
});
$('#prev').addEventListener('click', () => { listOffset = Math.max(0, listOffset - PAGE); search().catch(failed); });
$('#next').addEventListener('click', () => { listOffset += PAGE; search().catch(failed); });
$('#back').addEventListener('click', () => { screen('exams'); search().catch(failed); });

// --- one exam ---

function info(dl, pairs) {
  dl.replaceChildren();
  for (const [k, v] of pairs) {
    if (!v) continue;
    dl.append(element('dt', k), element('dd', v));
  }
}

function fillExam(exam) {
  const receipt = exam.querySelector('receipt');
  $('#exam-title').textContent = 'Exam ' + exam.getAttribute('code');
  info($('#exam-info'), [
    ['State', exam.getAttribute('state')], ['Clinic', exam.getAttribute('clinic')],
    ['Patient id', exam.getAttribute('patient-id')], ['Patient', patientName(exam.getAttribute('patient-name'))],
    ['Study date', niceDate(exam.getAttribute('study-date'))], ['Accession', exam.getAttribute('accession')],
    ['Received', niceDate(receipt?.getAttribute('received-date'))], ['Due', niceDate(receipt?.getAttribute('due-date'))],
    ['Notes', receipt?.getAttribute('notes')], ['Updated', exam.getAttribute('updated')],
  ]);
  info($('#fields'), [...exam.querySelectorAll(':scope > field')].map((f) => [f.getAttribute('name'), f.getAttribute('value')]));
}

// Lab keys set supplementary fields (an empty value removes one); a clinic key gets the
// server's refusal as the message.
$('#set-field').addEventListener('submit', (event) => {
  event.preventDefault();
  const f = new FormData(event.target);
  const field = `<field name="${escapeAttr(f.get('name'))}" value="${escapeAttr(f.get('value'))}"/>`;
  request(`<set-fields${attrs({ exam: current.code })}>${field}</set-fields>`)
    .then((doc) => {
      const exam = doc.querySelector('fields-set > exam');
      if (!exam) throw new ApiError(500, 'internal', 'The server answered without the exam.');
      fillExam(exam);
      show(`Field ${f.get('name')} set.`, 'info');
    })
    .catch(failed);
});

async function openExam(code) {
  show('Loading exam ' + code + ' …', 'info');
  document.body.dataset.state = 'loading';
  const started = performance.now();
  const doc = await request(`<exam-manifest${attrs({ exam: code })}/>`);
  const manifest = doc.querySelector('manifest');
  if (!manifest) throw new ApiError(500, 'internal', 'The server answered without a manifest.');
  const exam = manifest.querySelector(':scope > exam');
  const files = new Map([...manifest.querySelectorAll(':scope > file')].map((f) => [f.getAttribute('name'),
    { size: Number(f.getAttribute('size')), sha256: f.getAttribute('sha256') }]));
  current = { code, files, measurementsXml: null };
  const phases = { manifest: performance.now() - started };
  // The meshes download while the page fills in the exam's fields and tables.
  const model = files.size ? fetchModel(phases) : null;
  model?.catch(() => {});  // awaited below; a failure is shown from there
  screen('exam');
  fillExam(exam);
  const attention = $('#attention');
  attention.replaceChildren();
  if (exam.getAttribute('attention')) attention.append(element('p', 'Attention: ' + exam.getAttribute('attention'), 'warning'));
  for (const m of manifest.querySelectorAll(':scope > missing'))
    attention.append(element('p', `Missing ${m.getAttribute('output')}${m.getAttribute('arch') ? ' (' + m.getAttribute('arch') + ')' : ''}: ` +
      `${m.getAttribute('stage')} — ${m.getAttribute('reason')}`, 'warning'));
  fillFiles();
  fillMeasurementTable(manifest);
  if (!files.size) {
    show(`Exam ${code} is ${exam.getAttribute('state')}: nothing to show yet.`, 'info');
    document.body.dataset.state = 'empty';
    return;
  }
  buildModel(await model, phases);
  const beforeFrame = performance.now();
  scene.renderNow();
  scene.renderer.getContext().readPixels(0, 0, 1, 1, 0x1908, 0x1401, new Uint8Array(4));  // RGBA bytes: the frame is done
  phases.frame = performance.now() - beforeFrame;
  document.body.dataset.phases = JSON.stringify(Object.fromEntries(Object.entries(phases).map(([k, v]) => [k, Math.round(v)])));
  document.body.dataset.firstFrameMs = String(Math.round(performance.now() - started));
  document.body.dataset.state = 'ready';
  show('');
  fillGallery().catch(failed);
  loadLandmarks().catch(failed);
}

// Every mesh and occlusion.xml at once; { arch: { ply, teeth, occlusion } }. phases: the
// milliseconds of the downloads (with parsing, and parsing alone) for bench/viewer.
async function fetchModel(phases) {
  const t0 = performance.now();
  const { code, files } = current;
  const has = (n) => files.has(n);
  const occlusion = has('occlusion.xml') ? fileText(code, 'occlusion.xml').then((text) => {
    const xml = new DOMParser().parseFromString(text, 'application/xml');
    return Object.fromEntries(ARCHES.map((arch) => [arch, xml.querySelector(arch + '-transform')])
      .filter(([, t]) => t).map(([arch, t]) => [arch, matrixFromRows(t.getAttribute('rows'))]));
  }) : Promise.resolve({});
  const parse = (b, name) => {
    const t = performance.now();
    const out = parsePly(b, name);
    phases.parse = (phases.parse || 0) + performance.now() - t;
    return out;
  };
  const mesh = (name) => (has(name) ? fileBytes(code, name).then((b) => parse(b, name)) : null);
  const arches = {};
  await Promise.all(ARCHES.map(async (arch) => {
    if (!has(arch + '.ply')) return;
    const [ply, teeth, transforms] = await Promise.all([mesh(arch + '.ply'), mesh(`teeth/${arch}-teeth.ply`), occlusion]);
    arches[arch] = { ply, teeth, occlusion: transforms[arch] || identityMatrix() };
  }));
  phases.download = performance.now() - t0;
  return arches;
}

function buildModel(arches, phases) {
  const t1 = performance.now();
  if (!Object.keys(arches).length) throw new ApiError(404, 'not-found', `Exam ${current.code} has no arch model (maxillary.ply, mandible.ply).`);
  if (!scene) scene = new Scene3D($('#view'));
  else for (const a of Object.values(scene.arches)) scene.scene.remove(a.group);
  scene.arches = {};
  scene.clearMarkers();
  scene.setModel(arches, phases);
  if (!cut) cut = new VirtualCut(scene, { canvas: $('#section'), summary: $('#cut-summary'), contacts: $('#cut-contacts'),
    position: $('#cut-position'), positionOut: $('#cut-position-out'), turn: $('#cut-turn'), tilt: $('#cut-tilt') });
  cut.teeth = [];
  fillCutTeeth();
  setCut(false);
  setShow(arches.maxillary && arches.mandible ? 'both' : Object.keys(arches)[0]);
  fillTeeth();
  phases.build = performance.now() - t1;
  window.divitorTest = {
    project: (arch, x, y, z) => scene.project(arch, x, y, z),
    mmPerPixel: () => scene.mmPerPixel(),
    markers: () => scene.markers.children.filter((m) => m.type === 'Mesh').length,
    frames: () => scene.frames,
    render: () => scene.renderNow(),
    // bench/viewer: one frame turned by deg about the view's up axis, finished by the GPU (or SwiftShader).
    orbit: (deg) => scene.orbit(deg),
    triangles: () => { let n = 0; scene.scene.traverse((o) => { if (o.isMesh && o.visible && o.geometry.index) n += o.geometry.index.count / 3; }); return n; },
    teethDrawn: (arch) => [...scene.arches[arch].teeth.values()].filter((m) => m.visible).length,
    cut: () => cut.report(),
    // bench/viewer: the plane moved to `mm` and one frame drawn and finished; its milliseconds and the cut's share.
    cutTo: (mm) => {
      const started = performance.now();
      cut.set({ position: mm });
      scene.renderNow();
      const gl = scene.renderer.getContext();
      gl.readPixels(0, 0, 1, 1, gl.RGBA, gl.UNSIGNED_BYTE, new Uint8Array(4));
      return { frame: performance.now() - started, cut: cut.result.ms.total };
    },
  };
}

function setShow(which) {
  scene.setShow(which);
  for (const b of document.querySelectorAll('[data-show]')) b.classList.toggle('on', b.dataset.show === which);
}

function fillTeeth() {
  const box = $('#teeth');
  box.replaceChildren();
  for (const arch of ARCHES) {
    const a = scene.arches[arch];
    if (!a) continue;
    for (const fdi of a.teeth.keys()) {
      const label = element('label', '', 'tooth');
      const check = element('input');
      check.type = 'checkbox';
      check.checked = true;
      check.dataset.tooth = fdi;
      check.addEventListener('change', () => scene.setTooth(arch, fdi, check.checked));
      const swatch = element('span', String(fdi), 'swatch');
      swatch.style.backgroundColor = '#' + toothColour(fdi).getHexString();
      label.append(check, swatch);
      box.append(label);
    }
  }
}

function fillFiles() {
  const list = $('#files');
  list.replaceChildren();
  for (const [name, f] of current.files) {
    const li = element('li');
    const b = element('button', name, 'link');
    b.addEventListener('click', () => fileBlob(current.code, name).then((blob) => saveBlob(blob, name.replaceAll('/', '_'))).catch(failed));
    li.append(b, element('span', ` ${(f.size / 1024).toFixed(1)} KiB`, 'size'));
    list.append(li);
  }
}
$('#zip').addEventListener('click', () => zipBlob(current.code).then((b) => saveBlob(b, current.code + '.zip')).catch(failed));

async function fillGallery() {
  const box = $('#gallery');
  box.replaceChildren();
  for (const name of [...current.files.keys()].filter((n) => n.startsWith('snapshots/') && n.endsWith('.png'))) {
    const blob = await fileBlob(current.code, name);
    const img = element('img');
    img.alt = name;
    img.title = name;
    img.src = URL.createObjectURL(blob);
    box.append(img);
  }
}

// --- measurements ---

function fillMeasurementTable(manifest) {
  const body = $('#measurements tbody');
  body.replaceChildren();
  for (const m of manifest.querySelectorAll(':scope > measurement')) {
    const tr = element('tr');
    const value = m.getAttribute('value') ? `${m.getAttribute('value')} ${m.getAttribute('unit')}` : `absent: ${m.getAttribute('absent')}`;
    for (const c of [m.getAttribute('name'), m.getAttribute('arch'), m.getAttribute('tooth') || '', value]) tr.append(element('td', c));
    tr.dataset.name = m.getAttribute('name');
    tr.dataset.arch = m.getAttribute('arch') || '';
    tr.dataset.tooth = m.getAttribute('tooth') || '0';
    tr.addEventListener('click', () => highlight(tr));
    body.append(tr);
  }
}

async function loadLandmarks() {
  if (!current.files.has('measurements.xml')) return;
  current.measurementsXml = new DOMParser().parseFromString(await fileText(current.code, 'measurements.xml'), 'application/xml');
  // Each tooth's mesiodistal width gives its buccolingual cut plane.
  const point = (l) => ['x', 'y', 'z'].map((k) => Number(l.getAttribute(k)));
  cut.teeth = [];
  for (const arch of current.measurementsXml.querySelectorAll('arch')) {
    for (const m of arch.querySelectorAll(':scope > measurement[name="mesiodistal-width"]')) {
      const mesial = m.querySelector('landmark[name="mesial-contact"]'), distal = m.querySelector('landmark[name="distal-contact"]');
      if (mesial && distal) cut.teeth.push({ arch: arch.getAttribute('name'), fdi: Number(m.getAttribute('tooth')), mesial: point(mesial), distal: point(distal) });
    }
  }
  fillCutTeeth();
}

// The landmarks of the row's measurement (measurements.xml, in its arch's frame), marked.
function highlight(tr) {
  for (const r of document.querySelectorAll('#measurements tr.selected')) r.classList.remove('selected');
  tr.classList.add('selected');
  scene.clearMarkers();
  const xml = current.measurementsXml;
  if (!xml) return show('This exam has no measurements.xml: no landmarks to show.', 'info');
  const points = [];
  for (const arch of xml.querySelectorAll('arch')) {
    const name = arch.getAttribute('name');
    if (tr.dataset.arch && tr.dataset.arch !== 'both' && tr.dataset.arch !== name) continue;
    if (!scene.arches[name]) continue;
    for (const m of arch.querySelectorAll(':scope > measurement')) {
      if (m.getAttribute('name') !== tr.dataset.name || (m.getAttribute('tooth') || '0') !== tr.dataset.tooth) continue;
      for (const l of m.querySelectorAll('landmark'))
        points.push(scene.toWorld(name, Number(l.getAttribute('x')), Number(l.getAttribute('y')), Number(l.getAttribute('z'))));
    }
  }
  if (!points.length) return show(`No landmarks recorded for ${tr.dataset.name}.`, 'info');
  show('');
  scene.mark(points, { line: true });
}

// --- view controls ---

for (const b of document.querySelectorAll('[data-view]')) b.addEventListener('click', () => scene.view(b.dataset.view));
for (const b of document.querySelectorAll('[data-show]')) b.addEventListener('click', () => setShow(b.dataset.show));
$('#reset').addEventListener('click', () => {
  for (const f of document.querySelectorAll('#arch-controls fieldset')) {
    f.querySelector('[data-opacity]').value = 1;
    f.querySelector('[data-open]').value = 0;
    f.querySelector('[data-turn]').value = 0;
  }
  for (const c of document.querySelectorAll('#teeth input')) c.checked = true;
  scene.clearMarkers();
  scene.reset();
});
for (const f of document.querySelectorAll('#arch-controls fieldset')) {
  const arch = f.dataset.arch;
  f.querySelector('[data-opacity]').addEventListener('input', (e) => scene.setOpacity(arch, Number(e.target.value)));
  f.querySelector('[data-open]').addEventListener('input', (e) => scene.move(arch, { open: Number(e.target.value) }));
  f.querySelector('[data-turn]').addEventListener('input', (e) => scene.move(arch, { turn: Number(e.target.value) }));
  f.querySelector('[data-home]').addEventListener('click', () => {
    f.querySelector('[data-open]').value = 0;
    f.querySelector('[data-turn]').value = 0;
    scene.move(arch, { open: 0, turn: 0 });
  });
}

// The ruler: two clicks on the surface; the 3D distance and its projection on the
// occlusal plane (the occlusion frame's x-y plane: its z is the occlusal axis).
$('#ruler').addEventListener('click', () => {
  rulerOn = !rulerOn;
  rulerPoints = [];
  $('#ruler').classList.toggle('on', rulerOn);
  $('#ruler-out').textContent = rulerOn ? 'click two points' : '';
  scene.clearMarkers();
});
let down = null;
$('#view').addEventListener('pointerdown', (e) => { down = { x: e.clientX, y: e.clientY }; });
$('#view').addEventListener('pointerup', (e) => {
  if (!rulerOn || !down || Math.hypot(e.clientX - down.x, e.clientY - down.y) > 3) return;
  const hit = scene.pick(e.clientX, e.clientY);
  if (!hit) return;
  if (rulerPoints.length === 2) { rulerPoints = []; scene.clearMarkers(); }
  rulerPoints.push(hit.point);
  scene.mark([hit.point], { colour: 0x1060d0 });
  if (rulerPoints.length === 2) {
    const [a, b] = rulerPoints;
    const d = a.distanceTo(b), flat = Math.hypot(a.x - b.x, a.y - b.y);
    scene.mark([a, b], { line: true, colour: 0x1060d0 });
    const out = $('#ruler-out');
    out.textContent = `${d.toFixed(2)} mm (occlusal plane ${flat.toFixed(2)} mm)`;
    out.dataset.mm = String(d);
    out.dataset.flatMm = String(flat);
  }
});
$('#view').addEventListener('pointermove', (e) => {
  const tip = $('#tooltip');
  if (!scene || e.buttons || document.body.dataset.state !== 'ready') return (tip.hidden = true);
  const hit = scene.pick(e.clientX, e.clientY);
  tip.hidden = !hit || !hit.fdi;
  if (hit && hit.fdi) {
    tip.textContent = 'tooth ' + hit.fdi;
    const rect = $('#view').getBoundingClientRect();
    tip.style.left = `${e.clientX - rect.left + 12}px`;
    tip.style.top = `${e.clientY - rect.top + 12}px`;
  }
});

// --- the virtual cut (cut.js): a plane through the model, capped, its section in 2D ---

function fillCutTeeth() {
  const select = $('#cut-tooth');
  select.replaceChildren(element('option', 'Tooth…'));
  select.firstChild.value = '';
  for (const t of [...cut.teeth].sort((p, q) => p.fdi - q.fdi)) {
    const o = element('option', `${t.fdi} buccolingual`);
    o.value = `${t.arch}:${t.fdi}`;
    select.append(o);
  }
}
function markPlane() {
  for (const b of document.querySelectorAll('[data-plane]')) b.classList.toggle('on', cut.on && cut.preset === b.dataset.plane);
  if (!cut.preset.startsWith('tooth:')) $('#cut-tooth').value = '';
}
function setCut(on) {
  $('#cut-panel').hidden = !on;
  $('#cut').classList.toggle('on', on);
  cut.enable(on);
  markPlane();
}
$('#cut').addEventListener('click', () => setCut(!cut.on));
for (const b of document.querySelectorAll('[data-plane]')) b.addEventListener('click', () => { cut.choose(b.dataset.plane); markPlane(); });
$('#cut-tooth').addEventListener('change', (e) => {
  if (e.target.value) cut.choose('tooth:' + e.target.value);
  markPlane();
});
$('#cut-position').addEventListener('input', (e) => cut.set({ position: Number(e.target.value) }));
$('#cut-turn').addEventListener('input', (e) => cut.set({ turn: Number(e.target.value) }));
$('#cut-tilt').addEventListener('input', (e) => cut.set({ tilt: Number(e.target.value) }));
$('#cut-flip').addEventListener('click', () => cut.flip());
$('#cut-face').addEventListener('click', () => cut.face());
$('#cut-fit').addEventListener('click', () => { cut.fit(); cut.drawPanel(); });
$('#cut-cap').addEventListener('change', (e) => cut.setCap(e.target.checked));
$('#cut-tolerance').addEventListener('input', (e) => cut.setTolerance(Number(e.target.value)));
$('#section').addEventListener('wheel', (e) => {
  e.preventDefault();
  const r = e.target.getBoundingClientRect();
  cut.zoom(e.deltaY < 0 ? 1.25 : 0.8, e.clientX - r.left, e.clientY - r.top);
}, { passive: false });
// Dragging the plane: a drag from its frame's edge (or with Shift from anywhere) moves it
// along its normal; these capture-phase listeners keep the orbit controls and the ruler out.
let planeDrag = null;
$('#view').addEventListener('pointerdown', (e) => {
  if (!cut || e.button !== 0 || !cut.grabs(e.clientX, e.clientY, e.shiftKey)) return;
  e.stopImmediatePropagation();
  e.preventDefault();
  planeDrag = { x: e.clientX, y: e.clientY, id: e.pointerId };
  $('#view').setPointerCapture(e.pointerId);
}, { capture: true });
$('#view').addEventListener('pointermove', (e) => {
  if (!planeDrag || e.pointerId !== planeDrag.id) return;
  e.stopImmediatePropagation();
  cut.drag(e.clientX - planeDrag.x, e.clientY - planeDrag.y);
  planeDrag.x = e.clientX;
  planeDrag.y = e.clientY;
}, { capture: true });
for (const type of ['pointerup', 'pointercancel'])
  $('#view').addEventListener(type, (e) => {
    if (!planeDrag || e.pointerId !== planeDrag.id) return;
    e.stopImmediatePropagation();
    planeDrag = null;
  }, { capture: true });

// --- a picture of the view: the exam code and a 10 mm (or fitting) scale bar drawn on it ---

$('#save-png').addEventListener('click', () => {
  scene.renderNow();
  const gl = scene.renderer.domElement;
  const c = document.createElement('canvas');
  c.width = gl.width;
  c.height = gl.height;
  const g = c.getContext('2d');
  g.drawImage(gl, 0, 0);
  const mmPerPx = scene.mmPerPixel();
  const mm = [1, 2, 5, 10, 20, 50].find((m) => m / mmPerPx >= c.width / 8) || 50;
  const px = mm / mmPerPx, x = 20, y = c.height - 24;
  g.fillStyle = '#111';
  g.fillRect(x, y, px, 5);
  g.font = '16px sans-serif';
  g.fillText(`${mm} mm`, x, y - 6);
  g.fillText(`Exam ${current.code}`, 20, 28);
  c.toBlob((blob) => saveBlob(blob, `${current.code}-view.png`), 'image/png');
});

// --- start ---
screen(session.key() ? 'exams' : 'sign-in');
if (session.key()) search().catch(failed);
