// The report's frame viewer in a real browser: Debian's chromium driven by playwright-core.
//   node tests/browser/viewer_test.mjs MOT3D_CLI [SCREENSHOT.png]
// Makes a report with `mot3d demo`, opens a sequence's viewer page from the folder (file://, offline),
// steps frames with the keyboard and the buttons, toggles a layer, follows a timeline link, and checks what
// the page shows each time. Exit 0: passed; 1: failed; 77: skipped (no chromium or playwright-core, and not
// CI=true: under CI a browser that cannot start is a failure).
import { execFileSync } from "node:child_process";
import { existsSync, mkdtempSync, rmSync } from "node:fs";
import { tmpdir } from "node:os";
import path from "node:path";

const [cli, screenshot] = process.argv.slice(2);
const inCi = process.env.CI === "true";
const chromium = process.env.MOT3D_CHROMIUM || "/usr/bin/chromium";

function skipOrFail(why) {
  console.error(`viewer_test: ${why}`);
  process.exit(inCi ? 1 : 77);
}

let playwright;
try {
  playwright = await import("playwright-core");
} catch {
  skipOrFail("playwright-core is not installed (npm ci --prefix tests/browser)");
}
if (!existsSync(chromium)) skipOrFail(`no browser at ${chromium} (apt-get install -y chromium)`);

const failures = [];
function check(ok, what) {
  if (!ok) failures.push(what);
  console.log(`${ok ? "ok  " : "FAIL"} ${what}`);
}

const dir = mkdtempSync(path.join(tmpdir(), "mot3d-viewer-"));
let browser;
try {
  execFileSync(cli, ["demo", "--out", path.join(dir, "demo")], { stdio: "ignore" });
  const page_file = path.join(dir, "demo", "report", "sequences", "0000.html");
  check(existsSync(page_file), "mot3d demo wrote the viewer page of sequence 0000");
  try {
    browser = await playwright.chromium.launch({ executablePath: chromium, args: ["--no-sandbox"] });
  } catch (e) {
    skipOrFail(`the browser did not start: ${e.message.split("\n")[0]}`);
  }
  const page = await browser.newPage({ viewport: { width: 1180, height: 900 } });
  const errors = [];
  page.on("pageerror", e => errors.push(e.message));
  page.on("requestfailed", r => errors.push(`request failed: ${r.url()}`));
  await page.goto("file://" + page_file);
  const bev = page.locator("#bev");
  const frame = async () => Number(await bev.getAttribute("data-frame"));
  const shown = async key => Number(await bev.getAttribute(`data-${key}`));

  const heading = await page.locator("h1").textContent();
  check(/^mot3d demo: \d+ synthetic sequences \(seed \d+\), tracked with kitti-2022: sequence 0000$/.test(heading) &&
          !heading.includes(dir), `the title names the demo's results, not the folder it ran in ("${heading}")`);
  check((await frame()) === 0, "opens on the first frame");
  check(/frame 0 \(1 of \d+\)/.test(await page.locator("#frame-label").textContent()), "the label names the frame");
  await page.keyboard.press("ArrowRight");
  await page.keyboard.press("ArrowRight");
  check((await frame()) === 2, "the right arrow key steps forward");
  await page.keyboard.press("ArrowLeft");
  check((await frame()) === 1, "the left arrow key steps back");
  await page.click("#next");
  check((await frame()) === 2, "the next button steps forward");
  check((await page.locator("#slider").inputValue()) === "2", "the slider follows");

  // Layers: ground truth off and on again; the tracks drawn stay as they are.
  const gt = await shown("gt"), tracks = await shown("tracks");
  check(gt > 0 && tracks > 0, `frame 2 shows tracks (${tracks}) and ground truth (${gt})`);
  await page.click("#layer-gt");
  check((await shown("gt")) === 0 && (await shown("tracks")) === tracks, "unticking ground truth hides it alone");
  await page.click("#layer-gt");
  check((await shown("gt")) === gt, "ticking it again shows it again");

  const dets = await shown("detections");
  check(dets > 0, `the detections layer shows the frame's detections (${dets})`);
  await page.click("#layer-detections");
  check((await shown("detections")) === 0 && (await shown("gt")) === gt, "unticking detections hides them alone");
  await page.click("#layer-detections");

  // The timeline: a link to every frame with an error; following one shows that frame and its errors.
  const links = page.locator("#timeline a");
  const n = await links.count();
  check(n > 0, `the timeline marks the frames with errors (${n})`);
  const target = Number(await links.nth(Math.floor(n / 2)).getAttribute("data-frame"));
  await links.nth(Math.floor(n / 2)).click();
  await page.waitForFunction(f => document.getElementById("bev").dataset.frame === String(f), target);
  check((await frame()) === target, `a timeline link opens its frame (${target})`);
  const counts = await page.$$eval("[data-count]", cells =>
    Object.fromEntries(cells.map(c => [c.dataset.count, Number(c.textContent)])));
  const marked = counts.FP + counts.FN + counts.IDS + counts.FRAG;
  check(marked > 0 && (await shown("errors")) === marked, `its errors are counted and drawn (${marked})`);
  await page.click("#layer-errors");
  check((await shown("errors")) === 0, "unticking errors hides them");
  await page.click("#layer-errors");

  // Play runs the frames on, pause stops them.
  await page.keyboard.press("Home");
  await page.click("#play");
  await page.waitForFunction(() => Number(document.getElementById("bev").dataset.frame) >= 3);
  await page.click("#play");
  const stopped = await frame();
  await page.waitForTimeout(300);
  check(stopped >= 3 && (await frame()) === stopped, "play runs frames on and pause stops them");
  check(errors.length === 0, `no script errors and nothing fetched from outside (${errors.join("; ")})`);
  if (screenshot) {
    await page.goto("about:blank");  // the same address with the same #frame would not reload
    await page.goto("file://" + page_file + `#frame=${target}`);
    await page.screenshot({ path: screenshot, fullPage: true });
  }
} finally {
  if (browser) await browser.close();
  rmSync(dir, { recursive: true, force: true });
}
if (failures.length > 0) {
  console.error(`viewer_test: ${failures.length} check(s) failed`);
  process.exit(1);
}
console.log("viewer_test: passed");
