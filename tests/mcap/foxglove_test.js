// SPDX-License-Identifier: Apache-2.0
// corral's Foxglove WebSocket server checked with Foxglove's own client
// (@foxglove/ws-protocol over the `ws` package) and decoders (@foxglove/rosmsg,
// @foxglove/rosmsg2-serialization), against foxglove_feed (a synthetic run through the
// server library, as a world would feed it).
//
// Usage: node foxglove_test.js FEED_BIN
// 1. Client A connects with subprotocol foxglove.websocket.v1: serverInfo (capability time)
//    and every view channel advertised (cdr, ros2msg schemas that parse to the ros2humble
//    definitions); it subscribes to /clock and the four hunter poses.
// 2. The feed publishes 200 ticks at 10 ms. A receives every tick of each subscribed topic
//    once, in order, with the tick's log time, decoding to the feed's numbers to the bit;
//    and a time message per tick, in order. Nothing of a topic it did not subscribe to.
// 3. Client B joins mid-run and gets serverInfo and the whole channel list; subscribing to
//    /clock (which keeps its history) it gets tick 0, 1, ... in order, then the live ones.
// 4. A message that is not JSON gets a warning status, and the server keeps serving.
"use strict";
const { spawn } = require("child_process");
const readline = require("readline");
const common = require("./fox_common");

const [feedBin] = process.argv.slice(2);
const TICKS = 200;
const START = 1700000000000000000n;
const DT = 50000000n;
const HUNTERS = [1, 2, 3, 4];
const TIMEOUT_MS = 120000;

let feed;
const fail = common.makeFail("foxglove_test", () => feed && feed.kill("SIGKILL"));
setTimeout(() => fail("timed out"), TIMEOUT_MS).unref();
const connect = (port, name) => common.connect(port, name, fail);
const readerFor = (c) => common.readerFor(c, fail);
const until = (cond, what) => common.until(cond, what, TIMEOUT_MS / 2, fail);
const { FoxgloveClient } = common;

