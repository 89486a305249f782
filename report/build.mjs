// Bundles the report viewer: `node report/build.mjs OUTDIR` writes OUTDIR/report_viewer.js (one minified
// IIFE: no imports at run time, works from file://) and OUTDIR/report_viewer.css (uPlot's CSS and ours).
// riskspace's build embeds both into the program; `riskspace report` inlines them into report.html.
import * as esbuild from 'esbuild';
import { mkdirSync, readFileSync, writeFileSync, statSync } from 'node:fs';
import { dirname, join, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';

const here = dirname(fileURLToPath(import.meta.url));
const out = process.argv[2];
if (!out || process.argv.length > 3) {
  console.error('usage: node report/build.mjs OUTDIR');
  process.exit(2);
}
const outDir = resolve(out);
mkdirSync(outDir, { recursive: true });

const js = await esbuild.build({
  entryPoints: [join(here, 'src', 'main.js')],
  bundle: true,
  format: 'iife',
  platform: 'browser',
  target: ['es2020'],
  minify: true,
  legalComments: 'none',
  treeShaking: true,
  write: false,
  charset: 'utf8',
  logLevel: 'warning',
  define: { 'process.env.NODE_ENV': '"production"' },
});
let code = js.outputFiles[0].text;
// The bundle is inlined into a <script> element: no "</script" (nor "<!--") may appear in it.
code = code.replace(/<\/(script)/gi, '<\\/$1');
if (/<!--|<script/i.test(code)) {
  console.error('report/build.mjs: the bundle holds "<!--" or "<script", which would break the inline <script>');
  process.exit(1);
}
const licence = '/* riskspace report viewer. Bundles three.js (MIT, three.js authors) and uPlot (MIT, Leon Sorokin). */\n';
writeFileSync(join(outDir, 'report_viewer.js'), licence + code);

const css = await esbuild.build({
  entryPoints: [join(here, 'src', 'style.css')],
  bundle: true,
  minify: true,
  write: false,
  charset: 'utf8',
  logLevel: 'warning',
});
let cssText = readFileSync(join(here, 'node_modules', 'uplot', 'dist', 'uPlot.min.css'), 'utf8').trim() + '\n' + css.outputFiles[0].text;
cssText = cssText.replace(/<\/(style)/gi, '<\\/$1');
writeFileSync(join(outDir, 'report_viewer.css'), cssText);

for (const f of ['report_viewer.js', 'report_viewer.css']) {
  console.log(`${join(outDir, f)}: ${statSync(join(outDir, f)).size} bytes`);
}
