// Shared helpers of the browser tests and budgets: serve web/dist on loopback, launch Debian's
// headless Chromium through playwright-core, open the app, read window.bladesim, and measure
// screenshots (decoded inside the browser, so no image library is needed).
import { chromium } from "playwright-core";
import { existsSync, mkdirSync } from "node:fs";
import { dirname, join } from "node:path";
import { fileURLToPath } from "node:url";
import { serve } from "../../web/serve.mjs";

export const ROOT = join(dirname(fileURLToPath(import.meta.url)), "..", "..");
export const DIST = process.env.BLADESIM_DIST ?? join(ROOT, "web", "dist");
export const ARTIFACTS = join(ROOT, "tests", "artifacts", "browser");

/** Chromium flags that render eframe through WebGL2 (SwiftShader) without a GPU or network. */
export const CHROMIUM_ARGS = [
  "--no-sandbox",
  "--disable-gpu",
  "--enable-unsafe-swiftshader",
  "--disable-quic",
  "--no-first-run",
  "--disable-background-networking",
  "--disable-component-update",
  "--disable-sync",
  "--disable-background-timer-throttling",
  "--disable-renderer-backgrounding",
  "--disable-backgrounding-occluded-windows",
];

export function chromiumPath() {
  const p = process.env.CHROMIUM ?? "/usr/bin/chromium";
  if (!existsSync(p)) {
    throw new Error(`${p} not found: run 'bash web/setup.sh' (installs Debian's chromium)`);
  }
  return p;
}

/** Starts the static server on a free loopback port; returns { server, url }. */
export async function startServer() {
  if (!existsSync(join(DIST, "bladesim_bg.wasm"))) {
    throw new Error(`${DIST}/bladesim_bg.wasm missing: run 'bash web/build.sh' first`);
  }
  return serve({ dir: DIST, port: Number(process.env.BLADESIM_TEST_PORT ?? 0) });
}

/** Launches headless Chromium (a fresh temporary profile per launch). */
export function launch(extraArgs = []) {
  return chromium.launch({
    executablePath: chromiumPath(),
    headless: true,
    args: [...CHROMIUM_ARGS, ...extraArgs],
  });
}

export function artifact(name) {
  mkdirSync(ARTIFACTS, { recursive: true });
  return join(ARTIFACTS, name);
}

/**
 * A fresh browser context (empty profile: no localStorage, no cache) whose pages record
 * `window.__bladesimFirstFrameMs`: performance.now() (ms since navigation start) at the first
 * animation frame in which the app reports a drawn frame.
 */
export async function newAppContext(browser, viewport = { width: 1280, height: 720 }) {
  const ctx = await browser.newContext({ viewport });
  await ctx.addInitScript(() => {
    const poll = () => {
      try {
        if (window.bladesim && JSON.parse(window.bladesim.state()).frames >= 1) {
          window.__bladesimFirstFrameMs = performance.now();
          return;
        }
      } catch {
        // not started yet
      }
      requestAnimationFrame(poll);
    };
    requestAnimationFrame(poll);
  });
  return ctx;
}

/** Records console errors and uncaught page errors of a page. */
export function watchErrors(page) {
  const errors = [];
  page.on("console", (m) => {
    if (m.type() === "error") errors.push(`console.error: ${m.text()}`);
  });
  page.on("pageerror", (e) => errors.push(`pageerror: ${e.message}`));
  page.on("requestfailed", (r) => errors.push(`request failed: ${r.url()}`));
  page.on("response", (r) => {
    if (r.status() >= 400) errors.push(`HTTP ${r.status()}: ${r.url()}`);
  });
  return errors;
}

/** window.bladesim.state() parsed. */
export async function state(page) {
  return JSON.parse(await page.evaluate(() => window.bladesim.state()));
}

/** window.bladesim.set(patch) -> "" on success or the error string. */
export async function set(page, patch) {
  const arg = typeof patch === "string" ? patch : JSON.stringify(patch);
  return page.evaluate((a) => window.bladesim.set(a) ?? "", arg);
}

/** Polls fn() (async) until it returns a truthy value; throws with `what` after timeoutMs. */
export async function until(fn, what, timeoutMs = 20000, stepMs = 50) {
  const t0 = Date.now();
  let last;
  for (;;) {
    last = await fn();
    if (last) return last;
    if (Date.now() - t0 > timeoutMs) throw new Error(`timed out after ${timeoutMs} ms: ${what}`);
    await new Promise((r) => setTimeout(r, stepMs));
  }
}

/** Navigates to url and waits until the app has drawn `frames` frames (or shows an error). */
export async function openApp(page, url, frames = 3) {
  await page.goto(url);
  return waitReady(page, frames);
}

export async function waitReady(page, frames = 3) {
  await until(
    () =>
      page.evaluate((n) => {
        const err = document.getElementById("bladesim_error");
        if (err && !err.hidden) throw new Error(`page shows an error: ${err.innerText}`);
        if (!window.bladesim) return false;
        return JSON.parse(window.bladesim.state()).frames >= n;
      }, frames),
    `app to draw ${frames} frames`,
    60000,
  );
  return state(page);
}

