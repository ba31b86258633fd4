"""Wheel motors (sim.dynamics.motor_wheels) and commands (sim.dynamics.wheel_commands), pure numpy.

* No motor torque exceeds min(u_max, p_max / |psi_dot|), no commanded speed exceeds omega_max;
  every clipping is flagged; the force function's fast path equals the full law.
* The speed loop's derivatives equal finite differences; friction is viscous + tanh-Coulomb.
* Commands: the angle is the integral of the speed, the acceleration its derivative.
* Faults: motor-off leaves only friction, seized adds the brake J_a / seize_time, stuck freezes the
  command at the fault time.
* Presets carry their datasheet figures.
"""
import math

import numpy as np
import pytest
from scipy.integrate import quad

from gyroshape.sim.dynamics.motor_wheels import (WHEEL_PRESETS, MotorParams, MotorWheelLaw, WheelFault,
                                                 wheel_preset)
from gyroshape.sim.dynamics.wheel_commands import SpeedRamp, TorqueProfile

J_A = 0.02
MOTOR = MotorParams(torque_limit=0.2, speed_limit=600.0, power_limit=50.0, viscous_friction=1e-4,
                    coulomb_friction=5e-4, loop_bandwidth=4.0)


@pytest.mark.parametrize("shape", ["smooth", "linear"])
def test_ramp_angle_is_the_integral_and_acceleration_the_derivative(shape):
    ramp = SpeedRamp(final_speeds=[100.0, -50.0], ramp_time=7.0, start_time=2.0, initial_speeds=[10.0, 0.0],
                     shape=shape)
    for t in (1.0, 3.5, 8.9, 12.0):
        integral = [quad(lambda s, k=k: ramp.speed(s)[k], 0.0, t, points=[2.0, 9.0])[0] for k in range(2)]
        np.testing.assert_allclose(ramp.angle(t), integral, rtol=1e-10)
        d = 1e-6
        np.testing.assert_allclose(ramp.acceleration(t), (ramp.speed(t + d) - ramp.speed(t - d)) / (2 * d), rtol=1e-6)
        f, df, integ = ramp.scalar_fraction(t)
        np.testing.assert_allclose(ramp.speed(t), ramp.initial_speeds + f * (ramp.final_speeds - ramp.initial_speeds))
    np.testing.assert_array_equal(ramp.speed(9.0), ramp.final_speeds)


def test_limits_are_never_exceeded_and_clipping_is_flagged():
    rng = np.random.default_rng(0)
    n = 50
    command = SpeedRamp(final_speeds=rng.uniform(-900.0, 900.0, n), ramp_time=3.0)   # some beyond omega_max
    law = MotorWheelLaw(MOTOR, J_A, command)
    assert np.all(np.abs(law.command.final_speeds) <= MOTOR.speed_limit)
    np.testing.assert_array_equal(law.command_clipped, np.abs(command.final_speeds) > MOTOR.speed_limit)
    t = np.linspace(0.0, 6.0, 200)
    psi = rng.normal(0.0, 50.0, (t.size, n))
    rate = rng.uniform(-620.0, 620.0, (t.size, n))
    state = law.state(t, psi, rate)
    limit = np.minimum(MOTOR.torque_limit, MOTOR.power_limit / np.abs(rate))
    assert np.all(np.abs(state.motor_torque) <= limit * (1 + 1e-12))
    assert np.all(np.abs(state.commanded_speed) <= MOTOR.speed_limit)
    at_limit = np.isclose(np.abs(state.motor_torque), limit, rtol=1e-12)
    assert np.all(state.saturated[at_limit])
    # beyond omega_max no outward torque
    outward = (state.motor_torque * rate > 0) & (np.abs(rate) >= MOTOR.speed_limit)
    assert not np.any(outward)


def test_fast_path_equals_the_full_law_and_derivatives_equal_finite_differences():
    rng = np.random.default_rng(1)
    n = 20
    law = MotorWheelLaw(MOTOR, J_A, SpeedRamp(final_speeds=rng.uniform(-500, 500, n), ramp_time=5.0))
    for t in (0.3, 2.0, 4.9, 7.0):
        s = law.command.speed(t)
        psi = law.command.angle(t) + rng.normal(0.0, 0.01, n)
        rate = s + rng.normal(0.0, 0.05, n)
        tau, d_rate, d_angle = law.axial_torque(t, psi, rate)
        np.testing.assert_allclose(law.axial_torque_value(t, psi, rate), tau, rtol=1e-13, atol=1e-16)
        d = 1e-7
        fd_rate = (law.axial_torque(t, psi, rate + d)[0] - law.axial_torque(t, psi, rate - d)[0]) / (2 * d)
        fd_angle = (law.axial_torque(t, psi + d, rate)[0] - law.axial_torque(t, psi - d, rate)[0]) / (2 * d)
        np.testing.assert_allclose(d_rate, fd_rate, rtol=1e-5, atol=1e-9)
        np.testing.assert_allclose(d_angle, fd_angle, rtol=1e-5, atol=1e-9)


def test_friction_law():
    w = np.array([-100.0, -0.05, 0.0, 0.05, 3.0, 100.0])
    f, _ = MOTOR.friction(w)
    np.testing.assert_allclose(f, 1e-4 * w + 5e-4 * np.tanh(w / 0.1), rtol=1e-15)
    # Coulomb's sign law above ~3 speed scales to 0.5 %
    assert abs(MOTOR.friction(0.3)[0] - (1e-4 * 0.3 + 5e-4)) < 5e-3 * 5e-4


