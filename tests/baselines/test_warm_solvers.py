"""Warm-started collocation: the SQP warm solver, its failures as statuses, multiplier starts."""

import pickle

import numpy as np
import pytest

from baselines import Collocation, CollocationSettings, SolveStage
from baselines.solvers import DEFAULT_BLOCKSQP, DEFAULT_SQP, freeze, run_stats, thaw
from r2opt import Arm, Trajectory, inverse

ARM = Arm()
QA = inverse(ARM, np.array([-1.00, -0.20]))
QB = inverse(ARM, np.array([1.40, 1.40]))


def perturbed(opt: Trajectory) -> Trajectory:
    """The optimum's 9-configuration string with a 0.1 rad bump, run 10 % slower."""
    x, qs, qg = opt.string(7)
    configs = np.vstack([qs, x[1:].reshape(7, 2), qg])
    bump = 0.1 * np.sin(np.pi * np.arange(9) / 8)[:, None] * np.array([1.0, -1.0])
    return Trajectory.from_samples(np.arange(9) * x[0] * 1.1, configs + bump, "perturbed")


@pytest.fixture(scope="module")
def sqp_time():
    return Collocation(ARM, "time", CollocationSettings(warm_solver="sqp"))


@pytest.fixture(scope="module")
def cold(sqp_time):
    r = sqp_time.solve(QA, QB)
    assert r.success and r.solver == "ipopt"  # cold solves are IPOPT's whatever the warm solver
    return r


@pytest.mark.slow
def test_sqp_converges_from_a_perturbed_optimum_to_the_same_objective(sqp_time, cold):
    r = sqp_time.solve(QA, QB, warm_start=perturbed(cold.trajectory))
    assert r.warm and r.success and r.status == "Solve_Succeeded"
    assert r.solver == "sqp" and len(r.stages) == 1
    (stage,) = r.stages
    assert isinstance(stage, SolveStage) and stage.solver == "sqp" and stage.success
    assert r.iterations == stage.iterations > 0
    assert r.qp_solves >= r.iterations  # one QP per SQP iteration at least
    assert r.objective == pytest.approx(cold.objective, rel=1e-6)
    assert r.figures.peak_ratio <= 1.01
    # the result is the SQP's own iterate: its trajectory meets the end configurations
    np.testing.assert_allclose(r.trajectory.start, QA, atol=1e-7)
    np.testing.assert_allclose(r.trajectory.end, QB, atol=1e-7)
    back = pickle.loads(pickle.dumps(r))
    assert back.stages == r.stages and back.solver == "sqp"


@pytest.mark.slow
def test_a_failed_sqp_is_a_status_and_the_fallback_records_both_stages(cold):
    warm = perturbed(cold.trajectory)
    alone = Collocation(ARM, "time", CollocationSettings(warm_solver="sqp", sqp={"max_iter": 1}, sqp_fallback=False))
    r = alone.solve(QA, QB, warm_start=warm)
    assert not r.success and r.status != "Solve_Succeeded" and r.solver == "sqp"
    assert [s.solver for s in r.stages] == ["sqp"] and r.stages[0].iterations == 1
    assert r.trajectory is not None  # the last iterate is kept

    chained = Collocation(ARM, "time", CollocationSettings(warm_solver="sqp", sqp={"max_iter": 1}))
    r2 = chained.solve(QA, QB, warm_start=warm)
    assert r2.solver == "sqp+ipopt" and [s.solver for s in r2.stages] == ["sqp", "ipopt"]
    assert not r2.stages[0].success and r2.stages[1].success
    assert r2.success and r2.status == r2.stages[1].status == "Solve_Succeeded"
    assert r2.iterations == sum(s.iterations for s in r2.stages)
    assert r2.objective == pytest.approx(cold.objective, rel=1e-6)
    # the failed SQP solver was dropped and is rebuilt: a second solve fails the same way, not worse
    r3 = chained.solve(QA, QB, warm_start=warm)
    assert r3.stages[0].status == r2.stages[0].status and r3.success


def test_ipopt_stays_the_default_warm_solver():
    s = CollocationSettings()
    assert s.warm_solver == "ipopt"
    c = Collocation(ARM, "time", s)
    w = c.solve(QA, QB, warm_start=c.solve(QA, QB).trajectory)
    assert w.solver == "ipopt" and len(w.stages) == 1 and w.qp_solves == 0
    assert w.lam_x.shape == (c._n_x,) and w.lam_g.shape == c.bounds.lbg.shape


def test_duals_of_a_solve_restart_ipopt_at_its_optimum(cold, sqp_time):
    r = sqp_time.solve(QA, QB, duals=cold)  # primal start: the result's own trajectory
    assert r.success and r.solver == "ipopt"
    assert r.iterations < cold.iterations
    assert r.objective == pytest.approx(cold.objective, rel=1e-6)
    with pytest.raises(ValueError, match="duals"):
        sqp_time.solve(QA, QB, warm_start=cold.trajectory, duals=(np.zeros(3), np.zeros(2)))
    with pytest.raises(ValueError, match="primal start"):
        sqp_time.solve(QA, QB, duals=(cold.lam_x, cold.lam_g))


