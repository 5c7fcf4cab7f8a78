// The ward's page (breathcam ward, docs/ward.md), for real, in Debian's
// headless Chromium, fed by monitors on simulated beds through a Mosquitto
// broker of the test's own (a free loopback port, stopped at the end):
// a tile per bed with its figures and curve (and a bed's phase angle once its
// regions are split), the apnea alarm in red and
// sorted first, a bed whose monitor is killed greyed out with the time it
// went quiet, a malformed message counted and ignored. Prints how long after
// the bed published its alarm the page showed it. Saves a screenshot.
//
//   node ward_test.mjs BREATHCAM_BINARY OUT_DIR [BEDS]
// BEDS (default 3): with more, the extra beds are sim:spontaneous, every
// fourth with an apnea (the 20-bed run of docs/ward.md).
import { spawn, spawnSync } from "node:child_process";
import { mkdirSync, mkdtempSync, rmSync, writeFileSync } from "node:fs";
import net from "node:net";
import os from "node:os";
import { chromium } from "playwright-core";

const [bin, outDir, bedsArg] = process.argv.slice(2);
if (!bin || !outDir) {
  console.error("usage: node ward_test.mjs BREATHCAM_BINARY OUT_DIR [BEDS]");
  process.exit(2);
}
const nBeds = Math.max(3, Number(bedsArg || 3));
mkdirSync(outDir, { recursive: true });
const tmp = mkdtempSync(`${os.tmpdir()}/ward-test-`);
const roi = "0.06,-0.255,-0.02,0.36,-0.045,0.14"; // the simulator's infant, as cut by hand
const children = [];
process.on("exit", () => { for (const p of children) p.kill("SIGKILL"); });
let failed = false;
const check = (ok, what) => {
  console.log(`${ok ? "ok  " : "FAIL"} ${what}`);
  if (!ok) failed = true;
};
const sleep = (ms) => new Promise((r) => setTimeout(r, ms));

const freePort = () => new Promise((resolve) => {
  const s = net.createServer();
  s.listen(0, "127.0.0.1", () => { const p = s.address().port; s.close(() => resolve(p)); });
});
async function until(f, ms, what) {
  for (const end = Date.now() + ms; Date.now() < end; await sleep(100)) if (await f()) return true;
  throw new Error("timed out waiting for " + what);
}
function start(cmd, args, name) {
  const p = spawn(cmd, args, { stdio: ["ignore", "pipe", "pipe"] });
  p.out = "";
  p.stdout.on("data", (d) => { p.out += d; });
  p.stderr.on("data", (d) => { p.out += d; });
  p.name = name;
  children.push(p);
  return p;
}

// The broker: persistence in the scratch folder (as root, mosquitto would
// drop to the user "mosquitto", who cannot write there).
const brokerPort = await freePort();
writeFileSync(`${tmp}/mosquitto.conf`, `listener ${brokerPort} 127.0.0.1\nallow_anonymous true\n` +
  `persistence true\npersistence_location ${tmp}/\n` + (process.getuid() === 0 ? "user root\n" : ""));
const mosquitto = ["/usr/sbin/mosquitto", "mosquitto"].find((c) =>
  spawnSync(c, ["-h"]).error === undefined);
start(mosquitto, ["-c", `${tmp}/mosquitto.conf`], "mosquitto");
await until(() => new Promise((ok) => {
  const s = net.connect(brokerPort, "127.0.0.1", () => { s.destroy(); ok(true); });
  s.on("error", () => ok(false));
}), 10000, "the broker");

// The rigs of the simulated beds, so that no monitor calibrates.
const sims = {};
for (const preset of ["apnea", "spontaneous"]) {
  spawnSync(bin, ["simulate", "--preset", preset, "--duration", "0.2", "--fps", "15", "--out",
    `${tmp}/${preset}`], { stdio: "ignore" });
  sims[preset] = `${tmp}/${preset}/${preset === "apnea" ? "apnea01" : "spont01"}/truth/rig.json`;
}
const beds = [{ id: "A1", preset: "apnea", duration: 60 }, { id: "B2", preset: "spontaneous", duration: 60 },
  { id: "C3", preset: "spontaneous", duration: 90, kill: true }];