def test_faults():
    n = 3
    ramp = SpeedRamp(final_speeds=[300.0, 300.0, 300.0], ramp_time=10.0)
    faults = (WheelFault(0, 4.0, "motor-off"), WheelFault(1, 4.0, "seized"), WheelFault(2, 4.0, "stuck"))
    law = MotorWheelLaw(MOTOR, J_A, ramp, faults)
    t = 6.0
    rate = np.array([200.0, 150.0, 120.0])
    psi = np.array([0.0, 0.0, ramp.angle(4.0)[2] + 120.0 * 2.0])
    state = law.state(np.array([t]), psi[None], rate[None])
    friction = MOTOR.friction(rate)[0]
    assert state.motor_torque[0, 0] == 0.0 and state.motor_torque[0, 1] == 0.0
    np.testing.assert_allclose(state.friction_torque[0, :2], friction[:2] + np.array([0.0, J_A / MOTOR.seize_time * 150.0]))
    assert state.commanded_speed[0, 2] == pytest.approx(ramp.speed(4.0)[2])
    assert np.all(state.failed[0])
    assert not np.any(law.state(np.array([3.9]), psi[None], rate[None]).failed)
    with pytest.raises(ValueError, match="more than once"):
        MotorWheelLaw(MOTOR, J_A, ramp, (WheelFault(0, 1.0, "seized"), WheelFault(0, 2.0, "stuck")))
    with pytest.raises(ValueError, match="fault kind"):
        WheelFault(0, 1.0, "exploded")
    with pytest.raises(ValueError, match="fault wheel = 5"):
        MotorWheelLaw(MOTOR, J_A, ramp, (WheelFault(5, 1.0, "seized"),))


def test_torque_profile_and_bad_input():
    law = MotorWheelLaw(MOTOR, J_A, TorqueProfile([1.0, -0.1], period=2.0))
    tau = law.state(np.array([0.5]), np.zeros((1, 2)), np.zeros((1, 2))).motor_torque[0]
    np.testing.assert_allclose(tau, [0.2, -0.1])                     # 1 N m clipped to u_max
    with pytest.raises(ValueError, match="torque_limit"):
        MotorParams(torque_limit=0.0)
    with pytest.raises(ValueError, match="coulomb_speed_scale"):
        MotorParams(coulomb_speed_scale=-1.0)


def test_presets_carry_their_datasheet_figures():
    hr12 = wheel_preset("honeywell-hr12")
    assert (hr12.capacity, hr12.mass, hr12.motor.torque_limit) == (12.0, 6.0, 0.2)
    assert hr12.motor.speed_limit == pytest.approx(6000 * 2 * math.pi / 60)
    assert set(WHEEL_PRESETS) == {"honeywell-hr12", "honeywell-hr14", "honeywell-hr16"}
    with pytest.raises(ValueError, match="valid values are honeywell-hr12"):
        wheel_preset("rw-9000")


def test_a_sampled_drive_caps_the_outward_torque_so_a_held_sample_cannot_pass_omega_max():
    """drive_period T: outward |u| <= J_a (omega_max - |w|) / T (flagged), so a torque held for T
    brings the wheel at most to omega_max; inward torque and speeds far from the limit are untouched;
    the fast path and the drag agree with the full law."""
    j_a, w_max, period = 0.01, 600.0, 0.06
    motor = MotorParams(torque_limit=5.0, speed_limit=w_max, coulomb_friction=1e-3)
    law = MotorWheelLaw(motor=motor, axial_inertia=j_a, command=SpeedRamp(final_speeds=np.full(4, w_max)),
                        drive_period=period)
    w = np.array([590.0, 599.0, 100.0, 595.0])
    psi = np.asarray(law.command.angle(1.0), dtype=float).copy()
    psi[:2] -= 10.0                                              # wheels 0, 1: behind, pushing outward
    psi[3] += 100.0                                              # wheel 3: far ahead of its command angle
    state = law.state(1.0, psi, w)
    u = np.asarray(state.motor_torque)
    cap = j_a * (w_max - w) / period
    outward = u * w > 0
    assert np.all(np.abs(u[outward]) <= cap[outward] * (1 + 1e-12))
    assert state.saturated[0] and state.saturated[1]             # the cap binds near the limit
    assert np.all(w[outward] + np.abs(u[outward]) * period / j_a <= w_max * (1 + 1e-12))
    assert u[2] == pytest.approx(motor.torque_limit)             # far from the limit: full torque
    assert u[3] == pytest.approx(-motor.torque_limit)            # inward torque is not capped
    tau, _, _ = law.axial_torque(1.0, psi, w)
    np.testing.assert_allclose(law.axial_torque_value(1.0, psi, w), tau, rtol=1e-14)
    np.testing.assert_allclose(u - law.drag(1.0, w), tau, rtol=1e-14)
    with pytest.raises(ValueError, match="drive_period = -1.0"):
        MotorWheelLaw(motor=motor, axial_inertia=j_a, command=SpeedRamp(final_speeds=np.ones(4)), drive_period=-1.0)
