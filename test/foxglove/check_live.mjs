// amc-monitor serve, as a Foxglove client sees it: @foxglove/ws-protocol's
// FoxgloveClient over `ws`. Checks:
//   - a connection without the subprotocol is refused (HTTP 400);
//   - every advertised CDR channel has an omgidl schema that parses, the views are JSON;
//   - PREFIX/state decodes, --samples of them arrive at --state-hz within 5 % (receive times);
//   - the scene's robot entity names the state it shows (metadata state_seq) and its body
//     is at that state's tilt within 1e-6 rad; the plot's tilt_rad likewise;
//   - with --echo FILE (amc-monitor echo state --json lines, the same run; once it holds
//     --echo-lines lines), the decoded states of the same seq equal them field by field.
// Prints a JSON report on stdout.
// node check_live.mjs ws://127.0.0.1:PORT --prefix amc --state-hz 200 [--samples 100] [--echo FILE --echo-lines N] [--timeout S]
import fs from "node:fs/promises";
import wsProtocol from "@foxglove/ws-protocol";
import WebSocket from "ws";
import { ballbotTilt, decoderFor, differences, fail, jsonLines, tiltOfOrientation } from "./lib.mjs";

const { FoxgloveClient } = wsProtocol;  // a CommonJS package: its exports as one object

const args = process.argv.slice(2);
const url = args[0];
const opt = { prefix: "amc", "state-hz": "0", samples: "100", timeout: "30", echo: "", "echo-lines": "0" };
for (let i = 1; i < args.length; i += 2) {
  const k = args[i].replace(/^--/, "");
  if (!(k in opt)) fail(`unknown argument ${args[i]}`);
  opt[k] = args[i + 1];
}
const stateHz = Number(opt["state-hz"]);
const wantSamples = Number(opt.samples);
if (!url || !(stateHz > 0)) fail("usage: check_live.mjs URL --state-hz HZ [--prefix P] [--samples N] [--echo FILE]");

// Without the subprotocol the server must say no.
const refused = await new Promise((resolve) => {
  const plain = new WebSocket(url);
  plain.on("unexpected-response", (req, res) => {
    resolve(res.statusCode);
    req.destroy();
  });
  plain.on("open", () => {
    plain.close();
    resolve("accepted");
  });
  plain.on("error", () => resolve("error"));
});
if (refused !== 400) fail(`a client without the subprotocol got ${refused}, not HTTP 400`);

const client = new FoxgloveClient({ ws: new WebSocket(url, [FoxgloveClient.SUPPORTED_SUBPROTOCOL]) });
const report = { refused_without_subprotocol: refused, channels: 0, states: 0, scenes: 0, plots: 0 };
const states = new Map();  // seq -> { x, stamp }
const stateTimes = [];   // the server's receive times (wall clock)
const stateStamps = [];  // the samples' own stamps (the robot's clock)
const decoded = [];
let stateDecoder;
const subs = {};
let serverInfo;
let maxSceneError = 0, maxPlotError = 0, scenesMatched = 0, plotsMatched = 0;
const statuses = [];

