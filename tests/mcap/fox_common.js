// SPDX-License-Identifier: Apache-2.0
// What the Foxglove tests share: a client built on @foxglove/ws-protocol over `ws`, the
// check of a channel's ros2msg schema against @foxglove/rosmsg-msgs-common (ros2humble),
// and a bounded wait.
"use strict";
const WebSocket = require("ws");
const { FoxgloveClient } = require("@foxglove/ws-protocol");
const { parse: parseMsg } = require("@foxglove/rosmsg");
const { MessageReader } = require("@foxglove/rosmsg2-serialization");
const { ros2humble } = require("@foxglove/rosmsg-msgs-common");
const { parseIDL } = require("@foxglove/omgidl-parser");
const { MessageReader: IdlReader } = require("@foxglove/omgidl-serialization");

function makeFail(name, cleanup) {
  return (msg) => {
    console.error(`${name}: FAIL: ${msg}`);
    if (cleanup) cleanup();
    process.exit(1);
  };
}

/// A client: what it was told (serverInfo, channels, status, time stamps) is collected in
/// `seen` from the start.
function connect(port, name, fail) {
  const ws = new WebSocket(`ws://127.0.0.1:${port}/`, [FoxgloveClient.SUPPORTED_SUBPROTOCOL]);
  const client = new FoxgloveClient({ ws });
  const seen = { serverInfo: undefined, channels: [], status: [], times: [] };
  client.on("time", (t) => seen.times.push(t.timestamp));
  client.on("serverInfo", (i) => (seen.serverInfo = i));
  client.on("advertise", (c) => seen.channels.push(...c));
  client.on("unadvertise", (ids) => (seen.channels = seen.channels.filter((c) => !ids.includes(c.id))));
  client.on("status", (s) => seen.status.push(s));
  client.on("error", (e) => fail(`${name}: ${e && e.message}`));
  return { ws, client, seen };
}

/// The decoder of a channel; its ros2msg schema must parse to the ros2humble definitions.
function readerFor(channel, fail) {
  if (channel.encoding !== "cdr") fail(`${channel.topic}: encoding ${channel.encoding}`);
  if (channel.schemaEncoding === "omgidl") return new IdlReader(channel.schemaName, parseIDL(channel.schema));
  if (channel.schemaEncoding !== "ros2msg") fail(`${channel.topic}: schema encoding ${channel.schemaEncoding}`);
  const defs = parseMsg(channel.schema, { ros2: true });
  const ref = ros2humble[channel.schemaName.replace("/msg/", "/")];
  if (!ref || JSON.stringify(defs[0].definitions) !== JSON.stringify(ref.definitions))
    fail(`${channel.topic}: schema differs from ros2humble ${channel.schemaName}`);
  for (const d of defs.slice(1))
    if (JSON.stringify(d.definitions) !== JSON.stringify(ros2humble[d.name]?.definitions))
      fail(`${channel.topic}: nested ${d.name} differs from ros2humble`);
  return new MessageReader(defs);
}

/// Resolves once cond() holds; fails after limitMs.
function until(cond, what, limitMs, fail) {
  return new Promise((resolve) => {
    const t0 = Date.now();
    const poll = () => {
      if (cond()) return resolve();
      if (Date.now() - t0 > limitMs) fail("waiting for " + what);
      setTimeout(poll, 5);
    };
    poll();
  });
}

module.exports = { makeFail, connect, readerFor, until, FoxgloveClient };
