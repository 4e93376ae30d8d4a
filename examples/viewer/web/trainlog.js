// trainlog.js — a training run's train_log.csv (one row per iteration, written by the trainer) as
// column arrays, and the grouping of its columns into charts.

/** Parses CSV text with a header row of names; numbers → Number, empty → NaN. Throws on no rows. */
export function parseCsv(text, name) {
  const lines = text.split(/\r?\n/).filter((l) => l.length > 0);
  if (lines.length < 2) throw new Error(`${name}: no data rows (a header and at least one row are needed)`);
  const columns = lines[0].split(',').map((s) => s.trim());
  if (columns.length < 2) throw new Error(`${name}: not a CSV table (header "${lines[0].slice(0, 60)}")`);
  const values = Object.fromEntries(columns.map((c) => [c, []]));
  for (let i = 1; i < lines.length; ++i) {
    const cells = lines[i].split(',');
    columns.forEach((c, j) => {
      const s = cells[j] === undefined ? '' : cells[j].trim();
      values[c].push(s === '' ? NaN : Number(s));
    });
  }
  return { columns, values, rows: lines.length - 1 };
}

/** Charts for a train_log.csv: known groups first, every other numeric column in "other". */
export function trainGroups(columns) {
  const used = new Set(['iteration', 'env_steps', 'wall_s']);
  const take = (title, pred) => {
    const cols = columns.filter((c) => !used.has(c) && pred(c));
    cols.forEach((c) => used.add(c));
    return { title, columns: cols };
  };
  const groups = [
    take('return and episode length', (c) => c === 'mean_return' || c === 'mean_episode_length'),
    take('α, gates, standing time', (c) => c === 'mean_alpha' || c.startsWith('gate_') || c === 'standing_upright_s'),
    take('reward terms (per step)', (c) => c === 'mean_step_reward' || (c.startsWith('r_') && !c.startsWith('r_reg'))),
    take('regularisation terms', (c) => c.startsWith('r_reg')),
    take('discriminators', (c) => c.startsWith('d_')),
    take('PPO', (c) => c.startsWith('loss_') || ['entropy', 'kl', 'lr', 'action_std'].includes(c)),
    take('TPP', (c) => c.startsWith('tpp_')),
    take('throughput and blow-ups', (c) => c === 'steps_per_s' || c === 'blowup'),
  ];
  groups.push(take('other', () => true));
  return groups.filter((g) => g.columns.length > 0);
}
