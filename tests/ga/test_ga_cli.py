"""The ``r2opt ga`` verb, registered on a fresh parser."""

import argparse
import json

import pytest

from studies.commands import ga_cli


def _parser():
    parser = argparse.ArgumentParser()
    ga_cli.register(parser.add_subparsers(dest="command"))
    return parser


def test_ga_verb_prints_the_answer(capsys):
    args = _parser().parse_args(["ga", "--paper", "--generations", "20", "--criterion", "energy", "--seed", "3"])
    assert args.func(args) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["settings"] == {"torque_term": "paper", "polish": False, "generations": 20, "backend": "fast"}
    assert len(out["x"]) == 15 and out["evaluations"] == 100 + 20 * 99
    assert out["breakdown"]["f"] == pytest.approx(out["f_before_polish"])
    assert "polish" not in out


def test_ga_verb_rejects_a_point_out_of_reach():
    args = _parser().parse_args(["ga", "--paper", "--start", "3,0"])
    with pytest.raises(ValueError, match="out of reach"):
        args.func(args)
