"""Shear under the tip (3.18, 3.19), the blade's resistance (3.6, 3.7), the process window of
Figure 4.20 and Riemer's pressures (2.6, 2.7)."""

from __future__ import annotations

import math
import warnings

import mpmath
import numpy as np
import pytest

from solderpaste.core.errors import ParameterError
from solderpaste.squeegee import resistance, riemer, shear
from solderpaste.squeegee.motion import SinusoidalVibration
from solderpaste.squeegee.window import ProcessWindow

LAW = SinusoidalVibration(speed=0.02, amplitude=0.2e-3, frequency=150.0)


# -- shear (3.18, 3.19) ---------------------------------------------------------------------
def test_shear_strain_and_rate_are_equations_3_18_and_3_19():
    t = np.linspace(0.0, 0.01, 9)
    h = 0.15e-3
    np.testing.assert_allclose(shear.shear_strain(LAW, t, h), LAW.displacement(t) / h, rtol=1e-15)
    w = 2 * math.pi * 150.0
    np.testing.assert_allclose(shear.shear_rate(LAW, t, h),
                               0.02 / h + 0.2e-3 * w * np.cos(w * t) / h, rtol=1e-14)


def test_shear_rate_is_a_steady_rate_with_an_oscillation_superposed():
    h = 0.15e-3
    assert shear.steady_shear_rate(0.02, h) == pytest.approx(133.33, rel=1e-4)
    assert shear.oscillatory_shear_rate_amplitude(0.2e-3, 150.0, h) == pytest.approx(
        LAW.vibration_speed / h, rel=1e-15)
    assert shear.oscillatory_strain_amplitude(0.2e-3, h) == pytest.approx(4 / 3, rel=1e-15)
    t = np.linspace(0, 0.02, 101)
    rate = shear.shear_rate(LAW, t, h)
    assert rate.max() == pytest.approx((0.02 + LAW.vibration_speed) / h, rel=1e-3)


def test_shear_strain_is_zero_at_the_aperture_edge():
    t_edge = LAW.crossings(1e-3, 0.0, 0.1)[0][0]
    assert shear.shear_strain(LAW, t_edge, 0.15e-3, origin=1e-3) == pytest.approx(0.0, abs=1e-10)


@pytest.mark.parametrize("height", [0.0, -1e-4, math.nan])
def test_a_tip_height_must_be_positive(height):
    with pytest.raises(ParameterError, match="tip_height"):
        shear.shear_rate(LAW, 0.0, height)


# -- resistance (3.6, 3.7) ------------------------------------------------------------------
def test_liquid_rich_layer_from_0_2_r_to_0_3_r_gives_about_20_percent_less_resistance():
    # Thesis 3.1.3 B: delta = 0.2 r without vibration, 0.3 r with: "about 20 % smaller".
    ratio = resistance.resistance_ratio(0.3, 0.2)
    assert ratio == pytest.approx(math.log(2 / 0.3) / math.log(10.0), rel=1e-15)
    assert resistance.resistance_reduction(0.3, 0.2) == pytest.approx(0.176, abs=1e-3)
    assert 0.15 < resistance.resistance_reduction(0.3, 0.2) < 0.25


def test_total_resistance_ratio_is_independent_of_the_particle_sizes():
    rng = np.random.default_rng(1)
    radii = rng.uniform(10e-6, 22e-6, 500)  # type 3 powder, 20-45 um
    without = resistance.total_resistance(1.0, radii, 0.02, 0.2 * radii)
    with_layer = resistance.total_resistance(1.0, radii, 0.02, 0.3 * radii)
    assert with_layer / without == pytest.approx(resistance.resistance_ratio(0.3), rel=1e-13)


def test_particle_resistance_is_equation_3_6():
    f = resistance.particle_resistance(0.5, 20e-6, 0.02, 4e-6)
    assert f == pytest.approx(-16 / 5 * math.pi * 0.5 * 20e-6 * 0.02 * math.log(10.0), rel=1e-15)
    assert resistance.total_resistance(0.5, [20e-6, 20e-6], 0.02, [4e-6, 4e-6]) == \
        pytest.approx(2 * f, rel=1e-15)


def test_resistance_outside_the_lubrication_asymptote_is_refused():
    with pytest.raises(ParameterError, match="gap"):
        resistance.particle_resistance(1.0, 10e-6, 0.02, 25e-6)
    with pytest.raises(ParameterError, match="below 2"):
        resistance.resistance_ratio(2.5)
    with pytest.raises(ParameterError, match="viscosity"):
        resistance.particle_resistance(-1.0, 10e-6, 0.02, 1e-6)


