// Browser tests of the bladesim web app: the bundle in web/dist (bash web/build.sh) served on
// loopback, driven in Debian's headless Chromium through playwright-core. Screenshots go to
// tests/artifacts/browser/. Ends with the budgets table and the line `N passed, N failed`.
//   node tests/browser/run.mjs            (BLADESIM_SKIP_BUDGETS=1 skips the budgets)
import { execFileSync } from "node:child_process";
import { readFileSync, writeFileSync } from "node:fs";
import {
  DIST,
  ROOT,
  artifact,
  assert,
  imageStats,
  launch,
  launchSoftwareGl,
  makeRunner,
  measureFrames,
  newAppContext,
  openApp,
  set,
  startServer,
  state,
  until,
  waitReady,
  waitSim,
  watchErrors,
} from "./lib.mjs";
import { measureBudgets, printBudgets } from "./budgets.mjs";

const { server, url } = await startServer();
const browser = await launch();
const { test, summary } = makeRunner();
const context = await newAppContext(browser);
const page = await context.newPage();
const errors = watchErrors(page);
let controllerOn = null;

/** The `bladesim` command: $BLADESIM_CLI (the binary `cargo test` built) or cargo run. */
const cliCommand = () => (process.env.BLADESIM_CLI
  ? [process.env.BLADESIM_CLI, []]
  : ["cargo", ["run", "-q", "-p", "sim-core", "--bin", "bladesim", "--"]]);

const shot = async (p, name) => {
  const png = await p.screenshot();
  writeFileSync(artifact(name), png);
  return png;
};

await test("page loads and the app draws frames", async () => {
  const s = await openApp(page, url, 5);
  assert(typeof s.version === "string" && s.version.length > 0, `version ${s.version}`);
  const version = await page.evaluate(() => window.bladesim.version);
  assert(version === s.version, `bladesim.version ${version} == state().version ${s.version}`);
  const loadingHidden = await page.evaluate(
    () => document.getElementById("bladesim_loading").hidden,
  );
  assert(loadingHidden, "the loading message is gone once the app runs");
  const firstMs = await page.evaluate(() => window.__bladesimFirstFrameMs);
  return `version ${s.version}, renderer ${s.renderer}, first frame ${firstMs?.toFixed(0)} ms after navigation`;
});

if (summary().failed > 0) {
  // Everything below needs a running app; fail fast instead of timing out test by test.
  await shot(page, "00-did-not-start.png").catch(() => {});
  console.log(`console/page errors: ${errors.join("\n") || "none"}`);
  console.log("0 passed, 1 failed");
  await browser.close();
  server.close();
  process.exit(1);
}

await test("renders through WebGL2 or WebGPU", async () => {
  const s = await state(page);
  assert(["webgl2", "webgpu"].includes(s.renderer), `renderer = ${JSON.stringify(s.renderer)}`);
  return s.renderer;
});

await test("canvas is drawn (not blank)", async () => {
  await waitSim(page, 0.3);
  const png = await shot(page, "01-loaded.png");
  const st = await imageStats(browser, png);
  assert(st.width === 1280 && st.height === 720, `screenshot ${st.width}x${st.height}`);
  assert(st.distinct >= 16, `${st.distinct} distinct colours (>= 16)`);
  assert(st.dominantShare < 0.98, `the most common colour covers ${st.dominantShare} (< 0.98)`);
  return `${st.distinct} colours, dominant colour ${(100 * st.dominantShare).toFixed(1)} %`;
});

await test("canvas animates (two screenshots differ)", async () => {
  const a = await shot(page, "02-frame-a.png");
  await waitSim(page, 0.25);
  const b = await shot(page, "03-frame-b.png");
  const st = await imageStats(browser, a, b);
  assert(st.diffShare > 0.0005, `${st.diffShare} of the pixels changed (> 0.05 %)`);
  return `${(100 * st.diffShare).toFixed(2)} % of pixels changed`;
});

await test("simulated time advances", async () => {
  const a = await state(page);
  await page.waitForTimeout(1000);
  const b = await state(page);
  assert(b.sim_time_s > a.sim_time_s, `sim_time_s ${a.sim_time_s} -> ${b.sim_time_s}`);
  assert(b.frames > a.frames, `frames ${a.frames} -> ${b.frames}`);
  const rate = (b.sim_time_s - a.sim_time_s) / 1.0;
  const fps = (b.frames - a.frames) / 1.0;
  return `${rate.toFixed(2)} simulated s per wall s, ~${fps.toFixed(0)} frames/s`;
});

/** RMS of the tip over the last second once `settleS` more simulated seconds have passed. */
const rmsAfter = async (patch, settleS = 2.5) => {
  const err = await set(page, patch);
  assert(err === "", `set(${JSON.stringify(patch)}) -> ${JSON.stringify(err)}`);
  await until(async () => {
    const s = await state(page);
    return Object.entries(patch).every(([k, v]) => s[k] === v);
  }, `state to show ${JSON.stringify(patch)}`);
  const s = await waitSim(page, settleS);
  assert(Number.isFinite(s.tip_rms_1s_m), `tip_rms_1s_m ${s.tip_rms_1s_m}`);
  return s.tip_rms_1s_m;
};

await test("switching the controller on lowers the tip RMS", async () => {
  const s = await state(page);
  // The controller to switch on: $BLADESIM_TEST_CONTROLLER, else the thesis's switching LQG
  // (section 5.6; designed live in the browser in milliseconds), else the first one that is
  // not "off". Ids are the CLI/scenario method ids.
  const wanted = process.env.BLADESIM_TEST_CONTROLLER ?? "lqg";
  controllerOn = s.controllers.includes(wanted) ? wanted : s.controllers.find((c) => c !== "off");
  assert(s.controllers.includes("off") && controllerOn, `controllers ${s.controllers}`);
  const off = await rmsAfter({ controller: "off", air_speed_m_s: 10, seed: 2 });
  // A new seed restarts the runs, so the controller is on from the start: a vibration already
  // grown large saturates the actuator (coil current 0 to 2 i0), which cannot pull it down.
  const on = await rmsAfter({ controller: controllerOn, seed: 1 });
  const after = await state(page);
  const twin = after.tip_rms_1s_uncontrolled_m;
  assert(on < 0.8 * twin, `rms with ${controllerOn} ${on} < 0.8 x rms of the uncontrolled twin ${twin}`);
  assert(!["failed", "pending"].includes(after.controller_source), `controller_source ${after.controller_source}: ${after.error}`);
  await shot(page, "04-controller-on.png");
  return `off ${(off * 1e3).toFixed(3)} mm (seed 2); ${controllerOn} ${(on * 1e3).toFixed(3)} mm vs its uncontrolled twin ${(twin * 1e3).toFixed(3)} mm (${after.controller_source})`;
});

