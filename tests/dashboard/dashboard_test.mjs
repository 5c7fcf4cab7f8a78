// The monitor's dashboard, for real, in Debian's headless Chromium:
// the page loads, its numbers change as breaths arrive, it recovers after a
// reload (the browser disconnecting and reconnecting), a client that never
// reads does not hold the monitor up, and the apnea alarm shows during the
// simulated apnea. Saves a screenshot. Then a monitor subscribed to two
// capture agents shows each camera's link (frames lost, clock) on its page.
//
//   node dashboard_test.mjs BREATHCAM_BINARY OUT_DIR
import { spawn } from "node:child_process";
import { mkdirSync, readFileSync } from "node:fs";
import net from "node:net";
import { chromium } from "playwright-core";

const [bin, outDir] = process.argv.slice(2);
if (!bin || !outDir) {
  console.error("usage: node dashboard_test.mjs BREATHCAM_BINARY OUT_DIR");
  process.exit(2);
}
mkdirSync(outDir, { recursive: true });
const port = 20000 + (process.pid % 20000);
const url = `http://127.0.0.1:${port}/`;
const roi = "0.06,-0.255,-0.02,0.36,-0.045,0.14"; // the simulator's infant, as cut by hand
const eventsPath = `${outDir}/dashboard-events.jsonl`;

// The simulated infant breathes on its own, then stops at t = 20 s for 25 s.
const monitor = spawn(bin, ["monitor", "sim:apnea", "--duration", "34", "--fps", "15", "--realtime",
  "--apnea-s", "6", "--roi", roi, "--region-split-s", "8", "--http", `127.0.0.1:${port}`, "--http-linger", "30",
  "--events", eventsPath], { stdio: ["ignore", "pipe", "inherit"] });
let stdout = "";
monitor.stdout.on("data", (d) => { stdout += d; });
let failed = false;
const check = (ok, what) => {
  console.log(`${ok ? "ok  " : "FAIL"} ${what}`);
  if (!ok) failed = true;
};

async function waitForServer() {
  for (let k = 0; k < 100; ++k) {
    try {
      const r = await fetch(url + "health");
      if (r.ok) return;
    } catch {}
    await new Promise((r) => setTimeout(r, 200));
  }
  throw new Error("the dashboard did not come up at " + url);
}

// A client that asks for the event stream and never reads it.
function stalledClient() {
  const s = net.connect(port, "127.0.0.1", () => {
    s.write(`GET /events HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n`);
    s.pause();
  });
  s.on("error", () => {});
  return s;
}

// The network: two capture agents replay a simulated session's cameras (one
// agent's clock 250 ms ahead), and a monitor subscribed to them shows each
// camera's link, frames lost and clock offset, on its page, after a reload too.
const children = [];
const run = (args) => new Promise((resolve, reject) => {
  const p = spawn(bin, args, { stdio: ["ignore", "ignore", "inherit"] });
  p.on("exit", (code) => code === 0 ? resolve() : reject(new Error(`${args[0]} exited with ${code}`)));
});
function startAgent(source, extra) {  // resolves to the agent's port
  const p = spawn(bin, ["capture", source, "--publish", "tcp://127.0.0.1:*", ...extra],
    { stdio: ["ignore", "pipe", "inherit"] });
  children.push(p);
  let out = "";
  return new Promise((resolve, reject) => {
    p.stdout.on("data", (d) => {
      out += d;
      const m = out.match(/ on tcp:\/\/127\.0\.0\.1:(\d+)\n/);
      if (m) resolve(m[1]);
    });
    p.on("exit", () => reject(new Error("capture ended before publishing: " + out)));
  });
}
async function networkPhase() {
  const session = `${outDir}/net-session`;
  await run(["simulate", "--preset", "paper-table1", "--experiments", "10", "--duration", "12",
    "--fps", "15", "--out", session, "--force"]);
  const exp = `${session}/exp10`;
  const a = await startAgent(`${exp}#cam0`, []);
  const b = await startAgent(`${exp}#cam1`, ["--clock-shift", "0.25"]);
  const nport = port + 1;
  const m = spawn(bin, ["monitor", "--subscribe", `tcp://127.0.0.1:${a}`, "--subscribe",
    `tcp://127.0.0.1:${b}`, "--rig", `${exp}/truth/rig.json`, "--roi", roi,
    "--http", `127.0.0.1:${nport}`, "--http-linger", "30", "--events", `${outDir}/net-events.jsonl`],
    { stdio: ["ignore", "ignore", "inherit"] });
  children.push(m);
  const page = await browser.newPage();
  for (let k = 0; k < 100; ++k) {
    try { await page.goto(`http://127.0.0.1:${nport}/`); break; } catch { await new Promise((r) => setTimeout(r, 200)); }
  }
  const links = /cam0: 0 frames lost, clock [-+]\d+\.\d{4} s ± \d+\.\d\d ms.*cam1: 0 frames lost, clock /;
  const shown = async () => {
    for (let k = 0; k < 75; ++k) {
      const t = await page.textContent("#network");
      if (links.test(t)) return t;
      await new Promise((r) => setTimeout(r, 200));
    }
    return await page.textContent("#network");
  };
  const t1 = await shown();
  check(links.test(t1), `each agent's link on the page: ${t1}`);
  await page.reload();
  const t2 = await shown();
  check(links.test(t2), `and after a reload: ${t2}`);
  await page.close();
}

