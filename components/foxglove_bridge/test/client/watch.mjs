// A Foxglove WebSocket client, the official one (@foxglove/ws-protocol), as a viewer uses it:
// connects, lists the channels, subscribes to TOPIC, decodes COUNT messages against the
// channel's own omgidl schema (@foxglove/omgidl-serialization) and prints one JSON document:
// {server: {name, capabilities}, channels: [{topic, encoding, schemaName, schemaEncoding}],
//  messages: [{receive_time, value}], times: N, parameters: [...], statuses: [...]}.
// With --stall S it stops reading its socket for S seconds after subscribing to every channel
// (a slow client), then reads on.
import WebSocket from "ws";
import { FoxgloveClient } from "@foxglove/ws-protocol";
import { parseIDL } from "@foxglove/omgidl-parser";
import { MessageReader } from "@foxglove/omgidl-serialization";

const [url, topic, countText, ...rest] = process.argv.slice(2);
const count = Number(countText);
const stall = rest[0] === "--stall" ? Number(rest[1]) : 0;
const ws = new WebSocket(url, [FoxgloveClient.SUPPORTED_SUBPROTOCOL]);
const client = new FoxgloveClient({ ws });
const out = { server: null, channels: [], messages: [], times: 0, parameters: null, statuses: [] };
const readers = new Map();
let done = false;
const finish = (code) => {
  if (done) return;
  done = true;
  process.stdout.write(JSON.stringify(out, (k, v) => (typeof v === "bigint" ? v.toString() : v)) + "\n");
  client.close();
  process.exit(code);
};
setTimeout(() => { out.statuses.push("timed out"); finish(1); }, 20000 + stall * 1000);
client.on("serverInfo", (info) => {
  out.server = { name: info.name, capabilities: info.capabilities };
  client.getParameters([], "all");
});
client.on("status", (s) => out.statuses.push(s.message));
client.on("parameterValues", (p) => { out.parameters = p.parameters; });
client.on("time", () => { out.times++; });
client.on("advertise", (channels) => {
  for (const c of channels) {
    out.channels.push({ topic: c.topic, encoding: c.encoding, schemaName: c.schemaName, schemaEncoding: c.schemaEncoding });
    if (stall > 0 || c.topic === topic) {
      const id = client.subscribe(c.id);
      if (c.topic === topic) readers.set(id, new MessageReader(c.schemaName, parseIDL(c.schema)));
    }
  }
  if (stall > 0 && ws._socket && !ws._socket.isPaused()) {
    ws._socket.pause();
    setTimeout(() => ws._socket.resume(), stall * 1000);
  }
});
client.on("message", ({ subscriptionId, timestamp, data }) => {
  const reader = readers.get(subscriptionId);
  if (!reader || out.messages.length >= count) return;
  const bytes = new Uint8Array(data.buffer, data.byteOffset, data.byteLength);
  out.messages.push({ receive_time: timestamp, value: reader.readMessage(bytes) });
  if (out.messages.length >= count) finish(0);
});
client.on("error", (e) => { out.statuses.push(String(e && e.message ? e.message : e)); finish(1); });
