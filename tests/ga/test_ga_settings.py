"""GASettings: the paper's values, presets and ValueErrors on bad settings."""

import math

import pytest

import r2opt
from ga import GASettings


def test_paper_values():
    s = GASettings.paper()
    assert (s.population, s.tournament, s.p_crossover, s.p_mutation, s.m) == (100, 5, 0.8, 0.05, 7)
    assert s.sigma == pytest.approx(1 / math.sqrt(2 * math.pi))
    assert s.dt_bounds == (0.05, 1.6)
    assert s.torque_term == "paper" and s.polish is False


def test_default_preset_and_spec():
    s = GASettings.default()
    assert s.torque_term == "dense" and s.polish is True
    spec = s.spec("energy")
    # r2opt's default β for the energy criterion, written out (fitness.py docstring)
    assert spec == r2opt.FitnessSpec(
        "energy", r2opt.Weights(1.0, 10.0, 1e-5, 10.0, 1e-2, 100.0), "dense", points_per_interval=3, m=7
    )
    assert s.spec("time").weights == r2opt.Weights(1.0, 1e-5, 1e-7, 1e-3, 1e-3, 10.0)
    assert spec.beta.tolist() == [1.0, 10.0, 1e-5, 10.0, 1e-2, 100.0]
    w = r2opt.Weights(1, 0, 0, 0, 0, 5)
    assert GASettings.paper(weights=w).spec("time").weights == w


def test_evaluation_count():
    assert GASettings(population=100, generations=300).evaluations() == 100 + 300 * 99


@pytest.mark.parametrize(
    "kw, word",
    [
        (dict(population=4, tournament=5), "tournament"),
        (dict(population=1, tournament=1), "population"),
        (dict(p_crossover=1.5), "p_crossover"),
        (dict(p_mutation=-0.1), "p_mutation"),
        (dict(p_mutation=float("nan")), "p_mutation"),
        (dict(sigma=-1.0), "sigma"),
        (dict(dt_bounds=(0.5, 0.1)), "dt_bounds"),
        (dict(dt_bounds=(0.0, 1.0)), "dt_bounds"),
        (dict(dt_bounds=(0.5, 0.5)), "dt_bounds"),  # a fixed Δt and the barrier polish (the default polisher)
        (dict(generations=-1), "generations"),
        (dict(generations=2.5), "generations"),
        (dict(m=0), "m"),
        (dict(torque_term="sparse"), "torque_term"),
        (dict(backend="gpu"), "backend"),
        (dict(weights=(1, 2, 3)), "weights"),
    ],
)
def test_bad_settings_raise(kw, word):
    with pytest.raises(ValueError, match=word):
        GASettings(**kw)


def test_a_fixed_dt_is_allowed_where_no_barrier_polish_needs_a_box():
    assert GASettings(dt_bounds=(0.5, 0.5), polish=False).dt_bounds == (0.5, 0.5)
    assert GASettings(dt_bounds=(0.5, 0.5), polisher="ipopt").dt_bounds == (0.5, 0.5)


def test_criterion_weights_pick_the_criterion_and_validate():
    from ga import CriterionWeights

    wt, we = r2opt.Weights(1, 0, 0, 0, 0, 5), r2opt.Weights(1, 2, 0, 0, 0, 7)
    s = GASettings(weights=CriterionWeights(time=wt, energy=we), polish=False)
    assert s.spec("time").weights == wt and s.spec("energy").weights == we
    with pytest.raises(ValueError, match="energy"):
        CriterionWeights(time=wt, energy=(1, 2))
    with pytest.raises(ValueError, match="criterion"):
        CriterionWeights(time=wt, energy=we).for_criterion("speed")


@pytest.mark.parametrize("q", [(0.0, 3.2), (-3.2, 0.0), (float("nan"), 0.0)])
def test_solve_refuses_end_configurations_outside_the_joint_range(q):
    from ga import solve

    s = GASettings.paper(generations=1, population=4, tournament=2)
    with pytest.raises(ValueError, match="joint range|not finite"):
        solve(q, (0.1, 0.2), "time", s, configurations=True)
    with pytest.raises(ValueError, match="joint range|not finite"):
        solve((0.1, 0.2), q, "time", s, configurations=True)
    # the range's ends themselves are valid configurations
    assert solve((-math.pi, math.pi), (0.1, 0.2), "time", s, configurations=True).x.shape == (15,)


@pytest.mark.parametrize("p", [(1.0, 0.0, 0.0), (1.0,), "ab", [[1.0, 0.0]]])
def test_solve_refuses_a_point_of_the_wrong_shape(p):
    from ga import solve

    with pytest.raises(ValueError, match="start point must be two numbers"):
        solve(p, (0.5, 0.5), "time", GASettings.paper(generations=1))