/** CSV text (header row) to an array of row objects of numbers. */
const parseCsv = (text) => {
  const [head, ...lines] = text.trim().split("\n");
  const cols = head.split(",");
  return lines.map((l) => Object.fromEntries(l.split(",").map((v, i) => [cols[i], Number(v)])));
};

/**
 * Runs `patch` in the page from t = 0 and `bladesim simulate ...cliArgs --duration 20 --csv` in
 * the CLI, and compares the samples of the page's first 3.2 s: the same columns and times, the
 * tip, twin and sensor within 1e-9 m. Returns the state at the start and the comparison.
 */
const pageVsCli = async (patch, cliArgs, name) => {
  const err = await set(page, { ...patch, paused: false });
  assert(err === "", `set ${JSON.stringify(patch).slice(0, 80)} -> ${err}`);
  const s0 = await until(async () => {
    const t = await state(page);
    return t.seed === patch.seed && t.controller_source !== "pending" && t.sim_time_s < 1.0 && t;
  }, "the run to restart");
  await until(async () => (await state(page)).sim_time_s >= 3.2, "3.2 simulated seconds", 60000);
  const pageCsv = await page.evaluate(() => window.bladesim.csv());
  writeFileSync(artifact(`${name}-page.csv`), pageCsv);
  const cliPath = artifact(`${name}-cli.csv`);
  // $BLADESIM_CLI: the binary `cargo test` just built (tests/run-all.sh); else cargo builds it.
  const args = ["simulate", ...cliArgs, "--seed", String(patch.seed), "--duration", "20", "--csv", cliPath];
  const [cmd, base] = cliCommand();
  const cmdArgs = [...base, ...args];
  execFileSync(cmd, cmdArgs, { cwd: ROOT, stdio: ["ignore", "ignore", "inherit"] });
  const cliText = readFileSync(cliPath, "utf8");
  assert(pageCsv.split("\n")[0] === cliText.split("\n")[0], `same columns: ${pageCsv.split("\n")[0]}`);
  const pageRows = parseCsv(pageCsv);
  const cliByTime = new Map(parseCsv(cliText).map((r) => [r.t_s.toFixed(6), r]));
  let n = 0;
  let worst = 0;
  for (const r of pageRows) {
    const c = cliByTime.get(r.t_s.toFixed(6));
    if (!c) continue;
    n += 1;
    for (const k of ["tip_m", "tip_uncontrolled_m", "sensor_m"]) {
      worst = Math.max(worst, Math.abs(r[k] - c[k]));
    }
    assert(r.control_on === c.control_on, `control_on at t = ${r.t_s}`);
  }
  assert(pageRows.length >= 3000, `${pageRows.length} page samples (>= 3000 for 3 s at 1 kHz)`);
  assert(n === pageRows.length, `${n} of ${pageRows.length} page sample times are the CLI's`);
  assert(worst <= 1e-9, `largest page - CLI difference ${worst} m (<= 1e-9 m)`);
  return { s0, n, worst };
};

await test("the page and the CLI compute the same run (CSV samples within 1e-9 m)", async () => {
  // One model, one design path: the page's run of a preset is `bladesim simulate --preset`.
  const preset = "mr-filled-h2hinf";
  const { s0, n, worst } = await pageVsCli({ preset, seed: 7 }, ["--preset", preset], "preset");
  assert(s0.blade === "mr-filled", `blade ${s0.blade}`);
  assert(s0.controller_source === "shipped", `controller_source ${s0.controller_source} (${s0.error})`);
  return `${n} samples, largest difference ${worst.toExponential(2)} m`;
});

await test("a controller from python-control runs in the page as in the CLI; a bad one is refused", async () => {
  // sim-core/tests/fixtures/custom: an LQG made by python-control on the MR patch's plant.
  const dir = "sim-core/tests/fixtures/custom";
  const lqg = JSON.parse(readFileSync(`${ROOT}/${dir}/lqg-discrete.json`, "utf8"));
  const expected = JSON.parse(readFileSync(`${ROOT}/${dir}/lqg-expected.json`, "utf8"));
  const preset = "mr-patch-h2hinf";
  const { s0, n, worst } = await pageVsCli(
    { preset, seed: 9, controller: "custom", custom_controller: lqg },
    ["--preset", preset, "--controller", `${dir}/lqg-discrete.json`],
    "custom",
  );
  assert(s0.controller === "custom" && s0.controller_source === "custom", `controller ${s0.controller} ${s0.controller_source} (${s0.error})`);
  const ours = s0.design_gain_reduction_db;
  expected.gain_reduction_db.forEach((want, k) => {
    assert(Math.abs(ours[k] - want) < 0.01, `mode ${k + 1}: page ${ours[k]} vs python-control ${want}`);
  });
  // Refused with the reason; the blade keeps running the LQG.
  for (const [bad, why] of [
    [{ num: [1e8], den: [1] }, "unstable"],
    [{ a: [[-1]], b: [[1, 1]], c: [[1]], d: [[0, 0]] }, "1 input"],
    [{ num: [1], den: [1], dt: 0.01 }, "controller.system.dt"],
  ]) {
    const e = await set(page, { custom_controller: bad });
    assert(e.includes(why), `${JSON.stringify(bad)} -> ${e}`);
  }
  const s1 = await state(page);
  assert(s1.controller_source === "custom" && s1.sim_time_s > s0.sim_time_s, `after the refusals: ${s1.controller_source}`);
  await set(page, { controller: "off" });
  return `${n} samples, largest difference ${worst.toExponential(2)} m; mode 1/2 ${ours[0].toFixed(2)} / ${ours[1].toFixed(2)} dB (python-control ${expected.gain_reduction_db[0].toFixed(2)} / ${expected.gain_reduction_db[1].toFixed(2)})`;
});

