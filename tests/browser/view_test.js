// SPDX-License-Identifier: Apache-2.0
// End-to-end test of `corral view` in headless Chromium (Debian's chromium, driven by
// playwright-core from npm; tests/CMakeLists.txt installs it into the build tree).
//
//   node view_test.js CORRAL DOMAIN SIXTEEN_YAML ARTIFACT_DIR
//
// 1. `corral view` on the domain; the page opened headless; a realtime `corral launch`
//    of the default scenario: the page must show sim time advancing, then the capture,
//    and what it drew must match the world's result (vehicle count, capture flag, last
//    tick and sim time). Screenshot: ARTIFACT_DIR/view-capture.png.
// 2. A 16-hunter run recorded (lockstep) and replayed at half speed: the page follows
//    the replay (16 hunters drawn) at >= 20 frames per second (requestAnimationFrame
//    counter of the page), screenshot ARTIFACT_DIR/view-16-hunters.png.
"use strict";
const { spawn } = require("child_process");
const fs = require("fs");
const path = require("path");
const { chromium } = require("playwright-core");

const [corral, domainArg, sixteen, artifacts] = process.argv.slice(2);
const domain = String(domainArg);
const children = [];

function fail(msg) {
  console.log("FAIL: " + msg);
  cleanup().then(() => process.exit(1));
}

function start(args, name) {
  const p = spawn(corral, args, { stdio: ["ignore", "pipe", "pipe"] });
  p.name = name;
  p.out = "";
  p.stdout.on("data", d => { p.out += d; });
  p.stderr.on("data", d => { p.out += d; });
  p.done = new Promise(resolve => p.on("exit", (code, sig) => resolve({ code, sig })));
  children.push(p);
  return p;
}

async function cleanup() {
  for (const p of children) {
    if (p.exitCode === null && p.signalCode === null) {
      p.kill("SIGINT");
      const t = setTimeout(() => p.kill("SIGKILL"), 10000);
      await p.done;
      clearTimeout(t);
    }
  }
}

async function within(ms, promise, what) {
  let timer;
  const t = new Promise((_, rej) => { timer = setTimeout(() => rej(new Error("timed out after " + ms / 1000 + " s: " + what)), ms); });
  try { return await Promise.race([promise, t]); } finally { clearTimeout(timer); }
}

async function waitFor(fn, ms, what) {
  const until = Date.now() + ms;
  for (;;) {
    const v = await fn();
    if (v) return v;
    if (Date.now() > until) throw new Error("timed out after " + ms / 1000 + " s waiting for " + what);
    await new Promise(r => setTimeout(r, 50));
  }
}

