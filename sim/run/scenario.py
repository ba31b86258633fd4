"""The complete, validated description of one spin-up run, loaded from TOML.

A `Scenario` is a frozen dataclass of frozen sections, one per TOML table. Every default is the
paper's case [P, Sec. 4.2]; a TOML file (or a dict, or command-line overrides) only states what
differs. Everything is validated when the scenario is built, before any work: unknown tables and
keys are rejected with their full dotted name (``unknown key 'solver.stepp'``), wrong types with
the key, the value and the expected type (TypeError), out-of-range values with the key, the value
and the valid range (ValueError).

Schema (SI units; defaults in brackets)::

    title = "..."                                   free text [""]
    [plate]     youngs_modulus [70e9 Pa], poisson_ratio [0.3], density [2700 kg/m^3],
                thickness [0.01 m], outer_radius [1.01 m], hole_radius [0.01 m]
    [mesh]      n_radial [20], n_circumferential [48], grading [2.0]   (models.mesh defaults)
    [modes]     count [12]                          clamped-at-hole modes of the FFRF body
                damping_ratio [0.0]                 modal damping zeta, one number or one per reduced mode
    [hub]       mass [0 kg], inertia [[0, 0, 0] kg m^2] (principal moments about x, y, z)
    [gyricity]  method ['consistent' | 'paper' | 'none'], weight [-] (N of [P, eq. 14]),
                target_error [0.02 for 'consistent'], curvature [0.02 1/m] (C of w* = C r^2),
                model ['fem' | 'axisymmetric'], measure ['radial' | 'area'],
                load_form ['consistent' | 'paper'] (f_e form applied in the run), n_knots [-]
    [wheels]    layout [-] ("RINGSxWHEELS", e.g. "8x16"; absent: continuous gyricity),
                model ['gyrostat' | 'rotor' | 'rotor-body'; plate.model 'von-karman': 'gyrostat' | 'rotor'
                | 'motor', no faults], wheel_mass [- kg], rotor_fraction [-],
                capacity [- N m s], momentum_factors [-] (one factor, or one per wheel, on the
                wheels' stored momenta; 0 = a failed wheel; the wheels are sized on the nominal momenta)
                model 'motor' (rotors driven by a motor, sim.dynamics.motor_wheels): motor_coupling
                ['sampled'] ('sampled': rotors as axial momenta, motor law sampled once per step,
                sim.dynamics.motor_sampled; 'implicit': a spin coordinate per rotor), sample_time [- s]
                (the sampled drive's period, a multiple of solver.step; unset: 50 ms, a 20 Hz drive,
                rounded up to whole steps), anti_windup
                [- bool] (clamp the speed loop's integral while saturated; unset: on for 'sampled'), motor_preset [-] ('honeywell-hr12' | '-hr14' | '-hr16'; else MotorParams defaults),
                torque_limit [- N m], speed_limit [- rad/s], power_limit [- W], viscous_friction
                [- N m s/rad], coulomb_friction [- N m], loop_bandwidth [- rad/s] (override the preset),
                ramp_time [0 s] (speed command from 0 to the stored momenta / J_a, smooth; 0: held from
                t = 0), ramp_start [0 s], start_curvature [- 1/m] (the ramp starts from the momenta of the
                design for this curvature instead of rest: reshape C1 -> gyricity.curvature);
                [[wheels.faults]] tables: wheel (index), time [s], kind ('motor-off' | 'seized' | 'stuck')
    [spin]      omega_final [2 pi rad/s] (Omega_d), initial_rate [0.1 rad/s] (a),
                rate_constant [0.2 1/s] (lambda) of [P, eq. 65];
                control ['open-loop' | 'tracking' | 'none'], tracking_gain [1.0 1/s],
                gyric_feedforward [true], law ['logistic' | 'constant'] (constant: Omega = omega_final
                from t = 0; needs control 'none')
    [solver]    t_end [60 s], step [0.01 s], spectral_radius [1.0], adaptive [false],
                implementation ['matrix' | 'python']
    [output]    directory ['gyroshape-out'], snapshot_interval [10 s], figures [true]
    [control]   shape feedback (sim.dynamics.shape_feedback; needs wheels.model 'motor'): feedback [false],
                basis ['design' | 'rings'], reference ['design' | 'target'], gain [0.5 1/s],
                sample_period [0.1 s] (a multiple of solver.step), sensor_radii [- m] (default: rim and
                mid radius), sensor_angles [4], noise_w [0 m], noise_slope [0 rad], bias_w [0 m],
                bias_slope [0 rad], seed [0], rcond [1e-6], stability_margin [1.2] (plate.model
                'von-karman': the loop's scale <= lambda_cr / stability_margin, sim.run.feedback_stability;
                basis 'design' only)
    plate.design_youngs_modulus [- Pa]: E of the design model (gyricity optimum, wheel momenta, shape
                controller); the simulated plant has plate.youngs_modulus (a plant error)

Keys shown with [-] are optional: absent in TOML means None (in JSON: null).

Weight and target error (method 'consistent'): give exactly one. With neither, target_error =
0.02 (the least-gyricity optimum reaching 2 % relative RMS error, gyricity.optimal); giving
both is an error. Method 'paper' (the printed recipe, gyricity.paper) uses ``weight`` [1e-7] and
rejects ``target_error``; method 'none' rejects both.

Tracking gain: ``tracking_gain`` is a bandwidth (1/s); the controller's proportional gain on the
spin-rate error is ``tracking_gain * I_z`` (N m s/rad) with I_z of the whole spacecraft
(`Scenario.tracking_rate_gain`).

Snapshots: at t = 0, snapshot_interval, 2 snapshot_interval, ... <= t_end, plus t_end if it is not
a multiple ([P, Figs. 7-13]: 0, 10, ..., 60 s).
"""
from __future__ import annotations

import difflib
import importlib.resources
import json
import math
import numbers
import tomllib
from dataclasses import dataclass, field, fields
from pathlib import Path
from typing import Any, Callable, ClassVar, Mapping

from gyroshape.gyricity.wheels import parse_layout
from gyroshape.models.mesh import DEFAULT_GRADING, DEFAULT_N_CIRCUMFERENTIAL, DEFAULT_N_RADIAL, annular_mesh
from gyroshape.models import paper_case as paper
from gyroshape.models.params import PlateParams, check_plate_values
from gyroshape.sim.dynamics.spin_law import ConstantSpin, SpinLaw, check_spin_law_values
from gyroshape.sim.dynamics.trajectory import check_time_grid

