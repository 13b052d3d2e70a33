// The course (issue 17): a numeric prediction answered right and wrong, a design task failed
// and then passed on the student's own run, a seeded variant whose numbers differ, and the
// course page's scores (kept in localStorage, so within one browser context).
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { launch, openPage, waitIdle, setSlider, cliRun, shot, T_RUN } from './helpers.mjs';

let browser;
before(async () => {
  browser = await launch();
});
after(async () => {
  await browser?.close();
});

/** Opens a lesson step in `context`'s page and waits for its run. */
async function step(page, q, name, n) {
  await page.goto(page.url().replace(/\?.*$/, '') + q, { waitUntil: 'load' });
  await page.waitForFunction(() => document.body.dataset.ready === '1', null, { timeout: T_RUN });
  await page.waitForFunction(
    ([l, s]) => window.__impedanceLab.lesson?.name === l && window.__impedanceLab.lesson?.step === s,
    [name, n],
    { timeout: T_RUN },
  );
  await waitIdle(page);
  return page.evaluate(() => window.__impedanceLab.lesson);
}

/** The steady force of the CLI's run of paper-3 with these sets. */
async function cliForce(sets) {
  const m = JSON.parse((await cliRun('paper-3', sets, ['metrics'])).metrics.toString('utf8'));
  return m.force_steady_n;
}

