// A real Foxglove WebSocket client (@foxglove/ws-protocol over ws) for cli/tests/live_client.rs
// and benches/live.rs.
//
//   node client.mjs URL OUT.json SECONDS [--stall | --layout LAYOUT.json ...]
//
// Subscribes to /joints, /pa, /tf and /robot_description, decodes every message with the
// protobuf schema the server advertised (protobufjs' descriptor extension) and writes, after
// SECONDS, one JSON document: the server info, and per topic the log times (ns, as strings) and
// the decoded messages. With --stall it subscribes and then stops reading the socket: a client
// that has gone away without closing. With --layout it also subscribes to every topic the
// Foxglove layouts name, as Foxglove's panels would, and reports under `layout` what each of
// their message paths (`/pa.task_position[0]`) reads from the last message of its topic, and
// how many messages each topic the 3D panel draws brought.
import { createRequire } from "node:module";
import { writeFileSync } from "node:fs";
import WebSocket from "ws";

const require = createRequire(import.meta.url);
const { FoxgloveClient } = require("@foxglove/ws-protocol");
const protobuf = require("protobufjs");
const descriptor = require("protobufjs/ext/descriptor");

import { readFileSync } from "node:fs";

const [url, out, seconds, mode, ...layoutFiles] = process.argv.slice(2);
const stall = mode === "--stall";
const wanted = ["/joints", "/pa", "/tf", "/robot_description"];
// The layouts' message paths (plots, raw messages) and the topics their 3D panels draw.
const layoutPaths = new Set();
const layoutTopics = new Set();
if (mode === "--layout") {
  for (const file of layoutFiles) {
    const layout = JSON.parse(readFileSync(file, "utf8"));
    for (const config of Object.values(layout.configById)) {
      for (const p of config.paths ?? []) layoutPaths.add(p.value);
      if (config.topicPath) layoutPaths.add(config.topicPath);
      for (const t of Object.keys(config.topics ?? {})) layoutTopics.add(t);
      for (const layer of Object.values(config.layers ?? {})) {
        if (layer.topic) layoutTopics.add(layer.topic);
      }
    }
  }
  for (const p of layoutPaths) layoutTopics.add(p.split(".")[0]);
  for (const t of layoutTopics) if (!wanted.includes(t)) wanted.push(t);
}
// The Foxglove SDK's server speaks the protocol as "foxglove.sdk.v1" (what the Foxglove app asks
// for); its messages are those of ws-protocol's "foxglove.websocket.v1".
const ws = new WebSocket(url, ["foxglove.sdk.v1"]);
const client = new FoxgloveClient({ ws });
const decoders = new Map();
const topics = new Map();
const received = Object.fromEntries(wanted.map((t) => [t, []]));
let serverInfo = null;

client.on("serverInfo", (info) => {
  serverInfo = info;
});
client.on("error", (e) => {
  console.error(`client: ${e}`);
  process.exit(1);
});
client.on("advertise", (channels) => {
  for (const ch of channels) {
    if (!wanted.includes(ch.topic)) continue;
    let decode;
    if (ch.encoding === "protobuf") {
      const bytes = Buffer.from(ch.schema, "base64");
      const set = descriptor.FileDescriptorSet.decode(bytes);
      const root = protobuf.Root.fromDescriptor(set);
      const type = root.lookupType(ch.schemaName);
      decode = (data) =>
        type.toObject(type.decode(data), { longs: String, defaults: true, arrays: true });
    } else {
      // /robot_description: a ROS 1 std_msgs/String (u32 length, then the text).
      decode = (data) => ({ length: data.readUInt32LE(0) });
    }
    const id = client.subscribe(ch.id);
    decoders.set(id, decode);
    topics.set(id, ch.topic);
  }
  if (stall) {
    // Stop reading: the server's queue for this client fills, and it must drop.
    setTimeout(() => ws._socket && ws._socket.pause(), 50);
  }
});
client.on("message", ({ subscriptionId, timestamp, data }) => {
  const topic = topics.get(subscriptionId);
  const buf = Buffer.from(data.buffer, data.byteOffset, data.byteLength);
  received[topic].push({ t: timestamp.toString(), msg: decoders.get(subscriptionId)(buf) });
});
// A message path's value in a decoded message: `/topic.field[index].field...`.
function resolve(path) {
  const [topic, ...rest] = path.split(".");
  const msgs = received[topic] ?? [];
  let v = msgs.length ? msgs[msgs.length - 1].msg : undefined;
  for (const part of rest.join(".").split(".")) {
    const m = part.match(/^(\w+)((?:\[\d+\])*)$/);
    if (!m || v === undefined) return undefined;
    v = v[m[1]];
    for (const idx of m[2].matchAll(/\[(\d+)\]/g)) v = v?.[Number(idx[1])];
  }
  return v;
}
setTimeout(() => {
  const layout = {
    paths: Object.fromEntries([...layoutPaths].map((p) => [p, resolve(p) ?? null])),
    topics: Object.fromEntries([...layoutTopics].map((t) => [t, (received[t] ?? []).length])),
  };
  writeFileSync(out, JSON.stringify({ serverInfo, received, layout }));
  process.exit(0);
}, Number(seconds) * 1000);
