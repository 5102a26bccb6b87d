"""Study settings: frozen dataclasses filled from defaults, a TOML file and command-line flags.

A TOML file holds one table per study (``[paper]``, ``[compare]``, ``[bench]``); its keys are the
field names of the study's settings class. An ``[arm]`` table (the fields of :class:`r2opt.Arm`)
sets the arm of every study that has one (``paper``, ``compare``); an ``arm`` sub-table of a
study's own table (``[compare.arm]``) overrides its keys for that study. Precedence: flags > TOML > the
class defaults (or its ``quick()`` preset when ``--quick`` is given). Unknown keys are a
``ValueError`` so a typo never silently runs the defaults.

The GA and store-build presets the studies run (:func:`ga_settings_for`, :func:`build_settings_for`)
live here too: a preset is a name for settings of the lower layers.
"""

from __future__ import annotations

import dataclasses
import tomllib
from collections.abc import Mapping
from dataclasses import dataclass, fields, replace
from pathlib import Path
from typing import Any, TypeVar

from baselines import ReferenceSettings
from ga import GASettings
from r2opt import Arm
from store import BuildSettings

__all__ = [
    "PaperSettings",
    "CompareSettings",
    "BenchSettings",
    "PRESETS",
    "arm_from_table",
    "build_settings_for",
    "ga_settings_for",
    "load_settings",
    "settings_dict",
]

#: the GA presets of the studies: "plain" = the paper's GA as published, "default" = r2opt's
PRESETS: tuple[str, ...] = ("plain", "default")

S = TypeVar("S")

#: the paper's continuous query (Table 1)
PAPER_A: tuple[float, float] = (-1.00, -0.20)
PAPER_B: tuple[float, float] = (1.40, 1.40)


def _check_common(obj: Any) -> None:
    for c in getattr(obj, "cells", ()):
        if c < 4 or (c & (c - 1)) or (c.bit_length() - 1) % 2:
            raise ValueError(f"cells: {c} is not a power of 4 (4, 16, 64, 256, 1024 …)")
    for crit in getattr(obj, "criteria", ()):
        if crit not in ("time", "energy"):
            raise ValueError(f"criteria: {crit!r} is neither 'time' nor 'energy'")
    for p in getattr(obj, "presets", ()):
        if p not in PRESETS:
            raise ValueError(f"presets: {p!r} is neither 'plain' nor 'default'")
    gens = getattr(obj, "generations", None)
    if gens is not None and gens < 1:
        raise ValueError(f"generations must be >= 1, got {gens}")
    workers = getattr(obj, "workers", None)
    if workers is not None and workers < 1:
        raise ValueError(f"workers must be >= 1, got {workers}")
    arm = getattr(obj, "arm", None)
    if arm is not None and not isinstance(arm, Arm):
        raise ValueError(f"arm must be an r2opt.Arm, got {type(arm).__name__}")


def ga_settings_for(preset: str, generations: int | None = None) -> GASettings:
    """The GA settings of a preset, optionally with another number of generations.

    ``"plain"`` is :meth:`ga.GASettings.paper` (the paper's GA as published), ``"default"`` is
    :meth:`ga.GASettings.default` (r2opt's dense-aware torque term and polish).
    """
    kw = {} if generations is None else {"generations": generations}
    if preset == "plain":
        return GASettings.paper(**kw)
    if preset == "default":
        return GASettings.default(**kw)
    raise ValueError(f"unknown GA preset {preset!r} ({', '.join(PRESETS)})")


def build_settings_for(preset: str) -> BuildSettings:
    """The store build of a preset.

    The plain preset keeps the GA's own timing and one uniform time-scaling factor per tree answer
    (:meth:`store.BuildSettings.plain`); the default stores every answer slowed to meet the limits
    where it breaks them and times the tree answers per knot interval (``BuildSettings()``).
    """
    if preset not in PRESETS:
        raise ValueError(f"unknown GA preset {preset!r} ({', '.join(PRESETS)})")
    return BuildSettings() if preset == "default" else BuildSettings.plain()


