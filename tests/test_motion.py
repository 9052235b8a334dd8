"""The MotionLaw interface and the built-in laws: kinematics, turning points, exact crossings,
crossing counts, and third-party laws getting all of it for free."""

from __future__ import annotations

import math
import types

import mpmath
import numpy as np
import pytest
import xarray as xr
from hypothesis import assume, given, settings
from hypothesis import strategies as st

import solderpaste
from solderpaste.core.errors import ParameterError, PluginError
from solderpaste.core.hookspecs import Provides, hookimpl
from solderpaste.core.motion import MotionLaw
from solderpaste.squeegee.motion import ConstantSpeed, SinusoidalVibration
from solderpaste.testing import registered


def sinusoidal(speed=0.02, amplitude=0.15e-3, frequency=100.0):
    return SinusoidalVibration(speed=speed, amplitude=amplitude, frequency=frequency)


# -- the thesis' worked values --------------------------------------------------------------
def test_acceleration_modulus_of_section_3_2_4_at_0_2_mm_and_150_hz():
    # Thesis 3.2.4: A = 0.2 mm, omega = 150 Hz (about 942.5 rad/s): A omega^2 = 177.5 m/s^2,
    # A omega = 0.1884 m/s (3.1.2 rounds the same case to "about 176 m/s^2").
    law = SinusoidalVibration(speed="20 mm/s", amplitude="0.2 mm", frequency="150 Hz")
    assert law.angular_frequency == pytest.approx(942.5, abs=0.05)
    assert law.acceleration_modulus == pytest.approx(177.5, rel=2e-3)
    assert law.vibration_speed == pytest.approx(0.1884, rel=1e-3)


def test_acceleration_modulus_of_section_3_2_4_at_0_3_mm_and_100_hz():
    # Thesis 3.2.4: A = 0.3 mm, omega = 100 Hz (about 628.3 rad/s): 118.4 m/s^2, 0.1884 m/s,
    # and the 150 Hz case is 1.5 times as strong for the same vibration speed.
    low = SinusoidalVibration(amplitude="0.3 mm", frequency="100 Hz")
    high = SinusoidalVibration(amplitude="0.2 mm", frequency="150 Hz")
    assert low.angular_frequency == pytest.approx(628.3, abs=0.05)
    assert low.acceleration_modulus == pytest.approx(118.4, rel=1e-3)
    assert low.vibration_speed == pytest.approx(high.vibration_speed, rel=1e-15)
    assert high.acceleration_modulus / low.acceleration_modulus == pytest.approx(1.5, rel=1e-14)


@pytest.mark.parametrize("frequency, amplitude, speed, acceleration", [
    (80.0, 0.37e-3, 0.185, 93.5),    # thesis 4.2.3 A, the window's low-frequency corner
    (200.0, 0.10e-3, 0.126, 158.0),  # thesis 4.2.3 A, the high-frequency corner
    (100.0, 0.35e-3, None, 138.0),   # thesis 4.2.3 B
    (50.0, 0.8e-3, None, 79.0),      # thesis 4.2.3 B, "only about 79 m/s^2"
])
def test_vibration_speeds_and_accelerations_quoted_in_section_4_2_3(frequency, amplitude, speed,
                                                                    acceleration):
    law = SinusoidalVibration(amplitude=amplitude, frequency=frequency)
    assert law.acceleration_modulus == pytest.approx(acceleration, rel=6e-3)
    if speed is not None:
        assert law.vibration_speed == pytest.approx(speed, rel=6e-3)


# -- parameters -----------------------------------------------------------------------------
@pytest.mark.parametrize("name", ["speed", "amplitude", "frequency"])
@pytest.mark.parametrize("value", [-1.0, math.inf, -math.inf, math.nan])
def test_negative_or_non_finite_parameters_are_refused_naming_the_parameter(name, value):
    with pytest.raises(ParameterError, match=rf"'{name}' = "):
        SinusoidalVibration(**{name: value})


