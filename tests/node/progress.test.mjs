// The page's progress throttle (www/api.js `throttled`): the first report at once, then at most
// one per PROGRESS_MS with the latest value, and nothing after `cancel()`.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { throttled, PROGRESS_MS } from '../../www/api.js';

const sleep = (ms) => new Promise((r) => setTimeout(r, ms));

test('progress: the first at once, then the latest at most every PROGRESS_MS', async () => {
  const seen = [];
  const g = throttled((stage, f) => seen.push({ at: performance.now(), stage, f }));
  const t0 = performance.now();
  for (let i = 0; i <= 30; i++) {
    g('fit', i / 30);
    await sleep(PROGRESS_MS / 10);
  }
  await sleep(PROGRESS_MS * 1.5);
  assert.equal(seen[0].f, 0, 'the first report is shown at once');
  assert.ok(seen[0].at - t0 < PROGRESS_MS / 2);
  for (let i = 1; i < seen.length; i++) {
    assert.ok(seen[i].at - seen[i - 1].at >= PROGRESS_MS - 1, `reports ${i - 1} and ${i} ${(seen[i].at - seen[i - 1].at).toFixed(1)} ms apart`);
    assert.ok(seen[i].f > seen[i - 1].f, 'each shows a later value');
  }
  assert.ok(seen.length >= 3 && seen.length < 31, `${seen.length} of 31 reports shown`);
  assert.equal(seen.at(-1).f, 1, 'the last report is shown (trailing)');
});

test('progress: cancel() drops the pending report', async () => {
  const seen = [];
  const g = throttled((stage, f) => seen.push(f));
  g('refit', 0.1);
  g('refit', 0.2);
  g.cancel();
  await sleep(PROGRESS_MS * 2);
  assert.deepEqual(seen, [0.1]);
});
