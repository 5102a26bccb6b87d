"""GA settings: the paper's operators and their parameters, in one frozen dataclass."""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import r2opt

from .polish import DEFAULT_POLISHER, POLISHERS

__all__ = ["GASettings", "CriterionWeights", "PAPER_WEIGHTS", "BACKENDS", "POLISHERS", "TIGHTEN_ROUNDS"]

#: the two implementations of the same algorithm and random streams
BACKENDS: tuple[str, ...] = ("fast", "reference")


@dataclass(frozen=True)
class CriterionWeights:
    """One :class:`r2opt.Weights` per criterion: β of eq. (2) under f_MC = T and under f_MC = E_a."""

    time: r2opt.Weights
    energy: r2opt.Weights

    def __post_init__(self) -> None:
        for name in ("time", "energy"):
            if not isinstance(getattr(self, name), r2opt.Weights):
                raise ValueError(f"CriterionWeights.{name} must be an r2opt.Weights, got {getattr(self, name)!r}")

    def for_criterion(self, criterion: str) -> r2opt.Weights:
        """β of ``criterion`` ("time" or "energy")."""
        if criterion not in ("time", "energy"):
            raise ValueError(f"criterion must be 'time' or 'energy', got {criterion!r}")
        return getattr(self, criterion)


#: rounds of the feasibility pass in :meth:`GASettings.default` (the full 256-cell default minimum-time store: 99.84 %
#: of the stored answers pass the 1 ms check as the GA answers them, 5.7 % without the pass; docs/polish.md)
TIGHTEN_ROUNDS = 8

#: β of the paper preset (:meth:`GASettings.paper`), written out so that the published plain GA does not move
#: when r2opt's own defaults (:meth:`r2opt.Weights.default`) do. The paper gives no β; these are the values
#: the golden file (tests/ga/golden.json) was computed with.
PAPER_WEIGHTS = CriterionWeights(
    time=r2opt.Weights(mc=1.0, qd=1e-5, qdd=1e-7, pd=1e-3, pdd=1e-3, ot=10.0),
    energy=r2opt.Weights(mc=1.0, qd=10.0, qdd=1e-5, pd=10.0, pdd=1e-2, ot=100.0),
)


def _is_int(v: object) -> bool:
    return isinstance(v, int) and not isinstance(v, bool)


def _is_real(v: object) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