test('a numeric prediction, a design task, a seeded variant and the course page\'s scores', { timeout: 12 * T_RUN }, async () => {
  const { page, context, log } = await openPage(browser, '', { viewport: { width: 1280, height: 800 } });
  try {
    // A numeric prediction, wrong: the paper's desired 5 N.
    let info = await step(page, '?lesson=contact-force&step=8', 'contact-force', 8);
    assert.equal(info.kind, 'numeric');
    assert.ok((await page.locator('.card.veiled').count()) > 0, 'the force plot is veiled until the number is typed');
    await page.fill('#lesson-number', '5');
    await page.click('#lesson-predict');
    await page.waitForSelector('#lesson-explain', { timeout: T_RUN });
    const force = await cliForce([]);
    let explain = await page.textContent('#lesson-explain');
    assert.match(explain, /^Not quite\. The run gives /, explain);
    assert.ok(explain.includes(`settles at ${force.toFixed(3)} N`), `the CLI's ${force} N in: ${explain}`);
    assert.equal(await page.locator('.card.veiled').count(), 0, 'unveiled once typed');
    assert.equal((await page.evaluate(() => window.__impedanceLab.lesson)).typed, 5);
    assert.equal(await page.textContent('#lesson-scored'), 'scored: not right');
    await shot(page, 'course-numeric-wrong');

    // A seeded variant: its own wall, drawn by the seed, and the right number is the CLI's for it.
    const walls = {};
    for (const seed of [1, 2, 3, 4]) {
      await step(page, `?lesson=contact-force&step=8&seed=${seed}`, 'contact-force', 8);
      walls[seed] = Number(await page.evaluate(() => window.__impedanceLab.shownParam('wall.stiffness')));
      assert.match(page.url(), new RegExp(`seed=${seed}`), 'the URL keeps the seed');
      assert.match(await page.textContent('#lesson-variant'), new RegExp(`seed ${seed}\\): wall\\.stiffness = `));
    }
    assert.ok(new Set(Object.values(walls)).size > 1, `the seeds draw different walls: ${JSON.stringify(walls)}`);
    assert.ok(Object.values(walls).every((k) => k >= 100 && k <= 2000), `within the declared range: ${JSON.stringify(walls)}`);
    assert.ok(Object.values(walls).some((k) => k !== 1000), 'a variant differs from the lesson as written');
    // Right, on the variant of seed 4 (counted once: the lesson's step 8 was scored above).
    const k4 = walls[4];
    const f4 = await cliForce([['wall.stiffness', k4]]);
    await page.fill('#lesson-number', f4.toFixed(3));
    await page.click('#lesson-predict');
    await page.waitForSelector('#lesson-explain', { timeout: T_RUN });
    explain = await page.textContent('#lesson-explain');
    assert.match(explain, /^Right\. /, explain);
    assert.ok(explain.includes(`settles at ${f4.toFixed(3)} N`), `the variant's force ${f4} (k_w = ${k4}): ${explain}`);
    assert.equal(await page.textContent('#lesson-scored'), 'scored: not right', 'the first answer is the score');
    await shot(page, 'course-numeric-variant');

    // A design task: the setup (ζ = 3) misses the settling time, and says by how much.
    info = await step(page, '?lesson=damping-ratio&step=4', 'damping-ratio', 4);
    assert.equal(info.kind, 'task');
    const goals = await page.locator('#lesson-goals .goal').allTextContents();
    assert.match(goals[0], /Settling time.*: at most 0\.3/, goals[0]);
    await page.click('#lesson-check-task');
    await page.waitForSelector('#lesson-task-verdict[data-met="false"]', { timeout: T_RUN });
    const missed = await page.locator('#lesson-goals .goal[data-met="false"]').allTextContents();
    assert.ok(missed.length >= 1 && missed.some((t) => /Settling time/.test(t) && /(too high|no value).*missed/.test(t)), `the goal missed, and by how much: ${missed}`);
    assert.equal(await page.locator('#lesson-explain').count(), 0, 'no solution before the goals are met');
    assert.equal(await page.textContent('#lesson-scored'), 'scored: not right');
    await shot(page, 'course-task-missed');
    // Tuned: Kd = 900, Bd = 60 (ζ = 1, ω = 30 rad/s) meets every goal.
    await setSlider(page, 'impedance.stiffness', 900);
    await setSlider(page, 'impedance.damping', 60);
    await waitIdle(page);
    assert.deepEqual(JSON.parse(await page.evaluate(() => window.__impedanceLab.shownParam('impedance.stiffness'))), [900, 900]);
    await page.click('#lesson-check-task');
    await page.waitForSelector('#lesson-task-verdict[data-met="true"]', { timeout: T_RUN });
    assert.equal(await page.locator('#lesson-goals .goal[data-met="true"]').count(), goals.length, 'every goal met');
    await page.waitForSelector('#lesson-explain', { timeout: T_RUN });
    assert.doesNotMatch(await page.textContent('#lesson-explain'), /[{}]|could not be computed|NaN/);
    assert.equal(await page.textContent('#lesson-scored'), 'scored: right', 'a task met at a later try counts');
    await shot(page, 'course-task-met');

    // A variant of the task: its targets are drawn.
    const targets = new Set();
    for (const seed of [1, 2, 3, 4, 5]) {
      await step(page, `?lesson=damping-ratio&step=4&seed=${seed}`, 'damping-ratio', 4);
      targets.add((await page.locator('#lesson-goals .goal').allTextContents()).join(' | '));
      assert.match(await page.textContent('#lesson-variant'), /targets of your own/);
    }
    assert.ok(targets.size > 1, `the seeds draw different targets: ${[...targets]}`);

    // The course page: states and scores, kept in this browser across a reload.
    await page.reload({ waitUntil: 'load' });
    await page.waitForFunction(() => document.body.dataset.ready === '1', null, { timeout: T_RUN });
    await page.getByRole('button', { name: 'Lessons' }).click();
    const row = (n) => page.locator(`#lesson-list .course-lesson[data-lesson="${n}"]`);
    assert.equal(await row('contact-force').getAttribute('data-state'), 'in progress');
    assert.match(await row('contact-force').locator('.course-score').textContent(), /^0 of 8 right$/);
    assert.match(await row('damping-ratio').locator('.course-score').textContent(), /^1 of 4 right$/);
    assert.equal(await row('free-space').getAttribute('data-state'), 'not started');
    assert.match(await page.textContent('#lesson-list'), /1 of \d+ steps right; 0 of \d+ lessons done/);
    await shot(page, 'course-page');
    page.once('dialog', () => {});
    await page.click('#scores-reset');
    assert.equal(await row('damping-ratio').getAttribute('data-state'), 'not started', 'reset');
    assert.deepEqual(log.pageErrors, [], 'no page error');
  } finally {
    await context.close();
  }
});