def arm_from_table(table: Mapping[str, Any], where: str = "[arm]") -> Arm:
    """An :class:`r2opt.Arm` from a TOML table of its fields (missing fields keep ``Arm()``'s values).

    Unknown keys, non-numbers and values ``Arm`` refuses (non-positive lengths, masses or limits,
    negative g, dt_min > dt_max) are a ``ValueError`` naming ``where``.
    """
    if not isinstance(table, Mapping):
        raise ValueError(f"{where} must be a table of Arm fields, got {table!r}")
    known = [f.name for f in fields(Arm)]
    unknown = sorted(set(table) - set(known))
    if unknown:
        raise ValueError(f"{where}: unknown keys {', '.join(unknown)} (known: {', '.join(known)})")
    values: dict[str, float] = {}
    for k, v in table.items():
        if isinstance(v, bool) or not isinstance(v, (int, float)):
            raise ValueError(f"{where}: {k} must be a number, got {v!r}")
        values[k] = float(v)
    try:
        return Arm(**values)
    except ValueError as exc:
        raise ValueError(f"{where}: {exc}") from None


@dataclass(frozen=True)
class PaperSettings:
    """``r2opt study paper``: section 8 of the paper on r2opt's defaults.

    ``generations=None`` keeps each GA preset's own default. The stores hold the pairs into the
    goal's cell only (every pair a query to that goal can visit), so a query answers exactly as it
    would from the full store. ``arm`` is the arm of every solve, store and score of the study.
    """

    seed: int = 0
    cells: tuple[int, ...] = (4, 16, 64, 256)
    criteria: tuple[str, ...] = ("time", "energy")
    presets: tuple[str, ...] = ("plain", "default")
    generations: int | None = None
    start: tuple[float, float] = PAPER_A
    goal: tuple[float, float] = PAPER_B
    workers: int | None = None
    figures: bool = True
    arm: Arm = Arm()

    def __post_init__(self) -> None:
        _check_common(self)

    @classmethod
    def quick(cls, **kw: Any) -> PaperSettings:
        return cls(**{"cells": (4, 16), "generations": 40, **kw})


@dataclass(frozen=True)
class CompareSettings:
    """``r2opt study compare``: tree answers against GA, collocation and TOPP-RA on seeded random pairs.

    ``arm`` is the arm of every method, store and score of the study. ``reference_intervals`` and
    ``reference_fine_intervals`` are the coarse and fine transcriptions of the reference optimum
    (:class:`baselines.ReferenceSettings`: 40 and 80; a reference coarser than ``collocation_intervals``
    can lie above the collocation answers it measures), ``reference_detours`` its detour starts.
    ``figures`` writes the study's PNG figures. ``pairs`` point pairs serve every grid; minimum energy
    runs on the first ``energy_pairs`` of them (its references cost several times more).
    """

    seed: int = 0
    pairs: int = 200
    energy_pairs: int = 100
    cells: tuple[int, ...] = (4, 16, 64, 256)
    criteria: tuple[str, ...] = ("time", "energy")
    presets: tuple[str, ...] = ("plain", "default")
    ga_seeds: int = 3
    generations: int | None = None
    collocation_intervals: int | None = None
    reference_intervals: int = 40
    reference_fine_intervals: int = 80
    reference_detours: bool = True
    workers: int | None = None
    figures: bool = True
    arm: Arm = Arm()

    def __post_init__(self) -> None:
        _check_common(self)
        if self.pairs < 1 or self.energy_pairs < 1 or self.ga_seeds < 1:
            raise ValueError("pairs, energy_pairs and ga_seeds must be >= 1")
        if not (2 <= self.reference_intervals <= self.reference_fine_intervals):
            raise ValueError("reference_intervals must be >= 2 and at most reference_fine_intervals")

    def pairs_for(self, criterion: str) -> int:
        """How many of the study's pairs run under ``criterion``."""
        return min(self.pairs, self.energy_pairs) if criterion == "energy" else self.pairs

    def reference_settings(self) -> ReferenceSettings:
        """The :class:`baselines.ReferenceSettings` of the study's reference optimum."""
        base = ReferenceSettings()
        return ReferenceSettings(
            coarse=replace(base.coarse, intervals=self.reference_intervals),
            fine=replace(base.fine, intervals=self.reference_fine_intervals),
            detours=base.detours if self.reference_detours else (),
        )

    @classmethod
    def quick(cls, **kw: Any) -> CompareSettings:
        return cls(
            **{
                "pairs": 2,
                "cells": (4, 16),
                "ga_seeds": 2,
                "generations": 40,
                # the reference keeps its transcriptions, never coarser than the collocation it measures
                "reference_detours": False,
                **kw,
            }
        )


