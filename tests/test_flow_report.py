"""The Markdown tables of the eval-flow report, built from a hand-written eval-flow JSON."""

from __future__ import annotations

from faf_sim.eval.flow_report import markdown_table, reach_table, seeds_table


def _results():
    measured = {
        "ade": 12.345,
        "fde": 20.0,
        "ltdr": 0.5,
        "moved": 7.0,
        "true_moved": 30.25,
        "direction_cos": -0.125,
    }
    old = {"ade": 40.0, "fde": 50.0, "ltdr": 0.25}  # a JSON from before reach was measured
    return {
        "methods": {
            "faf": {
                "ms": 4.56,
                "in_domain": {"ee_exact": measured},
                "zero_shot": {"ee_exact": {"ade": 99.0}},
            },
            "fm": {"ms": None, "in_domain": {"ee_exact": old}},
        }
    }


def _row(table: str, name: str) -> list[str]:
    (line,) = [ln for ln in table.splitlines() if ln.startswith(f"| {name} |")]
    return [cell.strip() for cell in line.strip("|").split("|")]


def test_quality_table_shows_ltdr_in_percent_and_marks_what_is_missing():
    table = markdown_table(_results())
    header = _row(table, "Method")
    assert header[1:4] == ["in_domain ADE", "in_domain FDE", "in_domain LTDR [%]"]
    assert header[-1] == "Inf. [ms]"
    assert _row(table, "faf") == ["faf", "12.35", "20.00", "50.00", "99.00", "-", "-", "4.6"]
    assert _row(table, "fm")[1:4] == ["40.00", "50.00", "25.00"]
    assert _row(table, "fm")[-1] == "-"  # not timed


def test_reach_table_keeps_only_the_methods_whose_reach_was_measured():
    table = reach_table(_results())
    assert _row(table, "Method")[1:4] == ["in_domain moved", "in_domain true", "in_domain cos"]
    assert _row(table, "faf") == ["faf", "7.00", "30.25", "-0.12", "-", "-", "-"]
    assert "| fm |" not in table
    old_only = {"methods": {"fm": _results()["methods"]["fm"]}}
    assert reach_table(old_only) is None


def test_seeds_table_computes_the_interval_over_runs_for_a_json_without_it():
    ade = {"ade": 10.0, "ade_runs": [9.0, 11.0]}
    group = {"train_seeds": [0, 1], "in_domain": {"ee_exact": ade}, "zero_shot": {"ee_exact": ade}}
    d = {"diff": 1.0, "lo": 0.5, "hi": 1.5, "n": 30, "diff_by_seed": {"0": 0.0, "1": 2.0}}
    one_seed = {**d, "diff_by_seed": {"0": 3.0}}
    results = {
        "seeds": {
            "groups": {"faf": group, "k0": group},
            "paired": {"k0": {"in_domain": {"ee_exact": d}, "zero_shot": {"ee_exact": one_seed}}},
        }
    }
    row = _row(seeds_table(results), "k0")
    # in-domain: 0 and 2: mean 1, sd sqrt(2), t(0.975, 1 dof) 12.706: 1 -+ 12.706
    assert row[2:7] == ["10.00", "9.00 / 11.00", "+1.00 [+0.50, +1.50]", "+0.00 / +2.00"] + [
        "+1.00 [-11.71, +13.71]"
    ]
    assert row[-1] == "-"  # one seed: no interval over runs
