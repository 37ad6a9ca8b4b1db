// Links to a view and the published site's layout, without a browser: www/state.js round trips
// and rejects malformed parameters by name; www/site.js marks index.html, escapes the title,
// reads a site's files with plain messages and orders the quality slider.
import test from 'node:test';
import assert from 'node:assert/strict';
import { encodeState, decodeState, isLink, DEFAULT_TYPES } from '../../www/state.js';
import { publishedIndex, isPublished, parseSiteJson, checkFrontier, sliderOrder, pickPoint } from '../../www/site.js';

const q = (s) => new URLSearchParams(s);

test('a plain solve round trips through the URL', () => {
  const s = { example: 'grid12', options: { kink_deg: 0.1 + 0.2, divergence_mm: 3, deviation_mm: 50, costs: 'metal', types: ['plane', 'cone'], sharp_auto_deg: 20 },
    mode: 'kink', camera: [0.1, -2.5, 3, 1.2345678, 5, 6], present: true };
  const text = encodeState(s);
  const back = decodeState(q(text));
  assert.equal(back.example, 'grid12');
  assert.equal(back.options.kink_deg, 0.1 + 0.2, 'a threshold reads back bit for bit');
  assert.deepEqual(back.options.types, ['plane', 'cone']);
  assert.equal(back.options.sharp_auto_deg, 20);
  assert.equal(back.mode, 'kink');
  assert.deepEqual(back.camera, [0.1, -2.5, 3, 1.23456780, 5, 6]);
  const f32 = Array.from(new Float32Array([0.1, -2.5, 3, 1.2345678, 5, 6]));
  const cam = decodeState(q(encodeState({ camera: f32 }))).camera;
  assert.deepEqual(Array.from(new Float32Array(cam)), f32, 'a float32 camera reads back exactly');
  assert.equal(back.present, true);
  assert.ok(isLink(q(text)));
  assert.ok(!isLink(q('example=facade&present')), 'an example name alone is not a link to a view');
});

test('a frontier point link carries the grid; defaults are left out', () => {
  const text = encodeState({ example: 'facade', options: { costs: { name: 'custom', mold_cost: { plane: 1 }, panel_cost: {} }, types: DEFAULT_TYPES },
    grid: { kink_deg: [0.5, 1, 2], divergence_mm: [3] }, point: { kink_deg: 1, divergence_mm: 3 }, mode: 'type', present: false });
  assert.ok(!/types=|mode=|present/.test(text), text);
  const back = decodeState(q(text));
  assert.deepEqual(back.grid, { kink_deg: [0.5, 1, 2], divergence_mm: [3] });
  assert.deepEqual(back.point, { kink_deg: 1, divergence_mm: 3 });
  assert.equal(back.options.costs.mold_cost.plane, 1);
});

test('malformed link parameters are named', () => {
  assert.throws(() => decodeState(q('k=abc')), /k \(kink °\)/);
  assert.throws(() => decodeState(q('cam=1,2,3')), /cam needs 6 numbers/);
  assert.throws(() => decodeState(q('mode=<b>')), /mode "<b>" is not one of/);
  assert.throws(() => decodeState(q('pk=1')), /needs both pk and pd/);
  assert.throws(() => decodeState(q('costs={')), /costs is not a cost table/);
});

test('the published index.html carries the marker and the title as text', () => {
  const html = '<!doctype html><html><head><title>Paneling</title></head><body></body></html>';
  const out = publishedIndex(html, '<script>alert(1)</script> & Co');
  assert.ok(out.includes('<meta name="paneling-site" content="published">'));
  assert.ok(out.includes('<title>&#60;script&#62;alert(1)&#60;/script&#62; &#38; Co · Paneling</title>'), out);
  assert.equal(publishedIndex(out, null).match(/paneling-site/g).length, 1, 'marked once');
  const doc = { querySelector: (sel) => (out.includes('content="published"') && sel.includes('paneling-site') ? {} : null) };
  assert.ok(isPublished(doc));
  assert.throws(() => publishedIndex('<html></html>'), /no <head>/);
});

test('site files: missing, empty, truncated and foreign files get plain messages', () => {
  assert.throws(() => parseSiteJson('frontier.json', null), /frontier\.json is missing from this site/);
  assert.throws(() => parseSiteJson('frontier.json', '  '), /frontier\.json is empty/);
  assert.throws(() => parseSiteJson('frontier.json', '{"format": "paneling-frontier", "points": [1,'), /frontier\.json is truncated/);
  assert.throws(() => checkFrontier({ format: 'paneling-project' }), /is not a frontier/);
  assert.throws(() => checkFrontier({ format: 'paneling-frontier', points: [{}] }), /holds no panelings/);
});

test('the quality slider runs from the finest point to the cheapest', () => {
  const pts = [
    { kink_deg: 4, divergence_mm: 3, total_cost: 10, valid: true },
    { kink_deg: 0.5, divergence_mm: 3, total_cost: 30, valid: true },
    { kink_deg: 1, divergence_mm: 3, total_cost: 30, valid: true },
    { kink_deg: 2, divergence_mm: 3, total_cost: 20, valid: false },
  ];
  assert.deepEqual(sliderOrder(pts).map((p) => p.kink_deg), [0.5, 1, 4]);
  assert.equal(pickPoint(pts, { kink_deg: 4, divergence_mm: 3 }).kink_deg, 4);
  assert.equal(pickPoint(pts, { kink_deg: 9, divergence_mm: 3 }).kink_deg, 1, 'off the grid: the middle');
});