def test_constant_speed_refuses_a_negative_speed():
    with pytest.raises(ParameterError, match=r"'speed' = -0\.1"):
        solderpaste.load("motion", "constant", speed=-0.1)


def test_engineering_units_are_converted_once_to_si():
    law = solderpaste.load("motion", "sinusoidal", speed="20 mm/s", amplitude="150 um",
                           frequency="0.1 kHz")
    assert law.params == {"speed": 0.02, "amplitude": pytest.approx(150e-6), "frequency": 100.0}


def test_builtin_laws_are_registered_with_the_motion_interface():
    names = {e.name for e in solderpaste.registry("motion")}
    assert {"constant", "sinusoidal"} <= names
    assert isinstance(solderpaste.load("motion", "sinusoidal"), MotionLaw)


# -- kinematics -----------------------------------------------------------------------------
def test_kinematics_are_equations_3_1_to_3_3():
    law = sinusoidal(speed=0.02, amplitude=0.2e-3, frequency=150.0)
    t = np.linspace(0.0, 0.02, 7)
    w = 2 * np.pi * 150.0
    np.testing.assert_allclose(law.displacement(t), 0.02 * t + 0.2e-3 * np.sin(w * t), rtol=1e-15)
    np.testing.assert_allclose(law.velocity(t), 0.02 + 0.2e-3 * w * np.cos(w * t), rtol=1e-15)
    np.testing.assert_allclose(law.acceleration(t), -0.2e-3 * w**2 * np.sin(w * t),
                               rtol=1e-14, atol=1e-12)


def test_velocity_is_the_derivative_of_the_displacement_by_complex_step_free_differences():
    law = sinusoidal()
    t = np.linspace(1e-4, 0.02, 50)
    h = 1e-8
    numeric = (law.displacement(t + h) - law.displacement(t - h)) / (2 * h)
    np.testing.assert_allclose(law.velocity(t), numeric, rtol=0, atol=1e-7)


def test_scalar_in_scalar_out_and_xarray_in_labelled_dataarray_out():
    law = sinusoidal()
    assert isinstance(law.displacement(0.01), float)
    t = xr.DataArray(np.linspace(0, 0.01, 5), dims="time")
    out = law.velocity(t)
    assert out.dims == ("time",) and out.attrs["units"] == "m/s" and "long_name" in out.attrs


def test_non_finite_times_are_refused():
    with pytest.raises(ParameterError, match="finite"):
        sinusoidal().displacement([0.0, math.nan])


# -- turning points -------------------------------------------------------------------------
def test_turning_points_have_zero_velocity_and_alternate_crest_trough():
    law = sinusoidal(amplitude=0.25e-3)
    tp = law.turning_points(0.0, 0.05)
    assert tp.size == 10  # two per cycle of 10 ms
    np.testing.assert_allclose(law.velocity(tp), 0.0, atol=1e-15 * law.vibration_speed * 100)
    signs = np.sign(law.acceleration(tp))
    assert signs[0] == -1 and np.all(signs[1:] == -signs[:-1])  # crest first


def test_no_turning_points_when_the_tip_never_moves_backward():
    assert sinusoidal(amplitude=0.02e-3).turning_points(0, 1).size == 0  # V0 > A omega
    assert ConstantSpeed(speed=0.02).turning_points(0, 1).size == 0


