// The layout at the sizes the page is used at: a wide screen (1600x1000, also README's
// screenshot), a laptop and a classroom projector (1280x720, 1024x768), a phone (390x844).
// Screenshots of each go to tests/e2e/out/layout-WxH.png.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { launch, openPage, waitIdle, shot, redrawAfter, setSlider, T_RUN } from './helpers.mjs';

const SIZES = [
  [1600, 1000],
  [1280, 720],
  [1024, 768],
  [390, 844],
];

let browser;
before(async () => {
  browser = await launch();
});
after(async () => {
  await browser?.close();
});

/** Elements sticking out of the viewport on the right, as "tag#id.class: right edge". */
function overflowing(page) {
  return page.evaluate(() => {
    const w = document.documentElement.clientWidth;
    const out = [];
    for (const el of document.querySelectorAll('body *')) {
      const r = el.getBoundingClientRect();
      if (r.width === 0 || r.height === 0) continue;
      if (r.right > w + 0.5 || r.left < -0.5) {
        out.push(`${el.tagName.toLowerCase()}${el.id ? '#' + el.id : ''}${el.className ? '.' + String(el.className).replace(/ /g, '.') : ''}: ${r.left.toFixed(0)}..${r.right.toFixed(0)}`);
      }
    }
    return { scrollWidth: document.documentElement.scrollWidth, width: w, out: out.slice(0, 10) };
  });
}

/** The box of an element, in viewport pixels. */
function box(page, sel) {
  return page.evaluate((s) => {
    const el = document.querySelector(s);
    if (!el) return null;
    const r = el.getBoundingClientRect();
    return { top: r.top, bottom: r.bottom, left: r.left, right: r.right };
  }, sel);
}

const inView = (b, vh, vw) => b && b.top >= 0 && b.bottom <= vh + 0.5 && b.left >= 0 && b.right <= vw + 0.5;

for (const [w, h] of SIZES) {
  test(`layout at ${w}x${h}`, { timeout: 3 * T_RUN }, async () => {
    const { page, context, log } = await openPage(browser, '?scenario=paper-3', { viewport: { width: w, height: h } });
    try {
      await waitIdle(page);
      await shot(page, `layout-${w}x${h}`);
      if (w === 1600) await shot(page, 'readme-screenshot');
      // Below 1000 px the page scrolls: the whole of it too.
      if (w < 1000) await shot(page, `layout-${w}x${h}-full`, { fullPage: true });

      // Nothing sticks out sideways, the header included.
      const o = await overflowing(page);
      assert.ok(o.scrollWidth <= o.width, `no horizontal scrolling: ${o.scrollWidth} > ${o.width}`);
      assert.deepEqual(o.out, [], 'elements outside the viewport');
      const header = await page.evaluate(() => {
        const el = document.querySelector('header.top');
        return { scroll: el.scrollWidth, client: el.clientWidth };
      });
      assert.ok(header.scroll <= header.client, `the header fits: ${header.scroll} > ${header.client}`);

      // M, B, K: one slider for both axes; the per-axis ones in a closed disclosure.
      for (const p of ['impedance.mass', 'impedance.damping', 'impedance.stiffness']) {
        const d = await page.evaluate((path) => {
          const details = document.querySelector(`details[data-axes="${path}"]`);
          const visible = (el) => !!el && el.checkVisibility();
          return {
            both: visible(document.querySelector(`input[type=range][data-param="${path}"]`)),
            open: details ? details.open : null,
            axes: [0, 1].map((i) => visible(document.querySelector(`input[type=range][data-param="${path}[${i}]"]`))),
          };
        }, p);
        assert.deepEqual(d, { both: true, open: false, axes: [false, false] }, `${p}: one slider, the axes folded`);
      }

      if (w >= 1000) {
        // The controls in a column beside the plots; X1 and the force on screen.
        const controls = await box(page, 'aside.controls');
        const plots = await box(page, 'main.plots');
        assert.ok(controls.right <= plots.left, `the controls (${controls.left}..${controls.right}) left of the plots (${plots.left})`);
        assert.ok(Math.abs(controls.top - plots.top) < 2, 'side by side');
        for (const name of ['x1', 'force']) {
          assert.ok(inView(await box(page, `canvas[data-plot="${name}"]`), h, w), `${name} on screen at ${w}x${h}`);
        }
        // Whichever slider is moved, it is on screen with X1 and the force: the controls scroll
        // on their own.
        const paths = await page.evaluate(() =>
          [...document.querySelectorAll('aside input[type=range][data-param]')]
            .filter((el) => el.checkVisibility())
            .map((el) => el.dataset.param),
        );
        assert.ok(paths.length > 20, `sliders in the controls column (${paths.length})`);
        for (const p of paths) {
          const sel = `input[type=range][data-param="${p}"]`;
          await page.locator(sel).scrollIntoViewIfNeeded();
          assert.ok(inView(await box(page, sel), h, w), `slider ${p} on screen`);
          for (const name of ['x1', 'force']) {
            assert.ok(inView(await box(page, `canvas[data-plot="${name}"]`), h, w), `${name} on screen with slider ${p}`);
          }
        }
      }

      // The disclosure opens on a click and shows both axes.
      await page.locator('details[data-axes="impedance.stiffness"] > summary').scrollIntoViewIfNeeded();
      await page.click('details[data-axes="impedance.stiffness"] > summary');
      const axes = await page.evaluate(() =>
        [0, 1].map((i) => document.querySelector(`input[type=range][data-param="impedance.stiffness[${i}]"]`).checkVisibility()),
      );
      assert.deepEqual(axes, [true, true], 'per-axis stiffness sliders one click away');
      if (w === 1024) {
        // A per-axis slider works from the disclosure.
        await redrawAfter(page, () => setSlider(page, 'impedance.stiffness[0]', 300));
        assert.equal(await page.inputValue('input[type=number][data-param-number="impedance.stiffness[0]"]'), '300');
        await shot(page, `layout-${w}x${h}-axes`);
      }
      assert.deepEqual(log.pageErrors, [], 'no page error');
    } finally {
      await context.close();
    }
  });
}
