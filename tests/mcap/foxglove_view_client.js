// SPDX-License-Identifier: Apache-2.0
// A Foxglove client (@foxglove/ws-protocol) of `corral view --foxglove` during a realtime
// run (driven by mcap_it.py test_foxglove_view).
//
// Usage: node foxglove_view_client.js PORT
// Connects (prints "connected"), waits for the run's channels, subscribes to /clock, the hunter poses and /corral/truth,
// prints "subscribed"; at tick 100 a second client joins and must get serverInfo and every
// channel. Then it reads the launch's output folder from stdin (once the run is over) and
// checks that every tick 0 .. last of each subscribed topic arrived once, in order, with the
// tick's stamp and log time, poses equal to trajectory.csv to the bit, and a time message
// per tick in order.
"use strict";
const fs = require("fs");
const path = require("path");
const readline = require("readline");
const common = require("./fox_common");

const [portArg] = process.argv.slice(2);
const TIMEOUT_MS = 300000;
const fail = common.makeFail("foxglove_view_client");
setTimeout(() => fail("timed out"), TIMEOUT_MS).unref();
const until = (cond, what) => common.until(cond, what, TIMEOUT_MS / 2, fail);

function trajectory(dir) {
  const lines = fs.readFileSync(path.join(dir, "trajectory.csv"), "utf8").trim().split("\n");
  const head = lines[0].split(",");
  const rows = new Map();
  let last = 0;
  for (const l of lines.slice(1)) {
    const f = l.split(",");
    const r = Object.fromEntries(head.map((h, i) => [h, f[i]]));
    rows.set(`${r.tick}/${r.id}`, { x: Number(r.x), y: Number(r.y), theta: Number(r.theta) });
    last = Math.max(last, Number(r.tick));
  }
  return { rows, last };
}

(async () => {
  const a = common.connect(Number(portArg), "A", fail);
  await until(() => a.seen.serverInfo !== undefined, "serverInfo");
  console.log("connected"); // the driver starts the run now: every time message reaches A
  await until(() => a.seen.channels.some((c) => c.topic === "/clock"), "the run's channels");
  await until(() => a.seen.channels.some((c) => c.topic === "/corral/decision"), "every channel");
  if (!a.seen.serverInfo || !a.seen.serverInfo.capabilities.includes("time")) fail("serverInfo without time");
  const want = a.seen.channels.filter((c) => /^\/clock$|^\/corral\/hunter_\d+\/pose$|^\/corral\/truth$/.test(c.topic));
  const byId = new Map(a.seen.channels.map((c) => [c.id, c]));
  const readers = new Map(a.seen.channels.map((c) => [c.id, common.readerFor(c, fail)]));
  const subTopic = new Map();
  const got = new Map(want.map((c) => [c.topic, []]));
  const times = a.seen.times;
  a.client.on("message", ({ subscriptionId, timestamp, data }) => {
    const ch = subTopic.get(subscriptionId);
    if (!ch) fail(`a message for subscription ${subscriptionId}, never made`);
    const msg = readers.get(ch.id).readMessage(new Uint8Array(data.buffer, data.byteOffset, data.byteLength));
    got.get(ch.topic).push({ timestamp, msg });
  });
  for (const c of want) subTopic.set(a.client.subscribe(c.id), c);
  console.log(`subscribed ${want.length}`);

  // A second client in the middle of the run: the whole channel list.
  await until(() => got.get("/clock").length >= 100, "tick 100");
  const b = common.connect(Number(portArg), "B", fail);
  await until(() => b.seen.channels.length >= a.seen.channels.length, "B's channel list");
  if (!b.seen.serverInfo) fail("B: no serverInfo");
  const bTopics = new Set(b.seen.channels.map((c) => c.topic));
  for (const c of a.seen.channels) if (!bTopics.has(c.topic)) fail(`B: ${c.topic} not advertised`);
  b.client.close();
  console.log(`second client: ${b.seen.channels.length} channels`);

  // The run is over: its folder on stdin.
  const dir = await new Promise((resolve) => readline.createInterface({ input: process.stdin }).once("line", resolve));
  const traj = trajectory(dir.trim());
  const n = traj.last + 1;
  const complete = () => [...got.values()].every((v) => v.length >= n) && times.length >= n;
  await common.until(complete, `all ${n} ticks`, 30000, (m) =>
    fail(`${m}: ` + [...got].map(([t, v]) => `${t} ${v.length}`).join(", ") + `, time ${times.length}`));
  const clock = got.get("/clock");
  const start = clock[0].timestamp;
  const DT = 50000000n;
  for (const [topic, msgs] of got) {
    if (msgs.length !== n) fail(`${topic}: ${msgs.length} messages, expected ${n}`);
    msgs.forEach(({ timestamp, msg }, k) => {
      if (timestamp !== start + BigInt(k) * DT) fail(`${topic}: message ${k} at ${timestamp}`);
      if (topic === "/corral/truth") {
        if (Number(msg.tick_k) !== k) fail(`/corral/truth: message ${k} is tick ${msg.tick_k}`);
        for (const v of msg.vehicles) {
          const r = traj.rows.get(`${k}/${v.vid}`);
          if (!Object.is(v.pose.x, r.x) || !Object.is(v.pose.y, r.y) || !Object.is(v.pose.theta, r.theta))
            fail(`/corral/truth tick ${k}: vehicle ${v.vid}`);
        }
        return;
      }
      const stamp = topic === "/clock" ? msg.clock : msg.header.stamp;
      if (BigInt(stamp.sec) * 1000000000n + BigInt(stamp.nanosec) !== BigInt(k) * DT) fail(`${topic}: stamp of tick ${k}`);
      if (topic !== "/clock") {
        const r = traj.rows.get(`${k}/${/hunter_(\d+)/.exec(topic)[1]}`);
        if (!Object.is(msg.pose.position.x, r.x) || !Object.is(msg.pose.position.y, r.y))
          fail(`${topic} tick ${k}: (${msg.pose.position.x}, ${msg.pose.position.y}) != (${r.x}, ${r.y})`);
      }
    });
  }
  times.slice(0, n).forEach((t, k) => {
    if (t !== start + BigInt(k) * DT) fail(`time message ${k}: ${t}`);
  });
  a.client.close();
  console.log(`foxglove_view_client: OK: ${n} ticks x ${got.size} topics in order, equal to trajectory.csv`);
  process.exit(0);
})().catch((e) => fail(e.stack || String(e)));