def test_turning_phase_stays_accurate_as_alpha_approaches_one():
    # alpha = 1 - 1e-12: the crest sits delta = arccos(alpha)/(2 pi) before mid-cycle; 1 - alpha
    # taken from A omega - V0 directly keeps delta's relative accuracy (mpmath reference).
    a, f = 0.15e-3, 100.0
    vs = a * (2 * math.pi * f)
    speed = vs * (1 - 1e-12)
    law = sinusoidal(speed=speed, amplitude=a, frequency=f)
    # Reference from the same two floats V0 and A omega, in 40 digits: alpha's own rounding
    # (1e-16) would otherwise swamp 1 - alpha = 1e-12.
    mpmath.mp.dps = 40
    alpha = mpmath.mpf(speed) / mpmath.mpf(law.vibration_speed)
    expected = mpmath.acos(alpha) / (2 * mpmath.pi)
    assert law.crest_phase_offset() == pytest.approx(float(expected), rel=1e-12)
    naive = math.acos(speed / law.vibration_speed) / (2 * math.pi)
    assert abs(naive - float(expected)) > 1e-6 * float(expected)  # what the naive form loses


def test_a_stroke_with_too_many_turning_points_is_refused_before_allocating():
    with pytest.raises(ParameterError, match="turning points"):
        sinusoidal(frequency=1e5).turning_points(0.0, 1e3)


# -- crossings: conventions -----------------------------------------------------------------
def test_crossings_of_figure_3_12_amplitude_0_15_mm():
    # Figure 3.12, A = 0.15 mm at 100 Hz and 20 mm/s: line b, just below the first crest
    # (0.203 mm), is passed three times, forward, backward, forward; the first trough lies at
    # V0 t_f - A sqrt(1 - alpha^2) = -3.4 um, so only positions short of it are passed once.
    law = sinusoidal()
    times, directions = law.crossings(0.19e-3, 0.0, 0.03)
    assert directions.tolist() == [1, -1, 1]
    np.testing.assert_allclose(law.displacement(times), 0.19e-3, rtol=1e-13)
    trough = law.displacement(law.turning_points(0.0, 0.01)[1])
    assert trough == pytest.approx(-3.4e-6, rel=0.02)
    assert law.crossings(0.7e-3, 0.0, 0.03)[0].size == 0  # beyond the stroke's reach


def test_a_crest_exactly_on_the_position_is_a_touch_not_a_crossing():
    law = sinusoidal()
    crest = law.turning_points(0.0, 0.03)[0]
    level = law.displacement(crest)
    at, _ = law.crossings(level, 0.0, 0.03)
    above, _ = law.crossings(level * (1 + 1e-9), 0.0, 0.03)
    below, _ = law.crossings(level * (1 - 1e-9), 0.0, 0.03)
    assert at.size == above.size and below.size == at.size + 2
    assert not np.any(np.abs(at - crest) < 1e-9)


def test_a_trough_exactly_on_the_position_is_a_touch_not_a_crossing():
    law = sinusoidal()
    trough = law.turning_points(0.0, 0.03)[1]
    level = law.displacement(trough)
    at, _ = law.crossings(level, 0.0, 0.03)
    below, _ = law.crossings(level - 1e-12, 0.0, 0.03)
    above, _ = law.crossings(level + 1e-12, 0.0, 0.03)
    assert at.size == below.size and above.size == at.size + 2


def test_tangential_stop_at_v0_equal_a_omega_is_one_crossing_not_three():
    # Figure 3.3, curve 2: V_min = 0 exactly. The tip stops on the position and goes on.
    a, f = 0.15e-3, 100.0
    law = sinusoidal(speed=a * (2 * math.pi * f), amplitude=a, frequency=f)
    assert law.minimum_velocity() == 0.0 and law.turning_points(0, 1).size == 0
    stop = 0.5 / f  # omega t = pi: velocity V0 - A omega = 0
    assert law.velocity(stop) == pytest.approx(0.0, abs=1e-15)
    times, directions = law.crossings(law.displacement(stop), 0.0, 0.03)
    assert directions.tolist() == [1] and times[0] == pytest.approx(stop, rel=1e-6)
    positions = np.linspace(1e-6, 0.5e-3, 777)
    forward, backward = law.crossing_counts(positions, 0.0, 0.03)
    assert np.all(forward == 1) and np.all(backward == 0)


