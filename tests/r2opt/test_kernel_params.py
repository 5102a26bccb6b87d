"""The packed parameter vector of the compiled kernels: one layout, named entries, read by name."""

import re
from pathlib import Path

import numpy as np
import pytest

import r2opt
from r2opt import kernel_params as KP
from r2opt.kernel import kernel_data

ARM = r2opt.Arm(l1=0.9, l2=1.1, m1=1.3, m2=0.7, tau1_max=14.0, tau2_max=4.5)
NAMES = sorted(n for n in KP.__all__ if n.startswith("PRM_") and n != "PRM_FIELDS")


def test_names_cover_the_vector_once_in_the_order_of_the_fields():
    idx = sorted(getattr(KP, n) for n in NAMES)
    assert idx == list(range(KP.KERNEL_PARAMS))
    assert len(KP.PRM_FIELDS) == KP.KERNEL_PARAMS
    assert KP.PRM_FIELDS[KP.PRM_G] == "g" and KP.PRM_FIELDS[KP.PRM_POINTS] == "points_per_interval"
    assert KP.ARM_PARAMS == KP.PRM_BETA1 == KP.PRM_TAU2_MAX + 1


@pytest.mark.parametrize("criterion", ["time", "energy"])
@pytest.mark.parametrize("term", ["paper", "dense"])
def test_packing_puts_each_value_under_its_name(criterion, term):
    spec = r2opt.FitnessSpec(criterion=criterion, torque_term=term, points_per_interval=5)
    prm = KP.kernel_params(ARM, spec)
    assert prm.shape == (KP.KERNEL_PARAMS,) and prm.dtype == np.float64
    expect = {
        "l1": 0.9, "l2": 1.1, "m1": 1.3, "m2": 0.7, "g": ARM.g, "tau1_max": 14.0, "tau2_max": 4.5,
        **{f"beta{i + 1}": spec.beta[i] for i in range(6)},
        "energy": 1.0 if criterion == "energy" else 0.0, "dense": 1.0 if term == "dense" else 0.0,
        "points_per_interval": 5.0,
    }  # fmt: skip
    assert {name: prm[i] for i, name in enumerate(KP.PRM_FIELDS)} == expect
    np.testing.assert_array_equal(KP.arm_params(ARM), prm[: KP.ARM_PARAMS])
    np.testing.assert_array_equal(kernel_data(ARM, spec).prm, prm)


def test_kernel_sources_read_the_vector_by_name():
    root = Path(r2opt.__file__).parent
    for name in ("kernel.py", "dense_fast.py", "_kernel_n8.py", "_kernel_source.py"):
        src = (root / name).read_text()
        assert "prm[" in src, name
        assert not re.search(r"prm\[\d", src), name