const browser = await chromium.launch({
  executablePath: "/usr/bin/chromium",
  args: ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
    "--disable-background-networking", "--disable-component-update", "--disable-sync"],
});
try {
  await waitForServer();
  const stalled = stalledClient();
  const page = await browser.newPage({ viewport: { width: 1100, height: 820 } });
  await page.goto(url);
  check((await page.title()).includes("breathcam"), "the page loads");
  const breaths = () => page.evaluate(() => Number(document.getElementById("breaths").textContent));
  // The page is up before the monitor has calibrated from the simulated board
  // (29 s measured beside CI's other tests on two cores): the page says so,
  // and the waits for breaths start once monitoring has.
  let calibrationShown = false;
  for (let k = 0; k < 750 && !stdout.includes("\nmonitoring "); ++k) {
    calibrationShown ||= (await page.textContent("#status")).includes("calibrating");
    await new Promise((r) => setTimeout(r, 200));
  }
  check(stdout.includes("\nmonitoring "), "the monitor calibrated and started monitoring");
  await page.waitForFunction(() => document.getElementById("status").textContent.startsWith("monitoring"),
    null, { timeout: 10000 });
  check(true, `the page says what the monitor is doing${calibrationShown ? " (calibrating first)" : ""}`);
  await page.waitForFunction(() => Number(document.getElementById("breaths").textContent) >= 2,
    null, { timeout: 40000 });
  const n1 = await breaths();
  const vt1 = await page.textContent("#vt");
  check(/^\d+(\.\d)?$/.test(vt1), `Vt is a number (${vt1} mL)`);
  const [te, ie, mv] = [await page.textContent("#te"), await page.textContent("#ie"),
                        await page.textContent("#mv")];
  check(/^\d+\.\d\d$/.test(te) && /^1:\d+\.\d$/.test(ie) && /^\d+\.\d\d$/.test(mv),
        `Te, I:E and minute volume shown (${te} s, ${ie}, ${mv} L/min)`);
  await page.waitForFunction((n) => Number(document.getElementById("breaths").textContent) > n,
    n1, { timeout: 20000 });
  check(await breaths() > n1, `the numbers change as breaths arrive (${n1} → ${await breaths()})`);

  // The regions (the thorax–abdomen line decided after 8 s): the phase angle on
  // its dial, its label, the shares.
  await page.waitForFunction(() => document.getElementById("taa").textContent !== "–",
    null, { timeout: 30000 });
  const [taa, rel, thorax] = [await page.textContent("#taa"), await page.textContent("#taa-rel"),
                              await page.textContent("#thorax")];
  const needle = await page.evaluate(() => {
    const n = document.getElementById("taa-needle");
    return { x: Number(n.getAttribute("x2")), y: Number(n.getAttribute("y2")),
             shown: getComputedStyle(n).visibility !== "hidden" };
  });
  const a = Number(taa) * Math.PI / 180;
  check(/^\d+$/.test(taa) && Number(taa) <= 180 && /^(synchronous|asynchronous|paradoxical)$/.test(rel) &&
        /^-?\d+$/.test(thorax), `the phase angle and shares shown (${taa}° ${rel}, thorax ${thorax} %)`);
  check(needle.shown && Math.abs(needle.x - (60 - 44 * Math.cos(a))) < 1.5 &&
        Math.abs(needle.y - (60 - 44 * Math.sin(a))) < 1.5,
        `the dial's needle points at ${taa}° (${needle.x}, ${needle.y})`);

  // The browser goes away and comes back: it starts again from a snapshot.
  await page.reload();
  await page.waitForFunction(() => document.getElementById("vt").textContent !== "–",
    null, { timeout: 10000 });
  check(true, "figures back after a reload");
  check(await page.textContent("#conn") === "live", "connected after the reload");

  await page.waitForFunction(() => {
    const a = document.getElementById("alarm");
    return a.classList.contains("active") && a.textContent.includes("APNEA");
  }, null, { timeout: 40000 });
  const alarm = await page.textContent("#alarm");
  check(/APNEA since \d\d:\d\d:\d\d \(t = \d+\.\d s\)/.test(alarm), `apnea alarm shown: ${alarm}`);
  const curveDrawn = await page.evaluate(() => {
    const c = document.getElementById("plot");
    const g = c.getContext("2d").getImageData(0, 0, c.width, c.height).data;
    let blue = 0;
    for (let i = 0; i < g.length; i += 4) if (g[i + 2] > 200 && g[i] < 120) ++blue;
    return blue;
  });
  check(curveDrawn > 200, `the curve is drawn (${curveDrawn} curve pixels)`);
  await page.screenshot({ path: `${outDir}/dashboard.png` });
  console.log(`screenshot: ${outDir}/dashboard.png`);

  // The monitor reached the end of its stream with the stalled client still connected.
  for (let k = 0; k < 100 && !stdout.includes("end of stream"); ++k)
    await new Promise((r) => setTimeout(r, 200));
  check(stdout.includes("end of stream"), "the monitor was not held up by a client that never reads");
  const events = readFileSync(eventsPath, "utf8").trim().split("\n").map((l) => JSON.parse(l));
  check(events.some((e) => e.type === "alarm_raised" && e.alarm === "apnea"), "apnea in events.jsonl");
  stalled.destroy();
  await networkPhase();
} catch (e) {
  check(false, String(e));
} finally {
  await browser.close();
  monitor.kill();
  for (const p of children) p.kill();
}
process.exit(failed ? 1 : 0);
