// Checks a TrackStation log with a reader that is not ours: @mcap/core (npm), both its stream reader
// (every record, CRCs validated) and its indexed reader (footer, summary, Statistics).
//
//   node validate_mcap.mjs NODE_DIR LOG.mcap [TOPIC=COUNT ...] [TOPIC>=COUNT ...]
//
// NODE_DIR is where `npm install @mcap/core` was run. Exit 0 when valid, 1 with a reason otherwise.
import { createRequire } from "node:module";
import { readFileSync } from "node:fs";
import path from "node:path";

const [nodeDir, logPath, ...expectations] = process.argv.slice(2);
const require = createRequire(path.join(path.resolve(nodeDir), "package.json"));
const { McapStreamReader, McapIndexedReader } = require("@mcap/core");

function fail(text) {
  console.error(`validate_mcap: ${logPath}: ${text}`);
  process.exit(1);
}

const bytes = new Uint8Array(readFileSync(logPath));
const topics = [
  "/trackstation/header",
  "/trackstation/telemetry",
  "/trackstation/link/raw",
  "/trackstation/events",
  "/trackstation/link/stats",
];

// 1. Stream reader: every record in order, CRCs checked.
const stream = new McapStreamReader({ validateCrcs: true });
stream.append(bytes);
const schemas = new Map();
const channels = new Map();
const counts = new Map();
let header = null;
let dataEnd = null;
let footer = null;
for (let record; (record = stream.nextRecord()); ) {
  switch (record.type) {
    case "Header":
      header = record;
      break;
    case "Schema":
      schemas.set(record.id, record);
      break;
    case "Channel":
      channels.set(record.id, record);
      break;
    case "Message": {
      const channel = channels.get(record.channelId);
      if (!channel) fail(`message on unknown channel ${record.channelId}`);
      try {
        JSON.parse(new TextDecoder().decode(record.data));
      } catch (e) {
        fail(`message ${record.sequence} on ${channel.topic} is not JSON: ${e}`);
      }
      counts.set(channel.topic, (counts.get(channel.topic) ?? 0) + 1);
      break;
    }
    case "DataEnd":
      dataEnd = record;
      break;
    case "Footer":
      footer = record;
      break;
    default:
      break;
  }
}
if (!stream.done()) fail(`the stream reader stopped before the end (${stream.bytesRemaining()} bytes left)`);
if (!header || header.profile !== "trackstation") fail("no Header record with profile 'trackstation'");
if (!dataEnd || dataEnd.dataSectionCrc === 0) fail("no DataEnd with a data-section CRC");
if (!footer) fail("no Footer");
// The data section's CRC (DataEnd: CRC-32 of every byte before it; DataEnd is the 13-byte record
// just before the summary). Computed here, independently of both writer and reader.
const crcTable = Array.from({ length: 256 }, (_, n) => {
  let c = n;
  for (let k = 0; k < 8; k++) c = c & 1 ? 0xedb88320 ^ (c >>> 1) : c >>> 1;
  return c >>> 0;
});
function crc32(data) {
  let c = 0xffffffff;
  for (const b of data) c = crcTable[(c ^ b) & 0xff] ^ (c >>> 8);
  return (c ^ 0xffffffff) >>> 0;
}
const dataEndOffset = Number(footer.summaryStart) - 13;
if (bytes[dataEndOffset] !== 0x0f) fail(`no DataEnd record just before the summary (byte ${dataEndOffset})`);
if (crc32(bytes.subarray(0, dataEndOffset)) !== dataEnd.dataSectionCrc) fail("the data section's CRC does not match");
for (const topic of topics) {
  const channel = [...channels.values()].find((c) => c.topic === topic);
  if (!channel) fail(`no channel ${topic}`);
  if (channel.messageEncoding !== "json") fail(`${topic}: message encoding ${channel.messageEncoding}`);
  const schema = schemas.get(channel.schemaId);
  if (!schema || schema.encoding !== "jsonschema") fail(`${topic}: no jsonschema schema`);
  JSON.parse(new TextDecoder().decode(schema.data));
}

// 2. Indexed reader: footer, summary section and Statistics.
const indexed = await McapIndexedReader.Initialize({
  readable: {
    size: async () => BigInt(bytes.length),
    read: async (offset, length) => bytes.subarray(Number(offset), Number(offset + length)),
  },
});
const stats = indexed.statistics;
if (!stats) fail("the indexed reader found no Statistics");
const total = [...counts.values()].reduce((a, b) => a + b, 0);
if (Number(stats.messageCount) !== total) fail(`Statistics: ${stats.messageCount} messages, ${total} read`);
if (indexed.channelsById.size !== topics.length) fail(`summary: ${indexed.channelsById.size} channels`);
for (const [id, count] of stats.channelMessageCounts) {
  const topic = indexed.channelsById.get(id)?.topic;
  if (Number(count) !== (counts.get(topic) ?? 0)) fail(`Statistics: ${topic}: ${count}, read ${counts.get(topic)}`);
}

// 3. The caller's expectations.
for (const e of expectations) {
  const m = /^(.+?)(>=|=)(\d+)$/.exec(e);
  if (!m) fail(`bad expectation '${e}'`);
  const n = counts.get(m[1]) ?? 0;
  if (m[2] === "=" ? n !== Number(m[3]) : n < Number(m[3])) fail(`${m[1]}: ${n} messages, expected ${m[2]}${m[3]}`);
}
console.log(
  `validate_mcap: ${logPath}: valid MCAP (@mcap/core): ${total} messages; ` +
    topics.map((t) => `${t} ${counts.get(t) ?? 0}`).join(", "),
);
