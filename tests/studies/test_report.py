"""The headline table: medians over the grids, the row order, the markers, the command line."""

import pandas as pd
import pytest

from studies.cli import main
from studies.report import (
    BEGIN_MARKER,
    END_MARKER,
    headline_table,
    provenance,
    replace_between_markers,
    table_between_markers,
)


def _summary() -> pd.DataFrame:
    rows = []
    for n, gaps in ((4, (0.10, 2.0, 0.5)), (16, (0.20, 4.0, 0.7)), (64, (0.60, 3.0, 0.9))):
        for (method, gap), feas in zip(
            zip(("ga/default", "tree-smoothed/default", "my-method"), gaps), (0.0, 1.0, 0.5)
        ):
            rows.append({"criterion": "time", "n_cells": n, "method": method, "gap_median": gap, "feasible_rate": feas})
    rows.append(
        {"criterion": "energy", "n_cells": 4, "method": "ga/default", "gap_median": 0.027, "feasible_rate": 1.0}
    )
    return pd.DataFrame(rows)


def test_headline_table_takes_medians_over_the_grids_in_the_documented_order():
    lines = headline_table(_summary()).splitlines()
    assert lines[0] == "| method | time: gap | time: feasible | energy: gap | energy: feasible |"
    assert len(lines) == 2 + 3
    # tree rows first (METHOD_LABELS order), an unlisted method last under its own name
    assert lines[2].startswith("| tree, smoothed, default store (`tree-smoothed/default`) | +300 % | 100 % | – | – |")
    assert lines[3] == (
        "| GA, default (dense term, 100 generations, polish from two starts, feasibility pass) (`ga/default`) "
        "| +20.0 % | 0 % | +2.7 % | 100 % |"
    )
    assert lines[4] == "| my-method (`my-method`) | +70.0 % | 50 % | – | – |"


def test_headline_table_refuses_a_summary_without_its_columns():
    with pytest.raises(ValueError, match="gap_median"):
        headline_table(_summary().drop(columns=["gap_median"]))


def test_markers_round_trip():
    text = f"intro\n{BEGIN_MARKER}\nold table\n{END_MARKER}\noutro\n"
    new = replace_between_markers(text, "| a |\n")
    assert table_between_markers(new) == "| a |\n"
    assert new.startswith("intro\n") and new.endswith("outro\n")
    with pytest.raises(ValueError, match="markers"):
        replace_between_markers("no markers", "| a |\n")


def test_report_command_prints_and_writes_the_table(tmp_path, capsys):
    csv = tmp_path / "compare_summary.csv"
    _summary().to_csv(csv, index=False)
    assert main(["report", str(csv)]) == 0
    assert capsys.readouterr().out == headline_table(_summary())
    readme = tmp_path / "README.md"
    readme.write_text(f"# x\n{BEGIN_MARKER}\n{END_MARKER}\n")
    assert main(["report", str(csv), "--readme", str(readme)]) == 0
    assert table_between_markers(readme.read_text()) == headline_table(pd.read_csv(csv))
    assert main(["report", str(tmp_path / "missing.csv")]) == 2


def test_provenance_names_the_run_and_the_report_command_finds_the_manifest(tmp_path, capsys):
    manifest = {
        "settings": {"pairs": 6, "cells": [4, 16], "ga_seeds": 3, "generations": None, "seed": 0},
        "commit": "0123456789abcdef",
    }
    line = provenance(manifest)
    assert line == (
        "*`r2opt study compare`: 6 point pairs, the same on n_C ∈ {4, 16}, 3 GA seeds, each preset’s "
        "generations, seed 0; commit 0123456.*\n"
    )
    both = provenance({**manifest, "settings": {**manifest["settings"], "pairs": 200, "energy_pairs": 100}})
    assert both.startswith("*`r2opt study compare`: 200 point pairs (100 under minimum energy), the same on n_C")
    assert "40 generations" in provenance({**manifest, "settings": {**manifest["settings"], "generations": 40}})
    import json

    csv = tmp_path / "compare_summary.csv"
    _summary().to_csv(csv, index=False)
    (tmp_path / "compare_manifest.json").write_text(json.dumps(manifest))
    assert main(["report", str(csv)]) == 0
    assert capsys.readouterr().out == headline_table(_summary()) + "\n" + line
