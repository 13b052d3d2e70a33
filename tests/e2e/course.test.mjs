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
