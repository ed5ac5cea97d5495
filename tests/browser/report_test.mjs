// SPDX-License-Identifier: MIT
// report.html in a real browser (Debian's Chromium, driven by puppeteer-core): the results
// table is an HTML table with bold leaders and reference rows, every figure has a caption,
// and the dialog viewer draws an image with numbered boxes, lists its rounds, highlights a
// round's target when clicked, and shows a second policy beside the first.
//
//   node report_test.mjs   with CURIO_TEST_BIN (curio-run), CURIO_TEST_SOURCE (the
//   repository), CHROMIUM, CURIO_SHOTS_DIR (where report.png goes).
import { execFileSync } from "node:child_process";
import { cpSync, mkdtempSync, writeFileSync, rmSync, mkdirSync } from "node:fs";
import { tmpdir } from "node:os";
import path from "node:path";
import puppeteer from "puppeteer-core";

const bin = process.env.CURIO_TEST_BIN;
const source = process.env.CURIO_TEST_SOURCE;
const chromium = process.env.CHROMIUM || "/usr/bin/chromium";
if (!bin || !source) {
  console.error("report_test: set CURIO_TEST_BIN and CURIO_TEST_SOURCE");
  process.exit(2);
}
const scratch = mkdtempSync(path.join(tmpdir(), "curio-report-browser-"));
const shots = process.env.CURIO_SHOTS_DIR || scratch;
mkdirSync(shots, { recursive: true });
process.env.CURIO_CACHE_DIR = path.join(scratch, "cache");

let passed = 0, failed = 0;
function check(ok, what) {
  if (ok) { passed++; console.log(`ok - ${what}`); } else { failed++; console.log(`not ok - ${what}`); }
}

// A small run of Table 1's protocol shape: three policies, two folds, the paper's numbers
// from a reference file beside curio's.
writeFileSync(path.join(scratch, "ref.yaml"),
  "source: made-up reference numbers\nlabel: paper\nrows:\n  Random:\n    tiny: {R@1: 12.5, R@5: 20.0, AUC: 0.25}\n");
execFileSync(path.join(bin, "curio-run"), [
  path.join(source, "tests/data/experiments/tiny.yaml"), "--quiet",
  "--set", `datasets.tiny.path=${path.join(scratch, "data")}`,
  "--set", `output_dir=${path.join(scratch, "out")}`,
  "--set", `outputs.reference=${path.join(scratch, "ref.yaml")}`,
  "--set", "datasets.tiny.generate.width=320", "--set", "datasets.tiny.generate.height=240",
  "--set", "policies=[{label: Random, type: random}, {label: Entropy, type: entropy}, {label: Entropy+Context, type: entropy_context}]",
], { stdio: "inherit" });
const report = path.join(scratch, "out", "tiny", "report.html");