/** Waits until the simulated time has advanced by dt_s; returns the new state. */
export async function waitSim(page, dtS, timeoutMs = 60000) {
  const t0 = (await state(page)).sim_time_s;
  return until(async () => {
    const s = await state(page);
    return s.sim_time_s >= t0 + dtS ? s : null;
  }, `simulated time to advance ${dtS} s from ${t0}`, timeoutMs);
}

/**
 * Pixel statistics of PNG screenshots, decoded in a helper page of the same browser:
 * { width, height, distinct, dominantShare } for one image, and the share of pixels that differ
 * (any channel by more than 8/255) between two.
 */
export async function imageStats(browser, pngA, pngB = null) {
  const page = await browser.newPage();
  try {
    return await page.evaluate(
      async ([a, b]) => {
        const decode = async (b64) => {
          const bytes = Uint8Array.from(atob(b64), (c) => c.charCodeAt(0));
          const bmp = await createImageBitmap(new Blob([bytes], { type: "image/png" }));
          const c = new OffscreenCanvas(bmp.width, bmp.height);
          const ctx = c.getContext("2d");
          ctx.drawImage(bmp, 0, 0);
          return ctx.getImageData(0, 0, bmp.width, bmp.height);
        };
        const ia = await decode(a);
        const counts = new Map();
        for (let i = 0; i < ia.data.length; i += 4) {
          const k = (ia.data[i] << 16) | (ia.data[i + 1] << 8) | ia.data[i + 2];
          counts.set(k, (counts.get(k) ?? 0) + 1);
        }
        const n = ia.width * ia.height;
        const out = {
          width: ia.width,
          height: ia.height,
          distinct: counts.size,
          dominantShare: Math.max(...counts.values()) / n,
        };
        if (b) {
          const ib = await decode(b);
          let diff = 0;
          for (let i = 0; i < ia.data.length; i += 4) {
            if (
              Math.abs(ia.data[i] - ib.data[i]) > 8 ||
              Math.abs(ia.data[i + 1] - ib.data[i + 1]) > 8 ||
              Math.abs(ia.data[i + 2] - ib.data[i + 2]) > 8
            ) {
              diff++;
            }
          }
          out.diffShare = diff / n;
        }
        return out;
      },
      [pngA.toString("base64"), pngB ? pngB.toString("base64") : null],
    );
  } finally {
    await page.close();
  }
}

/**
 * A minimal test runner: sequential, prints each result and `N passed, N failed` at the end.
 * $BLADESIM_BROWSER_ONLY=text runs only the tests whose name contains `text`, and the first
 * (which loads the page), while developing.
 */
export function makeRunner() {
  const results = [];
  const only = process.env.BLADESIM_BROWSER_ONLY;
  return {
    async test(name, fn) {
      if (only && results.length > 0 && !name.includes(only)) return;
      const t0 = Date.now();
      try {
        const note = await fn();
        results.push({ name, ok: true });
        console.log(`ok   ${name} (${Date.now() - t0} ms)${note ? `: ${note}` : ""}`);
      } catch (e) {
        results.push({ name, ok: false });
        console.log(`FAIL ${name} (${Date.now() - t0} ms): ${e?.stack ?? e}`);
      }
    },
    summary() {
      const passed = results.filter((r) => r.ok).length;
      return { passed, failed: results.length - passed };
    },
  };
}

export function assert(cond, msg) {
  if (!cond) throw new Error(`assertion failed: ${msg}`);
}

/**
 * Chromium flags of a machine without GPU acceleration as the developers' guide measures it:
 * WebGL2 through ANGLE on SwiftShader (a blank WebGL2 page draws 60 fps with them here).
 */
export const SOFTWARE_GL_ARGS = [
  ...CHROMIUM_ARGS.filter((a) => a !== "--disable-gpu"),
  "--use-angle=swiftshader",
  "--ignore-gpu-blocklist",
];

/** Launches headless Chromium with [`SOFTWARE_GL_ARGS`]. */
export function launchSoftwareGl() {
  return chromium.launch({ executablePath: chromiumPath(), headless: true, args: SOFTWARE_GL_ARGS });
}

/**
 * Frames per second, simulated over wall time and the median app CPU per frame of a running
 * page over `seconds` (wall time read inside the page), after `warmupMs`.
 */
export async function measureFrames(page, seconds = 5, warmupMs = 2000) {
  await page.waitForTimeout(warmupMs);
  const read = () =>
    page.evaluate(() => ({ s: JSON.parse(window.bladesim.state()), t: performance.now() }));
  const a = await read();
  const cpu = [];
  const n = Math.max(1, Math.round(seconds * 5));
  for (let i = 0; i < n; i++) {
    await page.waitForTimeout(200);
    cpu.push((await read()).s.frame_cpu_ms);
  }
  const b = await read();
  const wall = (b.t - a.t) / 1e3;
  // The app's own clock of the two frames read (wall_time_s), when it has one: simulated time
  // advances per frame, so the page's clock at an arbitrary read would err by up to a frame.
  const appWall = b.s.wall_time_s - a.s.wall_time_s;
  cpu.sort((x, y) => x - y);
  return {
    fps: (b.s.frames - a.s.frames) / wall,
    simOverWall: (b.s.sim_time_s - a.s.sim_time_s) / (appWall > 0 ? appWall : wall),
    cpuMedianMs: cpu[Math.floor(cpu.length / 2)],
    wallS: wall,
    behind: b.s.behind_real_time ?? null,
  };
}
