// A Foxglove WebSocket client for tests/live.rs, on the npm registry's
// `@foxglove/ws-protocol` client (with `ws` and `ajv`): connects to the URL
// offering SUBPROTOCOL, subscribes to every advertised channel, validates
// each message against its channel's advertised JSON schema, and writes what
// it saw as JSON to OUT when the server closes the connection: every `time`
// the server broadcast (ns, in order) and, with each message, the last time
// received before it (`time_before_ns`, the time Lichtblick stamps it with). With
// NOTIFY_AFTER, it prints `received N` on stdout once it holds N messages,
// so that the test can act on that event (it waits on no clock).
//
// usage: node client.cjs URL SUBPROTOCOL OUT [NOTIFY_AFTER]
"use strict";
const fs = require("fs");
const { FoxgloveClient } = require("@foxglove/ws-protocol");
const WebSocket = require("ws");
const Ajv2020 = require("ajv/dist/2020").default;

const [url, subprotocol, outPath, notifyAfter] = process.argv.slice(2);
const ajv = new Ajv2020({ strict: false, allErrors: true });
const out = { serverInfo: null, channels: [], messages: [], times: [], errors: [], closed: false };
let lastTime = null;
const byChannel = new Map();
const bySubscription = new Map();
let written = false;

function finish() {
  if (written) return;
  written = true;
  fs.writeFileSync(outPath, JSON.stringify(out));
  process.exit(0);
}

const ws = new WebSocket(url, [subprotocol]);
const client = new FoxgloveClient({ ws });
client.on("error", (e) => out.errors.push(String(e && e.message ? e.message : e)));
client.on("serverInfo", (info) => { out.serverInfo = info; });
client.on("time", ({ timestamp }) => {
  lastTime = timestamp.toString();
  out.times.push(lastTime);
});
client.on("advertise", (channels) => {
  for (const c of channels) {
    out.channels.push(c);
    let validate = null;
    try {
      validate = ajv.compile(JSON.parse(c.schema));
    } catch (e) {
      out.errors.push(`${c.topic}: its schema does not compile: ${e.message}`);
    }
    byChannel.set(c.id, { channel: c, validate });
    bySubscription.set(client.subscribe(c.id), byChannel.get(c.id));
  }
});
client.on("message", ({ subscriptionId, timestamp, data }) => {
  const entry = bySubscription.get(subscriptionId);
  if (!entry) {
    out.errors.push(`a message on unknown subscription ${subscriptionId}`);
    return;
  }
  const bytes = Buffer.from(data.buffer, data.byteOffset, data.byteLength);
  let valid = false;
  let error = null;
  try {
    const value = JSON.parse(bytes.toString("utf8"));
    valid = entry.validate ? entry.validate(value) : false;
    if (!valid) error = entry.validate ? ajv.errorsText(entry.validate.errors) : "no schema";
  } catch (e) {
    error = `not JSON: ${e.message}`;
  }
  out.messages.push({
    topic: entry.channel.topic,
    log_time_ns: timestamp.toString(),
    time_before_ns: lastTime,
    data: bytes.toString("utf8"),
    valid,
    error,
  });
  if (notifyAfter && out.messages.length === Number(notifyAfter)) {
    process.stdout.write(`received ${out.messages.length}\n`);
  }
});
client.on("close", () => { out.closed = true; finish(); });
