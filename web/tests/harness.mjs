// What the browser tests and the benchmark share: Debian's Chromium through playwright-core
// (a fresh profile, no network beyond the server, software GL), and small helpers.
import { chromium } from 'playwright-core';
import { mkdtempSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';

export const CHROMIUM = process.env.DIVITOR_CHROMIUM || '/usr/bin/chromium';

// { context, page, close() }: close() also removes the profile folder.
export async function openBrowser({ width = 1280, height = 800 } = {}) {
  const profile = mkdtempSync(join(tmpdir(), 'divitor-chromium-'));
  let context;
  try {
    context = await chromium.launchPersistentContext(profile, {
      executablePath: CHROMIUM,
      headless: true,
      acceptDownloads: true,
      viewport: { width, height },
      args: ['--headless', '--no-sandbox', '--disable-gpu', '--disable-background-networking', '--no-first-run',
        '--disable-component-update', '--disable-sync', '--disable-quic', '--use-angle=swiftshader',
        '--enable-unsafe-swiftshader'],
    });
  } catch (e) {
    rmSync(profile, { recursive: true, force: true });
    throw e;
  }
  const page = context.pages()[0] || (await context.newPage());
  return {
    context,
    page,
    async close() {
      await context.close().catch(() => {});
      rmSync(profile, { recursive: true, force: true });
    },
  };
}

export function env(name) {
  const v = process.env[name];
  if (!v) throw new Error(`environment variable ${name} is not set`);
  return v;
}

export async function signIn(page, key) {
  await page.fill('#key', key);
  await page.click('#sign-in-form button[type=submit]');
}

// Opens an exam from the list; the milliseconds from the click to the first complete frame.
export async function openExam(page, code) {
  const started = Date.now();
  await page.click(`#exam-table tr[data-exam="${code}"]`);
  await page.waitForSelector('body[data-state="ready"]', { timeout: 60000 });
  return { wallMs: Date.now() - started, pageMs: Number(await page.getAttribute('body', 'data-first-frame-ms')) };
}
