// Independent reader for mcap_test: reads an MCAP file with the @mcap/core npm package (both
// the streaming reader, which checks the chunk and data CRCs, and the indexed reader, which uses
// the summary and message indexes) and prints what it found as JSON.
"use strict";
const fs = require("fs");
const { McapStreamReader, McapIndexedReader } = require("@mcap/core");

async function main() {
  const bytes = fs.readFileSync(process.argv[2]);
  const stream = new McapStreamReader({ validateCrcs: true });
  stream.append(bytes);
  const counts = {};
  let streamed = 0;
  let firstData = null;
  const channels = {};
  for (let rec; (rec = stream.nextRecord()); ) {
    if (rec.type === "Channel") channels[rec.id] = rec.topic;
    if (rec.type === "Message") {
      streamed += 1;
      const topic = channels[rec.channelId];
      counts[topic] = (counts[topic] || 0) + 1;
      if (firstData === null) firstData = Buffer.from(rec.data).toString("utf8");
    }
  }
  if (!stream.done()) throw new Error("stream reader did not reach the end magic");
  const readable = {
    size: async () => BigInt(bytes.length),
    read: async (offset, size) => bytes.subarray(Number(offset), Number(offset + size)),
  };
  const indexed = await McapIndexedReader.Initialize({ readable });
  let indexedCount = 0;
  let lastTime = -1n;
  let ordered = true;
  for await (const m of indexed.readMessages()) {
    indexedCount += 1;
    if (m.logTime < lastTime) ordered = false;
    lastTime = m.logTime;
  }
  console.log(JSON.stringify({
    streamed, indexed: indexedCount, ordered, counts, firstData,
    chunks: indexed.chunkIndexes.length,
    statistics_messages: Number(indexed.statistics ? indexed.statistics.messageCount : -1),
  }));
}
main().catch((e) => { console.error(String(e && e.stack || e)); process.exit(2); });
