// Browser tests of the page's features, for both backends (WebGPU with the SwiftShader flags,
// and WebGL2 forced with ?backend=webgl2), on a small generated input that solves fast: files,
// errors, cancel, panics, the frontier panel, exports, colour modes and picking, autosave. The examples and
// the timing are in examples.test.mjs and first-paneling.test.mjs.
import { test, describe, before, after } from 'node:test';
import assert from 'node:assert/strict';
import fs from 'node:fs';
import { serve, launch, openPage, openSmall, waitState, canvasStats, flatGridObj as grid, foldedInput, ARTIFACTS, BACKENDS } from './helpers.mjs';

const srv = await serve('/app/');
after(() => srv.close());


for (const backend of BACKENDS) {
  describe(`page on ${backend}`, () => {
    let browser;
    before(async () => { browser = await launch(backend); });
    after(async () => { await browser?.close(); });

    async function fresh(query = '') {
      const o = await openPage(browser, srv, backend, query);
      await waitState(o.page, 'done,error,idle');
      return o;
    }
    const small = () => openSmall(browser, srv, backend);

    test('a bad file shows an error naming the file; the last result stays', async () => {
      const { page, context } = await small();
      const before = await page.evaluate(() => window.paneling.report().total_cost);
      await page.setInputFiles('#file-input', { name: 'bad.paneling.json', mimeType: 'application/json', buffer: Buffer.from('{"format": "paneling-project", "version": 1, "surface": ') });
      await waitState(page, 'error');
      const shown = await page.$eval('#errors', (e) => e.textContent);
      assert.match(shown, /bad\.paneling\.json/);
      assert.match(shown, /ends too early|EOF/i);
      // Through the API: the promise rejects with the message shown.
      const msg = await page.evaluate(async () => {
        const f = new File(['v 0 0 0\n'], 'one.obj');
        try { await window.paneling.loadFiles([f]); return null; } catch (e) { return e.message; }
      });
      assert.ok(msg && msg.includes('one.obj'), msg);
      assert.ok((await page.$eval('#errors', (e) => e.textContent)).includes(msg));
      assert.equal(await page.evaluate(() => window.paneling.report().total_cost), before, 'previous result kept');
      await context.close();
    });

    test('two meshes load: the one with more faces is the surface, and the page says so', async () => {
      const { page, context } = await fresh('example=none');
      // A flat 2 m × 2 m surface of 8 × 8 quads (as triangles) and a 2 × 2 quad layout on it.
      const r = await page.evaluate(async ({ s, l }) => {
        const sum = await window.paneling.loadFiles([new File([l], 'layout.obj'), new File([s], 'surface.obj')]);
        const info = document.getElementById('input-info').textContent;
        const solved = await window.paneling.solve({});
        return { sum, info, solved, panels: window.paneling.report().panels.length };
      }, { s: grid(8, true), l: grid(2, false) });
      assert.match(r.sum.message, /took surface\.obj as the surface/);
      assert.match(r.info, /took surface\.obj as the surface/);
      assert.equal(r.panels, 4);
      assert.ok(r.solved.valid, 'a flat layout solves validly');
      // Roles given explicitly win; a bad OBJ names the file and the line.
      const bad = await page.evaluate(async () => {
        try {
          await window.paneling.loadFiles([new File(['v 0 0 0\nv 1 0 0\nf 1 2 9\n'], 'broken.obj'), new File(['v 0 0 0\n'], 'other.obj')]);
          return null;
        } catch (e) { return e.message; }
      });
      assert.match(bad, /broken\.obj:3/);
      assert.ok((await page.$eval('#errors', (e) => e.textContent)).includes(bad));
      await context.close();
    });

    test('controls re-solve: slider release, cost table edit, mold-type toggle; files dropped on the page load', async () => {
      const { page, context } = await small();
      const resolved = () => waitState(page, 'done');
      // A slider solves when released (the change event), not while dragging (input events).
      await page.$eval('#kink', (e) => { e.value = '2.5'; e.dispatchEvent(new Event('input', { bubbles: true })); });
      assert.equal(await page.$eval('#kink-out', (e) => e.textContent), '2.5 °');
      assert.equal(await page.$eval('#status', (e) => e.dataset.state), 'done', 'no solve while dragging');
      await page.$eval('#kink', (e) => e.dispatchEvent(new Event('change', { bubbles: true })));
      await page.waitForFunction(() => window.paneling.report()?.thresholds.kink_deg === 2.5);
      await resolved();
      // Editing the cost table switches to a custom table and re-solves with it.
      await page.fill('#cost-table input[data-kind="mold_cost"][data-type="cylinder"]', '7.5');
      await page.$eval('#cost-table input[data-kind="mold_cost"][data-type="cylinder"]', (e) => e.dispatchEvent(new Event('change', { bubbles: true })));
      await page.waitForFunction(() => window.paneling.report()?.cost_table.mold_cost.cylinder === 7.5);
      await resolved();
      assert.equal(await page.$eval('#cost-preset', (e) => e.value), 'custom');
      // Turning cylinders off: no cylinder molds in the next result.
      await page.uncheck('#types input[value="cylinder"]');
      await page.waitForFunction(() => { const r = window.paneling.report(); return r && !r.molds.some((m) => m.type === 'cylinder'); });
      await resolved();
      // Two meshes dropped on the page load (the page says which is the surface) and solve.
      const msg = await page.evaluate(async ({ surface, layout }) => {
        const dt = new DataTransfer();
        dt.items.add(new File([layout], 'drop-layout.obj'));
        dt.items.add(new File([surface], 'drop-surface.obj'));
        document.body.dispatchEvent(new DragEvent('drop', { dataTransfer: dt, bubbles: true, cancelable: true }));
        await new Promise((r) => setTimeout(r, 50));
        return null;
      }, (await import('./helpers.mjs')).smallInput(3, 2));
      assert.equal(msg, null);
      await page.waitForFunction(() => window.paneling.report()?.panels.length === 6);
      assert.match(await page.$eval('#input-info', (e) => e.textContent), /took drop-surface\.obj as the surface/);
      await context.close();
    });

    test('crease detection from the page: off, a folded sheet is invalid and the page says why; on, the fold is sharp and the paneling valid', async () => {
      const { page, context } = await openPage(browser, srv, backend, 'example=none');
      await waitState(page, 'idle,done');
      const state = () => page.evaluate(() => {
        const r = window.paneling.report();
        return { valid: r.valid, auto: r.thresholds.sharp_auto_deg, marked: r.summary.sharp_seams_marked, found: r.summary.sharp_seams_auto, messages: r.messages ?? [] };
      });
      await page.evaluate(async ({ surface, layout }) => {
        await window.paneling.loadFiles([new File([surface], 'fold.obj'), new File([layout], 'fold-layout.obj')]);
        await window.paneling.solve({});
      }, foldedInput());
      assert.equal(await page.$eval('#crease-auto', (e) => e.checked), false, 'off for an input without sharp_auto_deg');
      // The controls stay put while a solve runs (its progress bar and Cancel button appear in
      // the header, which must not wrap: a click aimed at a control would land elsewhere).
      const shift = await page.evaluate(async () => {
        const top = () => document.getElementById('crease-auto').getBoundingClientRect().top;
        const idle = top();
        const p = window.paneling.solve({});
        const during = top(), state = document.getElementById('status').dataset.state;
        await p;
        return { idle, during, state };
      });
      assert.equal(shift.state, 'solving');
      assert.equal(shift.during, shift.idle, 'no layout shift while solving');
      const off = await state();
      assert.deepEqual([off.valid, off.auto, off.marked, off.found], [false, null, 0, 0]);
      assert.ok(off.messages.some((m) => /itself kinks across 2 unmarked seam/.test(m)), off.messages.join(' | '));
      assert.match(await page.$eval('#stats', (e) => e.textContent), /kinks across 2 unmarked seam/);
      // Ticking the box re-solves with detection at the angle beside it (20°).
      await page.check('#crease-auto');
      await page.waitForFunction(() => window.paneling.report()?.thresholds.sharp_auto_deg === 20);
      await waitState(page, 'done');
      const on = await state();
      assert.deepEqual([on.valid, on.auto, on.marked, on.found], [true, 20, 0, 2]);
      assert.match(await page.$eval('#stats tr[data-key="sharp seams"]', (e) => e.textContent), /0 marked, 2 found above 20°/);
      // Above the fold's 33°, nothing is found; unticked, detection is off again.
      await page.fill('#crease-deg', '40');
      await page.$eval('#crease-deg', (e) => e.dispatchEvent(new Event('change', { bubbles: true })));
      await page.waitForFunction(() => window.paneling.report()?.thresholds.sharp_auto_deg === 40);
      await waitState(page, 'done');
      assert.deepEqual((({ valid, found }) => [valid, found])(await state()), [false, 0]);
      await page.uncheck('#crease-auto');
      await page.waitForFunction(() => window.paneling.report()?.thresholds.sharp_auto_deg === null);
      await waitState(page, 'done');
      assert.equal((await state()).valid, false);
      await context.close();
    });

    test('cancel stops a running solve and keeps the last result; the respawned worker solves again', async () => {
      const { page, context } = await small();
      const before = await page.evaluate(() => window.paneling.report());
      const r = await page.evaluate(async () => {
        const p = window.paneling.solve({ kink_deg: 3.3 }).then(() => 'resolved', (e) => `rejected: ${e.message}`);
        const during = document.getElementById('status').dataset.state;
        window.paneling.cancel();
        return { outcome: await p, during, after: document.getElementById('status').dataset.state };
      });
      assert.equal(r.during, 'solving');
      assert.match(r.outcome, /^rejected: cancelled/);
      assert.equal(r.after, 'done');
      const kept = await page.evaluate(() => window.paneling.report());
      assert.equal(kept.total_cost, before.total_cost);
      assert.equal(kept.thresholds.kink_deg, before.thresholds.kink_deg);
      const px = await canvasStats(page);
      assert.ok(px.variance > 20, 'the last result is still drawn');
      const s = await page.evaluate(() => window.paneling.solve({ kink_deg: 2 }));
      assert.ok(s.total_cost > 0);
      assert.equal(await page.evaluate(() => window.paneling.report().thresholds.kink_deg), 2);
      await context.close();
    });

    test('a kink change re-solves warm (the report says so); a divergence change solves cold', async () => {
      const { page, context } = await small();
      const r = await page.evaluate(async () => {
        const warmed = (rep) => (rep.messages ?? []).some((m) => /^warm-started/.test(m));
        await window.paneling.solve({ kink_deg: 1.5, divergence_mm: 3.25 });
        const a = window.paneling.report();
        await window.paneling.solve({ kink_deg: 2.5, divergence_mm: 3.25 });
        const b = window.paneling.report();
        await window.paneling.solve({ kink_deg: 2.5, divergence_mm: 4 });
        const c = window.paneling.report();
        return { b: warmed(b), c: warmed(c), kinks: [a.thresholds.kink_deg, b.thresholds.kink_deg], valid: [a.valid, b.valid, c.valid], bFit: b.seconds.fit ?? 0, aFit: a.seconds.fit ?? 0 };
      });
      assert.deepEqual(r.kinks, [1.5, 2.5]);
      assert.deepEqual(r.valid, [true, true, true]);
      assert.ok(r.b, 'the kink-only change is warm-started');
      assert.ok(!r.c, 'a divergence change is solved cold');
      assert.ok(r.bFit < r.aFit, `the warm solve skips the local fits (${r.bFit} s vs ${r.aFit} s)`);
      await context.close();
    });

    test('a worker panic is shown and the worker respawned', async () => {
      const { page, context } = await small();
      const msg = await page.evaluate(() => window.paneling._debugPanic().then(() => null, (e) => e.message));
      assert.match(msg, /crashed/);
      assert.match(await page.$eval('#errors', (e) => e.textContent), /crashed/);
      assert.equal(await page.$eval('#status', (e) => e.dataset.state), 'error');
      const s = await page.evaluate(() => window.paneling.solve({}));
      assert.ok(s.total_cost > 0, 'solves again after the respawn');
      await context.close();
    });

    test('a frontier runs in parallel workers and yields a clickable chart', async () => {
      const { page, context } = await small();
      // The page compiled the solver once at load; the frontier's workers only instantiate it.
      const wasmFetches = [];
      const workers = [];
      context.on('request', (r) => { if (r.url().endsWith('/paneling_worker_bg.wasm')) wasmFetches.push(r.url()); });
      page.on('worker', (w) => workers.push(w.url()));
      const f = await page.evaluate(() => window.paneling.frontier({ kink_deg: [0.5, 1, 2, 4], divergence_mm: [3] }));
      assert.equal(f.points.length, 4);
      assert.equal(f.partial, false);
      assert.deepEqual(wasmFetches, [], 'no frontier worker fetches (and compiles) the wasm again');
      const cores = await page.evaluate(() => navigator.hardwareConcurrency || 2);
      assert.equal(workers.length, Math.min(cores, 4), 'one frontier worker per core (at most one per point)');
      for (const p of f.points) assert.ok(p.total_cost > 0 && p.valid);
      assert.equal(await page.$$eval('#frontier-chart circle.pt', (c) => c.length), 4);
      assert.equal(await page.$$eval('#frontier-progress li[data-state="done"]', (c) => c.length), 4);
      // Points may overlap (same cost and kink): dispatch the click on the one wanted.
      await page.dispatchEvent('#frontier-chart circle.pt[data-kink="4"]', 'click');
      await page.waitForFunction(() => /frontier point/.test(document.getElementById('status-text').textContent));
      assert.equal(await page.evaluate(() => window.paneling.report().thresholds.kink_deg), 4);
      assert.equal(await page.$eval('#frontier-chart circle.pt.sel', (c) => c.dataset.kink), '4');
      await page.screenshot({ path: `${ARTIFACTS}/${backend}-frontier.png` });
      await context.close();
    });

    test('every export downloads and parses', async () => {
      const { page, context } = await small();
      const rep = await page.evaluate(() => window.paneling.report());
      const n = rep.panels.length;
      const get = async (fmt) => {
        const [dl] = await Promise.all([page.waitForEvent('download'), page.click(`[data-export="${fmt}"]`)]);
        const file = `${ARTIFACTS}/${backend}-${dl.suggestedFilename()}`;
        await dl.saveAs(file);
        return { name: dl.suggestedFilename(), bytes: fs.readFileSync(file) };
      };
      const r = JSON.parse((await get('report-json')).bytes.toString());
      assert.equal(r.format, 'paneling-report');
      assert.equal(r.panels.length, n);
      const csv = (await get('schedule-csv')).bytes.toString().trim().split('\n');
      assert.equal(csv[0], 'panel_id,segment,mold_id,type,area_m2,max_divergence_mm,max_kink_deg,max_deviation_mm,centroid_x,centroid_y,centroid_z,cost');
      assert.equal(csv.length, n + 1);
      let costSum = 0;
      for (const row of csv.slice(1)) {
        const f = row.split(',');
        assert.equal(f.length, 12);
        for (const k of [0, 1, 2, 4, 5, 6, 7, 8, 9, 10, 11]) assert.ok(Number.isFinite(Number(f[k])), row);
        costSum += Number(f[11]);
      }
      assert.ok(Math.abs(costSum - r.total_cost) < 1e-6 * Math.max(1, r.total_cost), 'cost column sums to total_cost');
      const obj = (await get('panels-obj')).bytes.toString().split('\n');
      assert.equal(obj.filter((l) => l.startsWith('o panel_')).length, n);
      assert.equal(obj.filter((l) => l.startsWith('# mold ')).length, n);
      const nv = obj.filter((l) => l.startsWith('v ')).length;
      for (const l of obj.filter((l) => l.startsWith('f '))) for (const i of l.split(' ').slice(1)) assert.ok(i >= 1 && i <= nv, l);
      const glb = (await get('glb')).bytes;
      assert.equal(glb.subarray(0, 4).toString(), 'glTF');
      assert.equal(glb.readUInt32LE(4), 2);
      assert.equal(glb.readUInt32LE(8), glb.length);
      const jl = glb.readUInt32LE(12);
      const gltf = JSON.parse(glb.subarray(20, 20 + jl).toString());
      assert.equal(gltf.meshes.length, n);
      const png = (await get('png')).bytes;
      assert.deepEqual([...png.subarray(0, 8)], [0x89, 0x50, 0x4e, 0x47, 0x0d, 0x0a, 0x1a, 0x0a]);
      assert.ok(png.length > 2000);
      const proj = await get('project-json');
      const pj = JSON.parse(proj.bytes.toString());
      assert.equal(pj.format, 'paneling-project');
      // Round trip: the exported project loads back and solves to the same cost.
      const again = await page.evaluate(async ({ text, name }) => {
        await window.paneling.loadFiles([new File([text], name)]);
        return (await window.paneling.solve({})).total_cost;
      }, { text: proj.bytes.toString(), name: proj.name });
      assert.ok(Math.abs(again - r.total_cost) < 1e-9 * Math.max(1, r.total_cost), `${again} vs ${r.total_cost}`);
      await context.close();
    });

    test('colour modes, legend with units, panel picking', async () => {
      const { page, context } = await small();
      const base = await canvasStats(page);
      // The axes toggle draws each cylinder panel's axis in magenta (the seed's Fig. 9).
      await page.check('#show-axes');
      await page.waitForTimeout(100);
      const axes = await canvasStats(page, `${ARTIFACTS}/${backend}-axes.png`);
      assert.ok(axes.magenta > base.magenta + 20, `axes drawn: ${base.magenta} → ${axes.magenta} magenta samples`);
      await page.uncheck('#show-axes');
      await page.waitForTimeout(100);
      assert.ok((await canvasStats(page)).magenta < base.magenta + 5, 'and hidden again');
      await page.selectOption('#color-mode', 'divergence');
      assert.match(await page.$eval('#legend', (e) => e.textContent), /divergence.*mm/s);
      await page.selectOption('#color-mode', 'kink');
      assert.match(await page.$eval('#legend', (e) => e.textContent), /kink.*°/s);
      await page.selectOption('#color-mode', 'zebra');
      await page.waitForTimeout(100);
      const zebra = await canvasStats(page, `${ARTIFACTS}/${backend}-zebra.png`);
      assert.ok(Math.abs(zebra.mean - base.mean) > 1 || Math.abs(zebra.variance - base.variance) > 50, 'zebra changes the picture');
      await page.selectOption('#color-mode', 'mold');
      assert.match(await page.$eval('#legend', (e) => e.textContent), /reuse/);
      await page.check('#show-ghost');
      const box = await page.$eval('#canvas', (c) => { const r = c.getBoundingClientRect(); return { x: r.x, y: r.y, w: r.width, h: r.height }; });
      let hit = false;
      for (let i = 0; i < 25 && !hit; i++) {
        const x = box.x + box.w * (0.3 + 0.1 * (i % 5)), y = box.y + box.h * (0.3 + 0.1 * Math.floor(i / 5));
        await page.mouse.click(x, y);
        hit = await page.$eval('#panel-info', (e) => !e.hidden);
      }
      assert.ok(hit, 'clicking the model shows a panel');
      const info = await page.$eval('#panel-info', (e) => e.textContent);
      for (const k of ['type', 'mold id', 'reuse count', 'max divergence', 'max kink', 'cost']) assert.ok(info.includes(k), `${k} in ${info}`);
      // Orbit and zoom redraw.
      const f0 = (await page.evaluate(() => window.paneling.renderer())).frames;
      await page.mouse.move(box.x + box.w / 2, box.y + box.h / 2);
      await page.mouse.down();
      await page.mouse.move(box.x + box.w / 2 + 80, box.y + box.h / 2 + 20, { steps: 4 });
      await page.mouse.up();
      await page.mouse.wheel(0, 200);
      await page.waitForTimeout(100);
      assert.ok((await page.evaluate(() => window.paneling.renderer())).frames > f0);
      await context.close();
    });

    test('the session is autosaved and restored on reload', async () => {
      const { page, context } = await small();
      await page.evaluate(() => window.paneling.solve({ kink_deg: 2.5, costs: 'metal' }));
      await page.selectOption('#color-mode', 'kink');
      await page.waitForTimeout(600);
      await page.reload();
      await waitState(page, 'done');
      assert.match(await page.$eval('#status-text', (e) => e.textContent), /restored/);
      const r = await page.evaluate(() => window.paneling.report());
      assert.equal(r.thresholds.kink_deg, 2.5);
      assert.equal(r.cost_table.name, 'metal');
      assert.equal(await page.$eval('#kink', (e) => Number(e.value)), 2.5);
      assert.equal(await page.$eval('#color-mode', (e) => e.value), 'kink');
      assert.equal(await page.$eval('#cost-preset', (e) => e.value), 'metal');
      // The restored input is re-fed to the fresh worker on the next solve.
      const s = await page.evaluate(() => window.paneling.solve({ kink_deg: 1 }));
      assert.ok(s.total_cost > 0);
      await context.close();
    });

  });
}

describe('without WebGPU (plain chromium)', () => {
  test('the page falls back to WebGL2 by itself and draws', async () => {
    const browser = await launch('auto', { plain: true });
    try {
      const { page, context, log } = await openSmall(browser, srv, 'auto');
      assert.equal(await page.evaluate(() => window.paneling.renderer().backend), 'webgl2');
      assert.equal(await page.$eval('#backend', (e) => e.textContent), 'WebGL2');
      const px = await canvasStats(page, `${ARTIFACTS}/fallback-webgl2.png`);
      assert.ok(px.colours > 20 && px.variance > 20, JSON.stringify(px));
      assert.deepEqual(log.errors, []);
      await context.close();
    } finally {
      await browser.close();
    }
  });
});