__all__ = ["Scenario", "PlateSection", "MeshSection", "ModesSection", "HubSection", "GyricitySection",
           "WheelsSection", "SpinSection", "SolverSection", "OutputSection", "ControlSection", "default_scenario",
           "load_scenario", "scenario_from_dict", "with_overrides", "parse_override", "parse_overrides",
           "example_scenario_path", "example_scenario_names", "SECTION_NAMES"]

DEFAULT_TARGET_ERROR = paper.TARGET_ERROR
DEFAULT_PAPER_WEIGHT = paper.WEIGHT
DEFAULT_CURVATURE = paper.CURVATURE
DEFAULT_TRACKING_GAIN = 1.0


# --------------------------------------------------------------------------------------------
# key specifications and generic checks
# --------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class _Key:
    """How one TOML key is typed and checked.

    kind: 'float' | 'int' | 'str' | 'bool' | 'vector3'. ``check`` returns True for valid values
    (after type coercion); ``valid`` describes the valid range for messages.
    """

    kind: str
    unit: str = ""
    doc: str = ""
    optional: bool = False
    choices: tuple = ()
    check: Callable[[Any], bool] | None = None
    valid: str = ""


def _key(default, kind, unit="", doc="", *, optional=False, choices=(), check=None, valid=""):
    return field(default=default, metadata={"key": _Key(kind, unit, doc, optional, tuple(choices), check, valid)})


_EXPECTED = {"float": "a number (float)", "int": "an integer", "str": "a string", "bool": "a boolean",
             "vector3": "a list of 3 numbers", "floats": "a number or a list of numbers",
             "faults": "a list of tables {wheel, time, kind}"}
FAULT_KINDS = ("motor-off", "seized", "stuck")  # sim.dynamics.motor_wheels.FAULT_KINDS (tested equal)


def _coerce_faults(name: str, value) -> tuple:
    """[[wheels.faults]]: a list of {wheel (int >= 0), time (s, >= 0), kind} -> ((wheel, time, kind), ...)."""
    if isinstance(value, (str, bytes, Mapping)) or not hasattr(value, "__len__"):
        raise _type_error(name, value, "faults")
    out = []
    for i, item in enumerate(value):
        if isinstance(item, Mapping):
            unknown = set(item) - {"wheel", "time", "kind"}
            if unknown or set(item) != {"wheel", "time", "kind"}:
                raise ValueError(f"{name}[{i}] = {dict(item)!r} is invalid: a fault has exactly the keys wheel, "
                                 "time, kind")
            wheel, t, kind = item["wheel"], item["time"], item["kind"]
        elif isinstance(item, (list, tuple)) and len(item) == 3:
            wheel, t, kind = item
        else:
            raise _type_error(f"{name}[{i}]", item, "faults")
        if not isinstance(wheel, numbers.Integral) or isinstance(wheel, bool) or wheel < 0:
            raise ValueError(f"{name}[{i}].wheel = {wheel!r} is invalid: valid range is an integer >= 0")
        if not _is_real(t) or not math.isfinite(t) or t < 0:
            raise ValueError(f"{name}[{i}].time = {t!r} is invalid: valid range is >= 0 (s)")
        if kind not in FAULT_KINDS:
            raise ValueError(f"{name}[{i}].kind = {kind!r} is invalid: valid values are "
                             f"{', '.join(repr(k) for k in FAULT_KINDS)}")
        out.append((int(wheel), float(t), str(kind)))
    return tuple(out)


def _is_real(v) -> bool:
    return isinstance(v, numbers.Real) and not isinstance(v, bool)


def _type_error(name: str, value, kind: str) -> TypeError:
    return TypeError(f"{name} = {value!r} has type {type(value).__name__}; expected {_EXPECTED[kind]}")


def _coerce(name: str, value, spec: _Key):
    """Type-check and convert ``value`` of key ``name`` (dotted); None only for optional keys."""
    if value is None:
        if spec.optional:
            return None
        raise TypeError(f"{name} = None is invalid: the key is required; expected {_EXPECTED[spec.kind]}")
    kind = spec.kind
    if kind == "faults":
        return _coerce_faults(name, value)
    if kind == "float":
        if not _is_real(value):
            raise _type_error(name, value, kind)
        value = float(value)
        if not math.isfinite(value):
            raise ValueError(f"{name} = {value!r} is invalid: it must be a finite number")
    elif kind == "int":
        if not isinstance(value, numbers.Integral) or isinstance(value, bool):
            raise _type_error(name, value, kind)
        value = int(value)
    elif kind == "str":
        if not isinstance(value, str):
            raise _type_error(name, value, kind)
        if spec.choices and value not in spec.choices:
            raise ValueError(f"{name} = {value!r} is invalid: valid values are "
                             f"{', '.join(repr(c) for c in spec.choices)}")
    elif kind == "bool":
        if not isinstance(value, bool):
            raise _type_error(name, value, kind)
    elif kind == "vector3":
        if isinstance(value, (str, bytes)) or not hasattr(value, "__len__"):
            raise _type_error(name, value, kind)
        if len(value) != 3:
            raise ValueError(f"{name} = {list(value)!r} is invalid: it must have exactly 3 components")
        for i, v in enumerate(value):
            if not _is_real(v):
                raise TypeError(f"{name}[{i}] = {v!r} has type {type(v).__name__}; expected a number (float)")
        value = tuple(float(v) for v in value)
        if not all(math.isfinite(v) for v in value):
            raise ValueError(f"{name} = {list(value)!r} is invalid: all components must be finite")
    elif kind == "floats":
        if _is_real(value):
            value = float(value)
        elif isinstance(value, (str, bytes)) or not hasattr(value, "__len__") or len(value) == 0:
            raise _type_error(name, value, kind)
        else:
            for i, v in enumerate(value):
                if not _is_real(v):
                    raise TypeError(f"{name}[{i}] = {v!r} has type {type(v).__name__}; expected a number (float)")
            value = tuple(float(v) for v in value)
        values = value if isinstance(value, tuple) else (value,)
        if not all(math.isfinite(v) for v in values):
            raise ValueError(f"{name} = {value!r} is invalid: all values must be finite")
        if spec.check is not None and not all(spec.check(v) for v in values):
            raise _range_error(name, list(value) if isinstance(value, tuple) else value, spec.valid, spec.unit)
        return value
    else:  # pragma: no cover - schema error
        raise AssertionError(kind)
    if spec.check is not None and not spec.check(value):
        raise _range_error(name, list(value) if isinstance(value, tuple) else value, spec.valid, spec.unit)
    return value


