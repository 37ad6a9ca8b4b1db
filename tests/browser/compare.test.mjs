// The Compare panel: the solver's paneling of the loaded model next to its
// planar-quad, conical planar-quad and developable-strips rationalisations, computed in the
// worker; the table's rows and numbers; a layout that is not all quads; the table survives a
// reload; a jittered layout over a wave, where the rationalisations cannot keep to the deviation
// margin and their rows say what they reached. On the small cylinder patch of helpers.mjs (4 × 3 quads: a cylinder with a conjugate
// layout, so the planar-quad mesh is exact).
import { test, describe, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { serve, launch, openPage, openSmall, waitState, flatGridObj as grid, ARTIFACTS, BACKENDS } from './helpers.mjs';

const srv = await serve('/app/');
after(() => srv.close());

const num = (s) => Number(String(s).trim());

/// A wave z = 0.6 sin(0.9 x) cos(0.7 y) over 6 × 4 m (a fine triangle surface) and a quad
/// layout of one-metre cells whose interior vertices are moved up to ±15% of a cell, every
/// vertex on the wave. OBJ text of both.
function jitteredWave(n = 6, m = 4, sub = 8) {
  const z = (x, y) => 0.6 * Math.sin(0.9 * x) * Math.cos(0.7 * y);
  const grid = (gn, gm, at) => {
    const v = [], f = [];
    for (let j = 0; j <= gm; j++) for (let i = 0; i <= gn; i++) v.push(`v ${at(i, j).map((x) => x.toFixed(9)).join(' ')}`);
    const id = (i, j) => j * (gn + 1) + i + 1;
    return { v, id };
  };
  const s = grid(n * sub, m * sub, (i, j) => [i / sub, j / sub, z(i / sub, j / sub)]);
  const sf = [];
  for (let j = 0; j < m * sub; j++) for (let i = 0; i < n * sub; i++) sf.push(`f ${s.id(i, j)} ${s.id(i + 1, j)} ${s.id(i + 1, j + 1)}`, `f ${s.id(i, j)} ${s.id(i + 1, j + 1)} ${s.id(i, j + 1)}`);
  const jitter = (i, j, k) => 0.15 * Math.sin(12.9898 * i + 78.233 * j + 37.719 * k);
  const l = grid(n, m, (i, j) => {
    const inner = i > 0 && j > 0 && i < n && j < m;
    const [x, y] = inner ? [i + jitter(i, j, 0), j + jitter(i, j, 1)] : [i, j];
    return [x, y, z(x, y)];
  });
  const lf = [];
  for (let j = 0; j < m; j++) for (let i = 0; i < n; i++) lf.push(`f ${l.id(i, j)} ${l.id(i + 1, j)} ${l.id(i + 1, j + 1)} ${l.id(i, j + 1)}`);
  return { surface: `${s.v.join('\n')}\n${sf.join('\n')}\n`, layout: `${l.v.join('\n')}\n${lf.join('\n')}\n` };
}

for (const backend of BACKENDS) {
  describe(`compare on ${backend}`, () => {
    let browser;
    before(async () => { browser = await launch(backend); });
    after(async () => { await browser?.close(); });

    test('Compare fills a table: solver, PQ, conical PQ and strips with cost, panels by type, maxima, valid', async () => {
      const { page, context, log } = await openSmall(browser, srv, backend);
      const solved = await page.evaluate(() => window.paneling.report());
      await page.click('#compare');
      await page.waitForFunction(() => document.querySelectorAll('#compare-table tr[data-method]:not(.sub)').length === 4, null, { timeout: 300000 });
      await waitState(page, 'done');
      const rows = await page.evaluate(() => window.paneling.compare());
      assert.deepEqual(rows.map((r) => r.method), ['solver', 'pq', 'pq-conical', 'strips']);
      for (const r of rows) assert.equal(r.error, null, `${r.method}: ${r.error}`);
      const [sol, pq, conical, strips] = rows;
      // The solver's row is the result on screen.
      assert.equal(sol.total_cost, solved.total_cost);
      assert.equal(sol.panels, 12);
      assert.equal(sol.max_kink_deg, solved.summary.max_kink_deg);
      assert.deepEqual(sol.panels_by_type, solved.summary.panels_by_type);
      assert.equal(sol.valid, solved.valid);
      // Planar quads: one plane mold, every panel planar, divergence 0 by construction, and
      // (a cylinder) planarity reached; strips: 2^2 strips per quad.
      for (const r of [pq, conical]) {
        assert.equal(r.panels, 12);
        assert.deepEqual(r.panels_by_type, { plane: 12 });
        assert.equal(r.molds, 1);
        assert.ok(r.max_divergence_mm < 1e-6, `${r.method} divergence ${r.max_divergence_mm}`);
        assert.ok(r.planarity_mm < 1e-3, `${r.method} planarity ${r.planarity_mm}`);
        assert.ok(r.max_kink_deg > 1, `${r.method}: planar quads on a 3 m cylinder kink (${r.max_kink_deg}°)`);
        assert.ok(r.iterations > 0);
      }
      assert.deepEqual(strips.panels_by_type, { plane: 48 });
      assert.ok(strips.max_kink_deg < pq.max_kink_deg, 'strips kink less than the coarse PQ mesh');
      // The table shows the same numbers.
      const shown = await page.$$eval('#compare-table tr[data-method]:not(.sub)', (trs) => trs.map((tr) => ({
        method: tr.dataset.method,
        cells: Object.fromEntries([...tr.querySelectorAll('td[data-key]')].map((td) => [td.dataset.key, td.textContent])),
        panels: tr.nextElementSibling?.textContent ?? '',
      })));
      for (const [i, r] of rows.entries()) {
        const s = shown[i];
        assert.equal(s.method, r.method);
        assert.equal(num(s.cells.cost), Number(r.total_cost.toFixed(1)));
        assert.equal(num(s.cells.kink), Number(r.max_kink_deg.toFixed(2)));
        assert.equal(num(s.cells.divergence), Number(r.max_divergence_mm.toFixed(2)));
        assert.equal(num(s.cells.deviation), Number(r.max_deviation_mm.toFixed(1)));
        assert.equal(s.cells.valid, r.valid ? 'yes' : 'no');
        assert.match(s.panels, new RegExp(`^${r.panels} panels: `));
        for (const [t, n] of Object.entries(r.panels_by_type)) assert.ok(s.panels.includes(`${t} ${n}`), `${t} ${n} in ${s.panels}`);
      }
      await page.screenshot({ path: `${ARTIFACTS}/${backend}-compare.png` });
      // The comparison is part of the autosaved session; a new input clears it.
      await page.reload();
      await waitState(page, 'done');
      assert.equal(await page.$$eval('#compare-table tr[data-method]:not(.sub)', (t) => t.length), 4, 'restored after a reload');
      await page.evaluate(() => window.paneling.loadExample('facade'));
      assert.match(await page.$eval('#compare-table', (t) => t.textContent), /press Compare/);
      assert.deepEqual(log.errors, []);
      await context.close();
    });

    test('on a layout that is not all quads the rationalisations say why; the solver row stays', async () => {
      const { page, context } = await openPage(browser, srv, backend, 'example=none&fresh');
      await waitState(page, 'idle,done');
      // A flat 2 m square (8 × 8 quads as triangles) and a layout of 2 × 2 quads cut into triangles.
      const rows = await page.evaluate(async ({ s, l }) => {
        await window.paneling.loadFiles([new File([s], 'flat.obj'), new File([l], 'tri-layout.obj')], { surface: 'flat.obj' });
        await window.paneling.solve({});
        return window.paneling.compare();
      }, { s: grid(8, true), l: grid(2, true) });
      assert.equal(rows.length, 4);
      assert.equal(rows[0].error, null);
      assert.equal(rows[0].panels, 8);
      for (const r of rows.slice(1)) assert.match(r.error, /needs a quad layout, but face 0 has 3 corners/, r.method);
      const failed = await page.$$eval('#compare-table tr.failed', (t) => t.map((tr) => tr.textContent));
      assert.equal(failed.length, 3);
      for (const t of failed) assert.match(t, /quad layout/);
      await context.close();
    });
    test('on a jittered layout over a wave the rationalisations report what they reached, in their rows', async () => {
      const { page, context, log } = await openPage(browser, srv, backend, 'example=none&fresh');
      await waitState(page, 'idle,done');
      const { surface, layout } = jitteredWave();
      const rows = await page.evaluate(async ({ s, l }) => {
        await window.paneling.loadFiles([new File([s], 'wave.obj'), new File([l], 'jittered.obj')], { surface: 'wave.obj' });
        await window.paneling.solve({});
        return window.paneling.compare();
      }, { s: surface, l: layout });
      assert.deepEqual(rows.map((r) => r.method), ['solver', 'pq', 'pq-conical', 'strips']);
      const names = { pq: 'pq', 'pq-conical': 'pq --conical', strips: 'strips' };
      for (const r of rows.slice(1)) {
        // A report, not an error about the user's layout (which lies on the wave).
        assert.equal(r.error, null, `${r.method}: ${r.error}`);
        assert.equal(r.valid, false, `${r.method} leaves the margin`);
        assert.ok(r.max_deviation_mm > 50, `${r.method}: deviation ${r.max_deviation_mm}`);
        const reason = r.messages.find((m) => m.startsWith(`${names[r.method]}: `));
        assert.ok(reason, `${r.method}: ${JSON.stringify(r.messages)}`);
        assert.match(reason, /cannot (both|all) hold on this layout; the rationalisation reached a planarity of .* panels lie up to [0-9.]+ mm from the surface \(margin 50 mm\)/);
        assert.ok(!reason.includes('layout: vertex'), reason);
        // The row shows it, visibly, under the row's numbers.
        const shown = await page.$$eval(`#compare-table tr.reason[data-method="${r.method}"]`, (trs) => trs.map((tr) => {
          const b = tr.getBoundingClientRect();
          return { text: tr.textContent, h: b.height, w: b.width };
        }));
        assert.ok(shown.some((t) => t.text === reason && t.h > 0 && t.w > 0), `${r.method}: ${JSON.stringify(shown)}`);
        assert.equal(await page.$eval(`#compare-table tr[data-method="${r.method}"]:not(.sub) td[data-key="valid"]`, (td) => td.textContent), 'no');
      }
      await page.locator('#compare-table').screenshot({ path: `${ARTIFACTS}/${backend}-compare-wave.png` });
      assert.deepEqual(log.errors, []);
      await context.close();
    });
  });
}
