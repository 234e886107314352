// A PNG of viewer.html live on amc-monitor serve, taken in Debian's headless
// Chromium (playwright-core drives it; no browser download): the README's
// picture of the 3D scene and the plots.
// node screenshot.mjs WS_URL OUT.png [SECONDS [SHOTS]]   (SECONDS of data before the shot, default 12;
// SHOTS > 1: one more every second after it, OUT-2.png, OUT-3.png, ... to pick from)
import path from "node:path";
import { fileURLToPath, pathToFileURL } from "node:url";
import { chromium } from "playwright-core";

const [url, out, seconds = "12", shots = "1"] = process.argv.slice(2);
if (!url || !out) {
  console.error("usage: node screenshot.mjs ws://127.0.0.1:8765 OUT.png [SECONDS]");
  process.exit(2);
}
const here = path.dirname(fileURLToPath(import.meta.url));
const page_url = `${pathToFileURL(path.join(here, "viewer.html"))}?ws=${encodeURIComponent(url)}`;
// The flags a closed network needs: no background connections, no updates, no sync.
const browser = await chromium.launch({
  executablePath: "/usr/bin/chromium",
  args: ["--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run", "--disable-background-networking",
         "--disable-component-update", "--disable-sync"],
});
const page = await browser.newPage({ viewport: { width: 1280, height: 640 } });
await page.goto(page_url);
await page.waitForTimeout(Number(seconds) * 1000);
const status = await page.textContent("#status");
if (!status.startsWith("connected")) {
  console.error(`viewer: ${status}`);
  await browser.close();
  process.exit(1);
}
for (let i = 1; i <= Number(shots); ++i) {
  const file = i === 1 ? out : out.replace(/\.png$/, `-${i}.png`);
  await page.screenshot({ path: file });
  console.log(`${file}: ${status}`);
  await page.waitForTimeout(1000);
}
await browser.close();