def _range_error(name: str, value, valid: str, unit: str = "") -> ValueError:
    unit = f" ({unit})" if unit else ""
    return ValueError(f"{name} = {value!r} is invalid: valid range is {valid}{unit}")


_POSITIVE = dict(check=lambda v: v > 0, valid="> 0")
_NONNEGATIVE = dict(check=lambda v: v >= 0, valid=">= 0")


@dataclass(frozen=True)
class _Section:
    """Base of all sections: generic typing and range checks of the annotated keys."""

    SECTION: ClassVar[str] = ""

    def __post_init__(self) -> None:
        for f in fields(self):
            spec = f.metadata["key"]
            object.__setattr__(self, f.name, _coerce(self.dotted(f.name), getattr(self, f.name), spec))
        self._check()

    def _check(self) -> None:
        """Cross-key checks of the section (override)."""

    @classmethod
    def dotted(cls, key: str) -> str:
        return f"{cls.SECTION}.{key}"

    @classmethod
    def keys(cls) -> tuple[str, ...]:
        return tuple(f.name for f in fields(cls))

    def to_dict(self) -> dict:
        """JSON-safe dict of this section (tuples as lists, None kept)."""
        return {f.name: (list(v) if isinstance(v := getattr(self, f.name), tuple) else v) for f in fields(self)}


# --------------------------------------------------------------------------------------------
# sections
# --------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class PlateSection(_Section):
    """[plate]: material and geometry (models.params.PlateParams), [P, Sec. 4.2]."""

    SECTION: ClassVar[str] = "plate"
    youngs_modulus: float = _key(paper.YOUNGS_MODULUS, "float", "Pa", "Young's modulus E")
    poisson_ratio: float = _key(paper.POISSON_RATIO, "float", "-", "Poisson's ratio nu")
    density: float = _key(paper.DENSITY, "float", "kg/m^3", "mass density rho")
    thickness: float = _key(paper.THICKNESS, "float", "m", "plate thickness h")
    outer_radius: float = _key(paper.OUTER_RADIUS, "float", "m", "outer (free) radius R")
    hole_radius: float = _key(paper.HOLE_RADIUS, "float", "m", "hole (clamped) radius r_h")
    model: str = _key("linear", "str", "", "plate theory of the spacecraft's body: linear, or von Karman "
                      "(models.vonkarman_body)", choices=("linear", "von-karman"))
    design_youngs_modulus: float | None = _key(None, "float", "Pa", "Young's modulus of the DESIGN model (gyricity "
                                               "optimum, wheel momenta, shape controller); None: youngs_modulus "
                                               "(plant = design)", optional=True, **_POSITIVE)

    def _check(self) -> None:
        check_plate_values(self.to_dict(), prefix="plate.")  # the ranges of models.params.PlateParams

    def params_dict(self) -> dict:
        """The models.params.PlateParams fields of [plate] (without the plate theory): the plant's."""
        values = self.to_dict()
        values.pop("model")
        values.pop("design_youngs_modulus")
        return values

    def design_params_dict(self) -> dict:
        """`params_dict` with E = design_youngs_modulus when given: the design model's plate."""
        values = self.params_dict()
        if self.design_youngs_modulus is not None:
            values["youngs_modulus"] = self.design_youngs_modulus
        return values

    @property
    def has_design_error(self) -> bool:
        """The design model's E differs from the plant's."""
        return self.design_youngs_modulus is not None and self.design_youngs_modulus != self.youngs_modulus


@dataclass(frozen=True)
class MeshSection(_Section):
    """[mesh]: annular sector mesh (models.mesh.annular_mesh)."""

    SECTION: ClassVar[str] = "mesh"
    n_radial: int = _key(DEFAULT_N_RADIAL, "int", "-", "number of rings N_r",
                         check=lambda v: v >= 1, valid=">= 1")
    n_circumferential: int = _key(DEFAULT_N_CIRCUMFERENTIAL, "int", "-", "number of sectors N_theta",
                                  check=lambda v: v >= 4, valid=">= 4")
    grading: float = _key(DEFAULT_GRADING, "float", "-", "radial grading exponent (1 = uniform)",
                          check=lambda v: v >= 1.0, valid=">= 1")


@dataclass(frozen=True)
class ModesSection(_Section):
    """[modes]: number of clamped-at-hole modes of the FFRF body."""

    SECTION: ClassVar[str] = "modes"
    count: int = _key(12, "int", "-", "number of elastic modes", check=lambda v: v >= 1, valid=">= 1")
    damping_ratio: float | tuple = _key(0.0, "floats", "-",
                                        "modal damping ratio: one number, or one per reduced mode (the modes "
                                        "plus the static-correction vector)", check=lambda v: 0.0 <= v < 1.0,
                                        valid="[0, 1) for each value")
    nonlinear_levels: float | tuple = _key((0.5, 1.0), "floats", "-",
                                           "plate.model = 'von-karman': spin-rate fractions of the final rate "
                                           "at which von Karman static solutions enter the basis",
                                           check=lambda v: 0.0 < v <= 4.0, valid="(0, 4] for each value")
    buckling_modes: bool = _key(True, "bool", "", "plate.model = 'von-karman': add the critical (bifurcation) "
                                "mode of the von Karman path and its membrane companion to the basis")


