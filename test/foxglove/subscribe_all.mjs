// A Foxglove client that subscribes to every channel amc-monitor serve
// advertises and counts what arrives for a while: the load of a viewer that
// shows everything (tools/foxglove/overhead.sh). Prints a JSON line.
// node subscribe_all.mjs ws://127.0.0.1:PORT SECONDS
import wsProtocol from "@foxglove/ws-protocol";
import WebSocket from "ws";

const { FoxgloveClient } = wsProtocol;
const [url, seconds = "10"] = process.argv.slice(2);
const client = new FoxgloveClient({ ws: new WebSocket(url, [FoxgloveClient.SUPPORTED_SUBPROTOCOL]) });
let messages = 0, bytes = 0, channels = 0;
client.on("advertise", (list) => {
  for (const c of list) client.subscribe(c.id);
  channels += list.length;
});
client.on("message", ({ data }) => {
  ++messages;
  bytes += data.byteLength;
});
client.on("error", (e) => {
  console.error(`subscribe_all: ${e.message ?? e}`);
  process.exit(1);
});
setTimeout(() => {
  console.log(JSON.stringify({ channels, messages, bytes, seconds: Number(seconds) }));
  client.close();
  process.exit(0);
}, Number(seconds) * 1000);
