// bench/viewer's browser part: opens EXAM RUNS times in a fresh headless Chromium profile
// each (signing in each time, nothing cached) and prints the median and worst time from
// the click on the exam to its first complete frame; then rotates the model FRAMES frames
// and prints the median and worst frame time, with the triangle count drawn and the GL
// renderer Chromium used (software: SwiftShader); then opens the virtual cut and moves each
// standard plane through the model FRAMES times in all: the milliseconds of a drag frame
// (the cut's sections, contacts, caps and 2D panel, and the whole frame with the 3D
// render). Environment: DIVITOR_URL, DIVITOR_KEY.
import { env, openBrowser, openExam, signIn } from '../../web/tests/harness.mjs';

const [exam, runs = '5', frames = '40'] = process.argv.slice(2);
const url = env('DIVITOR_URL'), key = env('DIVITOR_KEY');
const median = (v) => [...v].sort((a, b) => a - b)[Math.floor(v.length / 2)];

const opens = [];
let frameTimes = [], triangles = 0, renderer = '', cutFrames = [];
for (let run = 0; run < Number(runs); ++run) {
  const browser = await openBrowser();
  try {
    const { page } = browser;
    await page.goto(url + '/');
    await signIn(page, key);
    await page.waitForSelector(`#exam-table tr[data-exam="${exam}"]`);
    opens.push((await openExam(page, exam)).pageMs);
    console.log(`run ${run + 1}: phases (ms) ${await page.getAttribute('body', 'data-phases')}`);
    if (run === Number(runs) - 1) {
      triangles = await page.evaluate(() => window.divitorTest.triangles());
      renderer = await page.evaluate(() => {
        const gl = document.querySelector('#view').getContext('webgl2');
        const ext = gl.getExtension('WEBGL_debug_renderer_info');
        return ext ? gl.getParameter(ext.UNMASKED_RENDERER_WEBGL) : gl.getParameter(gl.RENDERER);
      });
      frameTimes = await page.evaluate((n) => {
        const t = [];
        window.divitorTest.orbit(3);
        for (let i = 0; i < n; ++i) {
          const start = performance.now();
          window.divitorTest.orbit(3);
          t.push(performance.now() - start);
        }
        return t;
      }, Number(frames));
      await page.click('#cut');
      for (const plane of ['sagittal', 'frontal', 'occlusal']) {
        await page.click(`[data-plane="${plane}"]`);
        cutFrames.push(...await page.evaluate(({ n, plane }) => {
          window.divitorTest.render();
          const { range: [lo, hi], position } = window.divitorTest.cut();
          // Back and forth over the middle third of the model (occlusal: ±2 mm about the bite).
          const half = plane === 'occlusal' ? 2 : (hi - lo) / 6;
          return Array.from({ length: n }, (_, i) => window.divitorTest.cutTo(position + half * Math.sin((2 * Math.PI * i) / n)));
        }, { n: Math.ceil(Number(frames) / 3), plane }));
      }
    }
  } finally {
    await browser.close();
  }
}
console.log(`open to first frame: median ${median(opens)} ms, worst ${Math.max(...opens)} ms over ${opens.length} runs (${opens.join(', ')})`);
const cutMs = cutFrames.map((f) => f.cut), cutFrameMs = cutFrames.map((f) => f.frame);
console.log(`cut drag frame over ${cutFrames.length} frames (sagittal, frontal, occlusal): the cut (sections, contacts, caps, 2D panel) ` +
  `median ${median(cutMs).toFixed(1)} ms, worst ${Math.max(...cutMs).toFixed(1)} ms; the whole frame with the 3D render median ` +
  `${median(cutFrameMs).toFixed(1)} ms, worst ${Math.max(...cutFrameMs).toFixed(1)} ms`);
console.log(`rotating ${triangles} triangles: frame median ${median(frameTimes).toFixed(1)} ms, worst ${Math.max(...frameTimes).toFixed(1)} ms over ${frameTimes.length} frames; renderer: ${renderer}`);