@dataclass(frozen=True)
class HubSection(_Section):
    """[hub]: rigid hub fixed to the floating frame, centred at the origin, principal axes = body axes.

    Deviation: [P] has no hub. A hub without inertia leaves the frame only the rotary inertia that
    the retained clamped modes do not carry (the n = 1 and torsion modes nearly reproduce rigid
    rotations about the 1 cm clamp), which is tiny: the equations become stiff and Newton stalls
    at ~1e-9 (measured: step reductions for hub inertia <= 1e-5 kg m^2). The default hub, 1 kg
    and 1e-3 kg m^2 about each axis (2e-5 of the plate's I_z), removes this and changes the
    results negligibly (tests/test_spinup.py).
    """

    SECTION: ClassVar[str] = "hub"
    mass: float = _key(1.0, "float", "kg", "hub mass", **_NONNEGATIVE)
    inertia: tuple = _key((1e-3, 1e-3, 1e-3), "vector3", "kg m^2", "principal moments about x, y, z",
                          check=lambda v: min(v) >= 0.0, valid="each component >= 0")

    def _check(self) -> None:
        a, b, c = self.inertia
        tol = 1e-12 * max(1.0, a + b + c)
        if a + b < c - tol or b + c < a - tol or c + a < b - tol:
            raise _range_error(self.dotted("inertia"), list(self.inertia),
                               "principal moments obeying the triangle inequality I_i + I_j >= I_k", "kg m^2")


@dataclass(frozen=True)
class GyricitySection(_Section):
    """[gyricity]: how h_r(r) is obtained and how its load is applied (module docstring)."""

    SECTION: ClassVar[str] = "gyricity"
    METHODS: ClassVar[tuple] = ("consistent", "paper", "none")
    method: str = _key("consistent", "str", "", "consistent optimum, printed recipe, or no gyricity",
                       choices=("consistent", "paper", "none"))
    weight: float | None = _key(None, "float", "m^2/(N m s/m^2)^2", "weight N of [P, eq. 14]",
                                optional=True, **_POSITIVE)
    target_error: float | None = _key(None, "float", "-", "target relative RMS shape error",
                                      optional=True, **_POSITIVE)
    curvature: float = _key(DEFAULT_CURVATURE, "float", "1/m", "target C of w* = C r^2",
                            check=lambda v: v != 0.0, valid="!= 0")
    model: str = _key("fem", "str", "", "state model of the optimum", choices=("fem", "axisymmetric"))
    measure: str = _key("radial", "str", "", "integration measure of the cost", choices=("radial", "area"))
    load_form: str = _key("consistent", "str", "", "form of f_e applied in the simulation",
                          choices=("consistent", "paper"))
    n_knots: int | None = _key(None, "int", "-", "hat-basis knots (None: library default)",
                               optional=True, check=lambda v: v >= 2, valid=">= 2")
    design_plate: str = _key("linear", "str", "", "plate theory of the consistent optimum's plant "
                             "(gyricity.optimal or gyricity.optimal_nonlinear)", choices=("linear", "von-karman"))
    stability_margin: float = _key(1.2, "float", "-", "design_plate = 'von-karman': smallest critical load factor "
                                   "of the design load", **_POSITIVE)
    scale: float = _key(1.0, "float", "-", "factor on the chosen field (e.g. past the critical load)", **_POSITIVE)
    imperfection: float = _key(0.0, "float", "-", "amplitude a of h_r (1 + a cos n theta) in the simulation",
                               check=lambda v: -1.0 < v < 1.0, valid="(-1, 1)")
    imperfection_harmonic: int = _key(2, "int", "-", "harmonic n of the imperfection", check=lambda v: v >= 2,
                                      valid=">= 2")

    def _check(self) -> None:
        if self.design_plate == "von-karman" and self.method != "consistent":
            raise ValueError(f"gyricity.design_plate = 'von-karman' is invalid with gyricity.method = "
                             f"{self.method!r}: valid with 'consistent' only")
        if self.method == "consistent":
            if self.weight is not None and self.target_error is not None:
                raise ValueError(
                    f"gyricity.weight = {self.weight!r} and gyricity.target_error = {self.target_error!r} "
                    "are both given: for method 'consistent' give exactly one of them")
            if self.weight is None and self.target_error is None:
                object.__setattr__(self, "target_error", DEFAULT_TARGET_ERROR)
        elif self.method == "paper":
            if self.target_error is not None:
                raise ValueError(f"gyricity.target_error = {self.target_error!r} is invalid with method 'paper': "
                                 "the printed recipe takes gyricity.weight only")
            if self.weight is None:
                object.__setattr__(self, "weight", DEFAULT_PAPER_WEIGHT)
        else:
            for name in ("weight", "target_error"):
                if getattr(self, name) is not None:
                    raise ValueError(f"gyricity.{name} = {getattr(self, name)!r} is invalid with method 'none' "
                                     "(no gyricity)")


