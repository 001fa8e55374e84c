#!/usr/bin/env node
// Decode every message of a rosbag2 MCAP file with the libraries Foxglove uses:
// @mcap/core (records, chunk CRCs), @foxglove/rosmsg (ros2msg schema text, ros2: true) and
// @foxglove/rosmsg2-serialization (CDR MessageReader); zstd chunks through @foxglove/wasm-zstd.
//
// Usage: node bagcheck.js FILE.mcap
// Prints one JSON object: {"complete": bool, "topics": {topic: {"type", "count"}},
// "errors": [...]} (the first failure of each kind and topic); exits 1 when any schema or
// message fails to parse, a message leaves more than CDR's alignment padding (3 bytes) unread,
// or the file does not end with its footer; 2 on a usage error.
'use strict';

const fs = require('fs');
const { McapStreamReader } = require('@mcap/core');
const { parse } = require('@foxglove/rosmsg');
const { MessageReader } = require('@foxglove/rosmsg2-serialization');
const zstd = require('@foxglove/wasm-zstd');

const MAX_PADDING = 3;

async function main(argv) {
  if (argv.length !== 1) {
    process.stderr.write('usage: bagcheck.js FILE.mcap\n');
    return 2;
  }
  await zstd.isLoaded;
  const reader = new McapStreamReader({
    validateCrcs: true,
    decompressHandlers: { zstd: (data, size) => zstd.decompress(data, Number(size)) },
  });
  reader.append(fs.readFileSync(argv[0]));
  const schemas = new Map();    // schema id -> {name, reader | error}
  const channels = new Map();   // channel id -> {topic, schemaId}
  const topics = {};
  const errors = [];
  const seen = new Set();
  const fail = (key, text) => {
    if (!seen.has(key)) {
      seen.add(key);
      errors.push(text);
    }
  };
  let record;
  try {
    while ((record = reader.nextRecord()) !== undefined) {
      if (record.type === 'Header' && record.profile !== 'ros2') {
        fail('profile', `profile is ${JSON.stringify(record.profile)}, not ros2`);
      } else if (record.type === 'Schema') {
        const entry = { name: record.name };
        try {
          if (record.encoding !== 'ros2msg') {
            throw new Error(`schema encoding ${record.encoding}`);
          }
          const text = new TextDecoder().decode(record.data);
          entry.reader = new MessageReader(parse(text, { ros2: true }));
        } catch (exc) {
          entry.error = exc.message;
          fail(`schema ${record.name}`, `schema ${record.name}: ${exc.message}`);
        }
        schemas.set(record.id, entry);
      } else if (record.type === 'Channel') {
        channels.set(record.id, record);
        const schema = schemas.get(record.schemaId);
        topics[record.topic] = topics[record.topic] ||
          { type: schema ? schema.name : '', count: 0 };
        if (record.messageEncoding !== 'cdr') {
          fail(`encoding ${record.topic}`,
            `${record.topic}: message encoding ${record.messageEncoding}`);
        }
      } else if (record.type === 'Message') {
        const channel = channels.get(record.channelId);
        const schema = channel && schemas.get(channel.schemaId);
        const topic = channel ? channel.topic : `channel ${record.channelId}`;
        if (!schema || !schema.reader) {
          fail(`noschema ${topic}`, `${topic}: messages without a usable schema`);
          continue;
        }
        try {
          schema.reader.readMessage(record.data);
          const left = record.data.byteLength - schema.reader.lastReadByteLength();
          if (left > MAX_PADDING) {
            throw new Error(`${left} bytes left after the message`);
          }
          topics[topic].count += 1;
        } catch (exc) {
          topics[topic].failed = (topics[topic].failed || 0) + 1;
          fail(`decode ${topic}`, `${topic} message ${record.sequence}: ${exc.message}`);
        }
      }
    }
  } catch (exc) {
    fail('mcap', `MCAP: ${exc.message}`);
  }
  const complete = reader.done();
  if (!complete) {
    fail('footer', 'the file does not end with a valid footer');
  }
  process.stdout.write(JSON.stringify({ complete, topics, errors }) + '\n');
  return errors.length ? 1 : 0;
}

main(process.argv.slice(2)).then((code) => { process.exitCode = code; }, (exc) => {
  process.stderr.write(`bagcheck: ${exc.message}\n`);
  process.exitCode = 1;
});
