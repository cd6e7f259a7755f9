// An independent client of thermomap's live server: @foxglove/ws-protocol's FoxgloveClient over
// the `ws` WebSocket, as Foxglove connects. Subscribes to every advertised channel, decodes the
// map (foxglove.PointCloud: base64 points of point_stride bytes) and the anomalies
// (foxglove.SceneUpdate), and prints one JSON line when the map holds the expected voxels (or at
// the timeout): {channels, voxels, anomalies: [{id, kind, max}], pointsWithTemperature, seconds}.
//   node live_client.js ws://127.0.0.1:PORT/ EXPECTED_VOXELS [TIMEOUT_S] [--garbage]
// --garbage also sends malformed and unknown messages first (the server must ignore them).
"use strict";
const { FoxgloveClient } = require("@foxglove/ws-protocol");
const WebSocket = require("ws");

const [url, expected, timeoutS = "60"] = process.argv.slice(2);
const garbage = process.argv.includes("--garbage");
const started = Date.now();
const ws = new WebSocket(url, [FoxgloveClient.SUPPORTED_SUBPROTOCOL]);
const client = new FoxgloveClient({ ws });
const bySubscription = new Map();
const result = { channels: [], voxels: 0, pointsWithTemperature: 0, anomalies: null, serverInfo: null, seconds: 0 };

function finish(code) {
  result.seconds = (Date.now() - started) / 1000;
  console.log(JSON.stringify(result));
  client.close();
  process.exit(code);
}

client.on("serverInfo", (info) => { result.serverInfo = info.name; });
client.on("advertise", (channels) => {
  if (garbage) {
    ws.send("not json at all");
    ws.send(JSON.stringify({ op: "advertise", channels: [] }));
    ws.send(JSON.stringify({ op: "subscribe", subscriptions: [{ id: "x", channelId: 999 }] }));
    ws.send(Buffer.from([2, 0, 0, 0, 0, 1, 2, 3]));
  }
  for (const c of channels) {
    result.channels.push({ topic: c.topic, schemaName: c.schemaName, encoding: c.encoding });
    bySubscription.set(client.subscribe(c.id), c);
  }
});
client.on("message", ({ subscriptionId, data }) => {
  const channel = bySubscription.get(subscriptionId);
  const msg = JSON.parse(new TextDecoder().decode(data));
  if (channel.schemaName === "foxglove.PointCloud") {
    const bytes = Buffer.from(msg.data, "base64");
    const temperature = msg.fields.find((f) => f.name === "temperature");
    const x = msg.fields.find((f) => f.name === "x");
    for (let off = 0; off + msg.point_stride <= bytes.length; off += msg.point_stride) {
      if (!Number.isFinite(bytes.readFloatLE(off + x.offset))) result.badPoints = (result.badPoints || 0) + 1;
      ++result.voxels;
      if (Number.isFinite(bytes.readFloatLE(off + temperature.offset))) ++result.pointsWithTemperature;
    }
  } else if (channel.schemaName === "foxglove.SceneUpdate") {
    result.anomalies = msg.entities.map((e) => {
      const meta = Object.fromEntries(e.metadata.map((m) => [m.key, m.value]));
      return { id: Number(e.id.replace("anomaly-", "")), kind: meta.kind, max: Number(meta.max_temperature_C), cubes: e.cubes.length };
    });
  }
  if (result.voxels >= Number(expected) && result.anomalies !== null && result.channels.length > 0) finish(0);
});
client.on("error", (e) => { result.error = String(e && e.message ? e.message : e); finish(2); });
client.on("close", () => finish(result.voxels >= Number(expected) ? 0 : 3));
setTimeout(() => finish(4), Number(timeoutS) * 1000);