def test_faster_printing_than_vibration_passes_every_position_once():
    law = sinusoidal(speed=0.02, amplitude=0.02e-3)  # V0 > A omega = 12.6 mm/s
    forward, backward = law.crossing_counts(np.linspace(1e-6, 0.5e-3, 300), 0.0, 0.03)
    assert np.all(forward == 1) and np.all(backward == 0)


@pytest.mark.parametrize("amplitude", [0.0, 1e-30])
def test_vanishing_amplitude_is_the_constant_speed_law(amplitude):
    law = sinusoidal(amplitude=amplitude)
    times, directions = law.crossings(0.4e-3, 0.0, 1.0)
    assert directions.tolist() == [1]
    assert times[0] == pytest.approx(0.4e-3 / 0.02, rel=1e-14)


def test_pure_vibration_crosses_inner_positions_twice_a_cycle_and_never_its_crest():
    law = sinusoidal(speed=0.0, amplitude=0.2e-3, frequency=100.0)
    times, directions = law.crossings(0.1e-3, 0.0, 0.1)  # ten cycles
    assert times.size == 20 and np.all(directions[1:] == -directions[:-1])
    assert law.crossings(0.2e-3, 0.0, 0.1)[0].size == 0  # the crest: touches only
    assert law.crossings(0.3e-3, 0.0, 0.1)[0].size == 0  # beyond the amplitude
    assert law.passage_bound(1e-3) is None


def test_a_law_at_rest_never_crosses():
    law = sinusoidal(speed=0.0, amplitude=0.0)
    assert law.crossings(0.0, 0.0, 1.0)[0].size == 0
    assert law.crossing_counts([0.0, 1.0], 0.0, 1.0)[0].tolist() == [0, 0]


def test_crossings_exactly_at_the_ends_of_the_closed_interval_are_reported():
    law = ConstantSpeed(speed=0.02)
    assert law.crossings(0.02 * 0.5, 0.0, 0.5)[0].tolist() == [0.5]
    assert law.crossings(0.0, 0.0, 0.5)[0].tolist() == [0.0]


def test_a_crossing_at_a_sample_friendly_instant_is_counted_once():
    # omega t = 3 pi at t = 15 ms: S is V0 t to the last digits; one crossing, at 15 ms.
    law = sinusoidal()
    level = law.displacement(0.015)
    times, directions = law.crossings(level, 0.0, 0.03)
    assert np.sum(np.abs(times - 0.015) < 1e-12) == 1 and directions.tolist() == [1, -1, 1]
    # The interval is closed: each half reports the crossing at the shared end.
    assert np.any(np.abs(law.crossings(level, 0.0, 0.015)[0] - 0.015) < 1e-12)
    assert np.any(np.abs(law.crossings(level, 0.015, 0.03)[0] - 0.015) < 1e-12)


def test_a_turning_point_at_the_start_of_the_interval_is_a_touch():
    law = sinusoidal()
    crest = float(law.turning_points(0.0, 0.01)[0])
    level = law.displacement(crest)
    assert law.crossings(level, crest, 0.004)[0].size == 0
    assert law.crossings(level, 0.0, crest)[0].size == 0


def test_interval_and_position_are_validated():
    law = sinusoidal()
    with pytest.raises(ParameterError, match=r"t0 <= t1"):
        law.crossings(0.0, 1.0, 0.5)
    with pytest.raises(ParameterError, match="finite"):
        law.crossings(math.nan, 0.0, 0.5)
    with pytest.raises(ParameterError, match="finite"):
        law.crossing_counts([0.0, math.inf], 0.0, 0.5)


def test_time_at_refuses_a_bracket_that_does_not_hold_the_level():
    law = ConstantSpeed(speed=0.02)
    assert law.time_at(0.01, 0.0, 1.0) == pytest.approx(0.5)
    with pytest.raises(ParameterError, match="does not hold"):
        law.time_at(0.05, 0.0, 1.0)


