// SPDX-License-Identifier: MIT
// curio-ask's page in a real browser (Debian's Chromium, driven by puppeteer-core): a person
// answers by clicking, the server restarts and the page resumes, and the session file and
// exported labels hold what was clicked. Run by CTest (tests/browser/CMakeLists.txt) or
// scripts/browser-tests.sh.
//
//   node ask_test.mjs   with CURIO_TEST_BIN (curio-ask, curio-data), CURIO_TEST_DATA (the
//   repository's data/), CHROMIUM (default /usr/bin/chromium), CURIO_SHOTS_DIR (where the two
//   screenshots go; default: the scratch folder).
import { spawn, execFileSync } from "node:child_process";
import { mkdtempSync, readFileSync, rmSync, existsSync, mkdirSync } from "node:fs";
import { tmpdir } from "node:os";
import path from "node:path";
import puppeteer from "puppeteer-core";

const bin = process.env.CURIO_TEST_BIN;
const dataRoot = process.env.CURIO_TEST_DATA;
const chromium = process.env.CHROMIUM || "/usr/bin/chromium";
if (!bin || !dataRoot) {
  console.error("ask_test: set CURIO_TEST_BIN and CURIO_TEST_DATA");
  process.exit(2);
}
const scratch = mkdtempSync(path.join(tmpdir(), "curio-ask-browser-"));
const shots = process.env.CURIO_SHOTS_DIR || scratch;
mkdirSync(shots, { recursive: true });
process.env.CURIO_CACHE_DIR = path.join(scratch, "cache");

let passed = 0, failed = 0;
function check(ok, what) {
  if (ok) { passed++; console.log(`ok - ${what}`); } else { failed++; console.log(`not ok - ${what}`); }
}

// ---- the data and the truth the "person" answers from -------------------------------------
const data = path.join(scratch, "clevr");
execFileSync(path.join(bin, "curio-data"), ["import-clevr", "--scenes", path.join(dataRoot, "clevr-real/scenes.json"),
  "--images", path.join(dataRoot, "clevr-real/images"), "--out", data], { stdio: "inherit" });
const truth = JSON.parse(readFileSync(path.join(data, "scenes.json"), "utf8")).scenes;
const session = path.join(scratch, "session.json");
const labels = path.join(scratch, "labels.json");

// ---- the server ---------------------------------------------------------------------------
function startServer(extra = []) {
  const child = spawn(path.join(bin, "curio-ask"),
                      ["--data", data, "--schema", "clevr", "--session", session, "--port", "0",
                       "--rounds", "40", "--policy", "entropy", ...extra], { stdio: ["ignore", "pipe", "inherit"] });
  return new Promise((resolve, reject) => {
    let out = "";
    const timer = setTimeout(() => reject(new Error("curio-ask did not start in 120 s")), 120000);
    child.stdout.on("data", chunk => {
      out += chunk;
      const m = out.match(/open (http:\/\/\S+)/);
      if (m) { clearTimeout(timer); resolve({ child, url: m[1] }); }
    });
    child.on("exit", code => { clearTimeout(timer); reject(new Error(`curio-ask exited with ${code}`)); });
  });
}
function stopServer(server) {
  return new Promise(resolve => {
    if (server.child.exitCode !== null || server.child.signalCode !== null) return resolve(server.child.exitCode);
    server.child.removeAllListeners("exit");
    server.child.on("exit", code => resolve(code));
    server.child.kill("SIGTERM");
  });
}
const getState = async server => (await fetch(new URL("/api/state", server.url))).json();

// ---- the person ---------------------------------------------------------------------------
const bodyIs = (page, key, value) =>
  page.waitForFunction((k, v) => document.body.dataset[k] === v, { timeout: 60000 }, key, String(value));

/// Clicks the button of the target's true state (or `choice`) and waits for the new state.
async function answer(page, server, choice) {
  const state = await getState(server);
  const q = state.question;
  const reply = choice || truth[state.image_index].objects[q.target][q.concept];
  await page.click(`button[data-choice="${reply}"]`);
  await bodyIs(page, "answers", state.answers + 1);
  const marked = await page.$(`.box.target[data-object="${q.target}"]`);
  check(marked !== null, `after the reply object ${q.target} is highlighted as the target`);
  return reply;
}
async function answerUntilOver(page, server) {
  let n = 0;
  while ((await getState(server)).question) { await answer(page, server); n++; }
  return n;
}
async function next(page, server, byKey = false) {
  const state = await getState(server);
  if (byKey) await page.keyboard.press("n"); else await page.click("#next");
  await bodyIs(page, state.image_index + 1 >= state.images ? "done" : "image",
               state.image_index + 1 >= state.images ? "true" : state.image_index + 1);
}