@dataclass(frozen=True)
class WheelsSection(_Section):
    """[wheels]: discrete momentum wheels realising the gyricity (gyricity.wheels); off if no layout."""

    SECTION: ClassVar[str] = "wheels"
    layout: str | None = _key(None, "str", "", "'RINGSxWHEELS', e.g. '8x16'", optional=True)
    model: str = _key("gyrostat", "str", "", "wheel dynamics model ('rotor-body' experimental)",
                      choices=("gyrostat", "rotor", "rotor-body", "motor"))
    wheel_mass: float | None = _key(None, "float", "kg", "mass of one wheel", optional=True, **_NONNEGATIVE)
    rotor_fraction: float | None = _key(None, "float", "-", "spinning share of the wheel mass",
                                        optional=True, check=lambda v: 0.0 < v <= 1.0, valid="(0, 1]")
    capacity: float | None = _key(None, "float", "N m s", "momentum capacity of one wheel",
                                  optional=True, **_POSITIVE)
    momentum_factors: float | tuple | None = _key(None, "floats", "-",
                                                  "factor on each wheel's stored momentum (0: failed wheel); "
                                                  "one number, or one per wheel", optional=True,
                                                  check=lambda v: v >= 0.0, valid=">= 0 for each value")
    # model 'motor' (sim.dynamics.motor_wheels; built by sim.dynamics.motor_setup)
    motor_preset: str | None = _key(None, "str", "", "commercial wheel class of the motor limits", optional=True,
                                    choices=("honeywell-hr12", "honeywell-hr14", "honeywell-hr16"))
    torque_limit: float | None = _key(None, "float", "N m", "motor torque limit u_max", optional=True, **_POSITIVE)
    speed_limit: float | None = _key(None, "float", "rad/s", "relative spin limit omega_max", optional=True,
                                     **_POSITIVE)
    power_limit: float | None = _key(None, "float", "W", "motor power limit p_max", optional=True, **_POSITIVE)
    viscous_friction: float | None = _key(None, "float", "N m s/rad", "bearing viscous friction c_v",
                                          optional=True, **_NONNEGATIVE)
    coulomb_friction: float | None = _key(None, "float", "N m", "bearing Coulomb friction c_c", optional=True,
                                          **_NONNEGATIVE)
    loop_bandwidth: float | None = _key(None, "float", "rad/s", "speed-loop bandwidth", optional=True, **_POSITIVE)
    motor_coupling: str = _key("sampled", "str", "", "motor wheels: rotors as momenta with the motor law sampled "
                               "once per step ('sampled', fast) or spin coordinates ('implicit')",
                               choices=("sampled", "implicit"))
    anti_windup: bool | None = _key(None, "bool", "", "clamp the speed loop's integral while the motor saturates "
                                    "(sampled drives; None: on for 'sampled', off for 'implicit')", optional=True)
    sample_time: float | None = _key(None, "float", "s", "motor drive sample period (coupling 'sampled'; a whole "
                                     "multiple of solver.step; None: 50 ms rounded up to whole steps)",
                                     optional=True, **_POSITIVE)
    ramp_time: float = _key(0.0, "float", "s", "speed command ramp from 0 to the stored momenta (0: held)",
                            **_NONNEGATIVE)
    ramp_start: float = _key(0.0, "float", "s", "start of the speed command ramp", **_NONNEGATIVE)
    start_curvature: float | None = _key(None, "float", "1/m", "curvature C1 of the design whose momenta the "
                                         "wheels hold before the ramp (reshape C1 -> gyricity.curvature); "
                                         "None: from rest", optional=True)
    faults: tuple = _key((), "faults", "", "[[wheels.faults]] tables {wheel, time, kind}")

    MOTOR_KEYS: ClassVar[tuple] = ("motor_preset", "torque_limit", "speed_limit", "power_limit", "viscous_friction",
                                   "coulomb_friction", "loop_bandwidth")

    def _check(self) -> None:
        if self.model != "motor":
            for name in self.MOTOR_KEYS:
                if getattr(self, name) is not None:
                    raise ValueError(f"wheels.{name} = {getattr(self, name)!r} is given but wheels.model = "
                                     f"{self.model!r}: the motor keys need wheels.model = 'motor'")
            for name, default in (("ramp_time", 0.0), ("ramp_start", 0.0), ("faults", ()), ("start_curvature", None),
                                  ("motor_coupling", "sampled"), ("sample_time", None), ("anti_windup", None)):
                if getattr(self, name) != default:
                    raise ValueError(f"wheels.{name} = {getattr(self, name)!r} is given but wheels.model = "
                                     f"{self.model!r}: it needs wheels.model = 'motor'")
        if self.start_curvature is not None and self.ramp_time == 0.0:
            raise ValueError(f"wheels.start_curvature = {self.start_curvature!r} is given with wheels.ramp_time = 0: "
                             "valid is ramp_time > 0 s (the ramp from the start design to the final one)")
        if self.layout is not None:
            n_rings, per_ring = parse_layout(self.layout, name=self.dotted("layout"))
            factors = self.momentum_factors
            if isinstance(factors, tuple) and len(factors) != n_rings * per_ring:
                raise ValueError(f"wheels.momentum_factors has {len(factors)} values: layout {self.layout!r} has "
                                 f"{n_rings * per_ring} wheels (give one number or one per wheel)")
            wheels = [f[0] for f in self.faults]
            for i, wheel in enumerate(wheels):
                if wheel >= n_rings * per_ring:
                    raise ValueError(f"wheels.faults[{i}].wheel = {wheel} is invalid: valid range is 0 .. "
                                     f"{n_rings * per_ring - 1} (layout {self.layout!r})")
            if len(set(wheels)) != len(wheels):
                raise ValueError(f"wheels.faults names a wheel more than once ({sorted(wheels)}): at most one "
                                 "fault per wheel")
        else:
            for name in ("wheel_mass", "rotor_fraction", "capacity", "momentum_factors"):
                if getattr(self, name) is not None:
                    raise ValueError(f"wheels.{name} = {getattr(self, name)!r} is given but wheels.layout is "
                                     "not: set wheels.layout (e.g. '8x16') to use discrete wheels")

    def to_dict(self) -> dict:
        d = super().to_dict()
        d["faults"] = [{"wheel": w, "time": t, "kind": k} for w, t, k in self.faults]
        return d

    @property
    def shape(self) -> tuple[int, int] | None:
        """(n_rings, wheels_per_ring) of the layout, or None."""
        return None if self.layout is None else parse_layout(self.layout, name=self.dotted("layout"))


@dataclass(frozen=True)
class SpinSection(_Section):
    """[spin]: the logistic spin-up law [P, eq. 65] and its torque control."""

    SECTION: ClassVar[str] = "spin"
    omega_final: float = _key(paper.FINAL_SPIN_RATE, "float", "rad/s", "final spin rate Omega_d")
    initial_rate: float = _key(paper.INITIAL_SPIN_RATE, "float", "rad/s", "initial spin rate a")
    rate_constant: float = _key(paper.SPIN_RATE_CONSTANT, "float", "1/s", "logistic rate lambda")
    control: str = _key("open-loop", "str", "", "spin torque: I_z dOmega_d/dt [P, eq. 60], + feedback, or none",
                        choices=("open-loop", "tracking", "none"))
    tracking_gain: float = _key(DEFAULT_TRACKING_GAIN, "float", "1/s", "tracking bandwidth k / I_z",
                                **_NONNEGATIVE)
    gyric_feedforward: bool = _key(True, "bool", "", "tracking: cancel the gyric frame torque")
    initial_state: str = _key("quasi-static", "str", "",
                              "plate at t = 0: in quasi-static equilibrium with the spin law, or at rest (flat)",
                              choices=("quasi-static", "rest"))
    law: str = _key("logistic", "str", "", "spin law: logistic [P, eq. 65] or constant omega_final",
                    choices=("logistic", "constant"))

    def _check(self) -> None:  # the ranges of sim.dynamics.spin_law.SpinLaw
        if self.law == "constant" and self.control != "none":
            raise ValueError(f"spin.law = 'constant' is invalid with spin.control = {self.control!r}: a constant "
                             "rate runs torque-free (valid: spin.control = 'none')")
        check_spin_law_values(self.omega_final, self.initial_rate, self.rate_constant,
                              {"final_rate": "spin.omega_final", "initial_rate": "spin.initial_rate",
                               "rate_constant": "spin.rate_constant"})