await test("the robustness map fills in while the page keeps drawing", async () => {
  // The map's cells are computed on the main thread, 4 ms per frame (app/src/robustness.rs).
  const err = await set(page, { preset: "mr-patch-h2hinf", seed: 11, all_panels: true });
  assert(err === "", `set -> ${err}`);
  const t0 = Date.now();
  const f0 = (await state(page)).frames;
  const s = await until(async () => {
    const t = await state(page);
    const m = t.robustness_map;
    return m && m[1] > 0 && m[0] === m[1] && t.seed === 11 && t;
  }, "the map to fill in", 60000, 100);
  const wallS = (Date.now() - t0) / 1e3;
  await set(page, { all_panels: false });
  const [done, total, ms] = s.robustness_map;
  assert(total === 42, `${total} cells`);
  assert(s.frames - f0 >= 2, `${s.frames - f0} frames while it filled in`);
  return `${done} of ${total} cells in ${ms.toFixed(0)} ms of compute, ${wallS.toFixed(2)} s of wall time, ${s.frames - f0} frames meanwhile`;
});

await test("old snake_case ids are accepted as aliases of the kebab-case ids", async () => {
  const s = await state(page);
  assert(s.blades.includes("mr-patch") && s.controllers.includes("velocity-feedback"), `ids ${s.blades} ${s.controllers}`);
  assert(s.presets.includes("mr-filled-switching-lqg"), `presets ${s.presets}`);
  const err = await set(page, { blade: "mr_patch", controller: "velocity_feedback" });
  assert(err === "", `old ids -> ${err}`);
  await until(async () => {
    const t = await state(page);
    return t.blade === "mr-patch" && t.controller === "velocity-feedback";
  }, "state to show the kebab-case ids");
  const e2 = await set(page, { controller: "design2" });
  assert(e2 === "", `design2 -> ${e2}`);
  await until(async () => {
    const t = await state(page);
    return t.controller === "mixed" && t.design === 2;
  }, "design2 to become mixed, design 2");
  await set(page, { controller: "off", design: 1 });
  return "mr_patch -> mr-patch, velocity_feedback -> velocity-feedback, design2 -> mixed/2";
});

await test("mixed H2/Hinf Designs 1 to 3 run their shipped designs on every actuated blade", async () => {
  // The web build has no LMI solver: each weighting design comes from assets/controllers.
  const seen = [];
  for (const blade of ["mr-patch", "pzt-patch", "mr-filled"]) {
    for (const design of [1, 2, 3]) {
      const err = await set(page, { blade, controller: "mixed", design });
      assert(err === "", `set ${blade} mixed ${design} -> ${err}`);
      const s = await until(async () => {
        const t = await state(page);
        return t.blade === blade && t.design === design && t.controller_source !== "pending" && t;
      }, `${blade} design ${design} to be installed`);
      assert(s.controller_source === "shipped", `${blade} design ${design}: ${s.controller_source} (${s.error})`);
      seen.push(`${blade}/${design}`);
    }
  }
  // The last one runs: the controlled tip moves less than its uncontrolled twin.
  const s = await waitSim(page, 2.5);
  assert(s.tip_rms_1s_m < 0.8 * s.tip_rms_1s_uncontrolled_m, `mixed D3 ${s.tip_rms_1s_m} vs twin ${s.tip_rms_1s_uncontrolled_m}`);
  await set(page, { blade: "mr-patch", controller: "off", design: 1 });
  return `${seen.length} shipped: ${seen.join(", ")}`;
});

await test("the lumped model runs in the page with its own mixed design", async () => {
  // blade.model "lumped" (docs/model.md §1): the engine and the design plant on 7 rigid
  // elements. A shipped design is used only on the plant it was made for (the beam), so the
  // lumped plant gets its own Design-1, solved in the page's design worker.
  const err = await set(page, { blade: "mr-patch", controller: "mixed", design: 1, blade_model: "lumped", lumped_elements: 7 });
  assert(err === "", `set lumped -> ${err}`);
  const s0 = await until(async () => {
    const t = await state(page);
    return t.blade_model === "lumped-7" && t.controller_source !== "pending" && t;
  }, "the lumped model to run", 90000);
  assert(s0.controller_source === "live", `lumped: ${s0.controller_source} (${s0.error})`);
  const s = await waitSim(page, 2.5);
  assert(s.tip_rms_1s_m < 0.8 * s.tip_rms_1s_uncontrolled_m, `lumped ${s.tip_rms_1s_m} vs twin ${s.tip_rms_1s_uncontrolled_m}`);
  await set(page, { blade_model: "beam", controller: "off" });
  await until(async () => (await state(page)).blade_model === "beam", "back to the beam");
  return `lumped-7, its own Design-1: ${(s.tip_rms_1s_m * 1e6).toFixed(1)} um vs twin ${(s.tip_rms_1s_uncontrolled_m * 1e6).toFixed(1)} um`;
});

await test("Riccati Hinf is designed live in the page, also for a moved sensor", async () => {
  // Riccati Hinf needs no LMI solver: the page designs it (milliseconds), like the CLI. Moving
  // the sensor designs it again for the new position (Scenario::with_sensor_position_m).
  const out = [];
  for (const sensor_position_m of [0.7, 0.6]) {
    const err = await set(page, { blade: "mr-filled", controller: "hinf", design: 1, sensor_position_m });
    assert(err === "", `set hinf at ${sensor_position_m} m -> ${err}`);
    const s = await until(async () => {
      const t = await state(page);
      return t.controller === "hinf" && t.sensor_position_m === sensor_position_m && t.controller_source !== "pending" && t;
    }, `hinf at ${sensor_position_m} m to be installed`);
    assert(s.controller_source === "live", `hinf at ${sensor_position_m} m: ${s.controller_source} (${s.error})`);
    const r = await waitSim(page, 2.5);
    assert(r.tip_rms_1s_m < 0.8 * r.tip_rms_1s_uncontrolled_m, `hinf at ${sensor_position_m} m: ${r.tip_rms_1s_m} vs twin ${r.tip_rms_1s_uncontrolled_m}`);
    out.push(`${sensor_position_m} m: ${(r.tip_rms_1s_m * 1e6).toFixed(1)} um vs ${(r.tip_rms_1s_uncontrolled_m * 1e6).toFixed(1)} um`);
  }
  await set(page, { blade: "mr-patch", controller: "off", design: 1, sensor_position_m: 0.7 });
  return out.join("; ");
});