for (let k = beds.length; k < nBeds; ++k)
  beds.push({ id: `bed-${String(k + 1).padStart(2, "0")}`, preset: k % 4 === 0 ? "apnea" : "spontaneous",
    duration: 60, seed: k + 1 });
const mqtt = `127.0.0.1:${brokerPort}`;

const ward = start(bin, ["ward", "--mqtt", mqtt, "--http", "127.0.0.1:0",
  "--mqtt-client-id", `ward-test-${process.pid}`], "ward");
await until(() => /ward: http:\/\/127\.0\.0\.1:\d+\//.test(ward.out), 10000, "the ward");
const url = ward.out.match(/ward: (http:\/\/127\.0\.0\.1:\d+\/)/)[1];

const monitors = new Map();
for (const b of beds)
  monitors.set(b.id, start(bin, ["monitor", `sim:${b.preset}`, "--rig", sims[b.preset], "--roi", roi,
    "--fps", "15", "--duration", String(b.duration), "--seed", String(b.seed || 1), "--realtime", "--apnea-s", "5",
    "--mqtt", mqtt, "--bed", b.id, "--mqtt-keepalive", "5", "--events", `${tmp}/${b.id}.jsonl`,
    // B2's regions split after 8 s (60 by default), so that its tile shows the phase angle.
    ...(b.id === "B2" ? ["--region-split-s", "8"] : [])],
    `monitor ${b.id}`));

const browser = await chromium.launch({
  executablePath: "/usr/bin/chromium",
  args: ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
    "--disable-background-networking", "--disable-component-update", "--disable-sync"],
});
try {
  const page = await browser.newPage({ viewport: { width: 1280, height: nBeds > 8 ? 1100 : 700 } });
  await page.goto(url);
  check((await page.title()).includes("ward"), "the page loads");
  const tiles = () => page.$$eval(".tile", (ts) => ts.map((t) => ({
    bed: t.dataset.bed, online: t.dataset.online, priority: t.dataset.priority, alarm: t.dataset.alarm,
    cls: t.className, rr: t.querySelector(".rr").textContent, vt: t.querySelector(".vt").textContent,
    it: t.querySelector(".it").textContent, text: t.querySelector(".alarm").textContent,
    taa: t.querySelector(".taa").textContent, relation: t.dataset.relation,
    alarmTime: t.dataset.alarmTime, shownAt: Number(t.dataset.shownAt || 0) })));
  await until(async () => (await tiles()).filter((t) => t.online === "true").length === nBeds, 120000,
    `${nBeds} beds online`);
  check(true, `a tile for each of the ${nBeds} beds`);
  await until(async () => (await tiles()).some((t) => t.bed === "B2" && /^\d+\.\d$/.test(t.rr)),
    60000, "B2's figures");
  const b2 = (await tiles()).find((t) => t.bed === "B2");
  check(/^\d+\.\d$/.test(b2.rr) && /^\d+$/.test(b2.vt) && /^\d\.\d\d$/.test(b2.it),
    `B2 shows RR ${b2.rr} /min, Vt ${b2.vt} mL, IT ${b2.it} s`);
  // The spontaneous infant's chest leads its abdomen by about 19° (docs/regions.md): synchronous.
  await until(async () => (await tiles()).some((t) => t.bed === "B2" && /^TAA \d+°$/.test(t.taa)),
    60000, "B2's phase angle");
  const b2taa = (await tiles()).find((t) => t.bed === "B2");
  const angle = Number(b2taa.taa.match(/\d+/)[0]);
  check(angle < 45 && b2taa.relation === "synchronous",
    `B2 shows its thoraco-abdominal phase angle: ${b2taa.taa} (${b2taa.relation})`);
  check((await tiles()).find((t) => t.bed === "A1").taa === "", "A1, without regions yet, shows none");
  const curvePixels = await page.$eval('.tile[data-bed="B2"] canvas', (c) => {
    const g = c.getContext("2d").getImageData(0, 0, c.width, c.height).data;
    let n = 0;
    for (let i = 0; i < g.length; i += 4) if (g[i + 3] > 0) ++n;
    return n;
  });
  check(curvePixels > 50, `B2's curve is drawn (${curvePixels} pixels)`);

  // A malformed message on the ward's topics: counted, shown, nothing else changes.
  spawnSync("mosquitto_pub", ["-h", "127.0.0.1", "-p", String(brokerPort), "-t",
    "breathcam/v1/bed/B2/state", "-m", "{not json"]);
  await until(async () => /1 malformed messages? ignored/.test(await page.textContent("#malformed")),
    20000, "the malformed count");
  check(true, "a malformed message is counted and ignored");

  // The apnea (from t = 20 s, alarm after 5 s without a breath): red, first.
  const apneaBeds = beds.filter((b) => b.preset === "apnea").map((b) => b.id);
  await until(async () => (await tiles()).filter((t) => t.priority === "high").length === apneaBeds.length,
    90000, "every apnea alarm");
  const now = await tiles();
  const a1 = now.find((t) => t.bed === "A1");
  check(a1.cls.includes("alarm-high") && a1.alarm === "apnea" && a1.text.includes("APNEA"),
    `A1 shows the apnea alarm in red (${a1.cls}: ${a1.text})`);
  check(now.slice(0, apneaBeds.length).every((t) => t.priority === "high"),
    `beds in alarm come first (${now.slice(0, apneaBeds.length).map((t) => t.bed).join(", ")})`);
  const colour = await page.$eval('.tile[data-bed="A1"]', (t) => getComputedStyle(t).backgroundColor);
  check(colour === "rgb(58, 20, 20)", `A1's tile is red-tinted (${colour})`);
  const lags = now.filter((t) => t.priority === "high").map((t) => t.shownAt - Date.parse(t.alarmTime));
  console.log(`apnea alarm on the page after the bed published it, ms: ${lags.join(", ")} ` +
    `(max ${Math.max(...lags)}; the page asks at most every 250 ms)`);

  // C3's monitor killed: the broker publishes its will, the tile goes grey.
  const killedAt = Date.now();
  monitors.get("C3").kill("SIGKILL");
  await until(async () => (await tiles()).some((t) => t.bed === "C3" && t.online === "false"), 30000,
    "C3 offline");
  const c3 = (await tiles()).find((t) => t.bed === "C3");
  console.log(`C3 offline on the page ${Date.now() - killedAt} ms after kill -9 (keep-alive 5 s)`);
  check(c3.cls.includes("offline") && /^offline since \d\d:\d\d:\d\d$/.test(c3.text),
    `C3 greyed out: ${c3.text}`);
  const order = (await tiles()).map((t) => t.bed);
  check(order[order.length - 1] === "C3", `the offline bed comes last (${order.join(", ")})`);
  const opacity = await page.$eval('.tile[data-bed="C3"]', (t) => getComputedStyle(t).opacity);
  check(Number(opacity) < 0.6, `C3 is faded (opacity ${opacity})`);
  await page.screenshot({ path: `${outDir}/ward.png` });
  console.log(`screenshot: ${outDir}/ward.png`);

  // A page opened now (a ward station started late) sees the same, from retained states.
  const late = await browser.newPage();
  await late.goto(url);
  await until(async () => (await late.$$(".tile")).length === nBeds, 20000, "the late page");
  check((await late.$eval('.tile[data-bed="A1"]', (t) => t.dataset.priority)) === "high",
    "a page opened later shows the alarm too");
} catch (e) {
  check(false, String(e));
  for (const p of children) console.log(`--- ${p.name}:\n${p.out.split("\n").slice(-6).join("\n")}`);
} finally {
  await browser.close();
  for (const p of children) p.kill("SIGKILL");
  rmSync(tmp, { recursive: true, force: true });
}
process.exit(failed ? 1 : 0);
