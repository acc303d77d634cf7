"""Base dynamics (lecture 4, section 3.1): plants that make a base slow, inaccurate and disturbed.

Both models wrap a kinematic base model of :mod:`kinstack.bases` and keep its interface
(``command``, ``twist``, ``step``, ``reset``), so the simulator runs them unchanged; like the
base models, each holds its parameters and a C++ ``plant`` (``kinstack::sim``,
``cpp/include/kinstack/sim/dynamics.hpp``) that does the arithmetic and holds the state:

* :class:`FirstOrderLag`: the base's own velocity loop as a first-order lag per body DOF,
  ``nu_dot = (nu_cmd - nu_measured) / tau``, regulating a *measured* velocity that carries a bias
  and noise (so the real velocity settles at ``nu_cmd - bias``);
* :class:`MassDampingThrusters`: a thruster vehicle's rigid-body dynamics per controlled DOF,
  ``m nu_dot + d (nu - nu_water) = tau``, with a PI velocity controller whose generalised force
  goes through the thruster allocation (saturation included).

Floating bases feel a :class:`Current`: a steady water velocity plus gusts (a deterministic sum of
sinusoids), in world axes. Body twists follow the conventions of :mod:`kinstack.bases`. The
velocity feedback noise is drawn here, from numpy's generator of the model's ``seed``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from kinstack._core import InvalidArgumentError
from kinstack._core import sim as _sim
from kinstack.bases import BaseModel, ThrusterVehicle, loop_plant, runs_natively


@dataclass
class Current:
    """Water velocity in world axes [m/s]: ``steady + sum_k a_k sin(2 pi t / T_k + phi_k)`` per axis.

    ``gust_amplitude`` [m/s] and ``gust_periods`` [s] set the gusts; phases come from ``seed``.
    """

    steady: tuple = (0.0, 0.0, 0.0)
    gust_amplitude: float = 0.0
    gust_periods: tuple = (4.0, 7.0, 11.0)
    seed: int = 0
    phases: np.ndarray = field(init=False, repr=False)

    def __post_init__(self):
        self.steady = np.asarray(self.steady, dtype=float)
        if self.steady.shape != (3,) or not np.isfinite(self.steady).all():
            raise InvalidArgumentError("current: steady must be a finite 3-vector [m/s]")
        if not math.isfinite(self.gust_amplitude) or self.gust_amplitude < 0:
            raise InvalidArgumentError("current: gust_amplitude must be finite and >= 0 [m/s]")
        if any((not math.isfinite(p)) or p <= 0 for p in self.gust_periods):
            raise InvalidArgumentError("current: gust periods must be finite and > 0 [s]")
        self.phases = np.random.default_rng(self.seed).uniform(0, 2 * np.pi, (3, len(self.gust_periods)))

    @property
    def native(self):
        """The current as the C++ plants take it (``kinstack._core.sim.WaterCurrent``)."""
        return _sim.WaterCurrent(self.steady, float(self.gust_amplitude), np.asarray(self.gust_periods, dtype=float),
                                 self.phases)

    def velocity(self, t: float) -> np.ndarray:
        """The water velocity at time t [s], world axes [m/s]."""
        return self.native.velocity(float(t))


def _check_current(current) -> None:
    if current is not None and not isinstance(current, Current):
        raise InvalidArgumentError(f"current must be a kinstack.dynamics.Current, received {type(current).__name__}")


class _Wrapper(BaseModel):
    """A model around a base model: its plant is built over the inner model's (the inner model's
    own C++ plant, or the adapter of a model written in Python), and again when that changes."""

    def _inner_plant(self):
        return loop_plant(self.base)

    @property
    def plant(self):
        inner = self.base.plant
        if "_plant" not in self.__dict__ or self.__dict__.get("_inner") is not inner:
            self.__dict__["_inner"] = inner
            self._build()
        return self.__dict__["_plant"]

    def __getstate__(self):
        state = super().__getstate__()
        state.pop("_inner", None)
        return state

    def __getattr__(self, name):  # the wrapped model's own API (ThrusterVehicle.fail, healthy, ...)
        if name.startswith("_") or name in ("base", "current"):
            raise AttributeError(name)
        return getattr(self.base, name)

    def constraints(self, eta):
        return self.base.constraints(eta)

    def actuator_limits(self):
        return self.base.actuator_limits()


def kinematic_model(base: BaseModel) -> BaseModel:
    """The kinematic base model inside the wrappers of this module (the one that names the base,
    what events act on and what a physics engine models)."""
    while isinstance(base, _Wrapper):
        base = base.base
    return base


def water_current(base: BaseModel) -> Current | None:
    """The current of the outermost wrapper that has one, or None."""
    while isinstance(base, _Wrapper):
        if base.current is not None:
            return base.current
        base = base.base
    return None


class InCurrent(_Wrapper):
    """A kinematic base model in a water current (or, for the multirotor, a wind): the vehicle
    achieves the body twist of its model relative to the water, and the water carries it,
    ``v_body = v_model + R^T c(t)`` (``c`` the :class:`Current`'s velocity, world axes [m/s];
    ``w_body`` unchanged). The controller sees the drift only through the measured pose, as a
    disturbance its feedback rejects. Everything else (commands, limits, ``fail`` of a thruster
    vehicle) is the wrapped model's.
    """

    def __init__(self, base: BaseModel, current: Current):
        if not isinstance(base, BaseModel) or isinstance(base, InCurrent):
            raise InvalidArgumentError(f"InCurrent wraps a kinematic base model, received {type(base).__name__}")
        if not isinstance(current, Current):
            raise InvalidArgumentError(f"current must be a kinstack.dynamics.Current, received {type(current).__name__}")
        self.base, self.current = base, current
        self.name = f"{base.name}+current"
        self.axes = base.axes
        self.actuator_names = base.actuator_names

    def _make_plant(self):
        return _sim.InCurrentPlant(self._inner_plant(), self.current.native)

    @property
    def t(self) -> float:
        """The time [s] the current has run."""
        return self.plant.time


class _Dynamics(_Wrapper):
    """What the dynamics models share: the velocity relative to the water, its measurement's
    bias and noise, the current."""

    noise_width = 6  # noise values drawn per plant step

    def __init__(self, base: BaseModel, current: Current | None, noise: float, bias, seed: int):
        _check_current(current)
        self.base = base
        self.name = f"{base.name}+{type(self).__name__}"
        self.axes = base.axes
        self.actuator_names = base.actuator_names
        self.current = current
        if not math.isfinite(noise) or noise < 0:
            raise InvalidArgumentError("noise must be finite and >= 0 [m/s or rad/s]")
        self.noise = float(noise)
        self.bias = np.zeros(6) if bias is None else np.asarray(bias, dtype=float)
        if self.bias.shape != (6,) or not np.isfinite(self.bias).all():
            raise InvalidArgumentError("bias: expected 6 finite values, body [v_x, v_y, v_z, w_x, w_y, w_z]")
        self.seed = seed
        self.rng = np.random.default_rng(self.seed)

    def reset(self):
        self.rng = np.random.default_rng(self.seed)
        self.plant.reset()

    def draw_noise(self, steps: int) -> None:
        """Draws the velocity feedback noise of the next ``steps`` plant steps (no-op without noise)."""
        if self.noise:
            self.plant.set_noise(self.rng.normal(0, self.noise, (steps, self.noise_width)))

    def step(self, u, dt):
        self.draw_noise(1)
        self.plant.step(u, dt)

    @property
    def nu(self) -> np.ndarray:
        """The body twist relative to the water, ``[v; w]`` [m/s, rad/s]."""
        return self.plant.velocity

    @property
    def t(self) -> float:
        """The time [s] the model has run."""
        return self.plant.time

    @property
    def eta(self) -> np.ndarray:
        """The pose of the last ``twist`` call (the simulator calls twist, then step)."""
        return self.plant.last_pose

    def _current(self):
        return None if self.current is None else self.current.native


class FirstOrderLag(_Dynamics):
    """First-order velocity loop per body DOF around a kinematic base model:
    ``nu_dot = (nu_cmd - nu_measured) / tau``, discretised exactly for a held set-point, with a
    measured velocity that carries a bias and noise (so the real velocity settles at
    ``nu_cmd - bias``).

    Args:
        base: the kinematic model whose ``twist(u)`` is the velocity set-point.
        time_constants: tau [s], one for all DOF or six (body v_x, v_y, v_z, w_x, w_y, w_z);
            much slower than the arm's (the arm is ideal in the simulator).
        noise: standard deviation of the velocity feedback noise [m/s, rad/s].
        bias: bias of the velocity feedback, body [v; w] (six values).
        current: water current (floating bases), or None.
    """

    def __init__(self, base, time_constants=1.0, noise=0.0, bias=None, current=None, seed=0):
        tau = np.broadcast_to(np.asarray(time_constants, dtype=float), (6,)).copy()
        if not np.isfinite(tau).all() or np.any(tau <= 0):
            raise InvalidArgumentError("time_constants must be finite and > 0 [s]")
        self.tau = tau
        super().__init__(base, current, noise, bias, seed)

    def _make_plant(self):
        return _sim.FirstOrderLagPlant(self._inner_plant(), self.tau, self.noise, self.bias, self._current())


class MassDampingThrusters(_Dynamics):
    """Rigid-body dynamics of a thruster vehicle per controlled DOF, driven by a PI velocity
    controller through the thruster allocation.

    ``m nu_dot = B u - d nu`` (``nu`` relative to the water), with ``u`` the allocation of
    ``tau_des = d nu_cmd + m kp (nu_cmd - nu_meas) + m ki int(nu_cmd - nu_meas)``, saturated by the
    vehicle. ``mass`` [kg or kg m^2] and ``damping`` per controlled DOF (``damping`` defaults to
    the vehicle's).
    """

    def __init__(self, vehicle: ThrusterVehicle, mass, damping=None, kp=2.0, ki=0.5, noise=0.0, bias=None,
                 current=None, seed=0):
        if not isinstance(vehicle, ThrusterVehicle) or not runs_natively(vehicle) or any(
                getattr(type(vehicle), m) is not getattr(ThrusterVehicle, m) for m in ("allocate", "generalized_force")):
            raise InvalidArgumentError(
                f"MassDampingThrusters needs a kinstack.bases.ThrusterVehicle whose allocation is kinstack's, received "
                f"{type(vehicle).__name__}")
        n = len(vehicle.axes)
        self.mass = np.broadcast_to(np.asarray(mass, dtype=float), (n,)).copy()
        self.d = vehicle.damping.copy() if damping is None else np.broadcast_to(np.asarray(damping, dtype=float), (n,)).copy()
        if np.any(self.mass <= 0) or np.any(self.d <= 0) or not (np.isfinite(self.mass).all() and np.isfinite(self.d).all()):
            raise InvalidArgumentError("mass and damping must be finite and > 0, one per controlled DOF")
        self.kp, self.ki = float(kp), float(ki)
        self.index = list(vehicle.rows)  # the body DOF of the controlled axes
        self.noise_width = n
        super().__init__(vehicle, current, noise, bias, seed)

    def step(self, u, dt):
        """Advances the dynamics by dt [s]; ``u`` is not read (the PI loop sets the thrusts) and
        may be None."""
        super().step(np.zeros(len(self.actuator_names)) if u is None else u, dt)

    def _make_plant(self):
        return _sim.MassDampingPlant(self.base.plant, self.index, self.mass, self.d, self.kp, self.ki, self.noise,
                                     self.bias, self._current())

    @property
    def integral(self) -> np.ndarray:
        """The PI loop's integral of the velocity error (controlled DOF)."""
        return self.plant.integral

    @property
    def nu_cmd(self) -> np.ndarray:
        """The commanded velocity (controlled DOF), from the vehicle's kinematic model."""
        return self.plant.commanded_velocity

    @property
    def u(self) -> np.ndarray:
        """The thrusts the PI loop set last."""
        return self.plant.thrusts