def test_crossing_counts_agree_with_located_crossings_including_exact_ties():
    law = sinusoidal(amplitude=0.25e-3)
    pieces = law.pieces(0.0, 0.04)
    rng = np.random.default_rng(5)
    positions = np.concatenate((pieces.displacements, rng.uniform(-0.3e-3, 1.2e-3, 300)))
    forward, backward = law.crossing_counts(positions, 0.0, 0.04)
    for x, fwd, bwd in zip(positions, forward, backward):
        _, d = law.crossings(x, 0.0, 0.04)
        assert (fwd, bwd) == ((d == 1).sum(), (d == -1).sum()), x


def test_one_hundred_thousand_cycles_stay_exact():
    # f = 1e5 Hz over a 1 s stroke: 2e5 turning points, handled as whole arrays (its speed is
    # measured in benchmarks/bench_squeegee.py, not here).
    law = sinusoidal(speed=0.02, amplitude=1e-6, frequency=1e5)
    times, directions = law.crossings(0.01, 0.0, 1.0)
    forward, backward = law.crossing_counts(np.linspace(1e-3, 1.9e-2, 1000), 0.0, 1.0)
    assert np.all(np.diff(times) > 0) and np.all(directions[1:] == -directions[:-1])
    np.testing.assert_allclose(law.displacement(times), 0.01, rtol=1e-13)
    assert np.all(forward - backward == 1)


# -- hypothesis properties ------------------------------------------------------------------
_LAWS = st.builds(
    lambda v, a, f: SinusoidalVibration(speed=v, amplitude=a, frequency=f),
    st.floats(0.0, 0.05), st.floats(0.0, 1e-3), st.floats(0.0, 500.0))


@settings(max_examples=150, deadline=None)
@given(law=_LAWS, x=st.floats(-1e-3, 2e-3), t1=st.floats(1e-4, 0.05))
def test_sinusoidal_crossings_alternate_and_sit_on_the_position(law, x, t1):
    times, directions = law.crossings(x, 0.0, t1)
    assert np.all(directions[1:] == -directions[:-1])
    assert np.all(np.diff(times) >= 0) and np.all((times >= 0.0) & (times <= t1))
    scale = abs(x) + law.amplitude + law.speed * t1 + (law.vibration_speed + law.speed) * t1
    assert np.all(np.abs(law.displacement(times) - x) <= 1e-13 * scale + 1e-300)


@settings(max_examples=150, deadline=None)
@given(law=_LAWS, x=st.floats(-1e-3, 2e-3), t0=st.floats(-0.01, 0.01), span=st.floats(0, 0.05))
def test_forward_minus_backward_crossings_is_the_net_passage(law, x, t0, span):
    t1 = t0 + span
    s0, s1 = law.displacement(t0) - x, law.displacement(t1) - x
    assume(s0 != 0.0 and s1 != 0.0)
    _, directions = law.crossings(x, t0, t1)
    assert int(directions.sum()) == (np.sign(s1) - np.sign(s0)) // 2
    forward, backward = law.crossing_counts([x], t0, t1)
    assert (int(forward[0]), int(backward[0])) == ((directions == 1).sum(),
                                                   (directions == -1).sum())