await test("a mixed H2/Hinf redesign with edited weights is solved live in the page's design worker", async () => {
  // The page's bundle has no LMI solver: the design path hands the LMI to web/design-worker.js
  // (sim-core's solver built for WASI) and finishes the design with its solution. The page
  // keeps drawing meanwhile, and the design is the CLI's (achieved norms within 0.1 %).
  let err = await set(page, { blade: "mr-patch", controller: "mixed", design: 1, sensor_position_m: 0.7, paused: false });
  assert(err === "", `set mixed -> ${err}`);
  const s0 = await until(async () => {
    const t = await state(page);
    return t.controller === "mixed" && t.controller_source === "shipped" && t.design_weights && t;
  }, "the shipped Design-1 with its weights in state().design_weights");
  const edited = structuredClone(s0.design_weights);
  edited.epsilon = Number((s0.design_weights.epsilon * 1.25).toPrecision(6));
  const t0 = Date.now();
  err = await set(page, { weights: edited });
  assert(err === "", `set weights -> ${err}`);
  let sawPending = false;
  let maxIterations = 0;
  const s1 = await until(async () => {
    const t = await state(page);
    if (t.controller_source === "pending") sawPending = true;
    maxIterations = Math.max(maxIterations, t.design_progress_iterations ?? 0);
    return t.controller_source !== "pending" && t.design_weights?.epsilon === edited.epsilon && t;
  }, "the live redesign to finish", 90000, 100);
  const wallS = (Date.now() - t0) / 1e3;
  const fps = (s1.frames - s0.frames) / wallS;
  assert(s1.controller_source === "live", `controller_source ${s1.controller_source} (${s1.error})`);
  assert(sawPending, "the design was pending while the worker solved it");
  assert(s1.frames - s0.frames >= 3, `${s1.frames - s0.frames} frames drawn during the ${wallS.toFixed(1)} s solve`);
  assert(s1.design_achieved_norms, `achieved norms ${JSON.stringify(s1.design_achieved_norms)}`);
  // The same design by the CLI (native solver).
  const sc = JSON.parse(readFileSync(`${ROOT}/assets/presets/mr-patch-h2hinf.json`, "utf8"));
  sc.controller.weights = edited;
  delete sc.controller.shipped;
  const scPath = artifact("live-mixed-scenario.json");
  writeFileSync(scPath, JSON.stringify(sc, null, 2));
  const args = ["design", "--scenario", scPath, "--json"];
  const [cmd, cmdArgs] = process.env.BLADESIM_CLI
    ? [process.env.BLADESIM_CLI, args]
    : ["cargo", ["run", "-q", "--release", "-p", "sim-core", "--bin", "bladesim", "--", ...args]];
  const cli = JSON.parse(execFileSync(cmd, cmdArgs, { cwd: ROOT, encoding: "utf8", stdio: ["ignore", "pipe", "inherit"] }));
  const [hinf, h2] = s1.design_achieved_norms;
  const rel = (a, b) => Math.abs(a - b) / Math.abs(b);
  assert(rel(hinf, cli.achieved_hinf) <= 1e-3, `Hinf page ${hinf} vs CLI ${cli.achieved_hinf}`);
  assert(rel(h2, cli.achieved_h2) <= 1e-3, `H2 page ${h2} vs CLI ${cli.achieved_h2}`);
  const r = await waitSim(page, 2.5);
  assert(r.tip_rms_1s_m < 0.8 * r.tip_rms_1s_uncontrolled_m, `live mixed ${r.tip_rms_1s_m} vs twin ${r.tip_rms_1s_uncontrolled_m}`);
  // A moved sensor has no shipped design either: the default weights are solved live too.
  err = await set(page, { weights: null, sensor_position_m: 0.6 });
  assert(err === "", `set sensor 0.6 m -> ${err}`);
  const s2 = await until(async () => {
    const t = await state(page);
    return t.sensor_position_m === 0.6 && t.controller_source !== "pending" && t;
  }, "the live design for a sensor at 0.6 m", 90000, 100);
  assert(s2.controller_source === "live", `sensor at 0.6 m: ${s2.controller_source} (${s2.error})`);
  await set(page, { controller: "off", sensor_position_m: 0.7 });
  return `sensor at 0.6 m designed live too; solved in ${wallS.toFixed(2)} s (${maxIterations} solver iterations seen), ${fps.toFixed(1)} frames/s meanwhile; ` +
    `Hinf ${hinf.toFixed(5)} vs CLI ${cli.achieved_hinf.toFixed(5)}, H2 ${h2.toFixed(5)} vs CLI ${cli.achieved_h2.toFixed(5)}`;
});

await test("every step of every lesson is reached by set() and by its link", async () => {
  // The lessons are data (assets/lessons/*.json); state().lessons lists them. Each step's
  // settings patch shows in state() (the fields state() reports), and a lesson link opens it.
  const { readdirSync } = await import("node:fs");
  const files = readdirSync(`${ROOT}/assets/lessons`).filter((f) => f.endsWith(".json")).sort();
  const lessons = files.map((f) => JSON.parse(readFileSync(`${ROOT}/assets/lessons/${f}`, "utf8")));
  const listed = (await state(page)).lessons;
  assert(listed.length === lessons.length, `state().lessons has ${listed.length}, files ${lessons.length}`);
  let steps = 0;
  let panelChecks = 0;
  for (const l of lessons) {
    assert(listed.some((x) => x.id === l.id && x.steps === l.steps.length), `state().lessons lists ${l.id}`);
    for (let k = 1; k <= l.steps.length; k++) {
      const err = await set(page, { lesson: l.id, lesson_step: k });
      assert(err === "", `set lesson ${l.id} step ${k} -> ${err}`);
      const s = await until(async () => {
        const t = await state(page);
        return t.lesson === l.id && t.lesson_step === k && t;
      }, `lesson ${l.id} step ${k}`);
      for (const [key, v] of Object.entries(l.steps[k - 1].set)) {
        if (["preset", "blade_model", "lumped_elements", "compare"].includes(key) || !(key in s)) continue;
        assert(JSON.stringify(s[key]) === JSON.stringify(v), `${l.id} step ${k}: ${key} = ${JSON.stringify(s[key])}, the step sets ${JSON.stringify(v)}`);
      }
      // The texts as shown: every number filled in by the model, none left as a placeholder.
      const texts = s.lesson_texts ?? [];
      assert(texts.length === 4 && texts.every((t) => !t.includes("{") && !t.includes("could not be computed")),
        `${l.id} step ${k}: lesson_texts ${JSON.stringify(texts)}`);
      // Every panel the step names is open, on screen (scrolled into view under the pinned
      // lesson bar) and shows no error (state().panels).
      const named = l.steps[k - 1].panels ?? [];
      const seen = await until(async () => {
        const t = await state(page);
        const ok = named.every((n) => {
          const p = (t.panels ?? []).find((x) => x.id === n);
          return p && p.open && p.on_screen && p.errors.length === 0;
        });
        return ok ? t : null;
      }, `${l.id} step ${k}: panels ${JSON.stringify(named)} open, on screen, without error`, 8000).catch(async (e) => {
        const t = await state(page);
        throw new Error(`${e.message}; state().panels ${JSON.stringify((t.panels ?? []).filter((x) => named.includes(x.id)))}`);
      });
      panelChecks += named.length;
      await new Promise((r) => setTimeout(r, 300));
      await shot(page, `lesson-${l.id}-${k}.png`);
      steps += seen ? 1 : 0;
    }
  }
  // A link opens the lesson at its step in a fresh page.
  const p2 = await context.newPage();
  await p2.goto(`${url}#lesson=electromagnet&step=2`);
  await waitReady(p2, 3);
  const s2 = await state(p2);
  assert(s2.lesson === "electromagnet" && s2.lesson_step === 2, `link: ${s2.lesson} step ${s2.lesson_step}`);
  assert(s2.blade === "mr-filled", `link step sets the MR-filled blade: ${s2.blade}`);
  await p2.close();
  const bad = await set(page, { lesson: "modes", lesson_step: 7 });
  assert(bad.includes("lesson_step"), `step 7 of modes -> ${bad}`);
  await set(page, { lesson: "", preset: "custom", controller: "off", blade: "mr-patch", aoa_deg: 17.2, air_speed_m_s: 10, bias_current_a: 2, compare: [], added_mass_pct: 0, blade_model: "beam" });
  return `${lessons.length} lessons, ${steps} steps, ${panelChecks} named panels open, on screen and without error at 1280x720 (screenshots lesson-ID-K.png); the link #lesson=electromagnet&step=2 opens step 2`;
});

