"""The paper's own numbers (section 8), as printed, for the columns beside ours.

The lists "{n_C: f} ≡ {4: …, 16: …, 64: …, 256: …, 8: …}" end with the continuous case (the "8" is a
garbled ∞, stored here under ``None``). Tables 2–3 print columns n_C = 4, 8, 16, 256; read as the
four grids 4, 16, 64, 256 garbled the same way (README, "Assumptions").
"""

from __future__ import annotations

#: Table 1: discretised initial point A and final point B per n_C (None: the continuous case)
TABLE1: dict[int | None, tuple[tuple[float, float], tuple[float, float]]] = {
    4: ((-1.00, -1.00), (1.00, 1.00)),
    16: ((-1.50, -0.50), (1.41, 1.41)),
    64: ((-1.25, -0.25), (1.25, 1.25)),
    256: ((-1.13, -0.13), (1.38, 1.38)),
    None: ((-1.00, -0.20), (1.40, 1.40)),
}

#: fitness per n_C (sections 8.1 and 8.2)
FITNESS: dict[str, dict[int | None, float]] = {
    "time": {4: 200.6, 16: 117.4, 64: 40.3, 256: 25.0, None: 21.2},
    "energy": {4: 93.1, 16: 63.2, 64: 33.0, 256: 13.6, None: 12.3},
}

#: the resulting Δt (s) of the continuous GA answer
DT: dict[str, float] = {"time": 0.05, "energy": 0.22}

#: {n_C, τ1, t}: the torque-limit breaks the paper reports (Nm, s)
TORQUE_BREAKS: dict[str, dict[int, tuple[float, float]]] = {
    "time": {4: (17.06, 0.30), 16: (16.60, 0.0)},
    "energy": {4: (17.1, 1.54), 16: (-16.1, 0.0)},
}

#: Tables 2 (time) and 3 (energy): energy error criteria per n_C, scale factors applied
ENERGY_ERRORS: dict[str, dict[str, dict[int, float]]] = {
    "time": {
        "QEIC": {4: 1.81e11, 16: 0.11e11, 64: 0.01e11, 256: 0.01e11},
        "TQEIC": {4: 1.12e10, 16: 0.17e10, 64: 0.01e10, 256: 0.01e10},
        "AIEC": {4: 1.98e5, 16: 0.50e5, 64: 0.17e5, 256: 0.15e5},
        "TAIEC": {4: 1.33e4, 16: 0.66e4, 64: 0.10e4, 256: 0.10e4},
    },
    "energy": {
        "QEIC": {4: 1.04e7, 16: 0.14e7, 64: 0.004e7, 256: 0.002e7},
        "TQEIC": {4: 2.30e6, 16: 0.56e6, 64: 0.02e6, 256: 0.01e6},
        "AIEC": {4: 3.10e3, 16: 1.25e3, 64: 0.20e3, 256: 0.15e3},
        "TAIEC": {4: 872.53, 16: 479.50, 64: 90.78, 256: 78.18},
    },
}
