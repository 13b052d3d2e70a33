// Hostile URL queries: each shows a message in #messages, runs no script, opens no dialog, and the
// page still draws.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { launch, openPage, waitReady, text, shot, T_RUN } from './helpers.mjs';

const HOSTILE = [
  ['markup', '?controller.gamma=<img src=x onerror=window.__pwned=1>'],
  ['markup-encoded', '?controller.gamma=%3Cimg%20src%3Dx%20onerror%3Dwindow.__pwned%3D1%3E'],
  ['nan', '?controller.gamma=NaN'],
  ['huge', '?controller.gamma=1e999'],
  ['unknown-name', '?nonsense.field=1'],
  ['script-scenario', '?scenario=<script>alert(1)</script>'],
  ['markup-name', '?<svg onload=alert(1)>=1'],
];

let browser;
before(async () => {
  browser = await launch();
});
after(async () => {
  await browser?.close();
});

for (const [name, q] of HOSTILE) {
  test(`hostile query ${name}: ${q}`, { timeout: 2 * T_RUN }, async () => {
    const { page, context, log } = await openPage(browser, q, { wait: false });
    try {
      await waitReady(page);
      await page.waitForLoadState('networkidle');
      // The message is written with the page's first render: waiting for it must not time out.
      await page.waitForFunction(() => document.querySelectorAll('#messages > *').length > 0, null, {
        timeout: 10_000,
      });
      const n = await page.locator('#messages > *').count();
      const msg = await text(page, '#messages');
      assert.ok(n > 0, `a message in #messages (has ${n}: "${msg}")`);
      assert.equal(await page.evaluate(() => window.__pwned), undefined, 'no injected script ran');
      assert.deepEqual(log.dialogs, [], 'no dialog');
      const injected = await page.evaluate(
        () => document.querySelectorAll('#messages img, #messages script, #messages svg, img[src="x"]').length,
      );
      assert.equal(injected, 0, 'no injected element');
      assert.deepEqual(log.pageErrors, [], 'no page error (no panic)');
      assert.ok(Number(await page.evaluate(() => document.body.dataset.runs || 0)) >= 1, 'the page still draws');
      await shot(page, `hostile-${name}`);
    } finally {
      await context.close();
    }
  });
}
