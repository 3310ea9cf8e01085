// Reads a recording of a lockstep run with independent readers (@mcap/core, the omgidl parser and
// CDR decoder from npm) and checks it against the run: channels and schemas, every message each
// publisher counted, and payloads equal to what the monitor saw (its CSV, 17 significant digits).
// Usage: node check_recording.mjs RECORDING.mcap MONITOR.csv STEPS
import { McapIndexedReader, McapStreamReader } from "@mcap/core";
import { parseIDL } from "@foxglove/omgidl-parser";
import { MessageReader } from "@foxglove/omgidl-serialization";
import { decompress } from "fzstd";
import { readFileSync } from "node:fs";

const [file, csvFile, stepsText] = process.argv.slice(2);
const steps = Number(stepsText);
let failures = 0;
const check = (ok, what) => {
  console.log(`${ok ? "ok  " : "FAIL"} ${what}`);
  if (!ok) failures++;
};

const bytes = readFileSync(file);
const decompressHandlers = { zstd: (buffer, size) => decompress(buffer, new Uint8Array(Number(size))) };
const readable = { size: async () => BigInt(bytes.length), read: async (o, l) => bytes.subarray(Number(o), Number(o + l)) };
const reader = await McapIndexedReader.Initialize({ readable, decompressHandlers });

const types = {
  "hov/state": "VehicleState", "hov/reference": "Reference", "hov/current_estimate": "CurrentEstimate",
  "hov/speed_command": "SpeedCommand", "hov/wrench": "Wrench", "hov/thruster_command": "ThrusterCommand",
  "hov/thruster_health": "ThrusterHealth", "hov/diagnosis": "FaultDiagnosis", "hov/allocation_status": "AllocationStatus",
  "hov/component_status": "ComponentStatus",
};
const decoders = new Map();
const topics = new Set();
for (const [id, channel] of reader.channelsById) {
  const schema = reader.schemasById.get(channel.schemaId);
  topics.add(channel.topic);
  check(channel.messageEncoding === "cdr", `${channel.topic}: message encoding cdr`);
  check(schema.encoding === "omgidl" && schema.name === `hov::msg::${types[channel.topic]}`,
        `${channel.topic}: schema ${schema.name} (${schema.encoding})`);
  decoders.set(id, new MessageReader(schema.name, parseIDL(new TextDecoder().decode(schema.data))));
}
check(Object.keys(types).every((t) => topics.has(t)), `all ${Object.keys(types).length} topics have a channel`);

// Every message, through the chunk indexes, decoded.
const counts = {};
const byTopic = {};
const finalStatus = {};
for await (const m of reader.readMessages()) {
  const topic = reader.channelsById.get(m.channelId).topic;
  const sample = decoders.get(m.channelId).readMessage(m.data);
  counts[topic] = (counts[topic] ?? 0) + 1;
  (byTopic[topic] ??= []).push(sample);
  if (topic === "hov/component_status") finalStatus[sample.component_name] = sample;
}
console.log("messages per topic:", JSON.stringify(counts));
check(Number(reader.statistics.messageCount) === Object.values(counts).reduce((a, b) => a + b, 0),
      "statistics message count = messages read");
for (const t of ["hov/state", "hov/reference", "hov/current_estimate", "hov/speed_command", "hov/wrench",
                 "hov/thruster_command", "hov/allocation_status"]) {
  check(counts[t] === steps, `${t}: ${counts[t]} messages, one per step (${steps})`);
}
// The publishers' own counters (their last ComponentStatus, recorded too).
const out = (name) => Number(finalStatus[name]?.samples_out ?? -1);
const n = (t) => counts[t] ?? 0;
check(out("vehicle") === n("hov/state") + n("hov/thruster_health"), `vehicle wrote ${out("vehicle")}`);
check(out("reference") === n("hov/reference"), `reference wrote ${out("reference")}`);
check(out("observer") === n("hov/current_estimate"), `observer wrote ${out("observer")}`);
check(out("kinematics") === n("hov/speed_command"), `kinematics wrote ${out("kinematics")}`);
check(out("dynamics") === n("hov/wrench"), `dynamics wrote ${out("dynamics")}`);
check(out("allocator") === n("hov/allocation_status") + n("hov/thruster_command"), `allocator wrote ${out("allocator")}`);

// Payloads equal what the monitor joined (pose, thrust).
const lines = readFileSync(csvFile, "utf8").trim().split("\n");
const header = lines[0].split(",");
const rows = lines.slice(1).map((l) => l.split(",").map(Number));
const col = (name) => header.indexOf(name);
let poseMismatch = 0, thrustMismatch = 0;
for (const s of byTopic["hov/state"]) {
  const row = rows[Number(s.header.source_sequence)];
  ["x", "y", "z", "psi"].forEach((name, i) => { if (row[col(name)] !== s.pose[i]) poseMismatch++; });
}
for (const c of byTopic["hov/thruster_command"]) {
  const row = rows[Number(c.header.source_sequence)];
  for (let i = 0; i < c.thrust.length; i++) if (row[col(`T${i + 1}`)] !== c.thrust[i]) thrustMismatch++;
}
check(rows.length === steps, `monitor CSV has ${rows.length} steps`);
check(poseMismatch === 0, `every recorded pose equals the monitor's (${poseMismatch} differ)`);
check(thrustMismatch === 0, `every recorded thrust command equals the monitor's (${thrustMismatch} differ)`);

// A stream reader reads the same messages.
const stream = new McapStreamReader({ decompressHandlers });
stream.append(bytes);
let streamed = 0;
for (let r; (r = stream.nextRecord());) if (r.type === "Message") streamed++;
check(streamed === Number(reader.statistics.messageCount), `stream reader: ${streamed} messages`);

if (failures > 0) {
  console.log(`${failures} failure(s)`);
  process.exit(1);
}
console.log("the recording checks out");
