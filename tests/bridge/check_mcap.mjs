// Reads a run log of fivebar-logd with the MCAP project's own TypeScript reader: McapIndexedReader
// (@mcap/core) through the file's summary, chunks decompressed by @mcap/support, CRCs checked;
// the data section's CRC is checked with node's zlib; the messages of --topic are decoded from their channel's omgidl schema with
// @foxglove/omgidl-serialization.
// Usage: node check_mcap.mjs --file FILE.mcap --topic fivebar/joint_state --out DECODED.jsonl
// Prints one JSON summary line; DECODED gets one JSON line per decoded message of the topic.
// Exit status 1 when the file cannot be read.
import fs from "node:fs";
import { parseArgs } from "node:util";
import zlib from "node:zlib";

import { parseIDL } from "@foxglove/omgidl-parser";
import { MessageReader } from "@foxglove/omgidl-serialization";
import { McapIndexedReader } from "@mcap/core";
import { loadDecompressHandlers } from "@mcap/support";

const { values: args } = parseArgs({
  options: { file: { type: "string" }, topic: { type: "string" }, out: { type: "string" } },
});

/// The IReadable McapIndexedReader reads through: a file handle.
async function fileReadable(path) {
  const handle = await fs.promises.open(path, "r");
  const { size } = await handle.stat();
  return {
    handle,
    size: async () => BigInt(size),
    read: async (offset, length) => {
      const buffer = new Uint8Array(Number(length));
      await handle.read(buffer, 0, buffer.length, Number(offset));
      return buffer;
    },
  };
}

/// JSON with bigints as decimal strings (timestamps in ns, int64 fields), typed arrays (the IDL's
/// fixed arrays) as arrays.
const text = (value) =>
  JSON.stringify(value, (_, v) =>
    typeof v === "bigint" ? v.toString() : ArrayBuffer.isView(v) ? Array.from(v) : v,
  );

try {
  const readable = await fileReadable(args.file);
  const reader = await McapIndexedReader.Initialize({
    readable,
    decompressHandlers: await loadDecompressHandlers(),
  });
  const channels = [...reader.channelsById.values()].map((channel) => {
    const schema = reader.schemasById.get(channel.schemaId);
    return {
      id: channel.id,
      topic: channel.topic,
      messageEncoding: channel.messageEncoding,
      schemaName: schema?.name ?? "",
      schemaEncoding: schema?.encoding ?? "",
      count: reader.statistics?.channelMessageCounts.get(channel.id) ?? 0n,
    };
  });
  const metadata = {};
  for await (const record of reader.readMetadata({ name: "fivebar" })) {
    for (const [key, value] of record.metadata) metadata[key] = value;
  }
  const read = {};
  const decoders = new Map();
  const out = fs.createWriteStream(args.out);
  let lastTime = -1n;
  let outOfOrder = 0;
  for await (const message of reader.readMessages({ validateCrcs: true })) {
    const channel = reader.channelsById.get(message.channelId);
    read[channel.topic] = (read[channel.topic] ?? 0) + 1;
    if (message.logTime < lastTime) ++outOfOrder;
    lastTime = message.logTime;
    if (channel.topic !== args.topic) continue;
    if (!decoders.has(channel.id)) {
      const schema = reader.schemasById.get(channel.schemaId);
      decoders.set(
        channel.id,
        new MessageReader(schema.name, parseIDL(new TextDecoder().decode(schema.data))),
      );
    }
    out.write(text(decoders.get(channel.id).readMessage(message.data)) + "\n");
  }
  await new Promise((resolve) => out.end(resolve));
  // Data End's CRC of every byte before it, which the reader keeps but does not check.
  const dataSection = await readable.read(0n, reader.dataEndOffset);
  const dataSectionCrcOk =
    reader.dataSectionCrc !== undefined && zlib.crc32(dataSection) === reader.dataSectionCrc;
  await readable.handle.close();
  console.log(
    text({
      profile: reader.header.profile,
      library: reader.header.library,
      statistics: {
        messageCount: reader.statistics?.messageCount,
        channelCount: reader.statistics?.channelCount,
        chunkCount: reader.statistics?.chunkCount,
        metadataCount: reader.statistics?.metadataCount,
        messageStartTime: reader.statistics?.messageStartTime,
        messageEndTime: reader.statistics?.messageEndTime,
      },
      chunkIndexes: reader.chunkIndexes.length,
      compression: [...new Set(reader.chunkIndexes.map((chunk) => chunk.compression))],
      channels,
      metadata,
      read,
      outOfOrder,
      dataSectionCrcOk,
    }),
  );
} catch (error) {
  console.error(`${args.file}: ${error.stack ?? error}`);
  process.exit(1);
}
