// SPDX-License-Identifier: MIT
// The README's two report.html shots, taken from the run the README names
// (scripts/readme-shots.sh makes it): the results table at the top of the page, and the
// dialog viewer with curio net beside Entropy+Context on the standard split, fold 0,
// image 2, round 3 selected. Both at 1280 x 900 px, as the README's captions say.
//
//   node readme_shots.mjs REPORT_HTML OUT_DIR    (CHROMIUM: default /usr/bin/chromium)
import path from "node:path";
import puppeteer from "puppeteer-core";

const [report, out] = process.argv.slice(2);
if (!report || !out) {
  console.error("usage: node readme_shots.mjs REPORT_HTML OUT_DIR");
  process.exit(2);
}
const browser = await puppeteer.launch({
  executablePath: process.env.CHROMIUM || "/usr/bin/chromium", headless: true,
  args: ["--no-sandbox", "--disable-gpu", "--allow-file-access-from-files"],
});
let status = 0;
try {
  const page = await browser.newPage();
  await page.setViewport({ width: 1280, height: 900 });
  const errors = [];
  page.on("pageerror", e => errors.push(String(e)));
  await page.goto("file://" + path.resolve(report), { waitUntil: "load" });
  // The table: the page's top, the table's header row in view.
  await page.evaluate(() => document.querySelector("table.results").scrollIntoView({ block: "start" }));
  await page.evaluate(() => window.scrollBy(0, -60));
  await page.screenshot({ path: path.join(out, "report.png") });
  // The viewer, as the caption says.
  const pick = async (name, value) => {
    const options = await page.$$eval(`#viewer-${name} option`, os => os.map(o => o.value));
    if (!options.includes(value)) throw new Error(`viewer-${name} has no '${value}' (it has ${options.join(", ")})`);
    await page.select(`#viewer-${name}`, value);
  };
  await pick("policy", "curio net");
  await pick("compare", "Entropy+Context");
  await pick("split", "standard");
  await pick("fold", "0");
  await pick("image", "2");
  const rounds = await page.$$(".dialog:first-of-type ol.rounds li");
  if (rounds.length < 4) throw new Error(`only ${rounds.length} rounds listed`);
  await rounds[3].click();
  await page.evaluate(() => document.getElementById("dialogs").scrollIntoView({ block: "start" }));
  await page.screenshot({ path: path.join(out, "report-dialogs.png") });
  if (errors.length) throw new Error("script errors: " + errors.join("; "));
  console.log(`readme_shots: ${path.join(out, "report.png")} and report-dialogs.png written`);
} catch (e) {
  console.error(`readme_shots: ${e.message}`);
  status = 1;
} finally {
  await browser.close();
}
process.exit(status);
