// The web build in headless Chromium (docs/web.md), run by `scripts/web test` (and so by
// `scripts/test`): the page draws, its numbers agree with the CLI, a bad link shows the CLI's
// message over the default scenario, and a Share link reopens the same scenario.
// `scripts/web bench` measures instead: the module's size, the first frame, and the page's
// real-time factor against native `skidpad run`.
//
//   node web/tests/run.mjs DIST [test|bench]
//   SKIDPAD_BIN  the native CLI (default target/release/skidpad)
//   UPDATE_SNAPSHOTS=1  rewrites the page's golden

import { execFileSync, spawnSync } from "node:child_process";
import fs from "node:fs";
import http from "node:http";
import os from "node:os";
import path from "node:path";
import zlib from "node:zlib";
import { chromium } from "playwright-core";

const [dist, mode = "test"] = process.argv.slice(2);
const here = path.dirname(new URL(import.meta.url).pathname);
const root = path.resolve(here, "../..");
const skidpad = process.env.SKIDPAD_BIN ?? path.join(root, "target/release/skidpad");
const golden = path.join(here, "goldens/ellipse_ice_t5.png");
const work = fs.mkdtempSync(path.join(os.tmpdir(), "skidpad-web-"));
const SIZE = { width: 1280, height: 720 };

// Chromium as the machine's package runs it: no GPU (WebGL2 on SwiftShader), no network.
const CHROMIUM_ARGS = [
  "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
  "--disable-background-networking", "--disable-component-update", "--disable-sync",
  "--enable-unsafe-swiftshader",
];

/// A static server for DIST on 127.0.0.1, as any static host would serve it.
function serve(dir) {
  const folder = path.resolve(dir);
  const types = { ".html": "text/html", ".js": "text/javascript", ".wasm": "application/wasm" };
  const server = http.createServer((req, res) => {
    const name = decodeURIComponent(new URL(req.url, "http://x").pathname);
    const file = path.join(folder, name === "/" ? "index.html" : name);
    if (!file.startsWith(folder) || !fs.existsSync(file) || fs.statSync(file).isDirectory()) {
      res.writeHead(404).end();
      return;
    }
    res.writeHead(200, { "content-type": types[path.extname(file)] ?? "application/octet-stream" });
    fs.createReadStream(file).pipe(res);
  });
  return new Promise((resolve) => server.listen(0, "127.0.0.1", () => resolve(server)));
}

/// `skidpad ARGS…`: its standard output, or its status and standard error. UPDATE_SNAPSHOTS is
/// for the page's golden only (`--update`), not for the comparisons against native frames.
function cli(...args) {
  const env = { ...process.env };
  delete env.UPDATE_SNAPSHOTS;
  const r = spawnSync(skidpad, args, { encoding: "utf8", env });
  return { code: r.status, out: r.stdout, err: r.stderr };
}

/// The CLI's summary of SCENARIO run to T (its `--json`, without the fields about files).
function cliSummary(scenario, t, sets = []) {
  const r = cli("run", scenario, "--duration", String(t), "--json", ...sets.flatMap((s) => ["--set", s]));
  if (r.code !== 0) throw new Error(`skidpad run ${scenario}: ${r.err}`);
  return JSON.parse(r.out);
}

/// The page at `query`, once it has drawn its first frame; its summary where `t` was given.
async function open(page, base, query) {
  // From a blank page, so that a link that differs only after `#` loads the page anew.
  await page.goto("about:blank");
  await page.goto(`${base}/index.html${query}`);
  await page.waitForFunction(
    () => document.getElementById("skidpad-first-frame").textContent !== "" ||
      document.getElementById("skidpad-error").textContent.startsWith("skidpad stopped"),
    null, { timeout: 60000 });
  const text = (id) => page.textContent(`#skidpad-${id}`);
  const summary = await text("summary");
  return {
    error: await text("error"),
    firstFrame: Number(await text("first-frame")),
    summary: summary ? JSON.parse(summary) : null,
  };
}

/// How far apart a number of the page and the CLI may be, relative: not at all. Both compute their
/// sines, exponentials and tanh with the libm crate (skidpad::math, and rapier's
/// enhanced-determinism), so they agree bit for bit (docs/web.md).
const RELATIVE = 0;

