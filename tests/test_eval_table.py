"""`faf-sim eval-table` merges reports per policy into one table."""

from __future__ import annotations

import json

from faf_sim.cli import main


def report(policy: str, task: str, successes: list[bool], seed0: int = 0) -> dict:
    episodes = [
        {
            "task": task,
            "seed": seed0 + i,
            "success": ok,
            "steps": 10,
            "sim_s": 1.0,
            "wall_s": 0.1,
            "success_step": 10 if ok else None,
            "error": None,
        }
        for i, ok in enumerate(successes)
    ]
    return {"policy": policy, "tasks": {}, "episodes": episodes, "git_commit": "abc"}


def test_merge_two_task_sets_and_two_policies(tmp_path, capsys):
    paths = []
    for i, rep in enumerate(
        [
            report("expert", "PushChair", [True, True, False, True]),
            report("expert", "StackCup", [True, True]),
            report("random", "PushChair", [False, False, False, False]),
        ]
    ):
        path = tmp_path / f"r{i}.json"
        path.write_text(json.dumps(rep))
        paths.append(str(path))
    out = tmp_path / "table.json"
    assert main(["eval-table", *paths, "--json", str(out)]) == 0
    merged = json.loads(out.read_text())["policies"]
    assert merged["expert"]["tasks"]["PushChair"]["successes"] == 3
    assert merged["expert"]["tasks"]["StackCup"]["success_rate"] == 1.0
    assert merged["random"]["tasks"]["PushChair"]["successes"] == 0
    assert len(merged["expert"]["sources"]) == 2
    text = capsys.readouterr().out
    assert "PushChair" in text and "StackCup" in text and "Avg." in text
    assert (tmp_path / "table.md").read_text().count("| expert") == 2  # plain and with CIs


def test_duplicate_episode_is_refused(tmp_path, capsys):
    path = tmp_path / "r.json"
    path.write_text(json.dumps(report("expert", "PushChair", [True])))
    assert main(["eval-table", str(path), str(path), "--json", str(tmp_path / "o.json")]) == 2
    assert "more than one report" in capsys.readouterr().err
