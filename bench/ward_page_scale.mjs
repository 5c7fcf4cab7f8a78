// Not a test: the ward's page itself, in headless Chromium, under many beds
// (issue 16, docs/ward.md). A broker of its own (a free loopback port), the
// real `breathcam ward`, event-only synthetic beds from `ward_scale
// --publish-only` (the monitor's client and payloads, one apnea alarm each),
// and the page open throughout. For each bed's alarm: how long after the bed
// published it the page drew it (the alarm's time against the browser's
// clock, same machine), and how long the page takes to draw one update.
//
//   node bench/ward_page_scale.mjs BREATHCAM_BINARY WARD_SCALE_BINARY [BEDS,BEDS,…] [SECONDS]
// (playwright-core from tests/dashboard: npm ci there first.)
import { spawn, spawnSync } from "node:child_process";
import { mkdtempSync, rmSync, writeFileSync } from "node:fs";
import net from "node:net";
import os from "node:os";
import { chromium } from "../tests/dashboard/node_modules/playwright-core/index.mjs";

const [bin, scale, countsArg, secondsArg] = process.argv.slice(2);
if (!bin || !scale) {
  console.error("usage: node ward_page_scale.mjs BREATHCAM_BINARY WARD_SCALE_BINARY [BEDS,…] [SECONDS]");
  process.exit(2);
}
const counts = (countsArg || "50,100,200,400").split(",").map(Number);
const seconds = Number(secondsArg || 40);
const children = [];
process.on("exit", () => { for (const p of children) p.kill("SIGKILL"); });
const sleep = (ms) => new Promise((r) => setTimeout(r, ms));
const freePort = () => new Promise((resolve) => {
  const s = net.createServer();
  s.listen(0, "127.0.0.1", () => { const p = s.address().port; s.close(() => resolve(p)); });
});
function start(cmd, args) {
  const p = spawn(cmd, args, { stdio: ["ignore", "pipe", "pipe"] });
  p.out = "";
  p.stdout.on("data", (d) => { p.out += d; });
  p.stderr.on("data", (d) => { p.out += d; });
  children.push(p);
  return p;
}
async function until(f, ms, what) {
  for (const end = Date.now() + ms; Date.now() < end; await sleep(100)) if (await f()) return;
  throw new Error("timed out waiting for " + what);
}
const pct = (v, p) => v.length ? [...v].sort((a, b) => a - b)[Math.min(v.length - 1, Math.round(p / 100 * (v.length - 1)))] : NaN;

const browser = await chromium.launch({
  executablePath: "/usr/bin/chromium",
  // A ward station's page is in front: no throttling of a page Chromium
  // would otherwise treat as in the background.
  args: ["--headless", "--no-sandbox", "--disable-gpu", "--no-first-run", "--disable-background-networking",
    "--disable-background-timer-throttling", "--disable-renderer-backgrounding",
    "--disable-backgrounding-occluded-windows"],
});
console.log("  beds  alarms drawn   lag p50   lag p95   lag max   draw p50   draw max");
for (const n of counts) {
  const tmp = mkdtempSync(`${os.tmpdir()}/ward-page-scale-`);
  const port = await freePort();
  writeFileSync(`${tmp}/mosquitto.conf`, `listener ${port} 127.0.0.1\nallow_anonymous true\n` +
    "max_queued_messages 100000\n" + (process.getuid() === 0 ? "user root\n" : ""));
  const mosquitto = ["/usr/sbin/mosquitto", "mosquitto"].find((c) => spawnSync(c, ["-h"]).error === undefined);
  const broker = start(mosquitto, ["-c", `${tmp}/mosquitto.conf`]);
  await until(() => new Promise((ok) => {
    const s = net.connect(port, "127.0.0.1", () => { s.destroy(); ok(true); });
    s.on("error", () => ok(false));
  }), 10000, "the broker");
  const ward = start(bin, ["ward", "--mqtt", `127.0.0.1:${port}`, "--http", "127.0.0.1:0",
    "--mqtt-client-id", `ward-page-scale-${n}`]);
  await until(() => /http:\/\/127\.0\.0\.1:\d+\//.test(ward.out), 10000, "the ward");
  const page = await browser.newPage({ viewport: { width: 1600, height: 1000 } });
  await page.goto(ward.out.match(/(http:\/\/127\.0\.0\.1:\d+\/)/)[1]);
  // Time each render (the page's render() wrapped), in the page.
  await page.evaluate(() => {
    window.drawMs = [];
    const r = window.render;
    window.render = (w) => { const t = performance.now(); r(w); window.drawMs.push(performance.now() - t); };
  });
  const beds = start(scale, ["--publish-only", String(port), String(n), String(seconds)]);
  await new Promise((ok) => beds.on("exit", ok));
  await sleep(3000);
  const tiles = await page.$$eval(".tile", (ts) => ts.map((t) => ({
    shownAt: Number(t.dataset.shownAt || 0), alarmTime: t.dataset.alarmTime })));
  const lags = tiles.filter((t) => t.shownAt && t.alarmTime).map((t) => t.shownAt - Date.parse(t.alarmTime));
  const draws = await page.evaluate(() => window.drawMs);
  const f = (x) => `${x.toFixed(0).padStart(6)} ms`;
  console.log(`${String(n).padStart(6)}  ${String(lags.length).padStart(5)}/${String(n).padEnd(5)}` +
    `${f(pct(lags, 50))} ${f(pct(lags, 95))} ${f(Math.max(...lags))}  ${f(pct(draws, 50))}  ${f(Math.max(...draws))}` +
    `   (${tiles.length} tiles; beds: ${beds.out.trim()})`);
  await page.close();
  for (const p of [ward, broker]) p.kill("SIGTERM");
  await sleep(500);
  rmSync(tmp, { recursive: true, force: true });
}
await browser.close();
process.exit(0);