test("the damping-ratio lesson's ζ readout, free and in contact, follows the sliders", { timeout: 4 * T_RUN }, async () => {
  const { page, context, log } = await openPage(browser, '', { viewport: { width: 1024, height: 768 } });
  try {
    // Step 3: Sim 3's wall (k_w = 1000 N/m), Md = 1 kg, Kd = 100 N/m and the lesson's Bd = 20 N s/m.
    await step(page, '?lesson=damping-ratio&step=3&present=1', 'damping-ratio', 3);
    const zeta = async () => ({
      x: await page.textContent('#zeta-free-x'),
      y: await page.textContent('#zeta-free-y'),
      contact: await page.textContent('#zeta-contact'),
    });
    assert.ok(await page.locator('#zeta').isVisible(), 'the readout is beside the step\'s sliders');
    // The step asks for ζ in contact and veils the impedance panel until the pick: the readout,
    // the same numbers, is veiled too.
    assert.deepEqual(await zeta(), { x: '?', y: '?', contact: '?' }, 'no answer before the pick');
    await page.click('#lesson-card .choice[data-choice-index="2"]');
    // 20 / (2 √(1 · 100)) = 1.00; 20 / (2 √(1 · 1100)) = 0.30.
    assert.deepEqual(await zeta(), { x: '1.00', y: '1.00', contact: '0.30' });
    assert.match(await page.textContent('#zeta'), /K = Kd \+ k_w = 1100 N\/m/);
    await shot(page, 'damping-ratio-step3-1024x768-present');
    // The paper's Bd = 60: 3.00 free, 60 / (2 √1100) = 0.90 in contact (docs/model.md §4).
    await setSlider(page, 'impedance.damping', 60);
    await waitIdle(page);
    assert.deepEqual(await zeta(), { x: '3.00', y: '3.00', contact: '0.90' });
    // A softer wall, 300 N/m: 60 / (2 √400) = 1.50.
    await setSlider(page, 'wall.stiffness', 300);
    await waitIdle(page);
    assert.equal((await zeta()).contact, '1.50');
    // Step 1: the push in free space, X1 with the desired second-order response over it.
    await step(page, '?lesson=damping-ratio&step=1&present=1', 'damping-ratio', 1);
    assert.match(await page.textContent('#zeta'), /no wall/);
    await shot(page, 'damping-ratio-step1-1024x768-present');
    assert.deepEqual(log.pageErrors, []);
  } finally {
    await context.close();
  }
});

/** The drawing areas of the arm's plots on screen under 150 px (their canvases' data-plot-area). */
async function squeezedArmPlots(page, where) {
  await page.waitForFunction(() => [...document.querySelectorAll('canvas[data-arm-plot]')]
    .filter((c) => c.checkVisibility() && c.clientHeight > 0)
    .every((c) => c.dataset.plotArea && c.dataset.plotArea !== 'none'), null, { timeout: T_RUN }).catch(() => {});
  const areas = await page.evaluate(() => [...document.querySelectorAll('canvas[data-arm-plot]')]
    .filter((c) => c.checkVisibility() && c.clientHeight > 0)
    .map((c) => ({ plot: c.dataset.armPlot, css: c.clientHeight, area: c.dataset.plotArea || null })));
  return areas
    .filter((a) => { const h = Number((a.area || '').split(' ')[1]); return !(h >= 150 && h <= a.css); })
    .map((a) => `${where}: arm plot ${a.plot}: drawing area ${a.area ?? 'not drawn'} px in a canvas ${a.css} px high`);
}