await test("every press of P toggles presentation mode (12 presses, 400 ms apart)", async () => {
  let err = await set(page, { lesson: "", challenge: "", presentation: false, paused: false });
  assert(err === "", `set -> ${err}`);
  await page.focus("canvas");
  let seq = "";
  for (let i = 0; i < 12; i++) {
    await page.keyboard.press("p");
    await new Promise((r) => setTimeout(r, 400));
    seq += (await state(page)).presentation ? "1" : "0";
  }
  assert(seq === "101010101010", `presentation after each press: ${seq}`);
  return `presentation after each press: ${seq}`;
});

await test("presentation mode at 1920x1080 shows the run's key numbers large", async () => {
  const p2 = await context.newPage();
  await p2.setViewportSize({ width: 1920, height: 1080 });
  await openApp(p2, url, 3);
  let err = await set(p2, { preset: "mr-patch-h2hinf", lesson: "", paused: false });
  assert(err === "", `set preset -> ${err}`);
  await until(async () => (await state(p2)).controller === "mixed", "the preset's controller");
  await waitSim(p2, 2.0);
  err = await set(p2, { presentation: true });
  assert(err === "", `set presentation -> ${err}`);
  const s = await until(async () => {
    const t = await state(p2);
    return t.presentation && t.key_numbers && t;
  }, "presentation mode on");
  const k = s.key_numbers;
  const close = (a, b) => Math.abs(a - b) <= 1e-9 * Math.max(1, Math.abs(b));
  assert(close(k.tip_rms_mm, s.tip_rms_1s_m * 1e3), `key tip RMS ${k.tip_rms_mm} mm vs state ${s.tip_rms_1s_m} m`);
  assert(close(k.tip_rms_uncontrolled_mm, s.tip_rms_1s_uncontrolled_m * 1e3), `twin ${k.tip_rms_uncontrolled_mm}`);
  await p2.waitForTimeout(300);
  writeFileSync(artifact("presentation-1920x1080.png"), await p2.screenshot());
  // One screen holds the key numbers, the blade and the tip plot (points: pixels / 1.6).
  const shown = await state(p2);
  const tip = shown.plots.find((q) => q.id === "tip_controlled");
  const blade = shown.panels.find((q) => q.id === "Blade view");
  assert(blade && blade.on_screen, `blade view on screen: ${JSON.stringify(blade)}`);
  assert(tip && tip.rect[3] <= 1080 / 1.6 + 1, `tip plot ends at ${tip && tip.rect[3]} pt, the screen at ${1080 / 1.6} pt`);
  err = await set(p2, { presentation: false });
  assert(err === "", `set presentation off -> ${err}`);
  await p2.close();
  return `controlled ${k.tip_rms_mm.toFixed(3)} mm, twin ${k.tip_rms_uncontrolled_mm.toFixed(3)} mm, ${k.reduction_db.toFixed(1)} dB, ${k.mean_power_w.toFixed(3)} W (screenshot presentation-1920x1080.png)`;
});

await test("a new air speed changes the running simulation: time goes on", async () => {
  let err = await set(page, { preset: "mr-patch-h2hinf", lesson: "", paused: false });
  assert(err === "", `set preset -> ${err}`);
  await waitSim(page, 1.5);
  const before = await state(page);
  err = await set(page, { air_speed_m_s: 12 });
  assert(err === "", `set air speed -> ${err}`);
  const after = await until(async () => {
    const t = await state(page);
    return t.air_speed_m_s === 12 && t.sim_time_s > before.sim_time_s + 0.2 && t;
  }, "air speed 12 m/s with time going on");
  assert(after.sim_time_s > before.sim_time_s, `time ${before.sim_time_s} -> ${after.sim_time_s}`);
  return `t = ${before.sim_time_s.toFixed(2)} s at 10 m/s -> ${after.sim_time_s.toFixed(2)} s at 12 m/s, no restart`;
});

await test("a new bias, added mass or sensor position changes the running simulation", async () => {
  let err = await set(page, { preset: "mr-patch-h2hinf", lesson: "", paused: false });
  assert(err === "", `set preset -> ${err}`);
  await waitSim(page, 1.0);
  const out = [];
  for (const patch of [{ bias_current_a: 3 }, { added_mass_pct: 10 }, { sensor_position_m: 0.6 }]) {
    const before = await state(page);
    err = await set(page, patch);
    assert(err === "", `set ${JSON.stringify(patch)} -> ${err}`);
    const [key, value] = Object.entries(patch)[0];
    const after = await until(async () => {
      const t = await state(page);
      return t[key] === value && t.sim_time_s > before.sim_time_s + 0.2 && t;
    }, `${key} ${value} with time going on`);
    assert(after.engine_available, `${key}: engine stopped: ${after.error}`);
    out.push(`${key} ${value}: t ${before.sim_time_s.toFixed(2)} -> ${after.sim_time_s.toFixed(2)} s`);
  }
  return `${out.join("; ")}, no restart`;
});