# -- process window (Figure 4.20) -----------------------------------------------------------
def test_the_window_corners_of_section_4_2_3_are_suitable_and_give_the_quoted_values():
    window = ProcessWindow()
    # 4.2.3 A: 80 Hz, 0.37 mm: A omega ~ 0.185 m/s, A omega^2 ~ 93.5 m/s^2; 200 Hz, 0.10 mm:
    # 0.126 m/s, 158 m/s^2 — the band's defaults.
    assert window.minimum_acceleration_modulus == pytest.approx(93.5, rel=1e-3)
    assert window.maximum_acceleration_modulus == pytest.approx(158.0, rel=1e-3)
    assert window.minimum_vibration_speed == pytest.approx(0.126, rel=3e-3)
    assert window.maximum_vibration_speed == pytest.approx(0.185, rel=6e-3)
    for f, a in ((80.0, 0.37e-3), (200.0, 0.10e-3), ("80 Hz", "0.37 mm"), ("200 Hz", "0.1 mm")):
        assert window.classify_one(_si(f, "Hz"), _si(a, "m"), 0.02) == ("suitable", ())


def _si(value, units):
    from solderpaste.core.units import to_si

    return to_si(value, units, name="x", owner="test") if isinstance(value, str) else value


def test_window_spans_exactly_the_ranges_of_conclusion_4_2_4_ii():
    # 4.2.4 (ii): 80-200 Hz and 0.1-0.37 mm, high frequency with small amplitude.
    window = ProcessWindow()
    f = np.geomspace(40.0, 400.0, 601)[:, None]
    a = np.geomspace(0.03e-3, 1.5e-3, 601)[None, :]
    classes, _ = window.classify(f, a, 0.02)
    inside = classes == 1
    assert f[:, 0][inside.any(axis=1)].min() == pytest.approx(80.0, rel=5e-3)
    assert f[:, 0][inside.any(axis=1)].max() == pytest.approx(200.0, rel=5e-3)
    assert a[0][inside.any(axis=0)].min() == pytest.approx(0.10e-3, rel=8e-3)
    assert a[0][inside.any(axis=0)].max() == pytest.approx(0.37e-3, rel=8e-3)
    # High frequency goes with small amplitude: the suitable amplitudes fall with frequency.
    mean_a = np.array([a[0][row].mean() for row in inside if row.any()])
    assert np.all(np.diff(mean_a) <= 0) and mean_a[0] > 3 * mean_a[-1]


def test_figure_4_19_high_frequency_and_large_amplitude_is_too_strong():
    # 4.2.3 C, Figure 4.19: 200 Hz with 0.24 mm, "the paste was pushed to flow away".
    name, reasons = ProcessWindow().classify_one(200.0, 0.24e-3, 0.02)
    assert name == "too-strong" and "acceleration-modulus-above-window" in reasons


def test_low_frequency_is_too_weak_for_lack_of_acceleration_modulus():
    # 4.2.3 B: below 50 Hz with small amplitude the effect is not significant; 50 Hz with
    # 0.8 mm gives only about 79 m/s^2 ("insufficient inertial force").
    for f, a in ((40.0, 0.15e-3), (50.0, 0.8e-3)):
        name, reasons = ProcessWindow().classify_one(f, a, 0.02)
        assert name == "too-weak" and "acceleration-modulus-above-window" not in reasons
        assert "acceleration-modulus-below-window" in reasons


def test_no_backward_motion_is_too_weak_whatever_the_acceleration():
    # A omega <= V0: the tip never retreats, never impacts the paste roll (3.1.2).
    window = ProcessWindow(minimum_acceleration_modulus=0.0, minimum_vibration_speed=0.0)
    name, reasons = window.classify_one(200.0, 0.01e-3, 0.02)
    assert name == "too-weak" and reasons == ("no-backward-motion",)


def test_a_speed_outside_the_experiment_is_flagged_but_still_classified():
    name, reasons = ProcessWindow().classify_one(150.0, 0.15e-3, 0.04)
    assert name == "suitable" and reasons == ("printing-speed-outside-experiment",)


def test_window_classify_broadcasts_and_validates():
    classes, reasons = ProcessWindow().classify([80.0, 200.0, 200.0], [0.37e-3, 0.1e-3, 0.3e-3],
                                                0.02)
    assert classes.tolist() == [1, 1, 2] and reasons.dtype == np.int16
    with pytest.raises(ParameterError, match="frequency"):
        ProcessWindow().classify(-1.0, 0.1e-3, 0.02)
    with pytest.raises(ParameterError, match="exceeds"):
        ProcessWindow(minimum_vibration_speed=1.0)


def test_window_records_that_it_is_one_paste():
    assert "one paste" in ProcessWindow().to_attrs()["window_source"]


