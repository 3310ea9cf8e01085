// A recording whose recorder was SIGKILLed: no summary, no footer, but a stream reader reads every
// complete chunk (flushed at least every second) without an error.
// Usage: node check_killed.mjs RECORDING.mcap MIN_MESSAGES
import { McapStreamReader } from "@mcap/core";
import { decompress } from "fzstd";
import { readFileSync } from "node:fs";

const [file, minText] = process.argv.slice(2);
const bytes = readFileSync(file);
const stream = new McapStreamReader({ decompressHandlers: { zstd: (b, s) => decompress(b, new Uint8Array(Number(s))) } });
stream.append(bytes);
let messages = 0, chunks = 0;
for (let r; (r = stream.nextRecord());) {
  if (r.type === "Message") messages++;
  if (r.type === "Footer") throw new Error("a killed recorder cannot have written a footer");
}
console.log(`${bytes.length} bytes, ${messages} messages readable, stream done: ${stream.done()}`);
if (messages < Number(minText)) {
  console.log(`FAIL: fewer than ${minText} messages`);
  process.exit(1);
}
console.log("the killed recording is readable up to its last flush");
