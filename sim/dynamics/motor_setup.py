"""The scenario's motor wheels: [wheels] model 'motor' keys -> a WheelSet driven by a MotorWheelLaw.

Motor parameters: the preset's (``wheels.motor_preset``, sim.dynamics.motor_wheels.WHEEL_PRESETS)
or the `MotorParams` defaults, each overridden by the explicit keys (torque_limit, speed_limit,
power_limit, viscous_friction, coulomb_friction, loop_bandwidth). Command: a smooth `SpeedRamp`
from zero to the stored momenta h_i / J_a (the layout's momenta times wheels.momentum_factors)
over [ramp_start, ramp_start + ramp_time]; ramp_time = 0 holds h_i / J_a from t = 0 (then the
model reproduces the gyrostat). Faults: the [[wheels.faults]] tables as `WheelFault`.
"""
from __future__ import annotations

from dataclasses import replace

import numpy as np

from gyroshape.sim.dynamics.motor_wheels import MotorParams, WheelFault, wheel_preset, with_motor_law
from gyroshape.sim.dynamics.wheel_commands import SpeedRamp

__all__ = ["motor_params_from_section", "motor_wheels_from_section"]

_OVERRIDES = ("torque_limit", "speed_limit", "power_limit", "viscous_friction", "coulomb_friction",
              "loop_bandwidth")


def motor_params_from_section(section) -> MotorParams:
    """`MotorParams` of a sim.run.scenario.WheelsSection (module docstring)."""
    base = MotorParams() if section.motor_preset is None else wheel_preset(section.motor_preset).motor
    changes = {name: getattr(section, name) for name in _OVERRIDES if getattr(section, name) is not None}
    params = replace(base, **changes)
    if section.motor_coupling == "sampled":   # anti-windup: on unless switched off (sampled drives only)
        params = replace(params, anti_windup=section.anti_windup is not False)
    return params


def motor_wheels_from_section(wheels, section):
    """``wheels`` (sim.dynamics.wheels.WheelSet, any model; its momenta are the targets) as model
    'motor' with the section's motor, speed command and faults."""
    j_a = wheels.properties.rotor_axial_inertia
    if not j_a > 0.0:
        raise ValueError(f"wheels.model = 'motor' needs rotors with inertia: rotor_axial_inertia = {j_a!r} "
                         "kg m^2 (give wheels.wheel_mass > 0 or leave it unset for realistic wheels)")
    speeds = np.asarray(wheels.momenta, dtype=float) / j_a
    if section.ramp_time == 0.0 and section.ramp_start == 0.0:
        command = SpeedRamp(final_speeds=speeds)
    else:
        command = SpeedRamp(final_speeds=speeds, ramp_time=section.ramp_time, start_time=section.ramp_start)
    faults = tuple(WheelFault(wheel=w, time=t, kind=k) for w, t, k in section.faults)
    wheels = with_motor_law(wheels, motor_params_from_section(section), command, faults)
    return replace(wheels, motor_coupling=section.motor_coupling, sample_time=section.sample_time)