@dataclass(frozen=True)
class SolverSection(_Section):
    """[solver]: generalized-alpha time integration (sim.mbs.solver.simulate)."""

    SECTION: ClassVar[str] = "solver"
    t_end: float = _key(paper.SIMULATED_TIME, "float", "s", "simulated time")
    step: float = _key(0.01, "float", "s", "time step")
    spectral_radius: float = _key(1.0, "float", "-", "generalized-alpha spectral radius (1: no damping)")
    adaptive: bool = _key(False, "bool", "", "allow the solver to change the step")
    implementation: str = _key("matrix", "str", "", "gyric loads in C++ matrices or Python",
                               choices=("matrix", "python"))

    def _check(self) -> None:  # the checks of the solver's time grid (sim.dynamics.trajectory)
        check_time_grid(self.t_end, self.step, self.spectral_radius, prefix="solver.")

    @property
    def n_steps(self) -> int:
        """Number of time steps t_end / step (-)."""
        return int(round(self.t_end / self.step))


@dataclass(frozen=True)
class OutputSection(_Section):
    """[output]: where and what to write."""

    SECTION: ClassVar[str] = "output"
    directory: str = _key("gyroshape-out", "str", "", "output directory",
                          check=lambda v: v.strip() != "", valid="a non-empty path")
    snapshot_interval: float = _key(paper.SNAPSHOT_INTERVAL, "float", "s", "time between shape snapshots", **_POSITIVE)
    figures: bool = _key(True, "bool", "", "write the [P, Figs. 5-16] PNGs")


@dataclass(frozen=True)
class ControlSection(_Section):
    """[control]: shape feedback on the motor wheels' momentum commands (sim.dynamics.shape_feedback)."""

    SECTION: ClassVar[str] = "control"
    feedback: bool = _key(False, "bool", "", "integral shape feedback on the wheel momentum commands")
    basis: str = _key("design", "str", "", "actuator groups: all wheels (one scale) or one scale per ring",
                      choices=("design", "rings"))
    reference: str = _key("design", "str", "", "reference shape: the design model's at the design momenta, or "
                          "the target C r^2 (least squares on the basis)", choices=("design", "target"))
    gain: float = _key(0.5, "float", "1/s", "integral gain k_I on the shape coefficients", **_POSITIVE)
    sample_period: float = _key(0.1, "float", "s", "controller sample period T (a multiple of solver.step)",
                                **_POSITIVE)
    sensor_radii: float | tuple | None = _key(None, "floats", "m", "radii of the sensor circles (default: rim "
                                              "and mid radius)", optional=True, **_POSITIVE)
    sensor_angles: int = _key(4, "int", "-", "sensor points per circle (equally spaced)",
                              check=lambda v: v >= 1, valid=">= 1")
    noise_w: float = _key(0.0, "float", "m", "standard deviation of the w readings", **_NONNEGATIVE)
    noise_slope: float = _key(0.0, "float", "rad", "standard deviation of the slope readings", **_NONNEGATIVE)
    bias_w: float = _key(0.0, "float", "m", "constant bias of the w readings")
    bias_slope: float = _key(0.0, "float", "rad", "constant bias of the slope readings")
    seed: int = _key(0, "int", "-", "seed of the sensor noise", **_NONNEGATIVE)
    rcond: float = _key(1e-6, "float", "-", "relative singular-value cut of the shape estimator",
                        check=lambda v: 0.0 < v < 1.0, valid="(0, 1)")
    stability_margin: float = _key(1.2, "float", "-", "plate.model = 'von-karman': the loop's momentum scale "
                                   "stays at or below lambda_cr / stability_margin (lambda_cr: critical load factor "
                                   "of the design layout's load, sim.run.feedback_stability)",
                                   check=lambda v: v >= 1.0, valid=">= 1")


_SECTIONS: dict[str, type[_Section]] = {cls.SECTION: cls for cls in (
    PlateSection, MeshSection, ModesSection, HubSection, GyricitySection, WheelsSection, SpinSection,
    SolverSection, OutputSection, ControlSection)}
SECTION_NAMES = tuple(_SECTIONS)
_TOP_LEVEL_KEYS = ("title",)