await test("the controlled and twin tip traces share one y range that holds their data", async () => {
  let err = await set(page, { all_panels: true });
  assert(err === "", `set all panels -> ${err}`);
  const s = await waitSim(page, 1.0);
  err = await set(page, { all_panels: false });
  assert(err === "", `set all panels off -> ${err}`);
  const c = s.plots.find((p) => p.id === "tip_controlled");
  const u = s.plots.find((p) => p.id === "tip_uncontrolled");
  assert(c && u, `tip plots in state().plots: ${JSON.stringify(s.plots.map((p) => p.id))}`);
  const same = (a, b) => Math.abs(a - b) <= 1e-9 * Math.max(1, Math.abs(a));
  assert(same(c.y_range[0], u.y_range[0]) && same(c.y_range[1], u.y_range[1]), `y ranges ${c.y_range} vs ${u.y_range}`);
  for (const p of [c, u]) {
    assert(p.data_y_range[0] >= p.y_range[0] && p.data_y_range[1] <= p.y_range[1], `${p.id}: data ${p.data_y_range} inside ${p.y_range}`);
  }
  return `both drawn on [${c.y_range.map((v) => v.toFixed(3)).join(", ")}] mm`;
});

await test("the mouse wheel over a plot scrolls the page and leaves the plot as it was", async () => {
  let err = await set(page, { all_panels: true, paused: true });
  assert(err === "", `set all panels, paused -> ${err}`);
  await until(async () => {
    const t = await state(page);
    return t.paused && t.plots.some((p) => p.id === "tip_controlled") && t;
  }, "paused with the tip plots drawn");
  await page.waitForTimeout(300);
  const s0 = await state(page);
  const p0 = s0.plots.find((p) => p.id === "tip_controlled");
  const [l, t, r, b] = p0.rect;
  await page.mouse.move((l + r) / 2, (t + b) / 2);
  await page.mouse.wheel(0, 400);
  const s1 = await until(async () => {
    const x = await state(page);
    const p = x.plots.find((q) => q.id === "tip_controlled");
    return (!p || p.rect[1] < t - 50) && x;
  }, "the page to scroll under the wheel", 5000);
  const p1 = s1.plots.find((p) => p.id === "tip_controlled");
  if (p1) {
    assert(JSON.stringify(p1.x_range) === JSON.stringify(p0.x_range) && JSON.stringify(p1.y_range) === JSON.stringify(p0.y_range),
      `plot ranges changed under the wheel: ${p0.x_range}/${p0.y_range} -> ${p1.x_range}/${p1.y_range}`);
  }
  err = await set(page, { all_panels: false, paused: false });
  assert(err === "", `set all panels off -> ${err}`);
  return `page scrolled from plot top ${t.toFixed(0)} to ${p1 ? p1.rect[1].toFixed(0) : "off screen"}; ranges unchanged`;
});

await test("a bias the engine cannot run is refused by set() and changes nothing", async () => {
  const s0 = await state(page);
  const err = await set(page, { blade: "mr-patch", controller: "off", bias_current_a: 4.5 });
  assert(err.includes("bias_current_a") && err.includes("critical"), `set bias 4.5 A -> ${err}`);
  await page.waitForTimeout(200);
  const s1 = await state(page);
  assert(s1.engine_available && s1.controller === s0.controller && s1.blade === s0.blade, `state changed: ${s1.controller} ${s1.blade}`);
  assert(s1.sim_time_s > s0.sim_time_s, `time stopped: ${s0.sim_time_s} -> ${s1.sim_time_s}`);
  return err;
});

await test("the page runs under a subpath of a static host and, after one visit, offline", async () => {
  // web/dist as a static host's project folder (http://host/bladesim/): relative URLs only.
  const { serve } = await import("../../web/serve.mjs");
  const sub = await serve({ dir: DIST, port: 0, prefix: "/bladesim/" });
  const ctx = await newAppContext(browser);
  const p = await ctx.newPage();
  try {
    await openApp(p, sub.url, 3);
    await waitSim(p, 0.5);
    // The service worker (web/sw.js) controls the page and holds the bundle and the solver.
    await until(() => p.evaluate(async () => {
      if (!navigator.serviceWorker?.controller) return false;
      const names = ["./bladesim_bg.wasm", "./bladesim.js", "./bladesim_lmi.wasm", "./design-worker.js"];
      const hits = await Promise.all(names.map((n) => caches.match(new URL(n, location.href).href)));
      return hits.every(Boolean);
    }), "the service worker to control the page and cache the bundle", 30000);
    // The network goes away: the server stops. A reload still starts and runs the page.
    sub.server.closeAllConnections();
    await new Promise((r) => sub.server.close(r));
    await p.reload();
    const s = await waitReady(p, 3);
    await waitSim(p, 0.5);
    const solver = await p.evaluate(async () => (await fetch("./bladesim_lmi.wasm")).ok);
    assert(solver, "the design worker's solver is served offline");
    return `served under /bladesim/, reloaded offline: engine ${s.engine_available}, the solver module from the cache`;
  } finally {
    await ctx.close();
    sub.server.close();
  }
});

await test("every design challenge gives the page's verdict as bladesim check's", async () => {
  // The page runs the challenge's preset to its duration and judges it with sim-core's
  // evaluate(), as the CLI does: the same verdict and the same values for the same controller.
  const { readdirSync } = await import("node:fs");
  const ids = readdirSync(`${ROOT}/assets/challenges`).filter((f) => f.endsWith(".json")).map((f) => f.slice(0, -5)).sort();
  assert(ids.length >= 6, `challenges: ${ids}`);
  const out = [];
  for (const id of ids) {
    const err = await set(page, { challenge: id, sim_speed: 5, paused: false });
    assert(err === "", `set challenge ${id} -> ${err}`);
    const s = await until(async () => {
      const t = await state(page);
      return t.challenge && t.challenge.id === id && t.challenge.done && t;
    }, `challenge ${id} to be judged`, 90000, 200);
    const [cmd, base] = cliCommand();
    const cli = JSON.parse(execFileSync(cmd, [...base, "--json", "check", "--challenge", id], { cwd: ROOT, encoding: "utf8" }));
    assert(s.challenge.passed === cli.passed, `${id}: page ${s.challenge.passed}, CLI ${cli.passed}`);
    for (const [i, c] of cli.criteria.entries()) {
      const p = s.challenge.criteria[i];
      assert(p.metric === c.metric && p.passed === c.passed, `${id} ${c.metric}: page ${JSON.stringify(p)}, CLI ${JSON.stringify(c)}`);
      if (typeof c.value === "number") {
        const rel = Math.abs(p.value - c.value) / Math.max(1e-12, Math.abs(c.value));
        assert(rel < 1e-6 || Math.abs(p.value - c.value) < 1e-9, `${id} ${c.metric}: page ${p.value}, CLI ${c.value}`);
      } else {
        assert(JSON.stringify(p.value) === JSON.stringify(c.value), `${id} ${c.metric}: page ${p.value}, CLI ${c.value}`);
      }
    }
    out.push(`${id} ${cli.passed ? "passed" : "not passed"}`);
  }
  await shot(page, "challenge-robust-certificate.png");
  const err = await set(page, { challenge: "", sim_speed: 1, preset: "custom", controller: "off" });
  assert(err === "", `leave the challenge -> ${err}`);
  return `${out.length} challenges, page = CLI: ${out.join(", ")}`;
});

