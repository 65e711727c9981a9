// A Foxglove WebSocket client driven line by line, for the live-view tests
// (test/test_live_view.py): Foxglove's own @foxglove/ws-protocol FoxgloveClient on a `ws`
// socket opened with the foxglove.sdk.v1 subprotocol, messages decoded with
// @foxglove/rosmsg + @foxglove/rosmsg2-serialization from the advertised ros2msg schemas,
// as the Foxglove app does.
//
//   node live.mjs ws://127.0.0.1:PORT
//
// Standard input, one JSON object per line:
//   {"op": "subscribe", "topics": ["/x", ...] | "all"}
//   {"op": "getParameters", "names": [...], "id": "..."}
//   {"op": "setParameters", "parameters": [{"name": ..., "value": ...}], "id": "..."}
//   {"op": "advertise", "topic": "/cmd/speed", "schemaName": "std_msgs/msg/Float64",
//    "encoding": "cdr" | "json"}
//   {"op": "publish", "topic": "/cmd/speed", "data": 40.0}   (null: NaN)
//   {"op": "summary"}   {"op": "close"}
// Standard output, one JSON object per line: {"event": "open" | "serverInfo" | "advertise"
// | "parameterValues" | "status" | "summary" | "error" | "close", ...}. A summary holds per
// topic the count of messages, of decode errors, and the last 200 decoded messages with
// their log times; and the count and last of the server's time messages.
import { createInterface } from "node:readline";

import { parse } from "@foxglove/rosmsg";
import { MessageReader, MessageWriter } from "@foxglove/rosmsg2-serialization";
import pkg from "@foxglove/ws-protocol";
import WebSocket from "ws";

const { FoxgloveClient } = pkg;
const KEEP = 200;
const url = process.argv[2];
const client = new FoxgloveClient({ ws: new WebSocket(url, ["foxglove.sdk.v1"]) });
const channels = new Map(); // id -> channel
const byTopic = new Map(); // topic -> channel
const subscriptions = new Map(); // subscription id -> {channel, reader}
const topics = {}; // topic -> {count, errors, last: [...]}
const advertised = new Map(); // topic -> {id, writer, encoding}
const time = { count: 0, last: null };

function say(event) {
  process.stdout.write(
    JSON.stringify(event, (_k, v) => (typeof v === "bigint" ? v.toString() : v)) + "\n",
  );
}

function plain(value) {
  if (typeof value === "number" && !Number.isFinite(value)) {
    return String(value); // NaN, Infinity, -Infinity: JSON has no such numbers
  }
  if (ArrayBuffer.isView(value)) {
    return Array.from(value, plain);
  }
  if (Array.isArray(value)) {
    return value.map(plain);
  }
  if (value && typeof value === "object") {
    return Object.fromEntries(Object.entries(value).map(([k, v]) => [k, plain(v)]));
  }
  return value;
}

client.on("open", () => say({ event: "open" }));
client.on("error", (error) => say({ event: "error", message: String(error?.message ?? error) }));
client.on("close", (event) => {
  say({ event: "close", code: event?.code });
  process.exit(0);
});
client.on("time", ({ timestamp }) => {
  time.count += 1;
  time.last = timestamp;
});
client.on("serverInfo", (info) => say({ event: "serverInfo", ...info }));
client.on("status", (status) => say({ event: "status", ...status }));
client.on("parameterValues", (message) => say({ event: "parameterValues", ...message }));
client.on("advertise", (list) => {
  for (const channel of list) {
    channels.set(channel.id, channel);
    byTopic.set(channel.topic, channel);
  }
  say({ event: "advertise", channels: list });
});
client.on("message", ({ subscriptionId, timestamp, data }) => {
  const sub = subscriptions.get(subscriptionId);
  if (!sub) {
    return;
  }
  const entry = (topics[sub.channel.topic] ??= { count: 0, errors: 0, last: [] });
  try {
    if (sub.reader instanceof Error) {
      throw sub.reader;
    }
    const message = sub.reader.readMessage(
      new Uint8Array(data.buffer, data.byteOffset, data.byteLength),
    );
    entry.count += 1;
    entry.last.push({ time: timestamp, message: plain(message) });
    if (entry.last.length > KEEP) {
      entry.last.shift();
    }
  } catch (error) {
    entry.errors += 1;
    entry.error = String(error?.message ?? error);
  }
});

function readerOf(channel) {
  if (channel.encoding !== "cdr" || channel.schemaEncoding !== "ros2msg") {
    return new Error(`not ros2msg/cdr: ${channel.schemaEncoding}/${channel.encoding}`);
  }
  try {
    return new MessageReader(parse(channel.schema, { ros2: true }));
  } catch (error) {
    return error;
  }
}

const float64 = parse("float64 data", { ros2: true });
const handlers = {
  subscribe({ topics: wanted }) {
    const list = wanted === "all" ? [...byTopic.keys()] : wanted;
    for (const topic of list) {
      const channel = byTopic.get(topic);
      if (!channel) {
        say({ event: "error", message: `no channel ${topic}` });
        continue;
      }
      if (channel.encoding !== "cdr") {
        continue; // the SDK's own scene channels (protobuf): not decoded here
      }
      const id = client.subscribe(channel.id);
      subscriptions.set(id, { channel, reader: readerOf(channel) });
    }
    say({ event: "subscribed", topics: list });
  },
  getParameters({ names, id }) {
    client.getParameters(names, id);
  },
  setParameters({ parameters, id }) {
    client.setParameters(parameters, id);
  },
  advertise({ topic, schemaName, encoding }) {
    const id = client.advertise({ topic, encoding, schemaName });
    advertised.set(topic, { id, encoding, writer: new MessageWriter(float64) });
    say({ event: "advertised", topic, id });
  },
  publish({ topic, data }) {
    const entry = advertised.get(topic);
    const value = data === null ? NaN : data;
    const bytes =
      entry.encoding === "json"
        ? new TextEncoder().encode(JSON.stringify({ data: value }))
        : entry.writer.writeMessage({ data: value });
    client.sendMessage(entry.id, bytes);
    say({ event: "published", topic, data });
  },
  summary() {
    say({ event: "summary", topics, time });
  },
  close() {
    client.close();
  },
};

createInterface({ input: process.stdin }).on("line", (line) => {
  if (!line.trim()) {
    return;
  }
  try {
    const command = JSON.parse(line);
    handlers[command.op](command);
  } catch (error) {
    say({ event: "error", message: String(error?.message ?? error) });
  }
});
