"""Do two rows of `faf-sim eval` reports hold the same episodes? For every (task, seed) of the
first row: its success, steps and policy calls against the second row's. A determinism check:
the same policy run, seeds and --threads must give the same episodes.

python scripts/same_episodes.py 'results/closed_loop/execute/episodes/execute8_*.json' \
    'results/closed_loop/action_frame/episodes/episode@step1800_*.json'
"""

from __future__ import annotations

import glob
import json
import sys


def episodes(pattern: str) -> dict:
    rows = {}
    for path in sorted(glob.glob(pattern)):
        for e in json.load(open(path))["episodes"]:
            stats = e.get("stats") or {}
            rows[e["task"], e["seed"]] = (e["success"], e["steps"], stats.get("policy_calls"))
    return rows


def main(argv: list[str]) -> int:
    if len(argv) != 2:
        print(__doc__, file=sys.stderr)
        return 2
    first, second = (episodes(pattern) for pattern in argv)
    if not first:
        print(f"{argv[0]}: no episodes", file=sys.stderr)
        return 2
    differ = [key for key in first if first[key] != second.get(key)]
    print(
        f"{len(first) - len(differ)} of {len(first)} episodes with the same success, steps and "
        f"policy calls; differ: {differ or 'none'}"
    )
    return 1 if differ else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
