// The README's screenshot of a replayed recording: headless Chromium on the web viewer
// that `mjland replay RUN --web` serves (a doc tool, not a test).
//
//   apt-get install -y chromium                      # Debian's /usr/bin/chromium
//   npm install --prefix /tmp/shot playwright-core   # the browser driver, no browser download
//   NODE_PATH=/tmp/shot/node_modules node docs/replay_screenshot.cjs \
//       [RUN_DIR=runs/example] [OUT=docs/replay_example.png] [AT_S=7]
//
// WebGL comes from SwiftShader (software), so no GPU is needed. The viewer streams the
// recording over gRPC; the script waits LOAD_WAIT_MS (default 60 s; on a loaded 2-core
// host 200 s) for it to load, puts
// the time cursor at AT_S seconds of sim_time (0: leave it at the end), and saves a
// 1600 x 1000 PNG.

const { spawn } = require("node:child_process");
const path = require("node:path");
const { chromium } = require("playwright-core");

const repo = path.resolve(__dirname, "..");
const [runDir = "runs/example", out = "docs/replay_example.png", atS = "7"] = process.argv.slice(2);
const mjland = process.env.MJLAND || path.join(repo, ".venv", "bin", "mjland");
const LOAD_WAIT_MS = Number(process.env.LOAD_WAIT_MS || 60000);

function serve() {
  // The URL is the line mjland prints once its server listens on both ports.
  return new Promise((resolve, reject) => {
    const proc = spawn(mjland, ["replay", runDir, "--web"], { cwd: repo, stdio: ["ignore", "pipe", "inherit"] });
    let buf = "";
    proc.stdout.on("data", (d) => {
      buf += d;
      const m = buf.match(/http:\/\/\S+/);
      if (m) resolve({ proc, url: m[0] });
    });
    proc.on("exit", (code) => reject(new Error(`mjland replay exited with ${code}`)));
  });
}

(async () => {
  const { proc, url } = await serve();
  const page_url = url;
  const browser = await chromium.launch({
    executablePath: process.env.CHROMIUM || "/usr/bin/chromium",
    headless: true,
    args: [
      "--no-sandbox", "--disable-gpu-sandbox", "--use-angle=swiftshader", "--enable-unsafe-swiftshader",
      "--disable-background-networking", "--disable-component-update", "--disable-sync", "--no-first-run",
    ],
  });
  try {
    const page = await browser.newPage({ viewport: { width: 1600, height: 1000 } });
    page.on("console", (msg) => {
      if (msg.type() === "error") console.error("viewer:", msg.text());
    });
    await page.goto(page_url, { waitUntil: "load", timeout: 120000 });
    await page.waitForTimeout(LOAD_WAIT_MS); // the wasm viewer, then the recording's chunks
    if (Number(atS) > 0) {
      // The viewer plays to the end of what it has loaded; a click on the collapsed time
      // panel's bar moves the cursor (it runs from x = 294 to 1391 px at this window size,
      // 0 s to the end, END_S: the run's last step).
      const endS = Number(process.env.END_S || 13.53);
      const x = 294 + (Number(atS) / endS) * (1391 - 294);
      await page.mouse.click(x, 986);
      await page.waitForTimeout(20000); // the views redraw at that time (software WebGL)
    }
    await page.screenshot({ path: path.resolve(repo, out), timeout: 180000 }); // software WebGL is slow
    console.log(`wrote ${out} from ${page_url}`);
  } finally {
    await browser.close();
    proc.kill("SIGTERM"); // mjland stops its rerun server with it
  }
})().catch((err) => {
  console.error(err.message);
  process.exit(1);
});
