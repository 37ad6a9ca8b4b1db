// The rendering on both backends, checked against analytic expectations rather than golden
// images: a lit plane's pixel against the lighting formula (lit() in shaders/common.wgsl, with
// the lights the viewer reports), two-sided panels (the back face darker by its factor), MSAA
// edge pixels with intermediate coverage (counted in the alpha of a transparent image), the
// 4× PNG export (16× the pixels, the same picture downsampled), reflection lines counted along
// a scanline of a cylinder against the stripe control, a 0.5° kink breaking them, the fit
// filling 80% of the canvas; and
// screenshots of every colour mode and material of the facade in test-artifacts/.
import { test, describe, before, after } from 'node:test';
import assert from 'node:assert/strict';
import fs from 'node:fs';
import { serve, launch, openPage, waitState, flatGridObj, ARTIFACTS, BACKENDS } from './helpers.mjs';

const srv = await serve('/app/');
after(() => srv.close());

/// A vertical cylinder band (axis z, radius 1 m, 120° of arc, 0.2 m tall: level with the eye,
/// the reflected rays hardly tilt up or down, so one scanline crosses every stripe) as a triangle surface
/// and a 2 × 1 quad layout on it. OBJ text.
function cylinderInput() {
  const grid = (n, m, tri) => {
    const v = [], f = [];
    for (let j = 0; j <= m; j++) for (let i = 0; i <= n; i++) {
      const a = (-60 + (120 * i) / n) * (Math.PI / 180);
      v.push(`v ${Math.sin(a).toFixed(9)} ${(-Math.cos(a)).toFixed(9)} ${((0.2 * j) / m).toFixed(9)}`);
    }
    const id = (i, j) => j * (n + 1) + i + 1;
    for (let j = 0; j < m; j++) for (let i = 0; i < n; i++) {
      if (tri) f.push(`f ${id(i, j)} ${id(i + 1, j)} ${id(i + 1, j + 1)}`, `f ${id(i, j)} ${id(i + 1, j + 1)} ${id(i, j + 1)}`);
      else f.push(`f ${id(i, j)} ${id(i + 1, j)} ${id(i + 1, j + 1)} ${id(i, j + 1)}`);
    }
    return `${v.join('\n')}\n${f.join('\n')}\n`;
  };
  return { surface: grid(60, 4, true), layout: grid(2, 1, false) };
}

async function openWith(browser, backend, files) {
  const o = await openPage(browser, srv, backend, 'example=none&fresh');
  await waitState(o.page, 'idle,done');
  await o.page.evaluate(async ({ surface, layout }) => {
    await window.paneling.loadFiles([new File([surface], 'model.obj'), new File([layout], 'model-layout.obj')]);
    await window.paneling.solve({});
  }, files);
  await o.page.evaluate(() => window.paneling._view().renderNow());
  return o;
}

/// Sets view controls the way a user does (the change event).
async function setControl(page, id, value) {
  await page.$eval(`#${id}`, (e, v) => {
    if (e.type === 'checkbox') e.checked = v; else e.value = String(v);
    e.dispatchEvent(new Event('change', { bubbles: true }));
  }, value);
}

