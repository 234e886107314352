// An MCAP recording of amc-monitor record or amc-experiment, read with
// @mcap/core (the indexed reader: summary, chunk indexes, zstd chunks) and
// every message decoded with its channel's own schema. Checks:
//   - every channel: message encoding cdr with an omgidl schema named as the DDS type, that
//     parses, or json with a jsonschema schema that is JSON (the views);
//   - the topics of --expect are channels;
//   - every message decodes (and the whole payload is used);
//   - per topic of --rates (topic: Hz, from amc-monitor hz during the recording), the count
//     within 1 % (at least one message) of rate x its span (first to last log time, plus one period);
//   - the samples of --echo (amc-monitor echo TOPIC --json lines, the same run) equal the
//     decoded messages of the same seq, field by field.
// Prints a JSON report on stdout.
// node check_mcap.mjs FILE.mcap --expect a,b --rates FILE.json --echo TOPIC=FILE.jsonl [--echo ...]
import fs from "node:fs/promises";
import { McapIndexedReader } from "@mcap/core";
import { decompress as zstdDecompress } from "fzstd";
import { decoderFor, differences, fail, jsonLines } from "./lib.mjs";

const args = process.argv.slice(2);
const file = args[0];
const expect = [];
let rates = {};
const echoes = [];
for (let i = 1; i < args.length; i += 2) {
  if (args[i] === "--expect") expect.push(...args[i + 1].split(",").filter((s) => s));
  else if (args[i] === "--rates") rates = JSON.parse(await fs.readFile(args[i + 1], "utf8"));
  else if (args[i] === "--echo") {
    const [topic, path] = args[i + 1].split("=");
    echoes.push({ topic, rows: jsonLines(await fs.readFile(path, "utf8")) });
  } else fail(`unknown argument ${args[i]}`);
}
if (!file) fail("usage: check_mcap.mjs FILE.mcap [--expect A,B] [--rates FILE] [--echo TOPIC=FILE]");

const handle = await fs.open(file, "r");
const readable = {
  size: async () => BigInt((await handle.stat()).size),
  read: async (offset, size) => {
    const buffer = new Uint8Array(Number(size));
    const { bytesRead } = await handle.read(buffer, 0, Number(size), Number(offset));
    if (bytesRead !== Number(size)) throw new Error(`short read at ${offset}`);
    return buffer;
  },
};
const compressions = new Set();
const reader = await McapIndexedReader.Initialize({
  readable,
  decompressHandlers: {
    zstd: (buffer, size) => {
      compressions.add("zstd");
      const out = zstdDecompress(buffer);
      if (BigInt(out.length) !== size) throw new Error(`zstd chunk: ${out.length} bytes, the index says ${size}`);
      return out;
    },
  },
});

const report = { channels: {}, chunks: reader.chunkIndexes.length, compressions: [], metadata: {} };
const decoders = new Map();
for (const [id, channel] of reader.channelsById) {
  const schema = reader.schemasById.get(channel.schemaId);
  if (!schema) fail(`channel ${channel.topic}: no schema`);
  const text = new TextDecoder().decode(schema.data);
  if (channel.messageEncoding === "json") {
    if (schema.encoding !== "jsonschema") fail(`channel ${channel.topic}: schema encoding ${schema.encoding}`);
    try {
      JSON.parse(text);
    } catch (e) {
      fail(`channel ${channel.topic}: its JSON Schema is not JSON: ${e.message}`);
    }
    decoders.set(id, { json: true, decode: (bytes) => JSON.parse(new TextDecoder().decode(bytes)) });
  } else {
    if (channel.messageEncoding !== "cdr") fail(`channel ${channel.topic}: message encoding ${channel.messageEncoding}`);
    if (schema.encoding !== "omgidl") fail(`channel ${channel.topic}: schema encoding ${schema.encoding}`);
    try {
      decoders.set(id, decoderFor(schema.name, text));
    } catch (e) {
      fail(`channel ${channel.topic}: schema ${schema.name} does not parse: ${e.message}`);
    }
  }
  report.channels[channel.topic] = { type: schema.name, messages: 0, first_ns: null, last_ns: null };
}
for (const t of expect) if (!(t in report.channels)) fail(`no channel for topic ${t} (channels: ${Object.keys(report.channels)})`);
for await (const m of reader.readMetadata()) report.metadata[m.name] = Object.fromEntries(m.metadata);

// Decoded samples of the echoed topics, by seq, to compare below.
const wanted = new Map(echoes.map((e) => [e.topic, new Map()]));
let messages = 0;
let lastLog = -1n;
for await (const m of reader.readMessages()) {
  const channel = reader.channelsById.get(m.channelId);
  const c = report.channels[channel.topic];
  let decoded;
  try {
    decoded = decoders.get(m.channelId).decode(m.data);
  } catch (e) {
    fail(`${channel.topic} message ${m.sequence}: does not decode: ${e.message}`);
  }
  if (m.logTime < lastLog) fail(`${channel.topic}: messages out of log-time order`);
  lastLog = m.logTime;
  const json = decoders.get(m.channelId).json === true;
  if (!json && decoded.header?.stamp_ns !== m.publishTime) fail(`${channel.topic}: publish time is not the header's stamp`);
  ++messages;
  ++c.messages;
  if (c.first_ns === null) c.first_ns = m.logTime;
  c.last_ns = m.logTime;
  const w = wanted.get(channel.topic);
  if (w) w.set(decoded.header.seq, decoded);
}
await handle.close();
report.messages = messages;
report.compressions = [...compressions];
if (reader.statistics && reader.statistics.messageCount !== BigInt(messages)) {
  fail(`the statistics count ${reader.statistics.messageCount} messages, the file holds ${messages}`);
}
if (!compressions.has("zstd")) fail("no zstd chunk");

// Counts against the rates amc-monitor hz measured.
report.rates = {};
for (const [topic, hz] of Object.entries(rates)) {
  const c = report.channels[topic];
  if (!c) fail(`no channel for ${topic}, whose rate hz measured`);
  const span_s = Number(c.last_ns - c.first_ns) / 1e9 + 1 / hz;
  const expected = hz * span_s;
  const ratio = c.messages / expected;
  report.rates[topic] = { hz, span_s: +span_s.toFixed(3), messages: c.messages, expected: +expected.toFixed(1), ratio: +ratio.toFixed(4) };
  // 1 %, or one message where 1 % is less (a 2 Hz topic holds 20 in 10 s).
  if (Math.abs(c.messages - expected) > Math.max(0.01 * expected, 1)) {
    fail(`${topic}: ${c.messages} messages over ${span_s.toFixed(3)} s, hz says ${hz} Hz: ${expected.toFixed(1)} (off by more than 1 %)`);
  }
}

// The echoed samples against the decoded ones.
report.compared = {};
for (const { topic, rows } of echoes) {
  const byseq = wanted.get(topic);
  const decoder = decoders.get([...reader.channelsById].find(([, ch]) => ch.topic === topic)?.[0]);
  if (!decoder) fail(`no channel for the echoed topic ${topic}`);
  let n = 0;
  for (const row of rows) {
    const d = byseq.get(BigInt(row.header.seq));
    if (!d) fail(`${topic}: echo's seq ${row.header.seq} is not in the recording`);
    const diff = differences(decoder, row, d);
    if (diff.length) fail(`${topic} seq ${row.header.seq}: ${diff.slice(0, 5).join("; ")}`);
    ++n;
  }
  report.compared[topic] = n;
}
console.log(JSON.stringify(report, (k, v) => (typeof v === "bigint" ? Number(v) : v), 1));
