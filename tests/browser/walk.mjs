// A lecturer's walk through the page, for looking at: software GL (no GPU), 1280x720 and
// presentation mode at 1920x1080, one screenshot per stop in tests/artifacts/browser/walk-*.png.
// Not part of .ci/run (it asserts little; the screenshots are for eyes).
//   node tests/browser/walk.mjs
import {
  artifact,
  launchSoftwareGl,
  newAppContext,
  openApp,
  set,
  startServer,
  state,
  until,
  waitSim,
} from "./lib.mjs";

const { server, url } = await startServer();
const browser = await launchSoftwareGl();
const log = [];
const shot = async (page, name, note) => {
  await new Promise((r) => setTimeout(r, 600));
  await page.screenshot({ path: artifact(`walk-${name}.png`) });
  const s = await state(page);
  log.push(`${name}: t = ${s.sim_time_s.toFixed(2)} s, ${note}`);
};
const must = async (page, patch) => {
  const e = await set(page, patch);
  if (e !== "") throw new Error(`set ${JSON.stringify(patch)} -> ${e}`);
};

try {
  const ctx = await newAppContext(browser);
  const page = await ctx.newPage();
  await openApp(page, url);
  await waitSim(page, 1.5);
  await shot(page, "01-start", "first view");

  await must(page, { lesson: "electromagnet", lesson_step: 2 });
  await waitSim(page, 1.0);
  await shot(page, "02-electromagnet-2", "bias step before the action");
  const t0 = (await state(page)).sim_time_s;
  await must(page, { bias_current_a: 3 });
  await waitSim(page, 1.0);
  const s = await state(page);
  await shot(page, "03-electromagnet-2-done", `bias 3 A, time ${t0.toFixed(2)} -> ${s.sim_time_s.toFixed(2)} s, action ${JSON.stringify(s.lesson_action)}`);

  await must(page, { lesson: "robust", lesson_step: 2 });
  await waitSim(page, 0.5);
  await must(page, { design: 2 });
  await until(async () => (await state(page)).controller_source !== "pending", "design 2", 60000);
  await waitSim(page, 0.5);
  await shot(page, "04-robust-2-done", `design 2: ${JSON.stringify((await state(page)).lesson_action)}`);

  await must(page, { lesson: "control", lesson_step: 2 });
  await waitSim(page, 0.5);
  await shot(page, "05-control-2-bode", "Bode with its legend above");

  await must(page, { lesson: "your-controller", lesson_step: 1 });
  await must(page, { controller: "custom", custom_controller: "tf([-1.8e5 0], [1 264 35530])" });
  await waitSim(page, 0.5);
  await shot(page, "06-custom-tf", `controller ${(await state(page)).controller_source}`);

  const refused = await set(page, { controller: "custom", custom_controller: "tf([3e4], [1])" });
  await must(page, { sandbox: true });
  await must(page, { controller: "custom", custom_controller: "tf([3e4], [1])" });
  await waitSim(page, 2.0);
  const sb = await state(page);
  await shot(page, "07-sandbox", `refused outside: ${refused.slice(0, 80)}; in the sandbox: ${sb.controller_source}, ${sb.metrics?.verdict}`);
  await must(page, { sandbox: false });
  await waitSim(page, 0.5);
  await shot(page, "07b-sandbox-left", `controller ${(await state(page)).controller} (${(await state(page)).controller_source})`);
  await ctx.close();

  const big = await newAppContext(browser, { width: 1920, height: 1080 });
  const p2 = await big.newPage();
  await openApp(p2, url);
  await must(p2, { preset: "mr-patch-h2hinf", presentation: true });
  await waitSim(p2, 3.0);
  await shot(p2, "08-presentation", "presentation, control on");
  await must(p2, { added_mass_pct: 10 });
  await waitSim(p2, 1.0);
  await shot(p2, "09-presentation-added-mass", "10 % added mass mid-run");
  await big.close();
} finally {
  console.log(log.join("\n"));
  await browser.close();
  server.close();
}