for (const backend of BACKENDS) {
  describe(`rendering on ${backend}`, () => {
    let browser;
    before(async () => { browser = await launch(backend); });
    after(async () => { await browser?.close(); });

    test('a lit plane matches the lighting formula on both faces; MSAA edges take intermediate values', async () => {
      const { page, context } = await openWith(browser, backend, { surface: flatGridObj(8, true), layout: flatGridObj(3, false) });
      await setControl(page, 'material', 'matte');
      await setControl(page, 'show-seams', false);
      const probe = (pitch) => page.evaluate(async (pitch) => {
        const { TYPE_COLORS } = await import('./colors.js');
        const view = window.paneling._view();
        const cam = view.camera();
        view.setCamera([0, 0, 0, cam[3], 0.4, pitch]);
        const L = view.lighting();
        const { width, height, rgba } = await view.image({ scale: 1 });
        const at = (x, y) => Array.from(rgba.subarray(4 * (y * width + x), 4 * (y * width + x) + 3));
        return { L, pixel: at(width >> 1, height >> 1), albedo: TYPE_COLORS.plane };
      }, pitch);
      const lin = (c) => (c <= 0.04045 ? c / 12.92 : ((c + 0.055) / 1.055) ** 2.4);
      const enc = (c) => { c = Math.min(1, Math.max(0, c)); return 255 * (c <= 0.0031308 ? 12.92 * c : 1.055 * c ** (1 / 2.4) - 0.055); };
      const norm = (v) => { const l = Math.hypot(...v); return v.map((x) => x / l); };
      const dot = (a, b) => a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
      // lit() of shaders/common.wgsl at the target (the centre pixel): n is the face normal
      // turned towards the eye; a back face (normal away from the eye) is scaled by backFactor.
      const expect = ({ L, albedo }, normal) => {
        const v = norm(L.eye.map((e, i) => e - L.target[i]));
        const back = dot(normal, v) < 0;
        const n = back ? normal.map((x) => -x) : normal;
        const hemi = L.ground.map((g, i) => g + (L.sky[i] - g) * (0.5 + 0.5 * n[2]));
        const diff = L.keyIntensity * Math.max(dot(n, L.key), 0) + L.fillIntensity * Math.max(dot(n, L.fill), 0);
        const h = norm(L.key.map((k, i) => k + v[i]));
        const spec = L.specular * L.keyIntensity * Math.max(dot(n, h), 0) ** L.shininess;
        return albedo.map((a, i) => enc((lin(a) * (hemi[i] + diff) + spec) * (back ? L.backFactor : 1)));
      };
      const above = await probe(0.9), below = await probe(-0.7);
      const close = (px, want) => px.every((c, i) => Math.abs(c - want[i]) <= 4);
      // Which face is the front depends on the panel mesh's winding: one of the two readings
      // must hold exactly, and either way the face seen from below is the other one.
      const up = [0, 0, 1], down = [0, 0, -1];
      const a = [expect(above, up), expect(below, up)], b = [expect(above, down), expect(below, down)];
      const msg = `above ${above.pixel} (want ${a[0].map(Math.round)} or ${b[0].map(Math.round)}), below ${below.pixel} (want ${a[1].map(Math.round)} or ${b[1].map(Math.round)})`;
      console.log(`# ${backend} lit plane: ${msg}`);
      assert.ok((close(above.pixel, a[0]) && close(below.pixel, a[1])) || (close(above.pixel, b[0]) && close(below.pixel, b[1])), msg);
      const lum = (p) => p[0] + p[1] + p[2];
      assert.ok(Math.min(lum(above.pixel), lum(below.pixel)) < 0.8 * Math.max(lum(above.pixel), lum(below.pixel)), 'the back face is darker');

      // MSAA: on a transparent background the plane's edge pixels have partial coverage (0 <
      // alpha < 255) with 4 samples, none with 1.
      const edges = await page.evaluate(async () => {
        const view = window.paneling._view();
        const cam = view.camera();
        view.setCamera([0, 0, 0, cam[3], 0.4, 0.9]);
        const count = async () => {
          const { width, height, rgba } = await view.image({ scale: 1, transparent: true });
          let partial = 0, opaque = 0;
          for (let i = 3; i < rgba.length; i += 4) {
            if (rgba[i] === 255) opaque++;
            else if (rgba[i] > 0) partial++;
          }
          return { partial, opaque, width, height };
        };
        const on = { ...(await count()), samples: view.samples, refused: view.lighting().msaaRefused };
        view.setMsaa(1);
        const off = { ...(await count()), samples: view.samples };
        view.setMsaa(4);
        return { on, off, restored: view.samples };
      });
      console.log(`# ${backend} MSAA: ${JSON.stringify(edges)}`);
      assert.equal(edges.off.samples, 1);
      assert.equal(edges.off.partial, 0, 'one sample: no partial coverage');
      assert.ok(edges.off.opaque > 1000, 'the plane is drawn');
      if (edges.on.refused) {
        assert.equal(edges.on.samples, 1, `MSAA refused: ${edges.on.refused}`);
      } else {
        assert.equal(edges.on.samples, 4);
        // The plane's outline is a quadrilateral about sqrt(opaque) px on a side.
        const perimeter = 4 * Math.sqrt(edges.on.opaque);
        assert.ok(edges.on.partial > 0.5 * perimeter, `${edges.on.partial} partially covered pixels on a ~${perimeter.toFixed(0)} px outline`);
        assert.equal(edges.restored, 4);
      }
      await context.close();
    });

    test('reflection lines: the stripes along a scanline of a cylinder follow the control', async () => {
      const { page, context } = await openWith(browser, backend, cylinderInput());
      await setControl(page, 'color-mode', 'zebra');
      await setControl(page, 'show-seams', false);
      const counts = [];
      for (const n of [12, 24]) {
        await setControl(page, 'stripes', n);
        counts.push(await page.evaluate(async () => {
          const view = window.paneling._view();
          const cam = view.camera();
          // Facing the middle of the arc (its normal is -y), level with the target.
          view.setCamera([cam[0], cam[1], cam[2], cam[3], -Math.PI / 2, 0]);
          view.fit();
          const { width, height, rgba } = await view.image({ scale: 1, transparent: true });
          const y = height >> 1;
          let lines = 0, dark = false, first = -1, last = -1;
          for (let x = 0; x < width; x++) {
            const i = 4 * (y * width + x);
            if (rgba[i + 3] < 255) continue;
            if (first < 0) first = x;
            last = x;
            const d = rgba[i] + rgba[i + 1] + rgba[i + 2] < 3 * 90;
            if (d && !dark) lines++;
            dark = d;
          }
          return { lines, span: last - first };
        }));
      }
      console.log(`# ${backend} reflection lines along the middle scanline: 12 → ${counts[0].lines}, 24 → ${counts[1].lines} (model ${counts[0].span} px wide)`);
      for (const [k, n] of [[0, 12], [1, 24]]) {
        // The control sets the stripes across the whole model's range of reflected directions;
        // the middle scanline sees most of it (10 of 12, 20 of 24 here).
        assert.ok(Math.abs(counts[k].lines - n) <= Math.max(2, 0.2 * n), `${n} stripes asked, ${counts[k].lines} counted`);
      }
      const ratio = counts[1].lines / counts[0].lines;
      assert.ok(Math.abs(ratio - 2) <= 0.3, `twice the stripes asked gives twice the lines: ${counts[0].lines} → ${counts[1].lines}`);
      await context.close();
    });

    test('reflection lines break at a 0.5° kink', async () => {
      // A 3 × 2 m sheet folded by 0.5° along x = 1.5, as two plane panels meeting there.
      const t = Math.tan((0.25 * Math.PI) / 180);
      const sheet = (n, m, tri) => {
        const v = [], f = [];
        for (let j = 0; j <= m; j++) for (let i = 0; i <= n; i++) {
          const x = (3 * i) / n;
          v.push(`v ${x.toFixed(9)} ${((2 * j) / m).toFixed(9)} ${(t * Math.abs(x - 1.5)).toFixed(9)}`);
        }
        const id = (i, j) => j * (n + 1) + i + 1;
        for (let j = 0; j < m; j++) for (let i = 0; i < n; i++) {
          if (tri) f.push(`f ${id(i, j)} ${id(i + 1, j)} ${id(i + 1, j + 1)}`, `f ${id(i, j)} ${id(i + 1, j + 1)} ${id(i, j + 1)}`);
          else f.push(`f ${id(i, j)} ${id(i + 1, j)} ${id(i + 1, j + 1)} ${id(i, j + 1)}`);
        }
        return `${v.join('\n')}\n${f.join('\n')}\n`;
      };
      const { page, context } = await openWith(browser, backend, { surface: sheet(24, 16, true), layout: sheet(2, 1, false) });
      const kink = await page.evaluate(() => window.paneling.report().summary?.max_kink_deg ?? null);
      await setControl(page, 'color-mode', 'zebra');
      await setControl(page, 'show-seams', false);
      await setControl(page, 'stripes', 20);
      const r = await page.evaluate(async () => {
        const view = window.paneling._view();
        const cam = view.camera();
        // Looking along the fold (from -y, 60° down): it is the canvas's middle column.
        view.setCamera([0, 0, 0, cam[3], -Math.PI / 2, 1.05]);
        view.fit();
        view.setCamera([0, 0, 0, view.camera()[3], -Math.PI / 2, 1.05]);
        const { width, height, rgba } = await view.image({ scale: 1 });
        const centres = (x) => {
          const out = [];
          let start = -1;
          for (let y = 0; y < height; y++) {
            const i = 4 * (y * width + x);
            const dark = rgba[i] + rgba[i + 1] + rgba[i + 2] < 3 * 90;
            if (dark && start < 0) start = y;
            if (!dark && start >= 0) { out.push((start + y - 1) / 2); start = -1; }
          }
          return out;
        };
        const cv = document.createElement('canvas');
        cv.width = width; cv.height = height;
        cv.getContext('2d').putImageData(new ImageData(new Uint8ClampedArray(rgba), width, height), 0, 0);
        const url = cv.toDataURL('image/png');
        const mid = width >> 1;
        // Each line's position in column x2, extrapolated from columns x0 and x1 (lines are
        // straight on a plane): the median miss is ~0 where the surface is smooth and the
        // jump where the reflection turns.
        const miss = (x0, x1, x2) => {
          const [p, q, r] = [centres(x0), centres(x1), centres(x2)];
          const near = (list, y) => list.reduce((best, z) => (Math.abs(z - y) < Math.abs(best - y) ? z : best), Infinity);
          const d = q.map((y) => {
            const slope = (y - near(p, y)) / (x1 - x0);
            const want = y + slope * (x2 - x1);
            return Math.abs(near(r, want) - want);
          }).filter(Number.isFinite).sort((u, v) => u - v);
          return { lines: q.length, miss: d.length ? d[d.length >> 1] : Infinity };
        };
        const beside = miss(mid - 30, mid - 20, mid - 10), across = miss(mid - 20, mid - 8, mid + 8);
        return { beside, across, url };
      });
      fs.writeFileSync(`${ARTIFACTS}/${backend}-render-kink.png`, Buffer.from(r.url.split(',')[1], 'base64'));
      delete r.url;
      console.log(`# ${backend} 0.5° fold (max kink ${kink}): ${JSON.stringify(r)}`);
      assert.ok(r.across.lines >= 5, `lines cross the fold: ${r.across.lines}`);
      assert.ok(r.beside.miss < 2, `straight beside the fold: ${r.beside.miss.toFixed(1)} px off`);
      assert.ok(r.across.miss > 3, `broken at the fold: ${r.across.miss.toFixed(1)} px off (lines 1.5 px wide)`);
      await context.close();
    });

    test('the facade fills 80% of the canvas; 4× PNG export is the same picture at 16× the pixels; every colour mode and material', async () => {
      const { page, context } = await openPage(browser, srv, backend, 'fresh');
      await waitState(page, 'done');
      // Framing: the model's extent in a transparent image (no background), after the load.
      const frame = await page.evaluate(async () => {
        const { width, height, rgba } = await window.paneling._view().image({ transparent: true });
        let x0 = width, x1 = -1, y0 = height, y1 = -1;
        for (let y = 0; y < height; y++) for (let x = 0; x < width; x++) {
          if (rgba[4 * (y * width + x) + 3] > 0) { x0 = Math.min(x0, x); x1 = Math.max(x1, x); y0 = Math.min(y0, y); y1 = Math.max(y1, y); }
        }
        return { fx: (x1 - x0 + 1) / width, fy: (y1 - y0 + 1) / height };
      });
      console.log(`# ${backend} facade framing: ${(100 * frame.fx).toFixed(1)}% of the width, ${(100 * frame.fy).toFixed(1)}% of the height`);
      const fill = Math.max(frame.fx, frame.fy);
      assert.ok(fill > 0.74 && fill < 0.86, `the larger extent fills ${(100 * fill).toFixed(1)}%`);

      // The material follows the cost preset (glass by default).
      assert.equal(await page.evaluate(() => window.paneling._view().materialShown), 'glass');
      // PNG export at 1× and 4× through the API; both decoded in the page. Seams are off for
      // the comparison: they are 1 px wide at every scale, so a quarter as wide at 4×.
      await setControl(page, 'show-seams', false);
      const png = async (scale) => {
        const [dl] = await Promise.all([page.waitForEvent('download'), page.evaluate((s) => window.paneling.export('png', { scale: s }), scale)]);
        const file = `${ARTIFACTS}/${backend}-facade-${scale}x.png`;
        await dl.saveAs(file);
        return { name: dl.suggestedFilename(), b64: fs.readFileSync(file).toString('base64') };
      };
      const one = await png(1), four = await png(4);
      assert.match(four.name, /@4x\.png$/);
      const cmp = await page.evaluate(async ([a, b]) => {
        const decode = async (b64) => {
          // Decoded here, not fetched: the page's CSP allows no fetch of a data: URL.
          const bytes = Uint8Array.from(atob(b64), (ch) => ch.charCodeAt(0));
          const img = await createImageBitmap(new Blob([bytes], { type: 'image/png' }));
          const c = new OffscreenCanvas(img.width, img.height);
          const g = c.getContext('2d');
          g.drawImage(img, 0, 0);
          return { w: img.width, h: img.height, d: g.getImageData(0, 0, img.width, img.height).data };
        };
        const p1 = await decode(a), p4 = await decode(b);
        let sum = 0, big = 0, n = 0;
        for (let y = 0; y < p1.h; y++) for (let x = 0; x < p1.w; x++) for (let k = 0; k < 3; k++) {
          let s = 0;
          for (let j = 0; j < 4; j++) for (let i = 0; i < 4; i++) s += p4.d[4 * ((4 * y + j) * p4.w + 4 * x + i) + k];
          const diff = Math.abs(s / 16 - p1.d[4 * (y * p1.w + x) + k]);
          sum += diff; n++;
          if (diff > 40) big++;
        }
        return { w1: p1.w, h1: p1.h, w4: p4.w, h4: p4.h, mean: sum / n, big: big / n };
      }, [one.b64, four.b64]);
      console.log(`# ${backend} 4× PNG: ${cmp.w1}×${cmp.h1} → ${cmp.w4}×${cmp.h4}; downsampled vs 1×: mean |diff| ${cmp.mean.toFixed(2)}, ${(100 * cmp.big).toFixed(2)}% over 40`);
      assert.equal(cmp.w4 * cmp.h4, 16 * cmp.w1 * cmp.h1);
      assert.equal(cmp.w4, 4 * cmp.w1);
      assert.ok(cmp.mean < 4 && cmp.big < 0.01, 'the same picture');

      await setControl(page, 'show-seams', true);
      // Screenshots of every colour mode, and of the materials in the mold-type mode.
      const shots = {};
      const shoot = (name) => page.evaluate(async () => {
        const { width, height, rgba } = await window.paneling._view().image();
        const c = document.createElement('canvas');
        c.width = width; c.height = height;
        c.getContext('2d').putImageData(new ImageData(new Uint8ClampedArray(rgba), width, height), 0, 0);
        const sig = [];
        for (let i = 0; i < rgba.length; i += 4 * 97) sig.push(rgba[i], rgba[i + 1], rgba[i + 2]);
        return { url: c.toDataURL('image/png'), sig };
      }).then(({ url, sig }) => {
        fs.writeFileSync(`${ARTIFACTS}/${backend}-render-${name}.png`, Buffer.from(url.split(',')[1], 'base64'));
        shots[name] = sig;
      });
      for (const m of ['type', 'mold', 'divergence', 'kink', 'deviation', 'importance', 'zebra']) {
        await setControl(page, 'color-mode', m);
        await shoot(`mode-${m}`);
      }
      await setControl(page, 'color-mode', 'type');
      for (const m of ['matte', 'metal', 'glass']) {
        await setControl(page, 'material', m);
        await shoot(`material-${m}`);
      }
      await setControl(page, 'show-ground', true);
      await shoot('ground');
      const differ = (a, b) => a.reduce((s, x, i) => s + Math.abs(x - b[i]), 0) / a.length;
      assert.ok(differ(shots['material-matte'], shots['material-glass']) > 2, 'glass differs from matte');
      assert.ok(differ(shots['material-matte'], shots['material-metal']) > 2, 'metal differs from matte');
      assert.ok(differ(shots['material-glass'], shots['material-metal']) > 2, 'metal differs from glass');
      assert.ok(differ(shots['material-matte'], shots.ground) > 1, 'the ground shows');
      await context.close();
    });
  });
}
