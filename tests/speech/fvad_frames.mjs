// Prints WebRTC's voice-activity decision for each 10 ms frame of a 16-bit
// mono WAV at 8, 16, 32 or 48 kHz, as one line of 0s and 1s:
//   node fvad_frames.mjs FILE.wav [MODE]
// MODE 0 (least aggressive) to 3; default 2.
import fs from "node:fs";
import fvad from "@echogarden/fvad-wasm";

const [file, modeText = "2"] = process.argv.slice(2);
const bytes = fs.readFileSync(file);
if (bytes.toString("ascii", 0, 4) !== "RIFF" || bytes.toString("ascii", 8, 12) !== "WAVE") {
  throw new Error(file + ": not a WAV file");
}
let rate = 0, channels = 0, bits = 0, data = null;
for (let at = 12; at + 8 <= bytes.length;) {
  const id = bytes.toString("ascii", at, at + 4);
  const size = bytes.readUInt32LE(at + 4);
  if (id === "fmt ") {
    channels = bytes.readUInt16LE(at + 10);
    rate = bytes.readUInt32LE(at + 12);
    bits = bytes.readUInt16LE(at + 22);
  } else if (id === "data") {
    data = bytes.subarray(at + 8, at + 8 + size);
  }
  at += 8 + size + (size % 2);
}
if (channels !== 1 || bits !== 16 || data === null) throw new Error(file + ": not 16-bit mono");
const m = await fvad();
const vad = m._fvad_new();
if (m._fvad_set_mode(vad, Number(modeText)) !== 0) throw new Error("bad mode " + modeText);
if (m._fvad_set_sample_rate(vad, rate) !== 0) throw new Error(file + ": rate " + rate + " not supported");
const frame = rate / 100;
const pointer = m._malloc(frame * 2);
const samples = new Int16Array(data.buffer, data.byteOffset, Math.floor(data.length / 2));
let out = "";
for (let at = 0; at + frame <= samples.length; at += frame) {
  m.HEAP16.set(samples.subarray(at, at + frame), pointer >> 1);
  const decision = m._fvad_process(vad, pointer, frame);
  if (decision < 0) throw new Error("fvad_process failed");
  out += decision ? "1" : "0";
}
m._free(pointer);
m._fvad_free(vad);
process.stdout.write(out + "\n");
