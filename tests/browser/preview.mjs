// Opens a `gazebake view` page from file:// in headless Chromium (Debian's,
// /usr/bin/chromium), scrubs it to the given times and reports what the page
// says (stdout, JSON): console errors, the eye directions at each time, and
// how many colours the saved screenshot has (decoded by Chromium itself).
//
//   node preview.mjs --page PAGE.html --times T1,T2,... --screenshot SHOT.png
import { chromium } from 'playwright-core';
import fs from 'node:fs';
import { pathToFileURL } from 'node:url';

function argument(name) {
  const index = process.argv.indexOf(name);
  if (index < 0 || index + 1 >= process.argv.length) {
    process.stderr.write(`preview.mjs: missing ${name}\n`);
    process.exit(2);
  }
  return process.argv[index + 1];
}

const page_path = argument('--page');
const times = argument('--times').split(',').map(Number);
const screenshot = argument('--screenshot');

// The flags this machine needs: no sandbox as root, no network chatter
// (connections are refused here), software WebGL.
const browser = await chromium.launch({
  executablePath: process.env.CHROMIUM ?? '/usr/bin/chromium',
  args: ['--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run',
    '--disable-background-networking', '--disable-component-update', '--disable-sync',
    '--use-angle=swiftshader', '--enable-unsafe-swiftshader'],
});
const report = { console_errors: [], page_errors: [], requests: [], samples: [] };
try {
  const context = await browser.newContext({ viewport: { width: 1280, height: 900 } });
  const page = await context.newPage();
  page.on('console', (message) => {
    if (message.type() === 'error') report.console_errors.push(message.text());
  });
  page.on('pageerror', (error) => report.page_errors.push(String(error)));
  // Anything fetched but the page itself would need a network at view time.
  page.on('request', (request) => {
    if (!request.url().startsWith('file:') && !request.url().startsWith('data:')) report.requests.push(request.url());
  });
  await page.goto(pathToFileURL(page_path).href);
  await page.waitForFunction(() => window.gazebakePreview && (window.gazebakePreview.ready || window.gazebakePreview.errors.length > 0), null, { timeout: 30000 });
  report.errors = await page.evaluate(() => window.gazebakePreview.errors);
  // What a hostile name could have become: the title as text, elements made
  // of it, a global it set.
  report.title_text = await page.evaluate(() => document.getElementById('title').textContent);
  report.document_title = await page.evaluate(() => document.title);
  report.handlers = await page.evaluate(() => document.querySelectorAll('[onerror], [onload], [onclick]').length);
  report.stray_images = await page.evaluate(() => [...document.images].filter((image) => !image.src.startsWith('data:')).length);
  report.injected = await page.evaluate(() => window.injected !== undefined);
  report.duration = await page.evaluate(() => window.gazebakePreview.duration);
  for (const t of times) {
    const sample = await page.evaluate((time) => {
      window.gazebakePreview.pause();
      window.gazebakePreview.setTime(time);
      return { t: window.gazebakePreview.time, ...window.gazebakePreview.eyeDirections() };
    }, t);
    report.samples.push(sample);
  }
  // Play for a moment: the clock moves.
  const before = await page.evaluate(() => { window.gazebakePreview.play(); return window.gazebakePreview.time; });
  await page.waitForTimeout(500);
  report.played = (await page.evaluate(() => window.gazebakePreview.time)) - before;
  await page.evaluate(() => window.gazebakePreview.pause());
  await page.screenshot({ path: screenshot });
  // Non-blank: count the screenshot's distinct colours (sampled).
  const png = fs.readFileSync(screenshot).toString('base64');
  report.distinct_colours = await page.evaluate(async (data) => {
    const image = new Image();
    image.src = `data:image/png;base64,${data}`;
    await image.decode();
    const canvas = document.createElement('canvas');
    canvas.width = image.width;
    canvas.height = image.height;
    const context = canvas.getContext('2d');
    context.drawImage(image, 0, 0);
    const pixels = context.getImageData(0, 0, image.width, image.height).data;
    const colours = new Set();
    for (let i = 0; i < pixels.length; i += 4 * 97) colours.add((pixels[i] << 16) | (pixels[i + 1] << 8) | pixels[i + 2]);
    return colours.size;
  }, png);
} finally {
  await browser.close();
}
process.stdout.write(`${JSON.stringify(report)}\n`);