# --------------------------------------------------------------------------------------------
# the scenario
# --------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class Scenario:
    """A complete, validated spin-up run (module docstring for the schema and defaults).

    Attributes
    ----------
    title : str
        Free text.
    plate, mesh, modes, hub, gyricity, wheels, spin, solver, output : sections
        One frozen dataclass per TOML table.
    """

    title: str = ""
    plate: PlateSection = field(default_factory=PlateSection)
    mesh: MeshSection = field(default_factory=MeshSection)
    modes: ModesSection = field(default_factory=ModesSection)
    hub: HubSection = field(default_factory=HubSection)
    gyricity: GyricitySection = field(default_factory=GyricitySection)
    wheels: WheelsSection = field(default_factory=WheelsSection)
    spin: SpinSection = field(default_factory=SpinSection)
    solver: SolverSection = field(default_factory=SolverSection)
    output: OutputSection = field(default_factory=OutputSection)
    control: ControlSection = field(default_factory=ControlSection)

    def __post_init__(self) -> None:
        if not isinstance(self.title, str):
            raise _type_error("title", self.title, "str")
        for name, cls in _SECTIONS.items():
            if not isinstance(getattr(self, name), cls):
                raise TypeError(f"{name} = {getattr(self, name)!r} has type {type(getattr(self, name)).__name__}; "
                                f"expected sim.run.scenario.{cls.__name__}")
        if self.wheels.layout is not None and self.gyricity.method == "none":
            raise ValueError(f"wheels.layout = {self.wheels.layout!r} is invalid with gyricity.method = 'none': "
                             "wheels realise a gyricity field, choose method 'consistent' or 'paper'")
        if self.control.feedback:
            self._check_feedback()
        if self.wheels.anti_windup and self.wheels.motor_coupling != "sampled":
            raise ValueError(f"wheels.anti_windup = true is invalid with wheels.motor_coupling = "
                             f"{self.wheels.motor_coupling!r}: the implicit model's speed loop has no integrator "
                             "state (valid: motor_coupling = 'sampled')")
        sample_time = self.wheels.sample_time
        if sample_time is not None:
            ratio = sample_time / self.solver.step
            if self.wheels.motor_coupling != "sampled":
                raise ValueError(f"wheels.sample_time = {sample_time!r} is invalid with wheels.motor_coupling = "
                                 f"{self.wheels.motor_coupling!r}: it needs motor_coupling = 'sampled'")
            if round(ratio) < 1 or abs(ratio - round(ratio)) > 1e-9 * ratio:
                raise ValueError(f"wheels.sample_time = {sample_time!r} is invalid: valid range is a whole multiple "
                                 f"(>= 1) of solver.step = {self.solver.step!r} s")

    def _check_feedback(self) -> None:
        """[control] feedback needs motor wheels and a sample period on the solver's grid."""
        if self.wheels.layout is None or self.wheels.model != "motor":
            raise ValueError(f"control.feedback = true is invalid with wheels.layout = {self.wheels.layout!r}, "
                             f"wheels.model = {self.wheels.model!r}: the feedback commands motor wheels "
                             "(valid: wheels.layout set and wheels.model = 'motor')")
        c, step = self.control, self.solver.step
        ratio = c.sample_period / step
        if abs(ratio - round(ratio)) > 1e-9 * ratio or c.sample_period > self.solver.t_end:
            raise ValueError(f"control.sample_period = {c.sample_period!r} is invalid: valid range is a multiple of "
                             f"solver.step = {step!r} s and <= solver.t_end = {self.solver.t_end!r} s")
        radii = c.sensor_radii if isinstance(c.sensor_radii, tuple) else (c.sensor_radii,)
        p = self.plate
        if c.sensor_radii is not None and any(not p.hole_radius <= r <= p.outer_radius for r in radii):
            raise ValueError(f"control.sensor_radii = {c.sensor_radii!r} is invalid: valid range is "
                             f"{p.hole_radius} .. {p.outer_radius} (m, plate.hole_radius .. plate.outer_radius)")
        if self.plate.model == "von-karman" and c.basis != "design":  # one scale: one stability limit
            raise ValueError(f"control.basis = {c.basis!r} is invalid with plate.model = 'von-karman': the "
                             "stability limit of the loop (sim.run.feedback_stability) is on one common scale "
                             "(valid: 'design')")
        if c.gain * c.sample_period > 0.5:   # sim.dynamics.shape_feedback.MAX_GAIN_STEP
            raise ValueError(f"control.gain = {c.gain!r} is invalid with control.sample_period = "
                             f"{c.sample_period!r}: valid range is gain * sample_period <= 0.5")

    # ---- serialisation ----
    def to_dict(self) -> dict:
        """The full resolved scenario as a JSON-safe nested dict; round-trips through `scenario_from_dict`."""
        d: dict[str, Any] = {"title": self.title}
        for name in _SECTIONS:
            d[name] = getattr(self, name).to_dict()
        return d

    def to_toml(self) -> str:
        """The full resolved scenario as TOML text (optional keys that are None are omitted)."""
        lines = [f"title = {_toml_value(self.title)}"]
        for name in _SECTIONS:
            lines += ["", f"[{name}]"]
            for key, value in getattr(self, name).to_dict().items():
                if value is not None:
                    lines.append(f"{key} = {_toml_value(value)}")
        return "\n".join(lines) + "\n"

    def to_json(self) -> str:
        return json.dumps(self.to_dict(), indent=2, allow_nan=False)

    # ---- library objects ----
    def plate_params(self) -> PlateParams:
        """models.params.PlateParams of [plate] (the simulated plant)."""
        return PlateParams(**self.plate.params_dict())

    def design_plate_params(self) -> PlateParams:
        """models.params.PlateParams of the design model (plate.design_youngs_modulus, if given)."""
        return PlateParams(**self.plate.design_params_dict())

    def build_mesh(self):
        """models.mesh.AnnularMesh of [plate] and [mesh]."""
        return annular_mesh(self.plate_params(), self.mesh.n_radial, self.mesh.n_circumferential,
                            grading=self.mesh.grading)

    def spin_law(self) -> SpinLaw:
        """sim.dynamics.spin_law.SpinLaw of [spin] [P, eq. 65] (ConstantSpin for spin.law = 'constant')."""
        if self.spin.law == "constant":
            return ConstantSpin(final_rate=self.spin.omega_final)
        return SpinLaw(final_rate=self.spin.omega_final, initial_rate=self.spin.initial_rate,
                       rate_constant=self.spin.rate_constant)

    def hub_params(self):
        """sim.dynamics.ffrf.HubParams of [hub]: centred at the origin, diagonal inertia (kg, kg m^2)."""
        import numpy as np

        from gyroshape.sim.dynamics.ffrf import HubParams

        return HubParams(mass=self.hub.mass, inertia=np.diag(self.hub.inertia))

    def tracking_rate_gain(self, inertia_z: float) -> float:
        """Proportional gain on the spin-rate error, tracking_gain * I_z (N m s/rad).

        Parameters
        ----------
        inertia_z : float
            Polar moment of inertia of the whole spacecraft (kg m^2).
        """
        if not (_is_real(inertia_z) and math.isfinite(inertia_z) and inertia_z > 0):
            raise ValueError(f"inertia_z = {inertia_z!r} is invalid: valid range is > 0 (kg m^2)")
        return self.spin.tracking_gain * float(inertia_z)

    def snapshot_times(self) -> tuple[float, ...]:
        """Snapshot times (s): 0, dt, 2 dt, ... <= t_end, and t_end (dt = output.snapshot_interval)."""
        dt, t_end = self.output.snapshot_interval, self.solver.t_end
        n = int(math.floor(t_end / dt + 1e-9))
        times = [k * dt for k in range(n + 1)]
        if t_end - times[-1] > 1e-9 * t_end:
            times.append(t_end)
        else:
            times[-1] = t_end
        return tuple(times)

    @property
    def output_directory(self) -> Path:
        return Path(self.output.directory)


def _toml_value(value) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        return repr(value)
    if isinstance(value, str):
        return json.dumps(value)  # a valid TOML basic string
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(_toml_value(v) for v in value) + "]"
    if isinstance(value, dict):  # inline table
        return "{" + ", ".join(f"{k} = {_toml_value(v)}" for k, v in value.items()) + "}"
    raise TypeError(f"cannot write {value!r} as TOML")  # pragma: no cover


