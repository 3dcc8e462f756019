"""pipeline.sim.loop_kernel: the fused step's force sum and its packed arguments."""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_array_equal

from idmp.control._jit import HAVE_NUMBA
from idmp.control.kernels import CompiledLaw, LawKind
from pipeline.sim import ArmGeometry
from pipeline.sim.loop_kernel import COLUMNS, RUN_WIDTH, _sense, pack_run, run_constants, unpack_run
from pipeline.sim.phantom_kinematics import jacobian_transpose_kernel
from pipeline.sim.scenes import contact_force

GEOM = ArmGeometry.from_urdf()


def _points(rng: np.random.Generator, m: int) -> tuple:
    """``m`` rows shaped like ``p.getContactPoints``'s (only the force fields matter)."""

    def unit() -> tuple[float, float, float]:
        v = rng.normal(size=3)
        return tuple((v / np.linalg.norm(v)).tolist())

    return tuple(
        (0, 1, 2, 4, -1, (0.0,) * 3, (0.0,) * 3, unit(), -1e-4, float(rng.uniform(0, 3)))
        + (float(rng.normal()), unit(), float(rng.normal()), unit())
        for _ in range(m)
    )


@pytest.mark.skipif(not HAVE_NUMBA, reason="the fused loop runs only compiled")
@pytest.mark.parametrize("m", [0, 1, 2, 3])
def test_the_kernel_sums_the_contact_force_as_the_scene_does(m):
    """The loop hands the kernel one contact point's fields as they are, and several (or none) summed
    by ``contact_force`` as a unit normal force; either way the logged force and its torque estimate
    are, bit for bit, what the per-step Python computes from ``scene.tip_force()``."""
    rng = np.random.default_rng(m)
    X = run_constants(0.8, GEOM, 2.0, 0.5, 10, False)
    lengths = np.array([GEOM.l1, GEOM.l2, GEOM.lp])
    for _ in range(20):
        points = _points(rng, m)
        q = (0.1, 0.4, -1.5) + rng.normal(scale=0.1, size=3)
        want = contact_force(points)
        if m == 1:
            (_, _, _, _, _, _, _, n, _, fn, fa, a, fb, b), = points  # fmt: skip
        else:
            n, fn, fa, a, fb, b = want, 1.0, 0.0, (0.0,) * 3, 0.0, (0.0,) * 3
        row = np.zeros(RUN_WIDTH)
        _sense(row, *q, 0.0, 0.0, 0.0, fn, *n, fa, *a, fb, *b, X)
        assert row[COLUMNS["force"]].tolist() == list(want)
        te = jacobian_transpose_kernel(q, want, X[0], lengths) if any(want) else np.zeros(3)
        assert_array_equal(row[COLUMNS["tau_e_hat"]], te)
        assert_array_equal(row[COLUMNS["q"]], q)


def test_packing_keeps_the_run_table_first_and_writes_the_leakage_scale_back():
    T, K, N = 5, 4, 7
    rng = np.random.default_rng(0)
    R, X = rng.normal(size=(T, RUN_WIDTH)), rng.normal(size=8)
    P, SV, U, c, p = (
        rng.normal(size=(T, 36)),
        rng.normal(size=(T, K)),
        rng.normal(size=(N + 1, 3)),
        np.ones(1),
        rng.normal(size=14),
    )
    SI, SN = rng.integers(0, N, size=(T, K)), rng.integers(0, K, size=T)
    law = CompiledLaw(LawKind.nn, (P, SI, SN, SV, U, c, p))
    F, I, V, U2 = pack_run(law, R, X)  # noqa: E741
    assert_array_equal(F, np.hstack([R, P, SV]))
    assert_array_equal(I, np.hstack([SN[:, None], SI]))
    assert_array_equal(V, np.concatenate([X, p, c]))
    assert U2 is U  # updated in place
    V[-1] = 0.25
    unpack_run(law, V)
    assert c.tolist() == [0.25]
    D, g = rng.normal(size=(T, 9)), rng.normal(size=6)
    F, _, V, _ = pack_run(CompiledLaw(LawKind.pd, (D, g)), R, X)
    assert_array_equal(F, np.hstack([R, D]))
    assert_array_equal(V, np.concatenate([X, g]))
    with pytest.raises(ValueError, match="no fused step"):
        pack_run(CompiledLaw("mpc", ()), R, X)