@dataclass(frozen=True)
class GASettings:
    """Settings of the genetic algorithm of section 4 (defaults: the paper's values, section 8).

    Parameters
    ----------
    population : int
        Strings per population (paper: 100).
    generations : int
        Generations after the random initial population (no other stopping rule). The default
        comes from the measured convergence curve of ``studies/bench_ga.py`` (docs/ga.md).
    tournament : int
        Tournament size k of the selection (paper: 5); must not exceed ``population``.
    p_crossover : float
        Probability that a pair of selected strings is crossed at one cut between genes (paper: 0.8).
    p_mutation : float
        Probability that one value of a string is mutated (paper: 0.05).
    sigma : float
        Standard deviation of the mutation step N(0, σ) (paper: 1/√(2π)).
    dt_bounds : (float, float)
        Bounds of Δt [s] for the initial population and the clipping of mutants (paper: 0.05, 1.6).
    m : int
        Configurations in a string (paper: 7).
    torque_term : "paper" | "dense"
        The f_ot variant of :class:`r2opt.FitnessSpec`.
    weights : r2opt.Weights, CriterionWeights or None
        β of eq. (2): one Weights for both criteria, one per criterion, or None for
        :meth:`r2opt.Weights.default` of the criterion.
    polish : bool
        Polish each final best string locally (a local NLP solver on the same string problem).
    line_start : bool
        With the polish, also polish the straight joint line q^j = q^0 + j (q^{m+1} − q^0)/(m + 1) (at the best of
        ``LINE_DTS`` Δt values, geometric on ``dt_bounds``) and answer the better of the two polished strings
        (:func:`ga.lines.line_starts`). The GA alone, from random strings, often ends in a basin of f far from
        the one around the continuous optimum (minimum time: 1.05–6.1× the collocation optimum's T, median 2.1×, on
        18 bench problems); from the joint line the polish finds that basin (1.01–1.29× on the same problems;
        docs/ga.md). Without the polish it does nothing. Off by default in the class, on in :meth:`default`.
    polisher : "barrier" | "ipopt"
        The polish's solver, a name of :data:`ga.polish.POLISHERS`: the compiled barrier method
        (:mod:`ga.polish.barrier`, the default, a few ms) or IPOPT through CasADi (:mod:`ga.polish.ipopt`, ~40 ms);
        both reach the same f in the median.
    tighten_rounds : int
        With the polish (barrier polisher), rounds R of the feasibility pass (:mod:`ga.polish.tighten`): an
        answer whose motion breaks a torque limit or the joint range on the 1 ms dense check is re-polished on
        limits tightened by what the check found, at most R times, and replaced by the first re-polished string
        that passes. 0 (the class default) skips it; :meth:`default` runs :data:`TIGHTEN_ROUNDS`.
    backend : "fast" | "reference"
        The compiled path (numba) or the numpy reference; both implement the same algorithm on the
        same random streams.
    """

    population: int = 100
    generations: int = 300
    tournament: int = 5
    p_crossover: float = 0.8
    p_mutation: float = 0.05
    sigma: float = 1.0 / math.sqrt(2.0 * math.pi)
    dt_bounds: tuple[float, float] = (0.05, 1.6)
    m: int = 7
    torque_term: str = "dense"
    weights: r2opt.Weights | CriterionWeights | None = None
    polish: bool = True
    backend: str = "fast"
    polisher: str = DEFAULT_POLISHER
    line_start: bool = False
    tighten_rounds: int = 0

    def __post_init__(self) -> None:
        if not (_is_int(self.population) and self.population >= 2):
            raise ValueError(f"population must be an integer >= 2, got {self.population!r}")
        if not (_is_int(self.tournament) and self.tournament >= 1):
            raise ValueError(f"tournament must be an integer >= 1, got {self.tournament!r}")
        if self.population < self.tournament:
            raise ValueError(
                f"population ({self.population}) must not be smaller than the tournament size ({self.tournament})"
            )
        if not (_is_int(self.generations) and self.generations >= 0):
            raise ValueError(f"generations must be an integer >= 0, got {self.generations!r}")
        for name in ("p_crossover", "p_mutation"):
            v = getattr(self, name)
            if not (_is_real(v) and 0.0 <= v <= 1.0):
                raise ValueError(f"{name} must be a probability in [0, 1], got {v!r}")
        if not (_is_real(self.sigma) and self.sigma >= 0.0):
            raise ValueError(f"sigma must be a finite number >= 0, got {self.sigma!r}")
        try:
            lo, hi = self.dt_bounds
        except (TypeError, ValueError):
            raise ValueError(f"dt_bounds must be a pair (lo, hi), got {self.dt_bounds!r}") from None
        if not (_is_real(lo) and _is_real(hi) and 0.0 < lo <= hi):
            raise ValueError(f"dt_bounds must satisfy 0 < lo <= hi (finite), got {self.dt_bounds!r}")
        object.__setattr__(self, "dt_bounds", (float(lo), float(hi)))
        if not (_is_int(self.m) and self.m >= 1):
            raise ValueError(f"m must be an integer >= 1, got {self.m!r}")
        if self.torque_term not in ("paper", "dense"):
            raise ValueError(f"torque_term must be 'paper' or 'dense', got {self.torque_term!r}")
        if self.weights is not None and not isinstance(self.weights, (r2opt.Weights, CriterionWeights)):
            raise ValueError(f"weights must be an r2opt.Weights, a CriterionWeights or None, got {self.weights!r}")
        if not isinstance(self.polish, bool):
            raise ValueError(f"polish must be True or False, got {self.polish!r}")
        if not isinstance(self.line_start, bool):
            raise ValueError(f"line_start must be True or False, got {self.line_start!r}")
        if self.polisher not in POLISHERS:
            raise ValueError(f"polisher must be one of {tuple(POLISHERS)}, got {self.polisher!r}")
        if self.polish and lo == hi and not POLISHERS[self.polisher].polisher.fixed_dt_ok:
            fixed_ok = " or ".join(f"polisher={n!r}" for n, e in POLISHERS.items() if e.polisher.fixed_dt_ok)
            raise ValueError(
                f"dt_bounds {self.dt_bounds!r} fix Δt: the {self.polisher} polish needs lo < hi "
                f"(use {fixed_ok} or polish=False)"
            )
        if not (_is_int(self.tighten_rounds) and self.tighten_rounds >= 0):
            raise ValueError(f"tighten_rounds must be an integer >= 0, got {self.tighten_rounds!r}")
        if self.polish and self.tighten_rounds and self.torque_term != "dense":
            raise ValueError(
                f"tighten_rounds={self.tighten_rounds} tightens the dense torque term's samples: it needs "
                f"torque_term='dense', got {self.torque_term!r}; set tighten_rounds=0"
            )
        if self.polish and self.tighten_rounds and self.polisher != "barrier":
            raise ValueError(
                f"tighten_rounds={self.tighten_rounds} needs polisher='barrier' (the feasibility pass re-polishes "
                f"with the barrier method), got polisher={self.polisher!r}; set tighten_rounds=0"
            )
        if self.backend not in BACKENDS:
            raise ValueError(f"backend must be one of {BACKENDS}, got {self.backend!r}")

    @classmethod
    def paper(cls, **kw) -> GASettings:
        """The paper's plain GA: its operators, its f_ot (torque_term="paper"), no polish, and its own β
        (:data:`PAPER_WEIGHTS`, not r2opt's defaults)."""
        kw.setdefault("torque_term", "paper")
        kw.setdefault("weights", PAPER_WEIGHTS)
        kw.setdefault("polish", False)
        return cls(**kw)

    @classmethod
    def default(cls, **kw) -> GASettings:
        """r2opt's defaults: the paper's operators, the dense-aware f_ot, 100 generations, the polish, and the
        joint line as a second start of the polish.

        100 instead of the paper's 300 generations: once polished, the answers are as good (the
        polished f has median ratio 1.000 to the one after 300 generations under both criteria,
        ``studies/bench_build.py`` → ``polish_cost.csv``) at a third of the GA's time, which is
        what lets the default 256-cell build fit in 4 minutes. Without the polish the paper's count
        is kept (``default(polish=False)`` runs 300 generations). With the polish, the polish also
        starts from the straight joint line (``line_start``) and the better answer is kept, and with the
        barrier polisher the feasibility pass (``tighten_rounds`` = :data:`TIGHTEN_ROUNDS`) re-polishes an answer that breaks a
        limit between the dense term's samples until it passes the 1 ms check.
        """
        kw.setdefault("torque_term", "dense")
        kw.setdefault("polish", True)
        kw.setdefault("generations", 100 if kw["polish"] else 300)
        kw.setdefault("line_start", kw["polish"])
        passable = kw["polish"] and kw.get("polisher", DEFAULT_POLISHER) == "barrier" and kw["torque_term"] == "dense"
        kw.setdefault("tighten_rounds", TIGHTEN_ROUNDS if passable else 0)
        return cls(**kw)

    def spec(self, criterion: str) -> r2opt.FitnessSpec:
        """The :class:`r2opt.FitnessSpec` these settings optimise under ``criterion``."""
        w = self.weights.for_criterion(criterion) if isinstance(self.weights, CriterionWeights) else self.weights
        return r2opt.FitnessSpec(criterion=criterion, weights=w, torque_term=self.torque_term, m=self.m)

    def with_(self, **kw) -> GASettings:
        """A copy with some fields changed."""
        return replace(self, **kw)

    @property
    def string_length(self) -> int:
        """1 + 2m values in a string."""
        return 1 + 2 * self.m

    def evaluations(self) -> int:
        """Fitness evaluations of one run: the initial population, then population − 1 per
        generation (the elite's fitness is carried over)."""
        return self.population + self.generations * (self.population - 1)