# -- Riemer (2.6, 2.7) ----------------------------------------------------------------------
def _mp_coefficients(angle):
    mpmath.mp.dps = 60
    a = mpmath.mpf(angle)
    d = a**2 - mpmath.sin(a) ** 2
    return 2 * a * mpmath.sin(a) / d, 2 * mpmath.sin(a) ** 2 / d


@pytest.mark.parametrize("angle", [1e-12, 1e-8, 1e-4, 1e-2, 0.3, 0.99, 1.0, 1.01, 1.5, 2.5, 3.1])
def test_riemer_coefficients_agree_with_mpmath_down_to_tiny_wedge_angles(angle):
    sq, sc = riemer.riemer_coefficients(angle)
    esq, esc = _mp_coefficients(angle)
    assert sq == pytest.approx(float(esq), rel=1e-14)
    assert sc == pytest.approx(float(esc), rel=1e-14)


def test_the_naive_formula_loses_its_digits_at_small_angles():
    # alpha^2 - sin^2 alpha ~ alpha^4/3 cancels: half the digits gone at 1e-4, all at 1e-8.
    a = np.array([1e-4, 1e-8])
    with np.errstate(divide="ignore"):
        naive = 2 * a * np.sin(a) / (a * a - np.sin(a) ** 2)
    esq = float(_mp_coefficients(1e-4)[0])
    assert abs(naive[0] - esq) / esq > 1e-9
    assert not abs(naive[1] - float(_mp_coefficients(1e-8)[0])) < 0.1 * 6e16
    assert riemer.riemer_coefficients(1e-4)[0] == pytest.approx(esq, rel=1e-14)


def test_riemer_coefficients_approach_their_small_angle_series():
    a = 1e-3
    sq, sc = riemer.riemer_coefficients(a)
    assert sq - 6 / a**2 == pytest.approx(-0.2, abs=1e-6)
    assert sc - 6 / a**2 == pytest.approx(-1.2, abs=1e-6)


def test_riemer_pressures_fall_as_one_over_the_distance_and_lift_is_equation_2_7():
    angle, eta, v = math.radians(60.0), 200.0, 0.02
    p1 = riemer.riemer_pressures(angle, eta, v, 1e-3)
    p2 = riemer.riemer_pressures(angle, eta, v, 2e-3)
    assert p1[0] == pytest.approx(2 * p2[0], rel=1e-15) and p1[1] == pytest.approx(2 * p2[1])
    sq, sc = riemer.riemer_coefficients(angle)
    assert p1 == pytest.approx((sq * eta * v / 1e-3, sc * eta * v / 1e-3), rel=1e-15)
    assert p1[0] / p1[1] == pytest.approx(angle / math.sin(angle), rel=1e-14)
    fq = riemer.roll_factor(5e-3, 45e-6)
    assert riemer.riemer_lift_force(angle, eta, v, fq) == pytest.approx(fq * sq * eta * v)


@pytest.mark.parametrize("angle", [0.0, -0.1, 3.2, math.nan])
def test_wedge_angles_outside_zero_to_pi_are_refused(angle):
    with pytest.raises(ParameterError, match="wedge angle"):
        riemer.riemer_coefficients(angle)


# -- Riemer at tiny wedge angles (SPEC 7: "small wedge angle in Riemer") --------------------
def _mp_riemer(angle):
    """The two factors of (2.6) in mpmath, with the digits that alpha^2 - sin^2 alpha ~
    alpha^4/3 cancels (about 2 |log10 alpha|) added to the working precision."""
    with mpmath.workdps(40 + int(2 * max(0.0, -math.log10(angle)))):
        a = mpmath.mpf(angle)
        d = a**2 - mpmath.sin(a) ** 2
        return +(2 * a * mpmath.sin(a) / d), +(2 * mpmath.sin(a) ** 2 / d)


@pytest.mark.parametrize("angle", [5e-324, 1e-300, 1e-200, 1.8e-154])
def test_riemer_coefficients_beyond_the_floats_are_inf_without_a_warning(angle):
    # ~6/alpha^2 > 1.8e308 below alpha ~ 1.83e-154: inf is the value, not a divide by zero.
    assert float(_mp_riemer(angle)[1]) == math.inf
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert riemer.riemer_coefficients(angle) == (math.inf, math.inf)


# (angle, viscosity, speed, distance): tiny angles whose coefficient overflows while the
# pressure does not (6e307 Pa at 1e-155 rad), and ordinary ones.
_RIEMER_CASES = [(1e-300, 2e-160, 3e-145, 1e-3), (1e-200, 1e-100, 1e-150, 5e-3),
                 (1e-155, 1.0, 1e-3, 1.0), (1.5e-154, 1e-3, 1.0, 1.0),
                 (1e-100, 1e-100, 1e-90, 1.0),
                 (1e-12, 200.0, 0.02, 1e-3), (1e-3, 200.0, 0.02, 1e-3), (0.5, 200.0, 0.02, 1e-3),
                 (2.0, 1e-150, 1e-150, 1e-5), (3.1, 50.0, 0.04, 5e-3)]


