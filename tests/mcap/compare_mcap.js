// SPDX-License-Identifier: Apache-2.0
// Two MCAP files of corral compared by what a tool reads from them, not by their bytes:
// both read with @mcap/core's McapIndexedReader (zstd from @mcap/support, CRCs checked),
// every message decoded with its channel's schema (@foxglove/rosmsg2-serialization for
// ros2msg, @foxglove/omgidl-serialization for corral's omgidl), then the channels (topic,
// schema, encodings, metadata) and, topic by topic, every message (log and publish time,
// sequence, decoded value, doubles compared bit for bit) must be equal.
//
// Usage: node compare_mcap.js A.mcap B.mcap [--other-run]
//   --other-run  A and B are two runs of the same lockstep scenario: times are compared
//                relative to each file's first message, and the wall-clock stamps the
//                samples carry (sent_wall_ns) are left out; everything else must be equal.
"use strict";
const fs = require("fs");
const { McapIndexedReader } = require("@mcap/core");
const { loadDecompressHandlers } = require("@mcap/support");
const { parse: parseMsg } = require("@foxglove/rosmsg");
const { MessageReader } = require("@foxglove/rosmsg2-serialization");
const { parseIDL } = require("@foxglove/omgidl-parser");
const { MessageReader: IdlReader } = require("@foxglove/omgidl-serialization");

function fail(msg) {
  console.error("compare_mcap: FAIL: " + msg);
  process.exit(1);
}

async function read(file) {
  const buf = fs.readFileSync(file);
  const reader = await McapIndexedReader.Initialize({
    readable: {
      size: async () => BigInt(buf.byteLength),
      read: async (offset, size) => buf.subarray(Number(offset), Number(offset + size)),
    },
    decompressHandlers: await loadDecompressHandlers(),
  });
  const decoders = new Map();
  for (const [id, s] of reader.schemasById) {
    const text = new TextDecoder().decode(s.data);
    if (s.encoding === "ros2msg") decoders.set(id, new MessageReader(parseMsg(text, { ros2: true })));
    else if (s.encoding === "omgidl") decoders.set(id, new IdlReader(s.name, parseIDL(text)));
    else fail(`${file}: schema ${s.name}: encoding ${s.encoding}`);
  }
  const channels = new Map(); // topic -> description
  for (const c of reader.channelsById.values()) {
    const s = reader.schemasById.get(c.schemaId);
    channels.set(c.topic, {
      messageEncoding: c.messageEncoding, metadata: [...c.metadata].sort(),
      schema: { name: s.name, encoding: s.encoding, data: Buffer.from(s.data).toString("base64") },
    });
  }
  const byTopic = new Map([...channels.keys()].map((t) => [t, []]));
  let first;
  for await (const m of reader.readMessages({ validateCrcs: true })) {
    const c = reader.channelsById.get(m.channelId);
    first = first ?? m.logTime;
    byTopic.get(c.topic).push({
      logTime: m.logTime, publishTime: m.publishTime, sequence: m.sequence,
      value: decoders.get(c.schemaId).readMessage(m.data),
    });
  }
  return { channels, byTopic, first, count: reader.statistics.messageCount };
}

// Deep equality; numbers bit for bit (Object.is: -0 and NaN too). Returns the first
// difference's path, or undefined.
function diff(a, b, path, skip) {
  if (typeof a !== typeof b) return `${path}: ${typeof a} vs ${typeof b}`;
  if (typeof a === "number" || typeof a === "bigint" || typeof a === "string" || typeof a === "boolean")
    return Object.is(a, b) ? undefined : `${path}: ${a} vs ${b}`;
  if (a === null || b === null) return a === b ? undefined : `${path}: null`;
  if (ArrayBuffer.isView(a) || Array.isArray(a)) {
    if (a.length !== b.length) return `${path}: length ${a.length} vs ${b.length}`;
    for (let i = 0; i < a.length; i++) {
      const d = diff(a[i], b[i], `${path}[${i}]`, skip);
      if (d) return d;
    }
    return undefined;
  }
  const ka = Object.keys(a).filter((k) => !skip.has(k)).sort();
  const kb = Object.keys(b).filter((k) => !skip.has(k)).sort();
  if (ka.join() !== kb.join()) return `${path}: fields ${ka} vs ${kb}`;
  for (const k of ka) {
    const d = diff(a[k], b[k], `${path}.${k}`, skip);
    if (d) return d;
  }
  return undefined;
}

(async () => {
  const [fa, fb, opt] = process.argv.slice(2);
  if (!fa || !fb || (opt && opt !== "--other-run")) fail("usage: compare_mcap.js A.mcap B.mcap [--other-run]");
  const otherRun = opt === "--other-run";
  const skip = new Set(otherRun ? ["sent_wall_ns"] : []);
  const [a, b] = await Promise.all([read(fa), read(fb)]);
  const d = diff(Object.fromEntries(a.channels), Object.fromEntries(b.channels), "channels", new Set());
  if (d) fail(d);
  if (a.count !== b.count) fail(`${a.count} messages vs ${b.count}`);
  if (a.count === 0n) fail("no messages");
  for (const [topic, ma] of a.byTopic) {
    const mb = b.byTopic.get(topic);
    if (ma.length !== mb.length) fail(`${topic}: ${ma.length} messages vs ${mb.length}`);
    for (let i = 0; i < ma.length; i++) {
      const x = ma[i], y = mb[i];
      const t = (m, first) => (otherRun ? m - first : m);
      if (t(x.logTime, a.first) !== t(y.logTime, b.first) || t(x.publishTime, a.first) !== t(y.publishTime, b.first))
        fail(`${topic} message ${i}: time ${x.logTime} vs ${y.logTime}`);
      if (x.sequence !== y.sequence) fail(`${topic} message ${i}: sequence ${x.sequence} vs ${y.sequence}`);
      const dv = diff(x.value, y.value, `${topic}[${i}]`, skip);
      if (dv) fail(dv);
    }
  }
  console.log(`compare_mcap: equal: ${a.count} messages on ${a.channels.size} channels` +
    (otherRun ? " (wall stamps aside)" : ""));
})().catch((e) => fail(e.stack || String(e)));