def test_solver_settings_are_validated_and_hashable():
    with pytest.raises(ValueError, match="warm_solver"):
        CollocationSettings(warm_solver="snopt")
    with pytest.raises(ValueError, match="SQP option"):
        CollocationSettings(sqp={"max_iter": [3]})
    with pytest.raises(ValueError, match="sqp_fallback"):
        CollocationSettings(sqp_fallback="yes")
    a = CollocationSettings(warm_solver="sqp", sqp={"qpsol_options": {"sparse": False, "printLevel": "none"}})
    b = CollocationSettings(warm_solver="sqp", sqp={"qpsol_options": {"printLevel": "none", "sparse": False}})
    assert a == b and hash(a) == hash(b)
    opts = a.solver_options("sqp")
    assert opts["qpsol_options"] == {"sparse": False, "printLevel": "none"}  # a nested dict replaces the default's
    assert opts["hessian_approximation"] == DEFAULT_SQP["hessian_approximation"]
    assert CollocationSettings().solver_options("sqp") == DEFAULT_SQP
    assert thaw(freeze(DEFAULT_SQP, "SQP option", nested=True)) == DEFAULT_SQP
    duals = CollocationSettings().ipopt_options(warm=True, duals=True)
    assert duals["warm_start_init_point"] == "yes"


@pytest.mark.slow
def test_blocksqp_converges_from_a_perturbed_optimum_to_the_same_objective(cold):
    c = Collocation(ARM, "time", CollocationSettings(warm_solver="blocksqp", sqp_fallback=False))
    r = c.solve(QA, QB, warm_start=perturbed(cold.trajectory))
    assert r.solver == "blocksqp" and len(r.stages) == 1
    assert r.success and r.status == r.stages[0].status == "SOLVER_RET_SUCCESS"
    assert 0 < r.iterations < 100  # counted from its gradient evaluations (its stats have no iter_count)
    assert r.objective == pytest.approx(cold.objective, rel=1e-6)
    assert r.figures.peak_ratio <= 1.01
    np.testing.assert_allclose(r.trajectory.end, QB, atol=1e-7)


@pytest.mark.slow
def test_a_convexified_sqp_reports_its_stage_and_the_answer_is_the_optimum(cold):
    """sqpmethod with an eigen-clipped Hessian: whatever its QPs do, the stage is reported and a
    failure is continued by IPOPT to the same optimum (in CasADi 3.8.2 its second QP fails)."""
    c = Collocation(ARM, "time", CollocationSettings(warm_solver="sqp", sqp={"convexify_strategy": "eigen-clip"}))
    r = c.solve(QA, QB, warm_start=perturbed(cold.trajectory))
    first = r.stages[0]
    assert first.solver == "sqp" and isinstance(first.status, str) and first.status
    if first.success:
        assert r.solver == "sqp"
    else:
        assert r.solver == "sqp+ipopt" and r.stages[1].success
    assert r.success and r.objective == pytest.approx(cold.objective, rel=1e-6)


class _Stats:
    def __init__(self, stats):
        self._stats = stats

    def stats(self):
        return self._stats


def test_run_stats_counts_blocksqp_iterations_from_its_gradient_evaluations():
    blk = run_stats(
        _Stats(
            {
                "n_call_nlp_gf_jg": 15,
                "success": True,
                "unified_return_status": "SOLVER_RET_SUCCESS",
                "t_wall_total": 0.5,
            }
        )
    )
    assert blk == {
        "status": "SOLVER_RET_SUCCESS",
        "success": True,
        "iterations": 14,
        "solver_time": 0.5,
        "qp_solves": 0,
    }
    sqp = run_stats(
        _Stats(
            {
                "iter_count": 6,
                "n_call_nlp_gf_jg": 99,
                "success": False,
                "return_status": "Search_Direction_Becomes_Too_Small",
                "n_call_QP": 6,
            }
        )
    )
    assert sqp["iterations"] == 6 and sqp["qp_solves"] == 6 and not sqp["success"]
    assert sqp["status"] == "Search_Direction_Becomes_Too_Small"
    assert run_stats(_Stats({}))["iterations"] == -1


def test_blocksqp_settings_merge_over_the_defaults():
    s = CollocationSettings(warm_solver="blocksqp", blocksqp={"max_iter": 7})
    opts = s.solver_options("blocksqp")
    assert opts["max_iter"] == 7 and opts["which_second_derv"] == DEFAULT_BLOCKSQP["which_second_derv"]
    assert CollocationSettings().solver_options("blocksqp") == DEFAULT_BLOCKSQP
    assert hash(s) == hash(CollocationSettings(warm_solver="blocksqp", blocksqp={"max_iter": 7}))
    with pytest.raises(ValueError, match="blocksqp option"):
        CollocationSettings(blocksqp={"max_iter": [7]})


@pytest.mark.slow
def test_a_fresh_sqp_solve_does_not_depend_on_the_solve_before_it(cold):
    c = Collocation(ARM, "time", CollocationSettings(warm_solver="sqp"))
    assert c.settings.sqp_fresh
    warm = perturbed(cold.trajectory)
    first = c.solve(QA, QB, warm_start=warm)
    c.solve(QA, QB, warm_start=cold.trajectory.time_scaled(1.3))  # another QP history in between
    again = c.solve(QA, QB, warm_start=warm)
    key = [(s.solver, s.status, s.success, s.iterations, s.qp_solves) for s in first.stages]
    assert [(s.solver, s.status, s.success, s.iterations, s.qp_solves) for s in again.stages] == key
    np.testing.assert_array_equal(again.lam_g, first.lam_g)
    assert again.objective == first.objective
    with pytest.raises(ValueError, match="sqp_fresh"):
        CollocationSettings(sqp_fresh=1)