# -- third-party laws -----------------------------------------------------------------------
class TriangleWave(MotionLaw):
    """A square-wave velocity: the tip moves forward at V0 + U for half a period and at
    V0 - U for the other half, so its displacement is a drifting triangle wave."""

    name = "triangle-wave"
    parameters = SinusoidalVibration.parameters[:1] + (
        solderpaste.core.parameters.Parameter("swing", 0.1, "m/s", "vibration speed U", low=0.0),
        SinusoidalVibration.parameters[2],
    )

    def _phase(self, t):
        return np.mod(t * self.frequency, 1.0)

    def _displacement(self, t):
        cycles = np.floor(t * self.frequency)
        phase = t * self.frequency - cycles
        half = 0.5 / self.frequency
        up = self.speed + self.swing
        down = self.speed - self.swing
        per_cycle = (up + down) * half
        within = np.where(phase < 0.5, up * phase / self.frequency,
                          up * half + down * (phase - 0.5) / self.frequency)
        return cycles * per_cycle + within

    def _velocity(self, t):
        return np.where(self._phase(t) < 0.5, self.speed + self.swing, self.speed - self.swing)

    def _acceleration(self, t):
        return np.zeros_like(t)

    def _turning_points(self, t0, t1):
        if self.swing <= self.speed:
            return np.empty(0)
        k = np.arange(math.floor(t0 * self.frequency) - 1, math.ceil(t1 * self.frequency) + 1)
        return np.column_stack(((k + 0.5) / self.frequency, (k + 1.0) / self.frequency)).ravel()


class EllipticalOrbit(MotionLaw):
    """A tip on an elliptical orbit: along the stroke x = V0 t + A cos(omega t)."""

    name = "elliptical-orbit"
    parameters = SinusoidalVibration.parameters

    def _displacement(self, t):
        return self.speed * t + self.amplitude * np.cos(2 * np.pi * self.frequency * t)

    def _velocity(self, t):
        w = 2 * np.pi * self.frequency
        return self.speed - self.amplitude * w * np.sin(w * t)

    def _acceleration(self, t):
        w = 2 * np.pi * self.frequency
        return -self.amplitude * w * w * np.cos(w * t)

    def _turning_points(self, t0, t1):
        # sin(omega t) = V0/(A omega): the same crests and troughs as (3.1), a quarter earlier.
        delta = SinusoidalVibration(**self.params).crest_phase_offset()
        if delta is None:
            return np.empty(0)
        f = self.frequency
        k = np.arange(math.floor(f * t0) - 1, math.ceil(f * t1) + 2)
        return np.column_stack(((k + 0.25 - delta) / f, (k + 0.25 + delta) / f)).ravel()


def _plugin():
    module = types.ModuleType("third_party_motion")
    module.TriangleWave, module.EllipticalOrbit = TriangleWave, EllipticalOrbit

    @hookimpl
    def solderpaste_register():
        return [Provides("motion", "triangle-wave", f"{__name__}:TriangleWave", "test law"),
                Provides("motion", "elliptical-orbit", f"{__name__}:EllipticalOrbit", "test")]

    module.solderpaste_register = solderpaste_register
    return module


def test_a_third_party_square_wave_law_gets_exact_crossings(clean_registry):
    with registered(_plugin(), distribution="third-party", version="1.0"):
        law = solderpaste.load("motion", "triangle-wave", speed=0.02, swing=0.1, frequency=100.0)
        # Forward at 0.12 m/s for 5 ms to 0.6 mm, back at 0.08 m/s to 0.2 mm at 10 ms, forward
        # to 0.8 mm at 15 ms, back to 0.4 mm at 20 ms: 0.5 mm is passed four times.
        times, directions = law.crossings(0.5e-3, 0.0, 0.02)
        expected = [0.5e-3 / 0.12, 0.005 + 0.1e-3 / 0.08, 0.01 + 0.3e-3 / 0.12,
                    0.015 + 0.3e-3 / 0.08]
        np.testing.assert_allclose(times, expected, rtol=1e-12)
        assert directions.tolist() == [1, -1, 1, -1]


def test_a_third_party_elliptical_law_matches_the_shifted_sinusoid(clean_registry):
    with registered(_plugin()):
        params = dict(speed=0.02, amplitude=0.2e-3, frequency=150.0)
        law = solderpaste.load("motion", "elliptical-orbit", **params)
        ref = SinusoidalVibration(**params)
        quarter = 0.25 / 150.0
        for x in (0.1e-3, 0.35e-3, 0.8e-3):
            times, directions = law.crossings(x, 0.0, 0.03)
            shifted, ref_dirs = ref.crossings(x + 0.02 * quarter, quarter, 0.03 + quarter)
            np.testing.assert_allclose(times, shifted - quarter, rtol=0, atol=1e-12)
            assert directions.tolist() == ref_dirs.tolist()