const browser = await puppeteer.launch({
  executablePath: chromium, headless: true,
  // CI runs as root, where Chromium's sandbox cannot start.
  args: ["--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage"],
});
let server;
try {
  const page = await browser.newPage();
  await page.setViewport({ width: 1360, height: 860 });
  page.on("pageerror", e => { failed++; console.log(`not ok - the page threw: ${e.message}`); });
  const external = [];
  page.on("request", r => { if (!r.url().startsWith("http://127.0.0.1:") && !r.url().startsWith("data:")) external.push(r.url()); });
  const failedLoads = [];  // issue 29: no 404s (the browser's /favicon.ico was one)
  page.on("response", r => { if (r.status() >= 400) failedLoads.push(`${r.status()} ${r.url()}`); });

  server = await startServer();
  await page.goto(server.url, { waitUntil: "networkidle0" });
  await bodyIs(page, "image", 0);
  const first = await getState(server);
  check(await page.$eval("#question", e => e.textContent) === first.question.text, "the page shows the question");
  const buttons = await page.$$eval("#choices button", bs => bs.map(b => b.dataset.choice));
  check(JSON.stringify(buttons) === JSON.stringify(first.question.choices), "one button per choice, refusals last");
  check((await page.$$(".box")).length === truth[0].objects.length, "one numbered box per object");
  check(await page.$eval("#agent", e => e.textContent) ===
          "asking: entropy · at most 40 questions per image, from --rounds",
        "the page names the policy asking and where its budget comes from");
  check(await page.$eval("button[data-choice=ambiguous_question] .label", b => b.textContent) === "I can't tell which one",
        "the refusal buttons speak plainly");

  // Layout: from 800 to 1920 px nothing overflows sideways, no belief column is cut, and the
  // image grows with the window.
  const layout = async width => {
    await page.setViewport({ width, height: 900 });
    await page.screenshot({ path: path.join(shots, `curio-ask-${width}.png`) });
    return page.evaluate(() => ({
      fits: document.documentElement.scrollWidth <= window.innerWidth,
      table: (() => { const w = document.querySelector(".tablewrap"); return w.scrollWidth <= w.clientWidth; })(),
      image: document.getElementById("image").getBoundingClientRect().width,
    }));
  };
  const narrow = await layout(800), wide = await layout(1920);
  check(narrow.fits && wide.fits, `nothing overflows horizontally at 800 and 1920 px`);
  check(narrow.table && wide.table, "the belief table shows every column at 800 and 1920 px");
  check(wide.image > 1000 && wide.image > narrow.image, `the image grows with the window (${narrow.image} px at 800, ${wide.image} at 1920)`);
  await page.setViewport({ width: 1360, height: 860 });

  // Keys: every button shows one; a digit or a first letter answers, u and Ctrl+Z undo.
  const hints = await page.$$eval("#choices button", bs => bs.map(b => b.querySelector("kbd")?.textContent));
  check(hints.every((k, i) => k === String(i + 1)), "every reply button shows its digit key");
  check(await page.$eval("#next kbd", k => k.textContent) === "n" && await page.$eval("#undo kbd", k => k.textContent) === "u",
        "Next image and Undo show their keys");
  await page.keyboard.press("2");
  await bodyIs(page, "answers", 1);
  check(JSON.parse(readFileSync(session, "utf8")).answers[0].answer === first.question.choices[1], "key 2 sends the second reply");
  await page.keyboard.press("u");
  await bodyIs(page, "answers", 0);
  check(JSON.stringify(await getState(server)) === JSON.stringify(first), "key u undoes it");
  const lettered = await page.$$eval("#choices button", bs => bs.filter(b => b.querySelector("u"))
                                                                 .map(b => [b.dataset.choice, b.querySelector("u").textContent]));
  check(lettered.length > 0, "replies with a unique first letter show it underlined");
  await page.keyboard.press(lettered[0][1].toLowerCase());
  await bodyIs(page, "answers", 1);
  check(JSON.parse(readFileSync(session, "utf8")).answers[0].answer === lettered[0][0], `key ${lettered[0][1]} sends ${lettered[0][0]}`);
  await page.keyboard.down("Control");
  await page.keyboard.press("z");
  await page.keyboard.up("Control");
  await bodyIs(page, "answers", 0);
  check(JSON.stringify(await getState(server)) === JSON.stringify(first), "Ctrl+Z undoes it");

  // Undo: a reply taken back leaves the state as it was before it, and the file one shorter.
  check(await page.$eval("#undo", b => b.disabled), "Undo is disabled before any reply");
  await answer(page, server, "invalid_question");
  await page.click("#undo");
  await bodyIs(page, "answers", 0);
  check(JSON.stringify(await getState(server)) === JSON.stringify(first), "Undo restores the state before the reply");
  check((await page.$eval("#notice", e => e.textContent)).startsWith("Took back your reply to “" + first.question.text + "”"),
        "Undo says on the page what it took back");
  check(JSON.parse(readFileSync(session, "utf8")).answers.length === 0, "Undo removes the reply from the session file");
  check(await page.$eval("#question", e => e.textContent) === first.question.text, "the page asks the question again");

  // Image 1: a refusal, then every question answered; a screenshot mid-dialog.
  let clicks = 0;
  await answer(page, server, "ambiguous_question"); clicks++;
  check((await page.$eval("#last", e => e.textContent)).includes("Nothing was learned"), "a refusal teaches nothing");
  for (let i = 0; i < 4 && (await getState(server)).question; i++) { await answer(page, server); clicks++; }
  await page.screenshot({ path: path.join(shots, "curio-ask.png") });
  const answeredCells = await page.$$("#beliefs td.answer");
  check(answeredCells.length >= 1, "answered entries show in the belief table");
  clicks += await answerUntilOver(page, server);
  check((await page.$eval("#question", e => e.textContent)).includes("knows every attribute"),
        "a finished image says so");
  await next(page, server);

  const trainedLine = await page.$eval("#trained", e => e.textContent);
  check(/After image 1 the visual system (trained on|kept) \d+ labels? of \d+ objects?/.test(trainedLine),
        "after Next image a line says what the visual system trained on");
  check(trainedLine.includes("trained on") || /so far size has \d+ of 10, color has \d+ of 40/.test(trainedLine),
        "a visual system that did not train yet says how many labels each concept has and needs: " + trainedLine);

  // Image 2: three answers, then the server restarts and the page picks up where it was.
  for (let i = 0; i < 3; i++) { await answer(page, server); clicks++; }

  // Issue 29: the labeller corrects the agent. Clicking a box opens the object's beliefs;
  // setting an attribute there is the person's label: kept, shown, recorded, undoable.
  {
    const state = await getState(server);
    const truthNow = truth[state.image_index].objects;
    // An object and concept the memory does not hold at the truth (a wrong f_v belief, or
    // an unknown one): what a labeller corrects.
    let object = -1, concept = null;
    for (const o of state.beliefs)
      for (const c of o.concepts)
        if (object < 0 && c.state !== truthNow[o.object][c.concept]) { object = o.object; concept = c.concept; }
    check(object >= 0, `image 2 has a belief to correct (object ${object}, ${concept})`);
    check(await page.$eval("#object", e => e.hidden), "the object panel is closed until a box is clicked");
    await page.click(`.box[data-object="${object}"]`);
    await page.waitForSelector("#object:not([hidden])");
    check(await page.$eval("#object-title", e => e.textContent) === `Object ${object}`, "clicking a box opens that object's beliefs");
    check(await page.$(`.box.selected[data-object="${object}"]`) !== null &&
          await page.$(`#beliefs tr.selected[data-object="${object}"]`) !== null,
          "the chosen object is marked on the image and in the table");
    const rows = await page.$$eval("#object-table select", ss => ss.map(s => s.dataset.concept));
    check(JSON.stringify(rows) === JSON.stringify(state.schema.concepts.map(c => c.name)), "one list per concept");
    await page.setViewport({ width: 1280, height: 900 });
    await page.screenshot({ path: path.join(shots, "curio-ask-label-1280.png") });
    const fits = await page.evaluate(() => document.documentElement.scrollWidth <= window.innerWidth);
    check(fits, "the page with the object panel fits 1280 px");
    await page.setViewport({ width: 1360, height: 860 });
    const right = truthNow[object][concept];
    const label = async () => {
      await page.select(`#object-table select[data-concept="${concept}"]`, right);
      await page.waitForFunction(o => document.querySelector("#notice").textContent.startsWith("Labelled:"), { timeout: 60000 }, object);
    };
    await label();
    const labelled = await getState(server);
    const cell = labelled.beliefs[object].concepts.find(c => c.concept === concept);
    check(cell.state === right && cell.source === "label", `the memory holds the label (${concept} ${right}) as the person's`);
    check(labelled.answers === state.answers && labelled.round === state.round &&
          JSON.stringify(labelled.question) === JSON.stringify(state.question), "a label uses no question");
    check(await page.$(`#beliefs tr[data-object="${object}"] td.label`) !== null, "the belief table shows it as a label");
    check((await page.$eval("#notice", e => e.textContent)) === `Labelled: the ${concept} of object ${object} is ${right.replace(/_/g, " ")}. ` +
          "The agent keeps it as your label; its visual system trains on it after this image.", "the page confirms the label");
    const savedLabel = JSON.parse(readFileSync(session, "utf8")).answers.at(-1);
    check(savedLabel.label === right && savedLabel.object === object && savedLabel.concept === concept, "the session file records the label");
    // Keys typed into a list are the list's; Escape closes the panel.
    await page.focus(`#object-table select[data-concept="${concept}"]`);
    await page.keyboard.press("n");
    check((await getState(server)).image_index === state.image_index, "n typed into a list does not go to the next image");
    await page.click("#undo");
    await page.waitForFunction(() => document.querySelector("#notice").textContent.startsWith("Took back"), { timeout: 60000 });
    check((await page.$eval("#notice", e => e.textContent)) ===
          `Took back your label: the ${concept} of object ${object} is ${right.replace(/_/g, " ")}.`, "Undo takes the label back and says so");
    check(JSON.stringify(await getState(server)) === JSON.stringify(state), "after the undo the state is as before the label");
    await label();  // kept this time: the restart below must replay it
    clicks++;
    await page.keyboard.press("Escape");
    check(await page.$eval("#object", e => e.hidden), "Escape closes the object panel");
  }
  const before = await getState(server);
  const lastText = await page.$eval("#last", e => e.textContent);
  check(await stopServer(server) === 0, "curio-ask stops cleanly on SIGTERM");
  server = await startServer(["--export-labels", labels]);
  await page.goto(server.url, { waitUntil: "networkidle0" });
  await bodyIs(page, "answers", before.answers);
  const after = await getState(server);
  check(JSON.stringify(after) === JSON.stringify({ ...before, labels_file: labels }), "the restart resumes the same state");
  check(await page.$eval("#last", e => e.textContent) === lastText, "the page shows the same last reply");
  check(existsSync(labels), "--export-labels writes the labels at once");
  await page.screenshot({ path: path.join(shots, "curio-ask-resumed.png") });
  clicks += await answerUntilOver(page, server);

  // The other 28 images: straight on (by key n), which trains the visual system each time.
  while (!(await getState(server)).done) await next(page, server, true);
  check((await page.$eval("#question", e => e.textContent)).startsWith("Every image is done"), "the page says all is done");
  const endText = await page.$eval("#end", e => e.textContent);
  check(endText.includes(session) && endText.includes("curio-data import-boxes --labels " + labels) &&
        endText.includes("curio-run ") && endText.includes("Ctrl-C"),
        "the end names the files written, the commands that use the labels, and how to stop");

  const saved = JSON.parse(readFileSync(session, "utf8"));
  check(saved.answers.length === clicks, `the session file holds every click (${clicks})`);
  check(saved.position.done === true && saved.position.image === 30, "the session file is at the end");
  const exported = JSON.parse(readFileSync(labels, "utf8"));
  const objects = exported.images.flatMap(im => im.objects.map(o => ({ file: im.file, ...o })));
  check(exported.images.length === 2 && objects.length === truth[0].objects.length + truth[1].objects.length,
        "every object of the two answered images is exported");
  check(objects.every(o => {
    const t = truth.find(s => s.image_filename === o.file).objects[o.object];
    return Object.entries(o.labels).every(([k, v]) => t[k] === v);
  }), "the exported labels are what was clicked");
  execFileSync(path.join(bin, "curio-data"), ["import-boxes", "--labels", labels, "--images", path.join(data, "images"),
    "--schema", "clevr", "--out", path.join(scratch, "relabelled")], { stdio: "inherit" });
  check(existsSync(path.join(scratch, "relabelled", "scenes.json")), "curio-data import-boxes accepts the labels");
  check(external.length === 0, "the page loads nothing from elsewhere" + (external.length ? `: ${external}` : ""));
  check(failedLoads.length === 0, "no request of the page failed" + (failedLoads.length ? `: ${failedLoads}` : ""));
} catch (e) {
  failed++;
  console.log(`not ok - ${e.stack || e}`);
} finally {
  await browser.close();
  if (server) await stopServer(server);
  if (!process.env.CURIO_SHOTS_DIR) console.log(`screenshots in ${shots}`);
  else rmSync(scratch, { recursive: true, force: true });
}
console.log(`${passed} passed, ${failed} failed`);
process.exit(failed ? 1 : 0);