@pytest.mark.parametrize("angle, eta, v, r", _RIEMER_CASES)
def test_riemer_pressures_and_lift_agree_with_mpmath_from_tiny_to_ordinary_angles(angle, eta, v,
                                                                                   r):
    sq, sc = _mp_riemer(angle)
    prefactor = mpmath.mpf(eta) * mpmath.mpf(v)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        p_sq, p_sc = riemer.riemer_pressures(angle, eta, v, r)
        lift = riemer.riemer_lift_force(angle, eta, v, 2.5)
    assert p_sq == pytest.approx(float(sq * prefactor / r), rel=1e-15, abs=0.0)
    assert p_sc == pytest.approx(float(sc * prefactor / r), rel=1e-15, abs=0.0)
    assert lift == pytest.approx(float(2.5 * sq * prefactor), rel=1e-15, abs=0.0)


def test_riemer_pressures_broadcast_like_their_scalars_at_tiny_angles():
    angles, eta, v, r = (np.array(c) for c in zip(*_RIEMER_CASES))
    p_sq, p_sc = riemer.riemer_pressures(angles[:, None], eta[:, None], v[:, None], r[None, :])
    assert p_sq.shape == p_sc.shape == (len(_RIEMER_CASES), len(_RIEMER_CASES))
    # Every case's pressures are representable, though four of the coefficients overflow.
    assert np.all(np.isfinite(np.diag(p_sq))) and np.all(np.diag(p_sc) > 0)
    for i, case in enumerate(_RIEMER_CASES):
        assert (p_sq[i, i], p_sc[i, i]) == riemer.riemer_pressures(*case)
    np.testing.assert_array_equal(riemer.riemer_lift_force(angles, eta, v),
                                  [riemer.riemer_lift_force(*c[:3]) for c in _RIEMER_CASES])


@pytest.mark.parametrize("angle", [5e-324, 1e-300, 1e-200, 1e-155, 1e-3, 1.0])
def test_zero_speed_gives_zero_pressure_and_lift_at_any_wedge_angle(angle):
    # Was NaN (inf * 0) wherever the coefficient overflows, with divide/invalid warnings.
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert riemer.riemer_pressures(angle, 1.0, 0.0, 1e-3) == (0.0, 0.0)
        assert riemer.riemer_pressures(angle, 0.0, 0.02, 1e-3) == (0.0, 0.0)
        assert riemer.riemer_lift_force(angle, 1.0, 0.0) == 0.0
        assert riemer.riemer_lift_force(angle, 200.0, 0.02, 0.0) == 0.0


def test_a_pressure_beyond_the_floats_is_inf_and_one_just_inside_is_finite():
    # 6e400 * 20 Pa is beyond the floats; 6e310 * 1e-3 = 6e307 Pa is not (it was inf).
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert riemer.riemer_pressures(1e-200, 1.0, 0.02, 1e-3) == (math.inf, math.inf)
        p_sq, _ = riemer.riemer_pressures(1e-155, 1.0, 1e-3, 1.0)
    assert p_sq == pytest.approx(6e307, rel=1e-15, abs=0.0)


# The classification of every setting the thesis names, as docs/squeegee.rst tabulates it
# (the thesis' statements conflict: no band in (A omega, A omega^2) agrees with all of them).
@pytest.mark.parametrize("f, a_mm, expected", [
    (50, "0.35", "too-weak"), (80, "0.31", "too-weak"), (100, "0.21", "too-weak"),
    (100, "0.26", "suitable"), (120, "0.30", "too-strong"), (150, "0.23", "too-strong"),
    (200, "0.15", "too-strong"), (150, "0.38", "too-strong"), (200, "0.24", "too-strong"),
    (150, "0.2", "too-strong"), (100, "0.35", "too-strong"), (50, "0.8", "too-weak")])
def test_the_settings_the_thesis_names_are_classified_as_the_docs_tabulate(f, a_mm, expected):
    name, _ = ProcessWindow().classify_one(float(f), float(a_mm) * 1e-3, 0.015)
    assert name == expected
    text = open(__file__.replace("tests/test_squeegee_physics.py", "docs/squeegee.rst"),
                encoding="utf-8").read()
    row = f"{f} Hz, {a_mm} mm"
    line = next(x for x in text.splitlines() if x.startswith(row + " "))
    assert expected.replace("-", " ") in line
