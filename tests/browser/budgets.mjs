// Budgets of the web app (issue 8), measured on the bundle in web/dist:
//   wasm size raw and gzipped (<= 7 MB raw, <= 2.8 MB gzipped; asserted: a test fails when over),
//   time to first frame on localhost (target <= 2 s, reported),
//   steady frame time in headless Chromium with every panel open (reported),
//   the simulation's real-time factor in the browser for the `reference` scenario
//   (target >= 300x, reported; a floor of 100x is asserted, loose enough for a loaded machine).
// Standalone: node tests/browser/budgets.mjs   (or bash web/budgets.sh). Prints a table.
import { readFileSync, writeFileSync } from "node:fs";
import { join } from "node:path";
import { gzipSync } from "node:zlib";
import { fileURLToPath } from "node:url";
import {
  DIST,
  artifact,
  launch,
  launchSoftwareGl,
  measureFrames,
  newAppContext,
  openApp,
  set,
  startServer,
  state,
  until,
} from "./lib.mjs";

const MB = 1e6;

/** Measures every budget; returns rows { name, value, value_text, target_text, ok, asserted }. */
export async function measureBudgets(browser, url) {
  const rows = [];
  const row = (name, value, valueText, target, targetText, asserted) =>
    rows.push({
      name,
      value,
      value_text: valueText,
      target_text: targetText,
      ok: value !== null && Number.isFinite(value) && value <= target,
      asserted,
    });

  const wasm = readFileSync(join(DIST, "bladesim_bg.wasm"));
  const gz = gzipSync(wasm, { level: 9 }).length;
  // Asserted (issue 8's budget): every feature must pay for its bytes.
  row("wasm size, raw", wasm.length / MB, `${(wasm.length / MB).toFixed(2)} MB`, 7, "7 MB", true);
  row("wasm size, gzip -9", gz / MB, `${(gz / MB).toFixed(2)} MB`, 2.8, "2.8 MB", true);
  // The design worker's solver module, fetched only when a mixed design is solved live.
  const lmi = readFileSync(join(DIST, "bladesim_lmi.wasm"));
  const lmiGz = gzipSync(lmi, { level: 9 }).length;
  row("design worker wasm (LMI solver), raw / gzip -9", lmi.length / MB, `${(lmi.length / MB).toFixed(2)} / ${(lmiGz / MB).toFixed(2)} MB`, 1.5, "1.5 MB raw", false);

  // Time to first frame: navigation start -> first frame the app publishes, fresh profile
  // (nothing cached), median of 3 loads.
  const ttff = [];
  for (let i = 0; i < 3; i++) {
    const ctx = await newAppContext(browser);
    const p = await ctx.newPage();
    await openApp(p, url, 1);
    ttff.push(await p.evaluate(() => window.__bladesimFirstFrameMs));
    await ctx.close();
  }
  ttff.sort((a, b) => a - b);
  const ttffMs = ttff[1];
  row("time to first frame (median of 3)", ttffMs / 1e3, `${(ttffMs / 1e3).toFixed(2)} s`, 2, "2 s", false);

  // Steady frames with every panel open: app CPU time per frame and the frame interval.
  const ctx = await browser.newContext({ viewport: { width: 1280, height: 720 } });
  const p = await ctx.newPage();
  await openApp(p, url, 3);
  const err = await set(p, { all_panels: true, paused: false });
  if (err) throw new Error(`set all_panels: ${err}`);
  await until(async () => {
    const s = await state(p);
    return s.all_panels === true || String(s.fragment ?? "").includes("all_panels=true");
  }, "all panels open");
  await p.waitForTimeout(2000);
  const cpu = [];
  let interval = 0;
  for (let i = 0; i < 30; i++) {
    const s = await state(p);
    cpu.push(s.frame_cpu_ms ?? s.frame_time_ms);
    interval = s.frame_interval_ms ?? s.frame_time_ms;
    await p.waitForTimeout(100);
  }
  writeFileSync(artifact("budget-all-panels.png"), await p.screenshot());
  cpu.sort((a, b) => a - b);
  const cpuMedian = cpu[Math.floor(cpu.length / 2)];
  row("frame CPU time, all panels (median)", cpuMedian, `${cpuMedian.toFixed(2)} ms`, 16.7, "16.7 ms", false);
  row("frame interval, all panels (1 s mean)", interval, `${interval.toFixed(2)} ms`, 16.7 * 1.1, "~16.7 ms (60 fps)", false);

  // Real-time factor of the reference scenario, run flat out in the page's wasm: 3 runs of 30
  // simulated seconds (~0.1 s each); the median is reported against the 300x target.
  const runs = await p.evaluate(() =>
    typeof window.bladesim.benchmark === "function"
      ? [0, 1, 2].map(() => JSON.parse(window.bladesim.benchmark("reference", 30)))
      : [{ error: "bladesim.benchmark is missing" }],
  );
  const good = runs.filter((r) => Number.isFinite(r.real_time_factor));
  good.sort((a, b) => a.real_time_factor - b.real_time_factor);
  const median = good.length === runs.length ? good[Math.floor(good.length / 2)] : null;
  const best = median ? good[good.length - 1] : null;
  const rtfText = (r) =>
    `${r.real_time_factor.toFixed(0)}x (${r.sim_s.toFixed(0)} s simulated in ${r.wall_ms.toFixed(0)} ms)`;
  const unmeasured = `not measured: ${runs.find((r) => r.error)?.error ?? "no result"}`;
  rows.push({
    name: "real-time factor, reference scenario (median of 3)",
    value: median ? median.real_time_factor : null,
    value_text: median ? rtfText(median) : unmeasured,
    target_text: ">= 300x",
    ok: Boolean(median) && median.real_time_factor >= 300,
    asserted: false,
  });
  // The target is reported; a floor far below it is asserted on the best run, so that a large
  // regression (or a missing benchmark) fails while a busy CI machine (a preempted run) does not.
  rows.push({
    name: "real-time factor, reference scenario (best of 3)",
    value: best ? best.real_time_factor : null,
    value_text: best ? rtfText(best) : unmeasured,
    target_text: ">= 100x floor",
    ok: Boolean(best) && best.real_time_factor >= 100,
    asserted: true,
  });
  await ctx.close();
  rows.push(...(await measureSoftwareGl(url)));
  return rows;
}

