// Approval mode in the browser (`mrs serve --approve`): the weld's plan waits for the operator
// with its ranked alternatives shown at the parts; the test approves the best one with the
// mouse and the weld happens.

import { join } from 'node:path';
import { SOURCE, assert, browserTest, dragTo, waitFor, waitTaskDone } from './lib.mjs';

await browserTest('a plan approved in the browser',
  join(SOURCE, 'config', 'scenarios', 'weld_cell.yaml'), ['--speed', '4', '--approve'],
  async (page, out) => {
    await dragTo(page, 'metal_part_1', 'welding_location', [0.08, 0]);
    await dragTo(page, 'metal_part_2', 'welding_location', [-0.08, 0]);
    await waitFor(page, 'the approval request', () => document.querySelector('#requests .request[data-kind="approval"]'));
    const proposals = await page.evaluate(() => [...window.mrs.model.requests.values()][0].proposals);
    assert(proposals.length >= 2, `the plan comes with its alternatives: ${JSON.stringify(proposals)}`);
    assert(proposals[0].rank === 1 && proposals[0].makespan_s <= proposals[1].makespan_s,
      `ranked by makespan: ${JSON.stringify(proposals)}`);
    const shown = await page.locator('#requests .request .proposal').count();
    assert(shown === proposals.length, `every proposal is shown: ${shown} of ${proposals.length}`);
    await page.screenshot({ path: join(out, 'approval-request.png') });
    await page.locator('#requests .request button[data-answer="approve"][data-rank="1"]').click();
    await waitTaskDone(page, 'Weld_Metal_Part');
    const origin = await page.evaluate(() => window.mrs.model.plans.get(1).origin);
    assert(origin === 'approved 1', `the plan executed is the one approved: ${origin}`);
  });