/// Where two summaries differ beyond RELATIVE (all fields but the wall time), and the largest
/// relative difference seen; identical text is bit for bit.
function compareNumbers(page, native) {
  const problems = [];
  let largest = 0;
  for (const [key, value] of Object.entries(page)) {
    if (key === "wall_s") continue;
    const other = native[key];
    if (!(key in native)) {
      problems.push(`${key}: not in the CLI's summary`);
    } else if (typeof value === "number" && typeof other === "number") {
      const rel = value === other ? 0 : Math.abs(value - other) / Math.max(Math.abs(value), Math.abs(other));
      largest = Math.max(largest, rel);
      if (!(rel <= RELATIVE)) problems.push(`${key}: page ${value}, CLI ${other}`);
    } else if (JSON.stringify(value) !== JSON.stringify(other)) {
      problems.push(`${key}: page ${JSON.stringify(value)}, CLI ${JSON.stringify(other)}`);
    }
  }
  return { problems, largest };
}

/// Whether two summaries agree (see compareNumbers).
function sameNumbers(page, native) {
  return compareNumbers(page, native).problems;
}

/// A scenario's text as `#toml=` carries it: raw deflate, URL-safe base64.
function pack(text) {
  return zlib.deflateRawSync(Buffer.from(text)).toString("base64url");
}

function check(condition, message) {
  if (!condition) throw new Error(message);
}