async function main() {
  fs.mkdirSync(artifacts, { recursive: true });
  const tmp = fs.mkdtempSync(path.join(require("os").tmpdir(), "corral-view-"));
  const view = start(["view", "--domain", domain, "--port", "0"], "view");
  const url = await waitFor(() => { const m = /http:\/\/[0-9.]+:\d+\//.exec(view.out); return m && m[0]; }, 30000, "corral view's URL");

  const browser = await chromium.launch({ executablePath: "/usr/bin/chromium", headless: true,
                                          args: ["--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage"] });
  try {
    const page = await browser.newPage({ viewport: { width: 1280, height: 800 } });
    await page.goto(url);
    await page.waitForFunction(() => window.corral && window.corral.connected, null, { timeout: 30000 });

    // --- 1. a live run to its capture -------------------------------------------------
    const out1 = path.join(tmp, "live");
    const launch = start(["launch", "--clock", "realtime", "--rate", "2", "--domain", domain, "--out", out1, "-q"], "launch");
    const times = [];
    const drawn = await waitFor(async () => {
      const d = await page.evaluate(() => Object.assign({}, window.corral.drawn));
      if (d.t !== null && (times.length === 0 || d.t !== times[times.length - 1])) times.push(d.t);
      return d.captured ? d : null;
    }, 180000, "the page to show the capture");
    const res = await within(60000, launch.done, "corral launch to exit");
    if (res.code !== 0) return fail("corral launch exited " + JSON.stringify(res) + ":\n" + launch.out.slice(-2000));
    await page.waitForTimeout(300);  // the result's frame
    const final = await page.evaluate(() => Object.assign({}, window.corral.drawn));
    await page.screenshot({ path: path.join(artifacts, "view-capture.png") });
    const result = JSON.parse(fs.readFileSync(path.join(out1, "result.json")));
    const run = JSON.parse(fs.readFileSync(path.join(out1, "run.json")));
    const nveh = run.scenario.hunters.length + 1;
    const increasing = times.every((t, i) => i === 0 || t > times[i - 1]);
    if (times.length < 10 || !increasing) return fail("sim time on the page did not advance steadily: " + times.slice(0, 20));
    if (final.vehicles !== nveh) return fail("the page drew " + final.vehicles + " vehicles, the world has " + nveh);
    if (final.captured !== result.captured || !result.captured) return fail("capture: page " + final.captured + ", world " + result.captured);
    if (final.tick !== result.ticks - 1) return fail("last tick: page " + final.tick + ", world " + (result.ticks - 1));
    if (Math.abs(final.t - (result.ticks - 1) * run.scenario.dt) > 1e-9) return fail("sim time: page " + final.t);
    if (!final.finished) return fail("the page does not show the run as ended");
    const status = await page.textContent("#status");
    if (!/CAPTURED/.test(status)) return fail("the status line reads '" + status + "'");
    console.log("ok: live run: %d sim-time updates seen (%s .. %s s), captured shown (%s), %d vehicles, last tick %d",
                times.length, times[0], times[times.length - 1], status, final.vehicles, final.tick);

    // --- 2. 16 hunters, replayed: frame rate ------------------------------------------
    const out2 = path.join(tmp, "sixteen");
    const rec = start(["launch", sixteen, "--clock", "lockstep", "--record", "--domain", domain, "--out", out2, "-q"], "launch16");
    const r2 = await within(300000, rec.done, "the 16-hunter launch");
    if (r2.code !== 0 && r2.code !== 1) return fail("16-hunter launch exited " + JSON.stringify(r2) + ":\n" + rec.out.slice(-2000));
    const replay = start(["replay", path.join(out2, "run.db"), "--rate", "0.5", "--domain", domain], "replay");
    await page.waitForFunction(() => window.corral.drawn.hunters === 16 && window.corral.drawn.t > 0.5 && !window.corral.drawn.finished,
                               null, { timeout: 60000 });
    const a = await page.evaluate(() => ({ frames: window.corral.frames, t: window.corral.drawn.t, now: performance.now() }));
    await page.waitForTimeout(4000);
    const b = await page.evaluate(() => ({ frames: window.corral.frames, t: window.corral.drawn.t, now: performance.now(),
                                            hunters: window.corral.drawn.hunters }));
    const fps = (b.frames - a.frames) * 1000 / (b.now - a.now);
    await page.screenshot({ path: path.join(artifacts, "view-16-hunters.png") });
    if (!(b.t > a.t)) return fail("the replay did not advance on the page (" + a.t + " -> " + b.t + ")");
    if (b.hunters !== 16) return fail("16-hunter replay: the page drew " + b.hunters + " hunters");
    console.log("ok: 16 hunters (replay at 0.5x, sim time %s -> %s s): %s frames per second (floor 20)", a.t.toFixed(2), b.t.toFixed(2), fps.toFixed(1));
    if (fps < 20) return fail("frame rate " + fps.toFixed(1) + " fps < 20 with 16 hunters");
    await page.waitForFunction(() => window.corral.drawn.finished, null, { timeout: 120000 });
    const rr = await within(60000, replay.done, "corral replay to exit");
    if (rr.code !== 0) return fail("replay exited " + JSON.stringify(rr));
    fs.writeFileSync(path.join(artifacts, "view-fps.txt"), fps.toFixed(1) + "\n");
  } finally {
    await browser.close();
  }
  await cleanup();
  fs.rmSync(tmp, { recursive: true, force: true });
  console.log("ok: screenshots in " + artifacts);
}

main().catch(e => fail(e.stack || String(e)));
