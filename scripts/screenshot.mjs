// The README's picture: loads the built page (dist/) with an example solved, in Debian's chromium
// through playwright-core (tests/browser/helpers.mjs's serve and launch), waits for the first
// frame drawn with the solve result, and writes a PNG of the whole 1280 × 800 page. When the PNG
// is larger than --max-kb it is scaled down (in the page, by an OffscreenCanvas) until it fits.
//
//   node scripts/screenshot.mjs [--out docs/images/page.png] [--example facade]
//                               [--backend webgl2|webgpu] [--max-kb 300]
//
// After `npm run build` (serves dist/, or $PANELING_DIST). `npm run screenshot` runs it with the
// defaults.
import fs from 'node:fs';
import path from 'node:path';
import { DIST, serve, launch, openPage, waitState, canvasStats } from '../tests/browser/helpers.mjs';

function parseArgs(argv) {
  const opt = { out: 'docs/images/page.png', example: 'facade', backend: 'webgl2', maxKb: 300 };
  for (let i = 0; i < argv.length; i++) {
    const value = () => {
      if (i + 1 >= argv.length) throw new Error(`${argv[i]} needs a value`);
      return argv[++i];
    };
    switch (argv[i]) {
      case '--out': opt.out = value(); break;
      case '--example': opt.example = value(); break;
      case '--backend': opt.backend = value(); break;
      case '--max-kb': opt.maxKb = Number(value()); break;
      case '-h': case '--help':
        console.log('usage: node scripts/screenshot.mjs [--out docs/images/page.png] [--example facade] [--backend webgl2|webgpu] [--max-kb 300]');
        process.exit(0);
        break;
      default: throw new Error(`unknown argument ${argv[i]} (try --help)`);
    }
  }
  if (!['webgl2', 'webgpu'].includes(opt.backend)) throw new Error(`--backend: webgl2 or webgpu, got ${opt.backend}`);
  if (!['facade', 'tower', 'library'].includes(opt.example)) throw new Error(`--example: facade, tower or library, got ${opt.example}`);
  if (!(opt.maxKb > 0)) throw new Error(`--max-kb: a positive number of kilobytes, got ${opt.maxKb}`);
  return opt;
}

/// The PNG `png` scaled by `scale` (0 < scale < 1), re-encoded in the page.
async function scaled(page, png, scale) {
  const b64 = await page.evaluate(async ({ b64, scale }) => {
    const img = new Image();
    img.src = `data:image/png;base64,${b64}`;
    await img.decode();
    const w = Math.round(img.width * scale), h = Math.round(img.height * scale);
    const c = new OffscreenCanvas(w, h);
    const g = c.getContext('2d');
    g.imageSmoothingQuality = 'high';
    g.drawImage(img, 0, 0, w, h);
    const bytes = new Uint8Array(await (await c.convertToBlob({ type: 'image/png' })).arrayBuffer());
    let s = '';
    for (let i = 0; i < bytes.length; i += 0x8000) s += String.fromCharCode(...bytes.subarray(i, i + 0x8000));
    return btoa(s);
  }, { b64: png.toString('base64'), scale });
  return Buffer.from(b64, 'base64');
}

async function main() {
  const opt = parseArgs(process.argv.slice(2));
  if (!fs.existsSync(path.join(DIST, 'index.html'))) throw new Error(`${DIST}/index.html not found: run \`npm run build\` first`);
  const srv = await serve();
  const browser = await launch(opt.backend);
  try {
    const { page, context, log } = await openPage(browser, srv, opt.backend, `example=${opt.example}&fresh`);
    try {
      const state = await waitState(page, 'done,error', 300000);
      if (state !== 'done') throw new Error(`the page ended in state ${state}: ${await page.$eval('#status-text', (e) => e.textContent)}`);
      await page.waitForFunction(() => window.paneling.metrics().firstPaneling != null, null, { timeout: 60000 });
      const px = await canvasStats(page);
      if (!(px.colours > 20 && px.variance > 20)) throw new Error(`the canvas is blank after the solve: ${JSON.stringify(px)}`);
      if (log.errors.length) throw new Error(`page errors: ${log.errors.join('; ')}`);
      const full = await page.screenshot({ type: 'png' });
      let png = full, scale = 1;
      while (png.length > opt.maxKb * 1024 && scale > 0.3) {
        scale = Math.round((scale - 0.1) * 10) / 10;
        png = await scaled(page, full, scale);
      }
      if (png.length > opt.maxKb * 1024) throw new Error(`the screenshot is ${Math.round(png.length / 1024)} KB even at scale ${scale}, over --max-kb ${opt.maxKb}`);
      fs.mkdirSync(path.dirname(opt.out), { recursive: true });
      const tmp = `${opt.out}.tmp`;
      fs.writeFileSync(tmp, png);
      fs.renameSync(tmp, opt.out);
      const backend = (await page.evaluate(() => window.paneling.renderer())).backend;
      console.log(`${opt.out}: ${Math.round(png.length / 1024)} KB, ${Math.round(1280 * scale)} × ${Math.round(800 * scale)} (scale ${scale}), ${opt.example} solved, backend ${backend}`);
    } finally {
      await context.close();
    }
  } finally {
    await browser.close();
    await srv.close();
  }
}

main().catch((e) => {
  console.error(`screenshot: ${e.message}`);
  process.exit(1);
});
