// trials.js — the trial list's rows from an evaluation's index.json (written by `unirelo eval
// --record`). An entry that is not a trial (null, a number, no .rollout file name) is skipped and
// described, so one bad entry does not take the whole list down.

/**
 * Rows of the trial list from the index at `indexPath` (relative to the served data folder).
 * Returns {rows: [{...entry, path}], problems: [message, ...]}.
 */
export function indexRows(indexPath, index) {
  const dir = indexPath.slice(0, indexPath.length - 'index.json'.length);
  const rows = [];
  const problems = [];
  if (!index || typeof index !== 'object' || index.format !== 'unirelo-eval-index' || !Array.isArray(index.trials)) {
    problems.push(`${indexPath}: not an evaluation index (expected "format": "unirelo-eval-index" and a ` +
                  '"trials" list); its trials are not listed');
    return { rows, problems };
  }
  index.trials.forEach((t, i) => {
    if (!t || typeof t !== 'object' || Array.isArray(t)) {
      problems.push(`${indexPath}: trials[${i}] is ${JSON.stringify(t)}, not a trial; skipped`);
    } else if (typeof t.file !== 'string' || !t.file.endsWith('.rollout')) {
      problems.push(`${indexPath}: trials[${i}].file is ${JSON.stringify(t.file)}, expected a .rollout file name; ` +
                    'skipped');
    } else {
      rows.push({ ...t, path: dir + t.file });
    }
  });
  return { rows, problems };
}