/**
 * Drawing budgets on a machine without GPU acceleration (WebGL2 on SwiftShader, the flags of
 * the developers' guide), reported: frames per second and simulated over wall time at speed 1
 * for 1280x720 with the default panels and 1600x1200 with every panel, the app's CPU per frame
 * with every panel, and the frames drawn while paused (no continuous repaint).
 */
export async function measureSoftwareGl(url) {
  const rows = [];
  const atLeast = (name, value, text, target, targetText) =>
    rows.push({ name, value, value_text: text, target_text: targetText, ok: Number.isFinite(value) && value >= target, asserted: false });
  const atMost = (name, value, text, target, targetText) =>
    rows.push({ name, value, value_text: text, target_text: targetText, ok: Number.isFinite(value) && value <= target, asserted: false });
  const browser = await launchSoftwareGl();
  try {
    for (const [w, h, all] of [
      [1280, 720, false],
      [1600, 1200, true],
    ]) {
      const ctx = await browser.newContext({ viewport: { width: w, height: h } });
      const p = await ctx.newPage();
      await openApp(p, url, 3);
      const err = await set(p, { all_panels: all, paused: false, sim_speed: 1 });
      if (err) throw new Error(`set: ${err}`);
      const m = await measureFrames(p, 5);
      const what = `${w}x${h}, ${all ? "all panels" : "default panels"}, software WebGL`;
      atLeast(`frames per second, ${what}`, m.fps, `${m.fps.toFixed(1)} fps`, all ? 15 : 30, all ? ">= 15 fps" : ">= 30 fps");
      atLeast(`simulated / wall time at speed 1, ${what}`, m.simOverWall, `${m.simOverWall.toFixed(3)}`, 0.95, ">= 0.95");
      if (!all) {
        // A live mixed redesign (Design-1, epsilon x1.25): solved in the design worker.
        await set(p, { blade: "mr-patch", controller: "mixed", design: 1 });
        const s0 = await until(async () => {
          const t = await state(p);
          return t.controller_source === "shipped" && t.design_weights && t;
        }, "the shipped Design-1", 60000);
        const w = structuredClone(s0.design_weights);
        w.epsilon = Number((w.epsilon * 1.25).toPrecision(6));
        const t0 = await p.evaluate(() => performance.now());
        await set(p, { weights: w });
        const s1 = await until(async () => {
          const t = await state(p);
          return t.controller_source !== "pending" && t.design_weights?.epsilon === w.epsilon && t;
        }, "the live redesign", 90000, 50);
        const solveS = ((await p.evaluate(() => performance.now())) - t0) / 1e3;
        const during = (s1.frames - s0.frames) / solveS;
        const ok = s1.controller_source === "live";
        atMost(`mixed Design-1 redesign in the page (design worker), ${what}`, ok ? solveS : NaN, ok ? `${solveS.toFixed(2)} s` : `failed: ${s1.error}`, 5, "<= 5 s");
        atLeast(`frames per second during the redesign, ${what}`, during, `${during.toFixed(1)} fps`, 10, ">= 10 fps");
      }
      if (all) {
        atMost(`app CPU per frame (median), ${what}`, m.cpuMedianMs, `${m.cpuMedianMs.toFixed(2)} ms`, 8, "<= 8 ms");
        await set(p, { paused: true });
        await p.waitForTimeout(1000);
        const a = await state(p);
        await p.waitForTimeout(3000);
        const b = await state(p);
        const idle = (b.frames - a.frames) / 3;
        atMost("frames per second while paused, nothing changing", idle, `${idle.toFixed(2)} fps`, 1, "<= 1 fps");
      }
      writeFileSync(artifact(`budget-software-gl-${w}x${h}.png`), await p.screenshot());
      await ctx.close();
    }
  } finally {
    await browser.close();
  }
  return rows;
}

export function printBudgets(rows) {
  const w = Math.max(...rows.map((r) => r.name.length));
  const v = Math.max(...rows.map((r) => r.value_text.length));
  console.log("\nbudgets (web/dist, headless Chromium on 127.0.0.1)");
  console.log(`${"budget".padEnd(w)}  ${"measured".padEnd(v)}  target         status`);
  for (const r of rows) {
    const status = r.ok ? "ok" : r.asserted ? "OVER (asserted)" : "over/unmeasured (reported)";
    console.log(`${r.name.padEnd(w)}  ${r.value_text.padEnd(v)}  ${r.target_text.padEnd(13)}  ${status}`);
  }
  console.log("");
}

if (process.argv[1] && fileURLToPath(import.meta.url) === process.argv[1]) {
  const { server, url } = await startServer();
  const browser = await launch();
  try {
    const rows = await measureBudgets(browser, url);
    printBudgets(rows);
    writeFileSync(artifact("budgets.json"), JSON.stringify(rows, null, 2));
    process.exitCode = rows.every((r) => r.ok || !r.asserted) ? 0 : 1;
  } finally {
    await browser.close();
    server.close();
  }
}
