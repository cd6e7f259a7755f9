// Loads thermomap's live page in headless Chromium through the DevTools protocol (over `ws`),
// waits until the page holds the expected voxels, turns the camera around the map for 4 s (its
// frames per second while it moves), lets it rest, then prints one JSON line with what the page
// shows (voxels, anomaly list items, frames per second) and writes a screenshot.
//   node page_check.js URL EXPECTED_VOXELS SCREENSHOT.png [TIMEOUT_S]
"use strict";
const { spawn } = require("child_process");
const fs = require("fs");
const os = require("os");
const path = require("path");
const WebSocket = require("ws");

const [url, expected, shot, timeoutS = "90"] = process.argv.slice(2);
const profile = fs.mkdtempSync(path.join(os.tmpdir(), "thermomap-page-"));
const browser = spawn("chromium", ["--headless=new", "--no-sandbox", "--use-angle=swiftshader", "--enable-unsafe-swiftshader",
  "--no-first-run", `--user-data-dir=${profile}`, "--window-size=1200,800", "--remote-debugging-port=0", url],
  { stdio: ["ignore", "ignore", "pipe"] });
// Chromium is stopped and waited for before its profile goes: it writes there until it exits.
const done = (code, result) => {
  if (result) console.log(JSON.stringify(result));
  const finish = () => {
    try {
      fs.rmSync(profile, { recursive: true, force: true, maxRetries: 5 });
    } catch (e) {
      console.error(`page_check: left ${profile}: ${e.message}`);
    }
    process.exit(code);
  };
  if (browser.exitCode !== null || browser.signalCode !== null) return finish();
  browser.on("exit", finish);
  browser.kill("SIGKILL");
};
setTimeout(() => done(4, { error: "timeout" }), Number(timeoutS) * 1000);

let stderr = "";
browser.stderr.on("data", async (chunk) => {
  stderr += chunk;
  const m = stderr.match(/DevTools listening on ws:\/\/127\.0\.0\.1:(\d+)\//);
  if (!m || browser.started) return;
  browser.started = true;
  const port = m[1];
  let page = null;
  for (let i = 0; i < 100 && !page; ++i) {
    const list = await (await fetch(`http://127.0.0.1:${port}/json/list`)).json();
    page = list.find((t) => t.type === "page" && t.url.startsWith(url.split("?")[0]));
    if (!page) await new Promise((r) => setTimeout(r, 100));
  }
  if (!page) return done(3, { error: "no page target" });
  const ws = new WebSocket(page.webSocketDebuggerUrl);
  let id = 0;
  const pending = new Map();
  const call = (method, params = {}) => new Promise((resolve) => { pending.set(++id, resolve); ws.send(JSON.stringify({ id, method, params })); });
  ws.on("message", (data) => { const m = JSON.parse(data); if (m.id && pending.has(m.id)) { pending.get(m.id)(m.result); pending.delete(m.id); } });
  ws.on("open", async () => {
    const look = async () => (await call("Runtime.evaluate", { returnByValue: true, expression:
      "JSON.stringify({voxels: (window.thermomap||{}).voxels||0, anomalies: document.querySelectorAll('#anomalies li').length, " +
      "fps: (window.thermomap||{}).fps||0, status: (document.getElementById('status')||{}).textContent||''})" })).result.value || "{}";
    let state = JSON.parse(await look());
    while (!(state.voxels >= Number(expected))) { await new Promise((r) => setTimeout(r, 250)); state = JSON.parse(await look()); }
    await call("Runtime.evaluate", { expression: "document.getElementById('spin').click()" });
    await new Promise((r) => setTimeout(r, 4000));
    state = JSON.parse(await look());
    await call("Runtime.evaluate", { expression: "document.getElementById('spin').click()" });
    await new Promise((r) => setTimeout(r, 1500));  // at rest: the whole map drawn
    const png = await call("Page.captureScreenshot", { format: "png" });
    fs.writeFileSync(shot, Buffer.from(png.data, "base64"));
    done(0, state);
  });
});