const tests = {
  async "the page draws ellipse_ice at t = 5 s as its golden, near native skidpad shot"(page, base) {
    const opened = await open(page, base, "?scenario=ellipse_ice&t=5");
    check(opened.error === "", `the page says: ${opened.error}`);
    // egui settles its layout over a few frames.
    await page.waitForTimeout(1000);
    const shot = path.join(work, "ellipse_ice_t5.png");
    await page.screenshot({ path: shot });
    const update = process.env.UPDATE_SNAPSHOTS ? ["--update"] : [];
    const r = cli("compare", shot, "--expect", golden, ...update);
    check(r.code === 0, `${r.out}${r.err}`);
    const native = path.join(work, "native.png");
    const made = cli("shot", "ellipse_ice", "--at", "5", "--size", `${SIZE.width}x${SIZE.height}`, "--out", native);
    check(made.code === 0, made.err);
    // The page has its own buttons and SwiftShader draws 1-px strokes its own way: the count
    // is reported, not held to the policy between two Mesa adapters (docs/web.md).
    const against = cli("compare", shot, "--expect", native);
    const differ = /(\d+) pixels over/.exec(against.err)?.[1] ?? "0";
    console.log(`    against native skidpad shot of the same frame: ${differ} pixels differ`);
    if (process.env.SKIDPAD_WEB_KEEP) {
      for (const f of [shot, native, native.replace(".png", ".diff.png")]) {
        if (fs.existsSync(f)) fs.copyFileSync(f, path.join(process.env.SKIDPAD_WEB_KEEP, path.basename(f)));
      }
    }
  },

  async "the summary is skidpad run's bit for bit (ideal plant, and rapier with noisy sensors)"(page, base) {
    for (const [scenario, t] of [["seed000_s1", 4], ["ellipse_ice_noisy", 3]]) {
      const opened = await open(page, base, `?scenario=${scenario}&t=${t}`);
      check(opened.summary, `${scenario}: no summary (${opened.error})`);
      const { problems, largest } = compareNumbers(opened.summary, cliSummary(scenario, t));
      check(problems.length === 0, `${scenario}: ${problems.join("; ")}`);
      console.log(`    ${scenario} to ${t} s: ${largest === 0 ? "bit for bit" : `within ${largest.toExponential(1)} relative`}`);
      check(opened.summary.rows === t * 1000 + 1, `${scenario}: ${opened.summary.rows} rows`);
    }
  },

  async "a bad key or name shows the CLI's message and opens the default scenario"(page, base) {
    const refused = cli("check", "seed000_s1", "--set", "controller.nope=1");
    check(refused.code === 2, "the CLI accepts controller.nope");
    const message = refused.err.replace(/^error: /, "").trim().split("\n")[0];
    const opened = await open(page, base, "?scenario=seed000_s1&set=controller.nope=1&t=1");
    check(opened.error.includes(message), `the page says ${JSON.stringify(opened.error)}, the CLI ${JSON.stringify(message)}`);
    check(opened.summary?.scenario === "ellipse_ice", `opened ${opened.summary?.scenario}`);
    check(opened.firstFrame > 0, "no frame drawn");
    const unknown = await open(page, base, "?scenario=no_such_thing");
    check(unknown.error.includes("no built-in scenario of that name"), unknown.error);
    const badTime = await open(page, base, "?scenario=seed000_s1&t=soon");
    check(badTime.error.includes("t=soon is not a time"), badTime.error);
  },

  async "a Share link reopens the same scenario: a built-in with edits, and a whole TOML"(page, base) {
    const share = async (query) => {
      const first = await open(page, base, query);
      check(first.error === "", first.error);
      await page.focus("#skidpad-canvas");
      await page.keyboard.press("l");
      await page.waitForFunction(() => document.getElementById("skidpad-share").textContent !== "");
      const link = await page.textContent("#skidpad-share");
      check(link.startsWith(`${base}/index.html`), `the link ${link} is not this page's`);
      // Reopened with the same `t`, for the numbers.
      const [search, hash] = link.slice(`${base}/index.html`.length).split("#");
      const t = new URLSearchParams(query.split("#")[0]).get("t");
      const again = (search ? `${search}&` : "?") + `t=${t}` + (hash === undefined ? "" : `#${hash}`);
      const second = await open(page, base, again);
      return { first, second, link };
    };
    const builtin = await share("?scenario=ellipse_ice&set=controller.omega_o=50&set=terrain.patches.0.mu=0.1&t=2");
    check(builtin.link.includes("?scenario=ellipse_ice&set=controller.omega_o%3D50"), builtin.link);
    check(sameNumbers(builtin.second.summary, builtin.first.summary).length === 0, "the link ran another scenario");
    check(sameNumbers(builtin.first.summary, cliSummary("ellipse_ice", 2, ["controller.omega_o=50", "terrain.patches.0.mu=0.1"])).length === 0,
      "the edits were not those of --set");
    const text = fs.readFileSync(path.join(root, "assets/scenarios/seed000_s1.toml"), "utf8")
      .replace(/^name = .*$/m, 'name = "from_a_link"') + "\n";
    check(text.includes('name = "from_a_link"'), "seed000_s1.toml has no name line");
    const file = path.join(work, "from_a_link.toml");
    fs.writeFileSync(file, text);
    const custom = await share(`?t=2#toml=${pack(text)}`);
    check(custom.link.includes("#toml="), custom.link);
    check(sameNumbers(custom.first.summary, cliSummary(file, 2)).length === 0,
      `the link's TOML ran otherwise than the file: ${sameNumbers(custom.first.summary, cliSummary(file, 2))}`);
    check(sameNumbers(custom.second.summary, custom.first.summary).length === 0, "the shared TOML ran another scenario");
  },

  async "F12 downloads the frame as a PNG, and a scenario dropped on the page opens"(page, base) {
    await open(page, base, "?scenario=seed000_s1&t=1");
    await page.focus("#skidpad-canvas");
    const [download] = await Promise.all([page.waitForEvent("download"), page.keyboard.press("F12")]);
    check(download.suggestedFilename() === "seed000_s1_t1.000.png", download.suggestedFilename());
    const saved = path.join(work, "frame.png");
    await download.saveAs(saved);
    const png = fs.readFileSync(saved);
    check(png.subarray(1, 4).toString() === "PNG", "the download is not a PNG");
    check(png.readUInt32BE(16) === SIZE.width && png.readUInt32BE(20) === SIZE.height,
      `the PNG is ${png.readUInt32BE(16)}×${png.readUInt32BE(20)}`);
    // The window's title, which winit puts on the canvas.
    const title = () => page.getAttribute("#skidpad-canvas", "alt");
    check(await title() === "skidpad · seed000_s1", await title());
    const text = fs.readFileSync(path.join(root, "assets/scenarios/seed001_gamma8.toml"), "utf8")
      .replace(/^name = .*$/m, 'name = "dropped_here"');
    await page.evaluate(([name, body]) => {
      const files = new DataTransfer();
      files.items.add(new File([body], name));
      document.dispatchEvent(new DragEvent("drop", { dataTransfer: files, bubbles: true, cancelable: true }));
    }, ["dropped_here.toml", text]);
    await page.waitForFunction(
      () => document.getElementById("skidpad-canvas").getAttribute("alt") === "skidpad · dropped_here",
      null, { timeout: 10000 });
  },

  async "the Tune panel searches between frames and finds what skidpad tune finds"(page, base) {
    const tuned = cli("tune", "ellipse_ice", "--set", "duration=3", "--param", "controller.omega_o=1:1000:log",
      "--over", "sensors.seed=0,1,2", "--budget", "40", "--out", path.join(work, "tuned.toml"));
    check(tuned.code === 0, tuned.err);
    const want = Number(/tuned\s+controller\.omega_o=([0-9.e+-]+)/.exec(tuned.out)?.[1]);
    check(Number.isFinite(want), tuned.out);
    // The same problem in the panel: ω_o in its slider's box (1 to 1000 rad/s, log), the noise
    // seeds 0, 1, 2, the mean, 40 candidates. egui draws on the canvas, so the panel's controls
    // are clicked where they sit at 1280×720 on ellipse_ice.
    const at = { omega: [324, 168], start: [338, 421], apply: [392, 421] };
    await open(page, base, "?scenario=ellipse_ice&set=duration=3&t=0.5");
    await page.focus("#skidpad-canvas");
    await page.keyboard.press("t");
    // egui sizes a new window over its first frames.
    await page.waitForTimeout(1000);
    await page.mouse.click(...at.omega);
    await page.waitForTimeout(300);
    await page.mouse.click(...at.start);
    // Apply is disabled until the search ends; then it sets ω_o (an edit that waits for the
    // next step, so that Share gives the whole TOML), and the link changes.
    await page.keyboard.press("l");
    await page.waitForFunction(() => document.getElementById("skidpad-share").textContent !== "");
    const before = await page.textContent("#skidpad-share");
    let link = before;
    for (let i = 0; i < 240 && link === before; i++) {
      await page.waitForTimeout(500);
      await page.mouse.click(...at.apply);
      await page.keyboard.press("l");
      link = await page.textContent("#skidpad-share");
    }
    if (process.env.SKIDPAD_WEB_KEEP) await page.screenshot({ path: path.join(process.env.SKIDPAD_WEB_KEEP, "tune.png") });
    check(link.includes("#toml="), `no new link after the search: ${link}`);
    const text = zlib.inflateRawSync(Buffer.from(link.split("#toml=")[1], "base64url")).toString();
    const controller = text.split(/^\[controller\]$/m)[1]?.split(/^\[/m)[0] ?? "";
    const got = Number(/^omega_o = (\S+)$/m.exec(controller)?.[1]);
    check(got === want, `the page tuned ω_o = ${got} rad/s, skidpad tune ${want}`);
  },
};

/// The figures of `scripts/web bench`.
async function bench(page, base) {
  const wasm = fs.readFileSync(path.join(dist, "skidpad_web_bg.wasm"));
  const gz = zlib.gzipSync(wasm, { level: 9 }).length;
  console.log(`module: ${(wasm.length / 1048576).toFixed(2)} MiB, ${(gz / 1048576).toFixed(2)} MiB gzipped`);
  const frames = [];
  for (let i = 0; i < 5; i++) frames.push((await open(page, base, "?scenario=ellipse_ice")).firstFrame);
  frames.sort((a, b) => a - b);
  console.log(`first frame of ellipse_ice after the page's start: median ${frames[2]} ms (${frames.join(", ")})`);
  const rtf = [];
  const native = [];
  for (let i = 0; i < 5; i++) {
    const opened = await open(page, base, "?scenario=ellipse_ice&t=20");
    rtf.push(opened.summary.simulated_s / opened.summary.wall_s);
    const run = cliSummary("ellipse_ice", 20);
    native.push(run.simulated_s / run.wall_s);
  }
  const median = (xs) => [...xs].sort((a, b) => a - b)[2];
  console.log(`ellipse_ice to 20 s as fast as it goes: page ${median(rtf).toFixed(0)}x real time, ` +
    `native skidpad run ${median(native).toFixed(0)}x: the page at ${(median(rtf) / median(native)).toFixed(2)} of native`);
}

const server = await serve(dist);
const base = `http://127.0.0.1:${server.address().port}`;
const browser = await chromium.launch({ executablePath: process.env.CHROMIUM ?? "/usr/bin/chromium", args: CHROMIUM_ARGS });
const page = await browser.newPage({ viewport: SIZE });
let failed = 0;
try {
  if (mode === "bench") {
    await bench(page, base);
  } else {
    console.log(`web: ${Object.keys(tests).length} tests in ${(await browser.version())}`);
    for (const [name, test] of Object.entries(tests)) {
      try {
        await test(page, base);
        console.log(`  ok    ${name}`);
      } catch (e) {
        failed += 1;
        console.log(`  FAIL  ${name}\n        ${e.message}`);
      }
    }
    console.log(failed ? `web: ${failed} failed` : "web: all passed");
  }
} finally {
  await browser.close();
  server.close();
  fs.rmSync(work, { recursive: true, force: true });
}
process.exit(failed ? 1 : 0);