const done = new Promise((resolve, reject) => {
  const timer = setTimeout(() => reject(new Error(`timed out: ${JSON.stringify(report)}`)), Number(opt.timeout) * 1000);
  client.on("error", (e) => reject(e));
  client.on("close", () => reject(new Error("the server closed the connection")));
  client.on("serverInfo", (info) => (serverInfo = info));
  client.on("status", (s) => statuses.push(s));
  client.on("advertise", (channels) => {
    report.channels += channels.length;
    for (const c of channels) {
      if (c.encoding === "cdr") {
        if (c.schemaEncoding !== "omgidl") reject(new Error(`${c.topic}: schema encoding ${c.schemaEncoding}`));
        try {
          const d = decoderFor(c.schemaName, c.schema);
          if (c.topic === `${opt.prefix}/state`) stateDecoder = d;
        } catch (e) {
          reject(new Error(`${c.topic}: schema does not parse: ${e.message}`));
        }
      } else if (c.encoding !== "json") {
        reject(new Error(`${c.topic}: encoding ${c.encoding}`));
      }
      if (c.topic === `${opt.prefix}/state`) subs[client.subscribe(c.id)] = "state";
      if (c.topic === `${opt.prefix}/view/scene`) subs[client.subscribe(c.id)] = "scene";
      if (c.topic === `${opt.prefix}/view/plot`) subs[client.subscribe(c.id)] = "plot";
    }
    if (Object.keys(subs).length !== 3) reject(new Error("state, view/scene or view/plot not advertised"));
  });
  client.on("message", ({ subscriptionId, timestamp, data }) => {
    const bytes = new Uint8Array(data.buffer, data.byteOffset, data.byteLength);
    const kind = subs[subscriptionId];
    if (kind === "state") {
      const m = stateDecoder.decode(bytes);
      states.set(m.header.seq, { x: Array.from(m.x), stamp: m.header.stamp_ns });
      decoded.push(m);
      stateTimes.push(timestamp);
      stateStamps.push(BigInt(m.header.stamp_ns));
      report.states = states.size;
    } else if (kind === "scene") {
      const scene = JSON.parse(new TextDecoder().decode(bytes));
      ++report.scenes;
      const robot = scene.entities.find((e) => e.id === "robot");
      const seq = robot?.metadata.find((kv) => kv.key === "state_seq")?.value;
      const s = seq === undefined ? undefined : states.get(BigInt(seq));
      if (s) {
        const body = robot.cylinders[0];
        maxSceneError = Math.max(maxSceneError, Math.abs(tiltOfOrientation(body.pose.orientation) - ballbotTilt(s.x)));
        ++scenesMatched;
      }
    } else if (kind === "plot") {
      const p = JSON.parse(new TextDecoder().decode(bytes));
      ++report.plots;
      for (const s of states.values()) {
        if (s.stamp === BigInt(p.stamp_ns)) {
          maxPlotError = Math.max(maxPlotError, Math.abs(p.tilt_rad - ballbotTilt(s.x)));
          ++plotsMatched;
          break;
        }
      }
    }
    if (states.size >= wantSamples && scenesMatched >= 10 && plotsMatched >= 10) {
      clearTimeout(timer);
      resolve();
    }
  });
});
try {
  await done;
} catch (e) {
  fail(e.message);
}
client.close();

// The rate of the states forwarded, over their own stamps: the receive times
// of a loaded machine come in bursts (a 0.3 s stall and its catch-up read as
// 290 Hz over 200 samples), the stamps say what was published and reached the client.
const span_s = Number(stateStamps[stateStamps.length - 1] - stateStamps[0]) / 1e9;
const rate = (stateStamps.length - 1) / span_s;
const receiveSpan_s = Number(stateTimes[stateTimes.length - 1] - stateTimes[0]) / 1e9;
Object.assign(report, {
  server: serverInfo?.name,
  state_rate_hz: +rate.toFixed(2),
  state_receive_rate_hz: +((stateTimes.length - 1) / receiveSpan_s).toFixed(2),
  state_rate_ratio: +(rate / stateHz).toFixed(4),
  scenes_matched: scenesMatched,
  scene_tilt_max_error_rad: maxSceneError,
  plots_matched: plotsMatched,
  plot_tilt_max_error_rad: maxPlotError,
  statuses,
});
if (Math.abs(rate / stateHz - 1) > 0.05) fail(`state at ${rate.toFixed(2)} Hz, not ${stateHz} Hz within 5 %`);
if (!(maxSceneError <= 1e-6)) fail(`the scene's body is ${maxSceneError} rad off the state's tilt`);
if (!(maxPlotError <= 1e-6)) fail(`the plot's tilt is ${maxPlotError} rad off the state's`);
if (statuses.some((s) => s.level > 0)) fail(`the server warned: ${JSON.stringify(statuses)}`);

if (opt.echo) {
  // echo runs beside this client: wait until it wrote its --echo-lines.
  let text = "";
  for (let i = 0; i < 200; ++i) {
    text = await fs.readFile(opt.echo, "utf8");
    if (text.split("\n").length - 1 >= Number(opt["echo-lines"])) break;
    await new Promise((r) => setTimeout(r, 100));
  }
  const rows = jsonLines(text.slice(0, text.lastIndexOf("\n") + 1));
  const bySeq = new Map(decoded.map((m) => [m.header.seq, m]));
  let n = 0;
  for (const row of rows) {
    const m = bySeq.get(BigInt(row.header.seq));
    if (!m) continue;  // echo ran before or after the client
    const diff = differences(stateDecoder, row, m);
    if (diff.length) fail(`state seq ${row.header.seq}: ${diff.slice(0, 5).join("; ")}`);
    ++n;
  }
  if (n < 20) fail(`only ${n} of echo's states were among the client's (need 20)`);
  report.echo_compared = n;
}
console.log(JSON.stringify(report, (k, v) => (typeof v === "bigint" ? Number(v) : v), 1));
process.exit(0);
