// The pictures of the page in docs/ (operator-page.md): the case study at 1280x800 at the
// default view, before the weld (a part held where it snaps), during it, and with a request open
// (robot_3 out of service, in a second session). In each, the labels are at least 12 px and none
// overlaps another. They are written to --out as page-*.png; docs/ has copies.

import { mkdtempSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { SOURCE, assert, browserTest, dragTo, labels, scenarioVariant, waitFor, waitTaskDone } from './lib.mjs';

const viewport = { width: 1280, height: 800 };

async function shot(page, out, name) {
  const l = await labels(page);
  assert(l.smallest >= 12 && l.overlaps === 0, `${name}: labels of 12 px or more, none overlapping: ${JSON.stringify(l)}`);
  await page.screenshot({ path: join(out, name) });
}

await browserTest('the pictures of the page: before the weld and during it',
  join(SOURCE, 'config', 'scenarios', 'weld_cell.yaml'), ['--speed', '1'], async (page, out) => {
    await shot(page, out, 'page-scene.png');
    await dragTo(page, 'metal_part_1', 'welding_location', [0.08, 0]);
    await dragTo(page, 'metal_part_2', 'welding_location', [-0.1, 0.01], async (p) => {
      await waitFor(p, 'the snap notice', () => !document.querySelector('#snap').hidden, null, 10000);
      await shot(p, out, 'page-snapping.png');
    });
    await waitFor(page, 'the weld to execute, robot_3 at work', () =>
      document.querySelector('#timeline .lane[data-robot="robot_3"] .bar.done'), null, 90000);
    await shot(page, out, 'page-welding.png');
    await waitTaskDone(page, 'Weld_Metal_Part');
  }, { viewport });

const dir = mkdtempSync(join(tmpdir(), 'mrs-browser-'));
const scenario = scenarioVariant(dir, 'robot_3_out.yaml',
  (text) => text.replace('  - id: robot_3\n', '  - id: robot_3\n    available: false\n'));
try {
  await browserTest('the pictures of the page: a request open', scenario, ['--speed', '2'], async (page, out) => {
    await dragTo(page, 'metal_part_1', 'welding_location', [0.08, 0]);
    await dragTo(page, 'metal_part_2', 'welding_location', [-0.08, 0]);
    await waitFor(page, 'the request', () => document.querySelector('#requests .request'));
    await page.mouse.move(20, 300);
    await shot(page, out, 'page-request.png');
    await page.getByRole('button', { name: 'Cancel task' }).click();
    await waitFor(page, 'the request to close', () => window.mrs.model.requests.size === 0);
  }, { viewport });
} finally {
  rmSync(dir, { recursive: true, force: true });
}