await test("air speed 15 m/s raises the tip RMS", async () => {
  // The air speed changes the running simulation: its step of the steady force rings for a
  // few mode-1 time constants (1.7 to 2.7 s), so each speed settles 8 s before its RMS.
  const low = await rmsAfter({ controller: "off", air_speed_m_s: 8 }, 8);
  const high = await rmsAfter({ air_speed_m_s: 15 }, 8);
  assert(high > 1.2 * low, `rms at 15 m/s ${high} > 1.2 x rms at 8 m/s ${low}`);
  await shot(page, "05-air-15.png");
  return `8 m/s ${(low * 1e3).toFixed(3)} mm -> 15 m/s ${(high * 1e3).toFixed(3)} mm`;
});

await test("bad input to set returns an error and the app keeps running", async () => {
  const before = await state(page);
  const cases = [
    [{ air_speed_m_s: 99 }, "air_speed_m_s"],
    [{ air_speed_m_s: -1 }, "air_speed_m_s"],
    [{ air_speed_m_s: "fast" }, /air_speed_m_s|invalid/],
    [{ controller: "no-such-controller" }, "controller"],
    [{ preset: "no-such-preset" }, "preset"],
    [{ warp_drive: true }, "warp_drive"],
    ["{not json", /./],
    [{ controller: controllerOn, air_speed_m_s: 1e9 }, "air_speed_m_s"],
  ];
  for (const [input, mention] of cases) {
    const err = await set(page, input);
    assert(typeof err === "string" && err.length > 0, `set(${JSON.stringify(input)}) -> error`);
    const hit = typeof mention === "string" ? err.includes(mention) : mention.test(err);
    assert(hit, `error for ${JSON.stringify(input)} mentions ${mention}: ${err}`);
  }
  const after = await waitSim(page, 0.3);
  assert(after.frames > before.frames, "frames keep coming");
  assert(after.air_speed_m_s === before.air_speed_m_s, "a rejected patch changed nothing");
  assert(after.controller === before.controller, "a rejected patch (even half valid) changed nothing");
  assert(!after.error, `no app error: ${after.error}`);
  return `e.g. ${await set(page, { air_speed_m_s: 99 })}`;
});

await test("the JS API answers whatever it is given and whatever the page is doing", async () => {
  // issue 17: set(undefined) threw, benchmark({}, 1) trapped the module, a 1 MB input came
  // back whole, and a paused page applied set() only when the mouse moved over the canvas
  const odd = await page.evaluate(() =>
    [undefined, null, 5, () => 1, Symbol("s"), 10n, [1]].map((v) => {
      try {
        return window.bladesim.set(v);
      } catch (e) {
        return `THREW ${e}`;
      }
    }),
  );
  for (const r of odd) {
    assert(typeof r === "string" && r.length > 0 && !r.startsWith("THREW"), `set(odd value) -> ${r}`);
  }
  const bench = await page.evaluate(() => JSON.parse(window.bladesim.benchmark({}, 1)));
  assert(typeof bench.error === "string", `benchmark({}, 1) -> ${JSON.stringify(bench)}`);
  // issue 28 item 8: a run too short for the clock still gives a factor; one that would block
  // the page for seconds is refused at once.
  const short = await page.evaluate(() => JSON.parse(window.bladesim.benchmark("mr-filled-switching-lqg", 0.01)));
  assert(Number.isFinite(short.real_time_factor) && short.wall_ms >= 2 && short.sim_s >= 0.01,
    `benchmark(lqg, 0.01) -> ${JSON.stringify(short)}`);
  const t0 = Date.now();
  const huge = await page.evaluate(() => JSON.parse(window.bladesim.benchmark("reference", 600)));
  const blockedMs = Date.now() - t0;
  assert((huge.error?.includes("block") || huge.wall_ms <= 1000) && blockedMs < 1500,
    `benchmark(reference, 600) -> ${JSON.stringify(huge)} after ${blockedMs} ms`);
  const long = await set(page, { preset: "x".repeat(1 << 20) });
  assert(long.length > 0 && long.length < 1000, `error for a 1 MB preset is ${long.length} characters`);
  assert((await set(page, { paused: true })) === "", "pause");
  await page.waitForTimeout(500);
  const before = await state(page);
  assert((await set(page, { air_speed_m_s: 13 })) === "", "set while paused");
  const s = await until(async () => {
    const st = await state(page);
    return st.air_speed_m_s === 13 ? st : null;
  }, "a set() while paused to apply without a mouse move", 3000);
  assert(s.paused && s.frames > before.frames, `paused ${s.paused}, frames ${before.frames} -> ${s.frames}`);
  assert((await set(page, { paused: false })) === "", "resume");
  return `set(undefined) -> ${odd[0]}`;
});

await test("a reload keeps the settings", async () => {
  await rmsAfter({ controller: controllerOn, air_speed_m_s: 12.5 }, 0.1);
  await page.waitForTimeout(2500); // the URL follows at once; localStorage is saved every 2 s
  await page.reload();
  const s = await waitReady(page, 3);
  assert(s.air_speed_m_s === 12.5, `air_speed_m_s after reload ${s.air_speed_m_s}`);
  assert(s.controller === controllerOn, `controller after reload ${s.controller}`);
  // The bare address (no #s= in it) restores them too, from localStorage.
  await page.goto(url);
  const s2 = await waitReady(page, 3);
  assert(s2.air_speed_m_s === 12.5 && s2.controller === controllerOn, `bare URL: ${s2.air_speed_m_s} ${s2.controller}`);
});