test('the Panda lesson switches the page to the arm, reveals on the arm and switches back', { timeout: 16 * T_RUN }, async () => {
  for (const [w, h, present] of [[1024, 768, true], [1600, 1000, false]]) {
    const { page, context, log } = await openPage(browser, '', { viewport: { width: w, height: h } });
    try {
      const squeezed = [];
      const names = await page.evaluate(() => window.__impedanceLab.lessons);
      assert.ok(names.includes('panda'), `the Panda lesson is listed: ${names}`);
      for (let n = 1; ; n++) {
        const info = await step(page, `?lesson=panda&step=${n}${present ? '&present=1' : ''}`, 'panda', n);
        await page.waitForFunction(() => window.__impedanceLab.idle() && window.__impedanceLab.shownParam('robot.model') === 'panda', null, { timeout: T_RUN });
        await shot(page, `lesson-panda-${n}-open-${present ? 'present-' : ''}${w}x${h}`);
        assert.equal(await page.locator('#app.urdf-arm').count(), 1, `step ${n}: the page shows the URDF arm`);
        // What to look at: one of the arm's cards, highlighted and on screen; the card beside it.
        const looks = await page.evaluate(() => [...document.querySelectorAll('.card.highlight')].filter((el) => el.checkVisibility()).map((el) => el.dataset.card));
        // The 3-D view: always on the arm's page, in presenter mode when the step looks at it.
        if (!present || looks.includes('arm-view')) assert.ok(await page.locator('canvas[data-arm-view]').isVisible(), `step ${n}: the 3-D view`);
        assert.ok(looks.length > 0 && looks.every((c) => c.startsWith('arm-')), `step ${n}: the arm's cards highlighted: ${looks}`);
        assert.equal(await page.locator('.card.veiled').count() > 0, info.veils, `step ${n}: veiled until the pick: ${info.veils}`);
        for (const sel of ['#lesson-question', '#lesson-card .choice']) {
          const b = await page.locator(sel).first().boundingBox();
          assert.ok(b && b.y >= 0 && b.y + b.height <= h + 0.5, `step ${n}: ${sel} on screen at ${w}x${h}: ${JSON.stringify(b)}`);
        }
        await page.click(`#lesson-card .choice[data-choice-index="${info.answer}"]`);
        await page.waitForSelector('#lesson-explain', { timeout: T_RUN });
        const explain = await page.textContent('#lesson-explain');
        assert.ok(explain.startsWith('Right.'), `step ${n}: ${explain}`);
        assert.doesNotMatch(explain, /[{}]|could not be computed|NaN/, `step ${n}: a filled-in explanation: ${explain}`);
        // The reveal is in the arm's run on screen.
        const reveal = Object.entries(info.reveal);
        if (reveal.length > 0) {
          await page.waitForFunction((pairs) => window.__impedanceLab.idle() && pairs.every(([p, v]) => {
            const j = (t) => { try { return JSON.parse(t); } catch { return t; } };
            return JSON.stringify(j(window.__impedanceLab.shownParam(p))) === JSON.stringify(j(v));
          }), reveal, { timeout: T_RUN });
        }
        assert.equal(await page.locator('.card.veiled').count(), 0, `step ${n}: nothing veiled after the pick`);
        await shot(page, `lesson-panda-${n}-${present ? 'present-' : ''}${w}x${h}`);
        squeezed.push(...(await squeezedArmPlots(page, `panda ${n} at ${w}x${h}`)));
        if (!(await page.locator('#lesson-next').count())) break;
      }
      assert.deepEqual(squeezed, [], 'every arm plot keeps a drawing area of 150 px or more');
      assert.deepEqual(log.pageErrors, [], 'no page error');
      if (present) continue;
      // A planar lesson opened from the list puts the planar arm back.
      await page.getByRole('button', { name: 'Lessons' }).click();
      await page.click('.lesson-open[data-lesson="feel-impedance"]');
      await page.waitForFunction(() => window.__impedanceLab.lesson?.name === 'feel-impedance' && window.__impedanceLab.shownParam('robot.model') === 'planar', null, { timeout: T_RUN });
      assert.equal(await page.locator('#app.urdf-arm').count(), 0, 'the planar arm is back');
      assert.deepEqual(log.pageErrors, [], 'no page error');
    } finally {
      await context.close();
    }
  }
});
