// Usage: node tests/web/report_3d.js REPORT_DIR OUT_DIR
// Opens REPORT_DIR/index.html (file://, no server) in Debian's headless Chromium through
// playwright-core, waits for the 3D view, screenshots its canvas, clicks the second grasp of the
// table, screenshots again. Prints one JSON line: console errors, page errors, grasps listed, the
// grasp shown before/after, the screenshots' paths. Exits 2 on a harness failure.
const path = require("path");
const { chromium } = require("playwright-core");

(async () => {
  const [dir, out] = process.argv.slice(2);
  const browser = await chromium.launch({
    executablePath: process.env.CHROMIUM || "/usr/bin/chromium",
    args: ["--no-sandbox", "--use-angle=swiftshader", "--enable-unsafe-swiftshader", "--ignore-gpu-blocklist"],
  });
  const page = await browser.newPage({ viewport: { width: 1280, height: 1000 } });
  const consoleErrors = [], pageErrors = [];
  page.on("console", (m) => { if (m.type() === "error") consoleErrors.push(m.text()); });
  page.on("pageerror", (e) => pageErrors.push(String(e)));
  await page.goto("file://" + path.resolve(dir, "index.html"));
  await page.waitForFunction(() => window.bigraspViewer && (window.bigraspViewer.ready || window.bigraspViewer.error),
                             null, { timeout: 60000 });
  const state = await page.evaluate(() => ({ error: window.bigraspViewer.error, shown: window.bigraspViewer.shown,
                                             grasps: window.bigraspViewer.grasps, object: window.bigraspViewer.object }));
  const canvas = page.locator("#bigrasp-canvas");
  const before = path.join(out, "view_before.png"), after = path.join(out, "view_after.png");
  await canvas.screenshot({ path: before });
  let clicked = null;
  if (state.grasps && state.grasps.length > 1) {
    clicked = state.grasps[1];
    await page.click(`#bigrasp-grasps tr[data-grasp="${clicked}"]`);
    await page.waitForFunction((id) => String(window.bigraspViewer.shown) === String(id), clicked, { timeout: 10000 });
  }
  const shownAfter = await page.evaluate(() => window.bigraspViewer.shown);
  await canvas.screenshot({ path: after });
  await page.screenshot({ path: path.join(out, "page.png"), fullPage: false });
  console.log(JSON.stringify({ consoleErrors, pageErrors, ...state, clicked, shownAfter, before, after }));
  await browser.close();
})().catch((e) => { console.error(String(e)); process.exit(2); });
