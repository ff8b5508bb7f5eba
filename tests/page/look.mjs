// A quick look (not a test): the page's states at 1366×768 and 390×844, full-page screenshots
// and heights, into target/page-artifacts/look-*.png. node tests/page/look.mjs
import { startServer, launchChromium } from './harness.mjs';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
const root = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '..', '..');
const out = process.argv[2] || path.join(root, 'target', 'page-artifacts');
const server = await startServer(root);
const browser = await launchChromium();
for (const [w, h] of [[1366, 768], [390, 844], [320, 640]]) {
  const ctx = await browser.newContext({ viewport: { width: w, height: h } });
  const page = await ctx.newPage();
  page.on('pageerror', (e) => console.log('pageerror', e.message));
  page.on('console', (m) => { if (m.type() === 'error') console.log('console.error', m.text()); });
  await page.goto(server.url);
  await page.waitForSelector('body[data-ready="true"]');
  const dims = () => page.evaluate(() => [document.documentElement.scrollHeight, document.documentElement.scrollWidth]);
  console.log(w, 'fresh', await dims());
  await page.screenshot({ path: path.join(out, `look-${w}-fresh.png`) });
  await page.click('[data-testid="load-example"]');
  await page.waitForFunction(() => /^done/.test(document.querySelector('[data-testid="run-status"]').textContent), null, { timeout: 30000 });
  await page.waitForTimeout(300);
  console.log(w, 'after example', await dims(), 'scrollY', await page.evaluate(() => scrollY), 'focus', await page.evaluate(() => document.activeElement.id));
  console.log(await page.locator('#result-summary').textContent());
  console.log(await page.locator('#fit-verdict').textContent());
  await page.screenshot({ path: path.join(out, `look-${w}-result.png`) });
  await page.screenshot({ path: path.join(out, `look-${w}-result-full.png`), fullPage: true });
  await ctx.close();
}
await browser.close();
server.proc.kill();