@dataclass(frozen=True)
class BenchSettings:
    """``r2opt study bench``: every benchmark of the project in one run."""

    seed: int = 0
    components: tuple[str, ...] = ("ga", "polish", "store", "build", "baselines", "reference", "answers", "warm")
    quick_components: bool = False

    def __post_init__(self) -> None:
        for c in self.components:
            if c not in ("ga", "polish", "store", "build", "baselines", "reference", "answers", "warm"):
                raise ValueError(f"components: unknown benchmark {c!r}")

    @classmethod
    def quick(cls, **kw: Any) -> BenchSettings:
        return cls(**{"quick_components": True, **kw})


def _coerce(value: Any) -> Any:
    """TOML lists become tuples (the dataclasses are frozen and hashable)."""
    if isinstance(value, list):
        return tuple(tuple(v) if isinstance(v, list) else v for v in value)
    return value


def _study_arm(path: Path, section: str, top: Any, own: Any) -> Arm:
    """The arm of a study: the file's ``[arm]`` table with the study's ``[<section>.arm]`` keys over it."""
    merged: dict[str, Any] = {}
    for where, table in ((f"{path}: [arm]", top), (f"{path}: [{section}.arm]", own)):
        if table is None:
            continue
        if not isinstance(table, Mapping):
            raise ValueError(f"{where} must be a table of Arm fields, got {table!r}")
        merged.update(table)
    return arm_from_table(merged, f"{path}: [{section}.arm]" if own is not None else f"{path}: [arm]")


def load_settings(
    cls: type[S],
    toml_path: str | Path | None,
    section: str,
    quick: bool = False,
    overrides: Mapping[str, Any] | None = None,
) -> S:
    """Settings of ``cls`` from its defaults (or ``quick()``), a TOML table and explicit overrides."""
    names = {f.name for f in fields(cls)}
    values: dict[str, Any] = {}
    if toml_path is not None:
        path = Path(toml_path)
        try:
            data = tomllib.loads(path.read_text())
        except FileNotFoundError:
            raise ValueError(f"settings file {path} does not exist") from None
        except tomllib.TOMLDecodeError as exc:
            raise ValueError(f"settings file {path} is not valid TOML: {exc}") from None
        table = dict(data.get(section, {}))
        unknown = sorted(set(table) - names)
        if unknown:
            raise ValueError(
                f"{path}: unknown keys in [{section}]: {', '.join(unknown)} (known: {', '.join(sorted(names))})"
            )
        if "arm" in names and ("arm" in data or "arm" in table):
            values["arm"] = _study_arm(path, section, data.get("arm"), table.pop("arm", None))
        values.update({k: _coerce(v) for k, v in table.items()})
    for k, v in (overrides or {}).items():
        if v is not None:
            if k not in names:
                raise ValueError(f"unknown setting {k!r}")
            values[k] = v
    base = cls.quick() if quick else cls()  # type: ignore[attr-defined]
    return dataclasses.replace(base, **values)


def settings_dict(obj: Any) -> dict[str, Any]:
    """A JSON-ready dict of a (nested) settings dataclass."""
    return json_ready(dataclasses.asdict(obj))


def json_ready(obj: Any) -> Any:
    if isinstance(obj, dict):
        return {str(k): json_ready(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [json_ready(v) for v in obj]
    if hasattr(obj, "tolist"):
        return obj.tolist()
    if dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        return settings_dict(obj)
    return obj