def test_a_third_party_law_works_in_the_levelling_analysis_unchanged(clean_registry):
    from solderpaste.squeegee.levelling import aperture_positions, levelling_counts

    with registered(_plugin()):
        law = solderpaste.load("motion", "triangle-wave", speed=0.02, swing=0.1, frequency=100.0)
        positions = aperture_positions(2e-3, 0.4e-3, 100)
        counts = levelling_counts(law, positions, 0.0, 0.2)
        # Each cycle advances 0.2 mm and falls back 0.4 mm: every position is passed 3 times
        # forward and twice backward, except the cycle ends, met at a crest or trough.
        assert np.all(counts.forward - counts.backward == 1)
        assert np.bincount(counts.backward).argmax() == 2
        ds = solderpaste.run({
            "study": "aperture-levelling",
            "models": {"motion": {"name": "triangle-wave", "speed": 0.02, "swing": 0.1,
                                  "frequency": 100.0}},
            "parameters": {"aperture_start": 2e-3, "aperture_width": 0.4e-3,
                           "num_positions": 100, "end_time": 0.2}})
        np.testing.assert_array_equal(ds["backward_count"].values, counts.backward)
        assert np.isnan(ds["strokes_per_position_exact"].values)  # no (A, f, V0) to use


def test_a_law_reporting_a_turning_point_twice_is_reported_as_a_plugin_bug():
    class Broken(ConstantSpeed):
        name = "broken"

        def _turning_points(self, t0, t1):
            return np.array([0.5, 0.5])

    with pytest.raises(PluginError, match="twice"):
        Broken(speed=0.02).crossings(0.0, 0.0, 1.0)


# -- found at drawn parameters (the method fuzzer) ------------------------------------------------
@pytest.mark.parametrize("method", ["displacement", "pieces", "crossings", "time_at"])
def test_regression_a_displacement_beyond_the_floats_is_refused_by_name(method):
    # S = V0 t = 3.6e308 m at 2 m/s and t = 1.8e308 s was a silent inf.
    law = solderpaste.load("motion", "constant", speed=2.0)
    t = 1.7976931348623157e308
    call = {"displacement": lambda: law.displacement(t),
            "pieces": lambda: law.pieces(0.0, t),
            "crossings": lambda: law.crossings(0.0, 0.0, t),
            "time_at": lambda: law.time_at(0.0, 0.0, t)}[method]
    with pytest.raises(ParameterError, match=r"t = 1.79.*e\+308 s is not allowed; the "
                                             r"displacement overflows"):
        call()


def test_regression_a_sinusoid_without_vibration_needs_no_phase():
    # A = 0: the phase omega t overflows at t = 1e306 s, but 0 * sin(omega t) is 0 anyway.
    law = solderpaste.load("motion", "sinusoidal", speed=0.02, amplitude=0.0)
    t = 1e306
    assert law.displacement(t) == 0.02 * t and law.velocity(t) == 0.02
    assert law.acceleration(t) == 0.0
    pieces = law.pieces(0.0, 1.7976931348623157e308)
    assert pieces.count == 1 and pieces.displacements[-1] == 0.02 * 1.7976931348623157e308


