// Reads a recording's scene as Foxglove's panels would: every channel whose schema is one of
// Foxglove's well-known schemas is decoded twice, with the schema the recording carries and with
// the OMG IDL that `@foxglove/schemas` itself generates for that name; the two must agree. Then
// sums up what the scene holds and checks it against the robot states recorded beside it.
// Prints one JSON document:
// {channels: {topic: {schema, count}}, foxglove_decoded, mismatches: [..], frames: ["parent>child"],
//  entities: {id: {frame_id, count, frame_locked, arrows, cubes, spheres, cylinders, lines, texts, max_points, texts_seen}},
//  images: {topic: {count, format, jpeg}}, tool_error_m: {left, right}, tool_matched}
import { readFileSync } from "node:fs";
import { createRequire } from "node:module";
import { isDeepStrictEqual } from "node:util";
import { McapIndexedReader } from "@mcap/core";
import { loadDecompressHandlers } from "@mcap/support";
import { parseIDL } from "@foxglove/omgidl-parser";
import { MessageReader } from "@foxglove/omgidl-serialization";

const require = createRequire(import.meta.url);
const internal = "@foxglove/schemas/dist/internal/";
const { generateOmgIdl } = require(internal + "generateOmgIdl.js");
const { foxgloveMessageSchemas, foxgloveEnumSchemas } = require(internal + "schemas.js");

// Foxglove's own definition of a schema: its generated IDL and that of everything it includes.
function foxgloveIdl(name) {
  const texts = [];
  const seen = new Set();
  const visit = (n) => {
    if (seen.has(n)) return;
    seen.add(n);
    const schema = foxgloveMessageSchemas[n] ?? foxgloveEnumSchemas[n];
    if (!schema) throw new Error(`@foxglove/schemas has no schema ${n}`);
    const idl = generateOmgIdl(schema);
    for (const m of idl.matchAll(/#include "foxglove\/(\w+)\.idl"/g)) visit(m[1] === "Time" ? "Timestamp" : m[1]);
    texts.push(idl.replace(/#include .*\n/g, ""));
  };
  visit(name);
  return texts.join("\n");
}

const file = readFileSync(process.argv[2]);
const reader = await McapIndexedReader.Initialize({
  readable: { size: async () => BigInt(file.byteLength), read: async (o, l) => file.subarray(Number(o), Number(o + l)) },
  decompressHandlers: await loadDecompressHandlers(),
});
const text = new TextDecoder();
const decoders = new Map();
function decoders_for(channel) {
  let d = decoders.get(channel.id);
  if (d) return d;
  const schema = reader.schemasById.get(channel.schemaId);
  d = { schema: schema.name, ours: new MessageReader(schema.name, parseIDL(text.decode(schema.data))) };
  const m = /^foxglove::(\w+)$/.exec(schema.name);
  if (m) d.theirs = new MessageReader(schema.name, parseIDL(foxgloveIdl(m[1])));
  decoders.set(channel.id, d);
  return d;
}

const channels = {};
const mismatches = [];
let foxgloveDecoded = 0;
const frames = new Set();
const entities = {};
const images = {};
const robot = [];        // [time, left tip, right tip]
const tools = { left: [], right: [] };  // [stamp, translation]
const stamp = (t) => Number(t.sec) * 1e9 + Number(t.nsec);

for await (const msg of reader.readMessages()) {
  const channel = reader.channelsById.get(msg.channelId);
  const d = decoders_for(channel);
  const c = (channels[channel.topic] ??= { schema: d.schema, count: 0 });
  c.count++;
  if (channel.topic === "robot/measured_cp") {
    const v = d.ours.readMessage(msg.data);
    if (v.valid) robot.push([stamp(v.header.stamp), v.arms[0].tip.position, v.arms[1].tip.position]);
    continue;
  }
  if (!d.theirs) continue;
  const value = d.theirs.readMessage(msg.data);
  foxgloveDecoded++;
  if (!isDeepStrictEqual(value, d.ours.readMessage(msg.data)) && mismatches.length < 5)
    mismatches.push({ topic: channel.topic, sequence: msg.sequence });
  if (d.schema === "foxglove::FrameTransforms") {
    for (const t of value.transforms) {
      frames.add(`${t.parent_frame_id}>${t.child_frame_id}`);
      const arm = { tool_left: "left", tool_right: "right" }[t.child_frame_id];
      if (arm) tools[arm].push([stamp(t.timestamp), t.translation]);
    }
  } else if (d.schema === "foxglove::SceneUpdate") {
    for (const e of value.entities) {
      const s = (entities[e.id] ??= { frame_id: e.frame_id, frame_locked: e.frame_locked, count: 0, arrows: 0, cubes: 0,
        spheres: 0, cylinders: 0, lines: 0, texts: 0, max_points: 0, texts_seen: [] });
      s.count++;
      for (const k of ["arrows", "cubes", "spheres", "cylinders", "lines", "texts"]) s[k] = Math.max(s[k], e[k].length);
      for (const l of e.lines) s.max_points = Math.max(s.max_points, l.points.length);
      for (const t of e.texts) if (s.texts_seen.length < 20 && !s.texts_seen.includes(t.text.split(":")[0])) s.texts_seen.push(t.text.split(":")[0]);
    }
  } else if (d.schema === "foxglove::CompressedImage") {
    const s = (images[channel.topic] ??= { count: 0, format: value.format, jpeg: true });
    s.count++;
    s.jpeg = s.jpeg && value.data[0] === 0xff && value.data[1] === 0xd8;
  }
}

// Each tool frame is where the robot state sent last before it put the tool (the scene draws
// the newest robot state at each of its ticks): the smallest distance to a robot state stamped
// within 2 ms before the frame.
const toolError = {};
let matched = 0;
for (const [arm, index] of [["left", 1], ["right", 2]]) {
  let worst = 0;
  let j = 0;
  for (const [t, p] of tools[arm]) {
    while (j < robot.length && robot[j][0] <= t) j++;
    let best = Infinity;
    for (let k = j - 1; k >= 0 && robot[k][0] >= t - 2e6; k--) {
      const q = robot[k][index];
      best = Math.min(best, Math.hypot(p.x - q.x, p.y - q.y, p.z - q.z));
    }
    if (Number.isFinite(best)) { worst = Math.max(worst, best); matched++; }
  }
  toolError[arm] = worst;
}

process.stdout.write(JSON.stringify({
  channels, foxglove_decoded: foxgloveDecoded, mismatches, frames: [...frames].sort(), entities, images,
  tool_error_m: toolError, tool_frames: tools.left.length + tools.right.length, tool_matched: matched,
}));