def default_scenario() -> Scenario:
    """The paper's case [P, Sec. 4.2] with the consistent optimum at 2 % target error."""
    return Scenario()


def _unknown(kind: str, name: str, valid) -> ValueError:
    hint = difflib.get_close_matches(name, list(valid), n=1)
    hint = f"; did you mean {hint[0]!r}?" if hint else ""
    return ValueError(f"unknown {kind} {name!r} (valid: {', '.join(valid)}){hint}")


def scenario_from_dict(d: Mapping) -> Scenario:
    """Build and validate a Scenario from a nested mapping {section: {key: value}} (TOML or JSON).

    Missing sections and keys take their defaults; unknown ones are rejected with their dotted
    name; None is accepted for optional keys only.

    Raises
    ------
    ValueError
        Unknown section or key, or a value outside its valid range.
    TypeError
        A value of the wrong type.
    """
    if not isinstance(d, Mapping):
        raise TypeError(f"scenario = {d!r} has type {type(d).__name__}; expected a mapping of sections")
    kwargs: dict[str, Any] = {}
    for name, value in d.items():
        if name in _TOP_LEVEL_KEYS:
            kwargs[name] = value
            continue
        if name not in _SECTIONS:
            raise _unknown("section", str(name), list(_SECTIONS) + list(_TOP_LEVEL_KEYS))
        cls = _SECTIONS[name]
        if not isinstance(value, Mapping):
            raise TypeError(f"{name} = {value!r} has type {type(value).__name__}; expected a table of keys")
        keys = cls.keys()
        for key in value:
            if key not in keys:
                raise _unknown("key", f"{name}.{key}", [f"{name}.{k}" for k in keys])
        kwargs[name] = cls(**dict(value))
    return Scenario(**kwargs)


def load_scenario(path) -> Scenario:
    """Read and validate a scenario TOML file.

    Raises
    ------
    ValueError
        Unreadable TOML (with the file and the parser's message), or any validation error.
    """
    path = Path(path)
    try:
        with path.open("rb") as stream:
            data = tomllib.load(stream)
    except tomllib.TOMLDecodeError as err:
        raise ValueError(f"scenario file {str(path)!r} is not valid TOML: {err}") from None
    except OSError as err:
        raise ValueError(f"scenario file {str(path)!r} cannot be read: {err.strerror}") from None
    return scenario_from_dict(data)


def _split_key(key: str) -> tuple[str, str | None]:
    if not isinstance(key, str):
        raise TypeError(f"override key {key!r} has type {type(key).__name__}; expected 'section.key'")
    if key in _TOP_LEVEL_KEYS:
        return key, None
    section, dot, name = key.partition(".")
    if section not in _SECTIONS:
        raise _unknown("section", section, list(_SECTIONS) + list(_TOP_LEVEL_KEYS))
    if not dot or name not in _SECTIONS[section].keys():
        raise _unknown("key", key, [f"{section}.{k}" for k in _SECTIONS[section].keys()])
    return section, name


def with_overrides(scenario: Scenario, overrides: Mapping[str, Any]) -> Scenario:
    """A new Scenario with dotted keys replaced, e.g. ``{"solver.t_end": 10.0, "wheels.layout": "8x16"}``.

    Values must already have their TOML types (see `parse_override` for command-line text); None
    clears an optional key. Weight and target error are alternatives: overriding one clears the
    other (unless both are given), and changing ``gyricity.method`` resets both to the new
    method's defaults unless they are given too.
    """
    if not isinstance(overrides, Mapping):
        raise TypeError(f"overrides = {overrides!r} has type {type(overrides).__name__}; expected a mapping")
    d = scenario.to_dict()
    for key, value in overrides.items():
        section, name = _split_key(key)
        if name is None:
            d[section] = value
        else:
            d[section][name] = value
    g = d["gyricity"]
    given = {k for k in ("weight", "target_error") if f"gyricity.{k}" in overrides}
    if "gyricity.method" in overrides and overrides["gyricity.method"] != scenario.gyricity.method:
        for k in {"weight", "target_error"} - given:
            g[k] = None
    elif len(given) == 1:
        other = ({"weight", "target_error"} - given).pop()
        if g[given.pop()] is not None:
            g[other] = None
    return scenario_from_dict(d)


def parse_override(text: str) -> tuple[str, Any]:
    """Parse a command-line override ``"section.key=value"``.

    The value is read as a TOML value (``10``, ``1e-7``, ``true``, ``[1, 1, 2]``, ``"8x16"``); text
    that is not valid TOML is taken as a bare string (``gyricity.method=paper``); ``null`` gives
    None (clears an optional key).
    """
    if not isinstance(text, str) or "=" not in text:
        raise ValueError(f"override {text!r} is invalid: expected 'section.key=value', e.g. 'solver.t_end=10'")
    key, _, raw = text.partition("=")
    key, raw = key.strip(), raw.strip()
    _split_key(key)
    if raw == "null":
        return key, None
    try:
        value = tomllib.loads(f"v = {raw}")["v"]
    except tomllib.TOMLDecodeError:
        value = raw
    return key, value


def parse_overrides(texts) -> dict[str, Any]:
    """`parse_override` for each text; later texts win."""
    return dict(parse_override(t) for t in (texts or ()))


def example_scenario_names() -> tuple[str, ...]:
    """Names of the example scenarios shipped in sim/scenarios (without '.toml')."""
    root = importlib.resources.files("gyroshape.sim.scenarios")
    return tuple(sorted(p.name[:-5] for p in root.iterdir() if p.name.endswith(".toml")))


def example_scenario_path(name: str) -> Path:
    """Path of a shipped example scenario, e.g. ``example_scenario_path("paper")``.

    Raises
    ------
    ValueError
        If there is no example of that name (the message lists the available ones).
    """
    stem = name[:-5] if isinstance(name, str) and name.endswith(".toml") else name
    names = example_scenario_names()
    if stem not in names:
        raise ValueError(f"example scenario {name!r} does not exist; available: {', '.join(names)}")
    return Path(str(importlib.resources.files("gyroshape.sim.scenarios") / f"{stem}.toml"))
