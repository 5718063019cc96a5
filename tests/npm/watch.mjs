// A Foxglove WebSocket client, the official one (@foxglove/ws-protocol), as a viewer uses it:
// connects, lists the channels, subscribes to TOPIC ("*": every channel), decodes each message
// against its channel's own omgidl schema (@foxglove/omgidl-serialization) and prints one JSON
// document when COUNT messages of TOPIC are decoded (0: no limit) or --for S seconds are over:
// {server: {name, capabilities}, channels: [{topic, encoding, schemaName, schemaEncoding}],
//  messages: [{receive_time, value}] (TOPIC's first COUNT, not with "*"), decoded: {topic: n},
//  undecodable: n, times: n, last_time, parameters: [...], statuses: [...]}.
//   node watch.mjs URL TOPIC COUNT [--stall S] [--for S] [--no-decode]
// --stall S: after subscribing, stop reading the socket for S seconds (a slow client), then read on.
// --no-decode: count the messages per topic in `decoded` without decoding them (a viewer whose
// decoding runs on another machine, for the benchmark).
import WebSocket from "ws";
import wsProtocol from "@foxglove/ws-protocol"; // a CommonJS module: no named exports

import { parseIDL } from "@foxglove/omgidl-parser";
import { MessageReader } from "@foxglove/omgidl-serialization";

const { FoxgloveClient } = wsProtocol;
const [url, topic, countText, ...rest] = process.argv.slice(2);
const count = Number(countText);
const option = (name) => (rest.indexOf(name) >= 0 ? Number(rest[rest.indexOf(name) + 1]) : 0);
const stall = option("--stall");
const forSeconds = option("--for");
const all = topic === "*";
const noDecode = rest.includes("--no-decode");
const ws = new WebSocket(url, [FoxgloveClient.SUPPORTED_SUBPROTOCOL]);
const client = new FoxgloveClient({ ws });
const out = { server: null, channels: [], messages: [], decoded: {}, undecodable: 0, times: 0, last_time: null,
              parameters: null, statuses: [] };
const readers = new Map(); // subscription id -> {topic, reader}
let done = false;
const finish = (code) => {
  if (done) return;
  done = true;
  client.close();
  // Exit once the document is written: a pipe is written asynchronously.
  process.stdout.write(JSON.stringify(out, (k, v) => (typeof v === "bigint" ? v.toString() : v)) + "\n", () =>
    process.exit(code));
};
if (forSeconds > 0) setTimeout(() => finish(0), forSeconds * 1000);
else setTimeout(() => { out.statuses.push("timed out"); finish(1); }, 20000 + stall * 1000);
client.on("serverInfo", (info) => {
  out.server = { name: info.name, capabilities: info.capabilities, metadata: info.metadata };
  client.getParameters([], "all");
});
client.on("status", (s) => out.statuses.push(s.message));
// Once COUNT messages are in, the document waits for what the server says it sends besides
// (its time, its parameters): a burst of messages may come before the first of them.
let counted = false;
const has = (capability) => out.server && (out.server.capabilities || []).includes(capability);
const finishWhenComplete = () => {
  if (counted && (out.times > 0 || !has("time")) && (out.parameters !== null || !has("parameters"))) finish(0);
};
client.on("parameterValues", (p) => { out.parameters = p.parameters; finishWhenComplete(); });
client.on("time", ({ timestamp }) => { out.times++; out.last_time = timestamp; finishWhenComplete(); });
client.on("advertise", (channels) => {
  for (const c of channels) {
    out.channels.push({ topic: c.topic, encoding: c.encoding, schemaName: c.schemaName, schemaEncoding: c.schemaEncoding });
    if (all || stall > 0 || c.topic === topic) {
      const id = client.subscribe(c.id);
      if (all || c.topic === topic) readers.set(id, { topic: c.topic, reader: new MessageReader(c.schemaName, parseIDL(c.schema)) });
    }
  }
  if (stall > 0 && ws._socket && !ws._socket.isPaused()) {
    ws._socket.pause();
    setTimeout(() => ws._socket.resume(), stall * 1000);
  }
});
client.on("message", ({ subscriptionId, timestamp, data }) => {
  const r = readers.get(subscriptionId);
  if (!r) return;
  if (noDecode) {
    out.decoded[r.topic] = (out.decoded[r.topic] || 0) + 1;
    return;
  }
  const bytes = new Uint8Array(data.buffer, data.byteOffset, data.byteLength);
  let value;
  try {
    value = r.reader.readMessage(bytes);
  } catch (e) {
    out.undecodable++;
    return;
  }
  out.decoded[r.topic] = (out.decoded[r.topic] || 0) + 1;
  if (all || (count > 0 && out.messages.length >= count)) return;
  out.messages.push({ receive_time: timestamp, value });
  if (count > 0 && out.messages.length >= count) {
    counted = true;
    finishWhenComplete();
  }
});
client.on("error", (e) => { out.statuses.push(String(e && e.message ? e.message : e)); finish(1); });