# -- the phase omega t far from t = 0 ---------------------------------------------------------
def test_velocity_where_the_phase_is_not_resolved_is_refused_naming_time_frequency_and_bound():
    # t = 1e300 s at 150 Hz: omega t = 9.4e302 rad, uncertain by 1e287 rad. The velocity was
    # -0.1559 m/s; the exact one (mpmath, 400 digits: 150 x 1e300 whole cycles) is 0.2085.
    law = solderpaste.load("motion", "sinusoidal", speed=0.02, amplitude=0.2e-3, frequency=150.0)
    with mpmath.workdps(400):
        omega = 2 * mpmath.pi * 150
        exact = 0.02 + mpmath.mpf(0.2e-3) * omega * mpmath.cos(omega * mpmath.mpf(1e300))
    assert float(exact) == pytest.approx(0.02 + law.vibration_speed, rel=1e-15)
    for method in ("velocity", "acceleration", "displacement"):
        with pytest.raises(ParameterError, match=r"t = 1e\+300 s is not allowed.*150 Hz is not "
                                                 r"resolved.*below 32768 s"):
            getattr(law, method)(1e300)
        with pytest.raises(ParameterError, match=r"t = -32768.0 s"):
            getattr(law, method)(np.array([0.0, 1.0, -32768.0]))


def test_times_below_the_resolved_bound_are_accurate_to_the_phase_tolerance():
    # The bound is where omega times 4 ulp(t) reaches 2^-26 rad; the actual phase and velocity
    # errors stay within it (mpmath), down to the last time accepted.
    from solderpaste.squeegee.motion import PHASE_TOLERANCE, time_resolution

    rng = np.random.default_rng(5)
    for frequency in (0.01, 1.0, 150.0, 1e5, 27.6e6):
        law = sinusoidal(amplitude=0.2e-3, frequency=frequency)
        bound = law.largest_resolved_time()
        last = math.nextafter(bound, 0.0)
        assert law.angular_frequency * time_resolution(last) <= PHASE_TOLERANCE
        assert law.angular_frequency * time_resolution(bound) > PHASE_TOLERANCE
        with pytest.raises(ParameterError, match="not resolved"):
            law.velocity(bound)
        times = np.concatenate(([last, -last], bound * 10.0 ** rng.uniform(-6, 0, 20)))
        times = times[np.abs(times) < bound]
        velocity = law.velocity(times)
        with mpmath.workdps(60):
            omega = 2 * mpmath.pi * mpmath.mpf(frequency)
            for t, v in zip(times, velocity):
                phase = omega * mpmath.mpf(t)
                assert abs(mpmath.mpf(law.angular_frequency * t) - phase) <= \
                    law.angular_frequency * time_resolution(t)
                exact = 0.02 + mpmath.mpf(0.2e-3) * omega * mpmath.cos(phase)
                assert abs(v - exact) <= law.vibration_speed * PHASE_TOLERANCE


def test_the_resolved_bound_is_32768_s_at_150_hz_and_none_without_vibration():
    assert sinusoidal(frequency=150.0).largest_resolved_time() == 2.0**15
    assert sinusoidal(frequency=1e5).largest_resolved_time() == 2.0**5
    assert sinusoidal(amplitude=0.0).largest_resolved_time() == math.inf
    assert sinusoidal(frequency=0.0).largest_resolved_time() == math.inf
    # At 1e-300 Hz the phase is resolved up to 2.8e306 s; at 1e-310 Hz at every float time.
    assert sinusoidal(frequency=1e-300).largest_resolved_time() == 2.0**1018
    assert sinusoidal(frequency=1e-310).largest_resolved_time() == math.inf


def test_a_stroke_whose_turning_points_resolve_but_whose_phase_does_not_is_refused():
    # At t = 1e5 s the turning points 3 ms apart are still told apart (times resolved to
    # 6e-11 s), but the phase is uncertain by 5e-8 rad: the displacement there is refused.
    law = sinusoidal(frequency=150.0)
    assert law.turning_points(1e5, 1e5 + 0.01).size == 3
    for call in (lambda: law.pieces(1e5, 1e5 + 0.01), lambda: law.crossings(0.0, 1e5, 1e5 + 0.01),
                 lambda: law.crossing_counts([0.0], 1e5, 1e5 + 0.01)):
        with pytest.raises(ParameterError, match=r"t = 100000.0 s is not allowed.*not resolved"):
            call()
