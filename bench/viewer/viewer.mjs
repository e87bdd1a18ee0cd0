// bench/viewer's browser part: opens EXAM RUNS times in a fresh headless Chromium profile
// each (signing in each time, nothing cached) and prints the median and worst time from
// the click on the exam to its first complete frame; then rotates the model FRAMES frames
// and prints the median and worst frame time, with the triangle count drawn and the GL
// renderer Chromium used (software: SwiftShader). Environment: DIVITOR_URL, DIVITOR_KEY.
import { env, openBrowser, openExam, signIn } from '../../web/tests/harness.mjs';

const [exam, runs = '5', frames = '40'] = process.argv.slice(2);
const url = env('DIVITOR_URL'), key = env('DIVITOR_KEY');
const median = (v) => [...v].sort((a, b) => a - b)[Math.floor(v.length / 2)];

const opens = [];
let frameTimes = [], triangles = 0, renderer = '';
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
    }
  } finally {
    await browser.close();
  }
}
console.log(`open to first frame: median ${median(opens)} ms, worst ${Math.max(...opens)} ms over ${opens.length} runs (${opens.join(', ')})`);
console.log(`rotating ${triangles} triangles: frame median ${median(frameTimes).toFixed(1)} ms, worst ${Math.max(...frameTimes).toFixed(1)} ms over ${frameTimes.length} frames; renderer: ${renderer}`);
