import numpy as np

import r2opt


def test_default_arm_reaches_paper_points():
    arm = r2opt.Arm()
    for p in ([-1.0, -0.2], [1.4, 1.4]):
        q = r2opt.inverse(arm, p)
        np.testing.assert_allclose(r2opt.forward(arm, q), p, atol=1e-12)
