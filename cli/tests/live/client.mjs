// A real Foxglove WebSocket client (@foxglove/ws-protocol over ws) for cli/tests/live_client.rs
// and benches/live.rs.
//
//   node client.mjs URL OUT.json SECONDS [--subprotocol NAME[,NAME...]]
//                   [--stall | --all | --layout LAYOUT.json ...]
//
// Offers the WebSocket subprotocols NAME (default: FoxgloveClient's own,
// "foxglove.websocket.v1", as a tool built on ws-protocol offers it), subscribes to /joints,
// /pa, /tf and /robot_description, decodes every message with the protobuf schema the server
// advertised (protobufjs' descriptor extension) and writes, after SECONDS, one JSON document:
// the subprotocol the server chose, the server info, and per topic the log times (ns, as
// strings) and the decoded messages. Under "foxglove.sdk.v1.1" the channels name their schema
// by an id of the connection's schema table, which the advertisements carry beside the
// channels (ws-protocol's client passes on only the channels): the client reads that table
// from the same messages, and counts its schemas (`schemaTable`). With --stall it subscribes
// and then stops reading the socket: a client that has gone away without closing. With --all
// it subscribes to every topic advertised and also reports each message's bytes (`hex`). With
// --layout it also subscribes to every topic the Foxglove layouts name, as Foxglove's panels
// would, and reports under `layout` what each of their message paths (`/pa.task_position[0]`)
// reads from the last message of its topic, and how many messages each topic the 3D panel
// draws brought. A refused connection is an error: exit 1, the reason on stderr.
import { createRequire } from "node:module";
import { writeFileSync } from "node:fs";
import WebSocket from "ws";

const require = createRequire(import.meta.url);
const { FoxgloveClient } = require("@foxglove/ws-protocol");
const protobuf = require("protobufjs");
const descriptor = require("protobufjs/ext/descriptor");

import { readFileSync } from "node:fs";

const [url, out, seconds, ...options] = process.argv.slice(2);
let subprotocols = [FoxgloveClient.SUPPORTED_SUBPROTOCOL];
let stall = false;
let all = false;
const layoutFiles = [];
for (let i = 0; i < options.length; i++) {
  const option = options[i];
  if (option === "--subprotocol") {
    subprotocols = options[++i].split(",");
  } else if (option === "--stall") {
    stall = true;
  } else if (option === "--all") {
    all = true;
  } else if (option === "--layout") {
    while (i + 1 < options.length && !options[i + 1].startsWith("--")) layoutFiles.push(options[++i]);
  } else {
    console.error(`client: unknown option ${option}`);
    process.exit(2);
  }
}
const wanted = ["/joints", "/pa", "/tf", "/robot_description"];
// The layouts' message paths (plots, raw messages) and the topics their 3D panels draw.
const layoutPaths = new Set();
const layoutTopics = new Set();
if (layoutFiles.length) {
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
const ws = new WebSocket(url, subprotocols);
// foxglove.sdk.v1.1's schema table: registered before FoxgloveClient's handler, so that the
// schemas of an advertisement are known when its channels arrive.
const schemaTable = new Map();
ws.on("message", (data, isBinary) => {
  if (isBinary) return;
  const msg = JSON.parse(data.toString());
  if (msg.op === "advertise") for (const s of msg.schemas ?? []) schemaTable.set(s.id, s);
});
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
    if (all && !wanted.includes(ch.topic)) {
      wanted.push(ch.topic);
      received[ch.topic] = [];
    }
    if (!wanted.includes(ch.topic)) continue;
    // Inline (foxglove.websocket.v1, foxglove.sdk.v1) or from the schema table (v1.1).
    const table = ch.schemaId === undefined ? undefined : schemaTable.get(ch.schemaId);
    const schemaName = table ? table.name : ch.schemaName;
    const schema = table ? table.data : ch.schema;
    let decode;
    if (ch.encoding === "protobuf") {
      const bytes = Buffer.from(schema, "base64");
      const set = descriptor.FileDescriptorSet.decode(bytes);
      const root = protobuf.Root.fromDescriptor(set);
      const type = root.lookupType(schemaName);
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
  const entry = { t: timestamp.toString(), msg: decoders.get(subscriptionId)(buf) };
  if (all) entry.hex = buf.toString("hex");
  received[topic].push(entry);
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
  const protocol = ws.protocol;
  writeFileSync(
    out,
    JSON.stringify({ protocol, schemaTable: schemaTable.size, serverInfo, received, layout }),
  );
  process.exit(0);
}, Number(seconds) * 1000);
