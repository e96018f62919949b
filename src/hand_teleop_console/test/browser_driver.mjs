// Browser side of the console test: a thin line-protocol driver around playwright-core.
//
// Launches Debian's Chromium headless with a fresh profile and executes one JSON command per stdin
// line, answering one JSON line per command on stdout:
//   -> {"id": 3, "op": "click", "selector": "#btn-stop"}
//   <- {"id": 3, "ok": true, "value": null, "ms": 41}     or {"id": 3, "ok": false, "error": "..."}
// The test logic and the ROS-side ground truth live in console_browser_test.py, which runs this
// script as a subprocess; keeping the steps there lets each browser action be followed by a rospy
// check. Ops: open, viewport, eval, wait, click, check, select, set_range, mouse, key, screenshot,
// errors, close.
// Everything the page logs as an error (console.error, uncaught exceptions, failed requests) is
// collected and returned by "errors".
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import readline from 'node:readline';
import { chromium } from 'playwright-core';

const CHROMIUM = process.env.CHROMIUM_PATH || '/usr/bin/chromium';
const ARGS = ['--headless', '--no-sandbox', '--disable-gpu', '--disable-background-networking',
  '--disable-component-update', '--disable-sync', '--no-first-run', '--disable-quic',
  '--autoplay-policy=no-user-gesture-required'];

let context = null;
let page = null;
let userDataDir = null;
const errors = [];

function send(obj) {
  process.stdout.write(JSON.stringify(obj) + '\n');
}

// Box of an element in viewport coordinates (the mouse works there), scrolled into view first.
async function box(selector) {
  await page.locator(selector).scrollIntoViewIfNeeded({ timeout: 5000 });
  const b = await page.locator(selector).boundingBox();
  if (!b) throw new Error(`no bounding box for ${selector} (hidden or absent)`);
  return b;
}

const ops = {
  async open({ url, width = 1600, height = 900, timeout = 30000 }) {
    userDataDir = fs.mkdtempSync(path.join(os.tmpdir(), 'console-test-chromium-'));
    context = await chromium.launchPersistentContext(userDataDir, {
      executablePath: CHROMIUM, headless: true, args: ARGS, viewport: { width, height },
    });
    page = context.pages()[0] || await context.newPage();
    page.on('console', (m) => {
      if (m.type() === 'error') errors.push(`console.error: ${m.text()} @ ${JSON.stringify(m.location())}`);
    });
    page.on('pageerror', (e) => errors.push(`pageerror: ${e.message}`));
    page.on('requestfailed', (r) => errors.push(`requestfailed: ${r.url()} ${r.failure()?.errorText}`));
    page.on('response', (r) => { if (r.status() >= 400) errors.push(`http ${r.status()}: ${r.url()}`); });
    const resp = await page.goto(url, { waitUntil: 'load', timeout });
    return { status: resp ? resp.status() : null, title: await page.title() };
  },
  // Value of a JS expression in the page (must be JSON-serialisable).
  async eval({ expr }) {
    return page.evaluate(expr);
  },
  // Polls a JS expression until truthy; returns its value. Fails after timeout ms.
  // On timeout the error also gives the expression's value then and how long evaluating it took
  // (a page whose main thread is blocked answers late).
  async wait({ expr, timeout_ms = 10000, polling = 100 }) {
    try {
      const h = await page.waitForFunction(expr, null, { timeout: timeout_ms, polling });
      return h.jsonValue();
    } catch (e) {
      const t0 = Date.now();
      let now;
      try { now = JSON.stringify(await page.evaluate(expr)); } catch (e2) { now = `(not evaluable: ${e2.message})`; }
      throw new Error(`${e.message} (value afterwards: ${now}, evaluated in ${Date.now() - t0} ms)`, { cause: e });
    }
  },
  async viewport({ width, height }) {
    await page.setViewportSize({ width, height });
    return page.viewportSize();
  },
  // count > 1: that many clicks in quick succession, as a fast user (or a double-click) makes them.
  async click({ selector, timeout = 5000, count = 1 }) {
    await page.locator(selector).click({ timeout, clickCount: count });
    return null;
  },
  async check({ selector, checked = true, timeout = 5000 }) {
    await page.locator(selector).setChecked(checked, { timeout });
    return page.locator(selector).isChecked();
  },
  async select({ selector, value, timeout = 5000 }) {
    return page.locator(selector).selectOption(value, { timeout });
  },
  // Sets an <input type=range> the way a user drag ends: value, then input and change events.
  async set_range({ selector, value }) {
    return page.locator(selector).evaluate((el, v) => {
      el.value = String(v);
      el.dispatchEvent(new Event('input', { bubbles: true }));
      el.dispatchEvent(new Event('change', { bubbles: true }));
      return el.value;
    }, value);
  },
  // Mouse on an element, at fractions (fx, fy) of its box: action "down" | "move" | "up".
  // "move" takes steps (intermediate mousemove events) so a drag is seen as continuous.
  async mouse({ selector, action, fx = 0.5, fy = 0.5, steps = 1 }) {
    const b = await box(selector);
    const x = b.x + fx * b.width;
    const y = b.y + fy * b.height;
    if (action === 'down') {
      await page.mouse.move(x, y);
      await page.mouse.down();
    } else if (action === 'move') {
      await page.mouse.move(x, y, { steps });
    } else if (action === 'up') {
      await page.mouse.move(x, y);
      await page.mouse.up();
    } else {
      throw new Error(`unknown mouse action ${action}`);
    }
    return { x, y };
  },
  async key({ key, action = 'press' }) {
    await page.keyboard[action](key);
    return null;
  },
  // The page, or with selector only that element.
  async screenshot({ file, fullPage = true, selector = null }) {
    fs.mkdirSync(path.dirname(file), { recursive: true });
    if (selector) await page.locator(selector).screenshot({ path: file, timeout: 10000 });
    else await page.screenshot({ path: file, fullPage });
    return file;
  },
  async errors() {
    return errors.slice();
  },
  async close() {
    if (context) await context.close();
    context = null;
    if (userDataDir) fs.rmSync(userDataDir, { recursive: true, force: true });
    return null;
  },
};

const rl = readline.createInterface({ input: process.stdin });
// Commands run one at a time, in order.
let chain = Promise.resolve();
rl.on('line', (line) => {
  chain = chain.then(async () => {
    let cmd;
    try {
      cmd = JSON.parse(line);
    } catch {
      send({ id: null, ok: false, error: `bad command line: ${line}` });
      return;
    }
    const t0 = Date.now();
    try {
      if (!ops[cmd.op]) throw new Error(`unknown op ${cmd.op}`);
      if (cmd.op !== 'open' && cmd.op !== 'close' && !page) throw new Error('no page: send "open" first');
      const value = await ops[cmd.op](cmd);
      send({ id: cmd.id, ok: true, value: value === undefined ? null : value, ms: Date.now() - t0 });
    } catch (e) {
      send({ id: cmd.id, ok: false, error: String(e && e.message ? e.message : e), ms: Date.now() - t0 });
    }
    if (cmd.op === 'close') process.exit(0);
  });
});
rl.on('close', () => {
  chain.then(() => ops.close()).finally(() => process.exit(0));
});
