import numpy as np
import pytest

from incipient import hydrodynamics as h


@pytest.mark.parametrize("re", [1e-3, 0.5, 1.0, 37.0, 1e4])
@pytest.mark.parametrize("alpha", [0.0, 15.0, 35.0, 90.0])
def test_sphere_drag_is_the_standard_curve(re, alpha):
    expected = 24.0 / re + 3.0 / np.sqrt(re) + 0.42
    assert h.drag_coefficient(re, 1.0, alpha) == pytest.approx(expected, rel=1e-12)


def test_blend_endpoints_and_monotone_weight():
    f, re = 0.5, 10.0
    A0, B0, C0 = h.drag_terms_axial(f)
    A9, B9, C9 = h.drag_terms_broadside(f)
    assert h.drag_coefficient(re, f, 0.0) == pytest.approx(A0 / re + B0 / np.sqrt(re) + C0)
    assert h.drag_coefficient(re, f, 90.0) == pytest.approx(A9 / re + B9 / np.sqrt(re) + C9)
    # sin^3 of |alpha|: symmetric in alpha
    assert h.drag_coefficient(re, f, -35.0) == h.drag_coefficient(re, f, 35.0)


def test_lift_is_zero_flat_and_upright_and_positive_between():
    assert h.lift_ratio(0.0) == 0.0
    assert abs(h.lift_ratio(90.0)) < 1e-16
    a = np.linspace(1, 89, 89)
    assert np.all(h.lift_ratio(a) > 0)


def test_fluid_forces_match_eq2():
    v, d, f, al, rho, nu = 0.7, 1e-3, 0.75, 15.0, 1.0, 1e-5
    drag, lift = h.fluid_forces(v, d, f, al, rho, nu)
    re = v * d / nu
    cd = h.drag_coefficient(re, f, al)
    s_ep = np.pi * d**2 / 4
    assert drag == pytest.approx(cd / 2 * s_ep * rho * v**2, rel=1e-13)
    assert lift == pytest.approx(h.lift_coefficient(re, f, al) / 2 * s_ep * rho * v**2, rel=1e-13)
    assert h.fluid_forces(0.0, d, f, al, rho, nu) == (0.0, 0.0)


def test_drag_is_finite_near_sphere():
    # f = 1 - 1e-12: Thomsen can push Phi above 1; the clamp keeps Eq. 4 finite
    for f in (1 - 1e-12, 1 - 1e-9, 0.999999):
        assert np.isfinite(h.drag_coefficient(1.0, f, 20.0))