const browser = await puppeteer.launch({
  executablePath: chromium, headless: true,
  args: ["--no-sandbox", "--disable-gpu", "--allow-file-access-from-files"],
});
try {
  const page = await browser.newPage();
  await page.setViewport({ width: 1400, height: 1000 });
  const errors = [];
  page.on("pageerror", e => errors.push(String(e)));
  await page.goto("file://" + report, { waitUntil: "load" });

  const table = await page.evaluate(() => {
    const t = document.querySelector("table.results");
    return t && {
      rows: t.querySelectorAll("tbody tr").length,
      bound: Array.from(t.querySelectorAll("tr.bound th")).map(th => th.textContent.trim()),
      bold: t.querySelectorAll("tbody td b").length,
      reference: Array.from(t.querySelectorAll("tr.reference td")).map(td => td.textContent.trim()),
    };
  });
  check(table !== null, "the results are an HTML table");
  check(table && table.rows === 6, "one row per policy, the reference row and two bound rows");
  check(table && table.bound.join("|") === "Question bound|Question bound (blind)",
        "the question bound's two rows close the table");
  check(table && table.bold >= 3, "the best value of each column is bold");
  check(table && table.reference[0] === "paper" && table.reference[1] === "12.5",
        "the reference row sits under Random with its numbers");
  check(!(await page.$("pre")), "no Markdown in a <pre> block");
  // Issue 29: the table scrolls in its own box with the policy column fixed, so the page
  // never grows sideways (Table 1's nine policies over three splits are 1398 px wide).
  await page.setViewport({ width: 420, height: 1000 });
  const scroll = await page.evaluate(() => {
    const wrap = document.querySelector(".tablewrap");
    const first = () => document.querySelector("table.results tbody th").getBoundingClientRect().left;
    const before = first();
    wrap.scrollLeft = wrap.scrollWidth;
    return { page: wrap.getBoundingClientRect().right <= window.innerWidth,
             scrolls: wrap.scrollWidth > wrap.clientWidth && wrap.scrollLeft > 0,
             fixed: Math.abs(first() - before) < 1 };
  });
  check(scroll.page, "at 420 px the table's box is no wider than the window");
  check(scroll.scrolls && scroll.fixed, "the table scrolls inside its box and its policy column stays");
  await page.setViewport({ width: 1280, height: 1000 });
  check(await page.evaluate(() => document.documentElement.scrollWidth <= window.innerWidth),
        "at 1280 px the page is no wider than the window");
  const viewerNote = await page.$eval("#dialogs + p.note", p => p.textContent);
  check(viewerNote.includes("orange") && viewerNote.includes("dark red") && viewerNote.includes("yellow"),
        "the viewer's note explains every colour it uses");
  check((await page.$eval("#travels", p => p.textContent)).includes("copy the folder whole"),
        "the page says its folder travels with it");
  const figures = await page.evaluate(() => Array.from(document.querySelectorAll("figure")).map(f => ({
    caption: f.querySelector("figcaption")?.textContent ?? "", loaded: f.querySelector("img").naturalWidth > 0 })));
  check(figures.length === 8, `8 figures (got ${figures.length})`);
  check(figures.every(f => f.caption.length > 20), "every figure has a caption");
  check(figures.every(f => f.loaded), "every figure's SVG loads");

  // The viewer: Entropy on image 1, then Random beside it.
  await page.select("#viewer-policy", "Entropy");
  await page.select("#viewer-image", "1");
  const panels = await page.$$(".dialog");
  check(panels.length === 1, "one dialog panel");
  const boxes = await page.$$eval(".dialog rect.box", r => r.length);
  check(boxes >= 3, `the image's boxes are drawn (${boxes})`);
  const numbers = await page.$$eval(".dialog text.boxnum", t => t.map(e => e.textContent));
  check(numbers.length === boxes && numbers[0] === "0", "the boxes are numbered from 0");
  const loaded = await page.$eval(".dialog svg image", i => i.getAttribute("href"));
  check(loaded && loaded.startsWith("viewer_images/") && loaded.endsWith(".jpg"),
        "the image is the report's own copy of the render");
  const loads = href => page.evaluate(h => new Promise(done => {
    const i = new Image();
    i.onload = () => done(i.naturalWidth);
    i.onerror = () => done(0);
    i.src = h;
  }), href);
  check(await loads(loaded) > 0, "the image loads");
  const rounds = await page.$$(".dialog ol.rounds li");
  check(rounds.length >= 2, `round 0 and the played rounds are listed (${rounds.length})`);
  await rounds[1].click();
  const highlighted = await page.$$eval(".dialog rect.box.target", r => r.length);
  check(highlighted === 1, "clicking a round highlights its target");
  const text = await page.$eval(".dialog ol.rounds li.current", li => li.textContent);
  check(/recall \d+\.\d%/.test(text), "the round shows its recall");
  await page.select("#viewer-compare", "Random");
  check((await page.$$(".dialog")).length === 2, "a second policy is shown beside the first");
  check(errors.length === 0, `no script errors (${errors.join("; ")})`);
  await page.screenshot({ path: path.join(shots, "report.png"), fullPage: false });
  await page.evaluate(() => document.getElementById("dialogs").scrollIntoView());
  await page.screenshot({ path: path.join(shots, "report-dialogs.png"), fullPage: false });

  // The folder copied elsewhere, the dataset and the cache gone: the report keeps its image.
  const moved = path.join(scratch, "moved");
  cpSync(path.join(scratch, "out", "tiny"), moved, { recursive: true });
  rmSync(path.join(scratch, "out"), { recursive: true, force: true });
  rmSync(path.join(scratch, "data"), { recursive: true, force: true });
  rmSync(path.join(scratch, "cache"), { recursive: true, force: true });
  await page.goto("file://" + path.join(moved, "report.html"), { waitUntil: "load" });
  const href = await page.$eval(".dialog svg image", i => i.getAttribute("href"));
  check(await loads(href) > 0, "a moved report still shows its images");
  // report.html alone: its figures say what is missing and why.
  const alone = path.join(scratch, "alone");
  mkdirSync(alone);
  cpSync(path.join(moved, "report.html"), path.join(alone, "report.html"));
  await page.goto("file://" + path.join(alone, "report.html"), { waitUntil: "load" });
  const alts = await page.$$eval("figure img", is => is.map(i => i.alt));
  check(alts.length > 0 && alts.every(a => a.startsWith("missing: ") && a.includes("copy the folder whole")),
        "report.html copied alone says its plots are missing and why");
} finally {
  await browser.close();
}
rmSync(scratch, { recursive: true, force: true });
console.log(`report_test: ${passed} passed, ${failed} failed`);
process.exit(failed ? 1 : 0);
