// Reads an MCAP file with the official TypeScript reader, checking CRCs, and decodes every
// message against its channel's omgidl schema. Prints one JSON document:
// {messages: [{topic, schema, sequence, log_time, publish_time, value}], stream_messages,
//  statistics, channels: [{id, topic, message_encoding, metadata}], metadata: [{name, metadata}]}
// 64-bit integers are printed as strings, byte sequences as arrays of numbers.
import { readFileSync } from "node:fs";
import { McapIndexedReader, McapStreamReader } from "@mcap/core";
import { loadDecompressHandlers } from "@mcap/support";
import { parseIDL } from "@foxglove/omgidl-parser";
import { MessageReader } from "@foxglove/omgidl-serialization";

const file = readFileSync(process.argv[2]);
const decompressHandlers = await loadDecompressHandlers();

// The indexed reader: footer, summary (its CRC), chunk indexes, then each chunk (its CRC).
const readable = {
  size: async () => BigInt(file.byteLength),
  read: async (offset, length) => file.subarray(Number(offset), Number(offset + length)),
};
const reader = await McapIndexedReader.Initialize({ readable, decompressHandlers });
const decoders = new Map();
const text = new TextDecoder();
function decoderFor(channel) {
  let d = decoders.get(channel.id);
  if (!d) {
    const schema = reader.schemasById.get(channel.schemaId);
    if (!schema) throw new Error(`channel ${channel.topic} has no schema`);
    if (schema.encoding !== "omgidl") throw new Error(`schema ${schema.name} is ${schema.encoding}`);
    if (channel.messageEncoding !== "cdr") throw new Error(`channel ${channel.topic} is ${channel.messageEncoding}`);
    d = { schema: schema.name, reader: new MessageReader(schema.name, parseIDL(text.decode(schema.data))) };
    decoders.set(channel.id, d);
  }
  return d;
}
const messages = [];
for await (const m of reader.readMessages({ validateCrcs: true })) {
  const channel = reader.channelsById.get(m.channelId);
  const d = decoderFor(channel);
  messages.push({
    topic: channel.topic, schema: d.schema, sequence: m.sequence,
    log_time: m.logTime, publish_time: m.publishTime, value: d.reader.readMessage(m.data),
  });
}
const metadata = [];
for await (const r of reader.readMetadata()) metadata.push({ name: r.name, metadata: Object.fromEntries(r.metadata) });

// The stream reader over the whole file: every record in order, chunk CRCs checked.
const stream = new McapStreamReader({ decompressHandlers, validateCrcs: true });
stream.append(file);
let streamMessages = 0;
for (let r; (r = stream.nextRecord()); ) if (r.type === "Message") streamMessages++;
if (!stream.done()) throw new Error("the stream reader did not reach the footer");

const channels = [...reader.channelsById.values()].map((c) => ({
  id: c.id, topic: c.topic, message_encoding: c.messageEncoding, metadata: Object.fromEntries(c.metadata),
}));
const out = { messages, stream_messages: streamMessages, statistics: reader.statistics, channels, metadata };
process.stdout.write(JSON.stringify(out, (k, v) => {
  if (typeof v === "bigint") return v.toString();
  if (ArrayBuffer.isView(v)) return Array.from(v);
  if (v instanceof Map) return Object.fromEntries(v);
  return v;
}));