await test("a shared URL restores the state in a fresh browser profile", async () => {
  // Weights edited in the design panel travel with the link (here the LQG's R).
  const lqg_weights = { q_output: 10, q_velocity: 0, r: 0.25, process_noise: 1, measurement_noise: 0.1 };
  const err = await set(page, { lqg_weights });
  assert(err === "", `set lqg_weights -> ${JSON.stringify(err)}`);
  await rmsAfter({ controller: "lqg", air_speed_m_s: 7.5 }, 0.1);
  const link = await page.evaluate(() => window.bladesim.shareUrl());
  assert(link.startsWith(url) && link.includes("#") && link.includes("7.5"), `share URL ${link}`);
  assert(link.includes("lqg_weights=") && link.includes("0.25"), `share URL without the weights: ${link}`);
  const fresh = await browser.newContext({ viewport: { width: 1280, height: 720 } });
  try {
    const p2 = await fresh.newPage();
    const errs2 = watchErrors(p2);
    const s = await openApp(p2, link, 3);
    assert(s.air_speed_m_s === 7.5 && s.controller === "lqg", `restored ${s.air_speed_m_s} ${s.controller}`);
    assert(s.fragment.includes("lqg_weights=") && s.fragment.includes("0.25"), `restored fragment ${s.fragment}`);
    // Edited weights: designed live in the page, not the shipped design.
    assert(s.controller_source === "live", `controller_source ${s.controller_source} (${s.error})`);
    assert(errs2.length === 0, `console errors: ${errs2.join("; ")}`);
    await shot(p2, "06-shared-url.png");
    return link.slice(url.length);
  } finally {
    await fresh.close();
  }
});

await test("at speed 1 the simulation keeps real time at 1280x720 in software WebGL", async () => {
  // A machine without GPU acceleration (SwiftShader, the developers' guide's flags) draws a
  // few frames per second; each frame then steps its whole interval (the cap is CPU time per
  // frame, not the frame interval), so simulated time keeps pace with wall time.
  const sw = await launchSoftwareGl();
  try {
    const ctx = await sw.newContext({ viewport: { width: 1280, height: 720 } });
    const p = await ctx.newPage();
    await openApp(p, url, 3);
    const err = await set(p, { paused: false, sim_speed: 1 });
    assert(err === "", `set -> ${err}`);
    const m = await measureFrames(p, 5);
    assert(m.simOverWall >= 0.95, `simulated / wall ${m.simOverWall.toFixed(3)} over ${m.wallS.toFixed(1)} s at ${m.fps.toFixed(1)} fps (>= 0.95)`);
    return `simulated / wall ${m.simOverWall.toFixed(3)} at ${m.fps.toFixed(1)} frames/s, app CPU ${m.cpuMedianMs.toFixed(1)} ms per frame`;
  } finally {
    await sw.close();
  }
});

await test("no console errors during the session", async () => {
  assert(errors.length === 0, errors.join("\n"));
});

await test("a Rust panic shows a readable message in the page", async () => {
  const ctx = await browser.newContext({ viewport: { width: 1280, height: 720 } });
  try {
    const p = await ctx.newPage();
    await openApp(p, url, 3);
    await p.evaluate(() => {
      try {
        window.bladesim.debugPanic();
      } catch {
        // the wasm trap after the panic hook ran
      }
    });
    const text = await until(
      () => p.evaluate(() => {
        const e = document.getElementById("bladesim_error");
        return e && !e.hidden ? e.innerText : null;
      }),
      "error box after the panic",
      5000,
    );
    assert(text.includes("crashed") && text.includes("debugPanic"), `message: ${text}`);
    const canvasHidden = await p.evaluate(
      () => getComputedStyle(document.getElementById("bladesim_canvas")).visibility === "hidden",
    );
    assert(canvasHidden, "the frozen canvas is hidden behind the message");
    await shot(p, "07-panic.png");
    return text.split("\n")[0];
  } finally {
    await ctx.close();
  }
});

await test("without WebGL2 and WebGPU the page says so", async () => {
  const noGl = await launch(["--disable-3d-apis", "--disable-webgl", "--disable-webgpu"]);
  try {
    const p = await noGl.newPage({ viewport: { width: 1280, height: 720 } });
    await p.goto(url);
    const text = await until(
      () => p.evaluate(() => {
        const e = document.getElementById("bladesim_error");
        return e && !e.hidden ? e.innerText : null;
      }),
      "error box without WebGL",
      20000,
    );
    assert(/WebGL2/.test(text) && /WebGPU/.test(text), `message: ${text}`);
    await shot(p, "08-no-webgl.png");
    return text.split("\n")[0];
  } finally {
    await noGl.close();
  }
});

await test("without WebAssembly SIMD the page says so", async () => {
  // The bundle needs wasm SIMD (web/build.sh); index.html probes it before loading the module.
  const ctx = await browser.newContext({ viewport: { width: 1280, height: 720 } });
  try {
    // A browser without wasm SIMD: only index.html's probe calls WebAssembly.validate.
    await ctx.addInitScript(() => {
      WebAssembly.validate = () => false;
    });
    const p = await ctx.newPage();
    await p.goto(url);
    const text = await until(
      () => p.evaluate(() => {
        const e = document.getElementById("bladesim_error");
        return e && !e.hidden ? e.innerText : null;
      }),
      "error box without SIMD",
      20000,
    );
    assert(/SIMD/.test(text), `message: ${text}`);
    const started = await p.evaluate(() => typeof window.bladesim === "object");
    assert(!started, "the wasm module is not loaded without SIMD");
    return text.split("\n")[0];
  } finally {
    await ctx.close();
  }
});

await page.close();
await context.close();

if (process.env.BLADESIM_SKIP_BUDGETS !== "1") {
  let budgets = [];
  await test("budgets measured", async () => {
    budgets = await measureBudgets(browser, url);
  });
  if (budgets.length) printBudgets(budgets);
  for (const b of budgets.filter((x) => x.asserted)) {
    await test(`budget: ${b.name} ${b.value_text} (budget ${b.target_text})`, async () => {
      assert(b.ok, `${b.name} = ${b.value_text}, budget ${b.target_text}`);
    });
  }
}

await browser.close();
server.close();
const { passed, failed } = summary();
console.log(`${passed} passed, ${failed} failed`);
process.exit(failed === 0 ? 0 : 1);
