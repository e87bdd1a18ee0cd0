// Bundles the viewer: src/main.js (three.js, three-mesh-bvh) → app/viewer.js, src/viewer.css
// → app/viewer.css, src/index.html copied; each with a .gz beside it (divitor-scp sends it
// to browsers that accept gzip). Usage: node build.mjs --out DIR
import { build } from 'esbuild';
import { gzipSync } from 'node:zlib';
import { copyFileSync, mkdirSync, readFileSync, renameSync, writeFileSync } from 'node:fs';
import { dirname, join } from 'node:path';
import { fileURLToPath } from 'node:url';

const here = dirname(fileURLToPath(import.meta.url));
const at = process.argv.indexOf('--out');
if (at < 0 || !process.argv[at + 1]) {
  console.error('usage: node build.mjs --out DIR');
  process.exit(2);
}
const out = process.argv[at + 1];
mkdirSync(join(out, 'app'), { recursive: true });

await build({
  entryPoints: { viewer: join(here, 'src/main.js'), 'viewer-style': join(here, 'src/viewer.css') },
  bundle: true,
  minify: true,
  format: 'esm',
  target: ['chrome110', 'firefox115', 'safari16'],
  outdir: join(out, 'app'),
  legalComments: 'linked',
  logLevel: 'warning',
});
// esbuild names a CSS entry after its key; the page links app/viewer.css.
renameSync(join(out, 'app/viewer-style.css'), join(out, 'app/viewer.css'));
copyFileSync(join(here, 'src/index.html'), join(out, 'index.html'));

for (const f of ['index.html', 'app/viewer.js', 'app/viewer.css']) {
  writeFileSync(join(out, f + '.gz'), gzipSync(readFileSync(join(out, f)), { level: 9 }));
}