(async () => {
  const subscribed = ["/clock", ...HUNTERS.map((h) => `/corral/hunter_${h}/pose`)];
  feed = spawn(feedBin, [String(TICKS), "10", String(subscribed.length)], { stdio: ["pipe", "pipe", "inherit"] });
  let port, lastTick = -1, done = false, feedExit;
  feed.on("exit", (code) => (feedExit = code));
  readline.createInterface({ input: feed.stdout }).on("line", (l) => {
    let m;
    if ((m = /^port (\d+)$/.exec(l))) port = Number(m[1]);
    else if ((m = /^tick (\d+)$/.exec(l))) lastTick = Number(m[1]);
    else if (l.startsWith("done")) done = l;
  });
  await until(() => port !== undefined || feedExit !== undefined, "the feed's port");
  if (port === undefined) fail(`the feed exited ${feedExit}`);

  // 1. Client A: server info, channels, subscriptions.
  const a = connect(port, "A");
  const wantTopics = ["/clock", "/tf", "/corral/markers", "/corral/target/pose",
    ...HUNTERS.flatMap((h) => [`/corral/hunter_${h}/pose`, `/corral/hunter_${h}/cmd_vel`])];
  await until(() => a.seen.channels.length >= wantTopics.length, "A's channel list");
  if (a.ws.protocol !== FoxgloveClient.SUPPORTED_SUBPROTOCOL) fail(`subprotocol '${a.ws.protocol}'`);
  if (!a.seen.serverInfo || !a.seen.serverInfo.capabilities.includes("time")) fail("serverInfo without time");
  const byTopic = new Map(a.seen.channels.map((c) => [c.topic, c]));
  for (const t of wantTopics) if (!byTopic.has(t)) fail(`${t} not advertised`);
  const readers = new Map(a.seen.channels.map((c) => [c.id, readerFor(c)]));
  const subTopic = new Map();
  const got = new Map(subscribed.map((t) => [t, []]));
  const times = a.seen.times;
  a.client.on("message", ({ subscriptionId, timestamp, data }) => {
    const topic = subTopic.get(subscriptionId);
    if (!topic) fail(`a message for subscription ${subscriptionId}, never made`);
    const ch = byTopic.get(topic);
    const msg = readers.get(ch.id).readMessage(new Uint8Array(data.buffer, data.byteOffset, data.byteLength));
    got.get(topic).push({ timestamp, msg });
  });
  for (const t of subscribed) subTopic.set(a.client.subscribe(byTopic.get(t).id), t);

  // 3. Client B mid-run.
  await until(() => lastTick >= TICKS / 2, "the middle of the run");
  const b = connect(port, "B");
  await until(() => b.seen.channels.length >= wantTopics.length, "B's channel list");
  if (!b.seen.serverInfo) fail("B got no serverInfo");
  // B subscribes to /clock, which keeps its history: ticks 0, 1, ... in order, then live.
  const joinedAt = lastTick;
  const bClock = [];
  const bClockCh = b.seen.channels.find((c) => c.topic === "/clock");
  const bReader = readerFor(bClockCh);
  b.client.on("message", ({ data }) =>
    bClock.push(bReader.readMessage(new Uint8Array(data.buffer, data.byteOffset, data.byteLength))));
  b.client.subscribe(bClockCh.id);
  await until(() => bClock.length > joinedAt + 1, "B's /clock history");
  bClock.forEach((m, k) => {
    if (BigInt(m.clock.sec) * 1000000000n + BigInt(m.clock.nanosec) !== BigInt(k) * DT)
      fail(`B: /clock message ${k} is not tick ${k} (history first, in order)`);
  });
  // 4. Garbage from B: a warning status back, nothing breaks.
  b.ws.send("this is not JSON");
  await until(() => b.seen.status.length > 0, "B's warning status");
  if (b.seen.status[0].level !== 1) fail("the status for garbage is not a warning");
  b.client.close();

  // 2. Every tick, in order, to the bit.
  await until(() => done, "the end of the run");
  await until(() => [...got.values()].every((v) => v.length >= TICKS) && times.length >= TICKS, "every tick");
  for (const [topic, msgs] of got) {
    if (msgs.length !== TICKS) fail(`${topic}: ${msgs.length} messages, expected ${TICKS}`);
    msgs.forEach(({ timestamp, msg }, k) => {
      const at = START + BigInt(k) * DT;
      if (timestamp !== at) fail(`${topic}: message ${k} at ${timestamp}, expected ${at}`);
      const stamp = topic === "/clock" ? msg.clock : msg.header.stamp;
      if (BigInt(stamp.sec) * 1000000000n + BigInt(stamp.nanosec) !== BigInt(k) * DT) fail(`${topic}: stamp of tick ${k}`);
      if (topic !== "/clock") {
        const v = Number(/hunter_(\d+)/.exec(topic)[1]);
        if (!Object.is(msg.pose.position.x, v + k / 100) || !Object.is(msg.pose.position.y, -v))
          fail(`${topic} tick ${k}: position (${msg.pose.position.x}, ${msg.pose.position.y})`);
        if (Math.abs(msg.pose.orientation.z - Math.sin(k / 10 / 2)) > 4e-16) fail(`${topic} tick ${k}: orientation`);
      }
    });
  }
  times.forEach((t, k) => {
    if (t !== START + BigInt(k) * DT) fail(`time message ${k}: ${t}`);
  });
  a.client.close();
  feed.stdin.end();
  await until(() => feedExit !== undefined, "the feed's exit");
  if (feedExit !== 0) fail(`the feed exited ${feedExit}`);
  console.log(`foxglove_test: OK: ${TICKS} ticks x ${subscribed.length} topics in order, ${times.length} time ` +
    `messages; a client joining at tick ${TICKS / 2} got ${b.seen.channels.length} channels; ${done}`);
  process.exit(0);
})().catch((e) => fail(e.stack || String(e)));
