"""Base dynamics (lecture 4, section 3.1): plants that make a base slow, inaccurate and disturbed.

Both models wrap a kinematic base model of :mod:`kinstack.bases` and keep its interface
(``command``, ``twist``, ``step``), so the simulator runs them unchanged:

* :class:`FirstOrderLag`: the base's own velocity loop as a first-order lag per body DOF,
  ``nu_dot = (nu_cmd - nu_measured) / tau``, regulating a *measured* velocity that carries a bias
  and noise (so the real velocity settles at ``nu_cmd - bias``);
* :class:`MassDampingThrusters`: a thruster vehicle's rigid-body dynamics per controlled DOF,
  ``m nu_dot + d (nu - nu_water) = tau``, with a PI velocity controller whose generalised force
  goes through the thruster allocation (saturation included).

Floating bases feel a :class:`Current`: a steady water velocity plus gusts (a deterministic sum of
sinusoids), in world axes. Body twists follow the conventions of :mod:`kinstack.bases`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from kinstack._core import InvalidArgumentError
from kinstack.bases import BaseModel, ThrusterVehicle
from kinstack.fixed_order import matvec
from kinstack.geometry import rotation_rpy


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

    def velocity(self, t: float) -> np.ndarray:
        """The water velocity at time t [s], world axes [m/s] (summed in a fixed order with the
        C library's sine, so that every machine and the C++ simulator agree to the last bit)."""
        out = self.steady.copy()
        if self.gust_amplitude > 0:
            n = len(self.gust_periods)
            for axis in range(3):
                total = 0.0
                for k, period in enumerate(self.gust_periods):
                    total += math.sin(2 * math.pi / period * t + self.phases[axis, k])
                out[axis] += self.gust_amplitude / n * total
        return out


class InCurrent(BaseModel):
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
        self.t = 0.0

    def __getattr__(self, name):  # the wrapped model's own API (ThrusterVehicle.fail, healthy, ...)
        if name in ("base", "current"):
            raise AttributeError(name)
        return getattr(self.base, name)

    def reset(self):
        self.base.reset()
        self.t = 0.0

    def command(self, zeta_base, eta):
        return self.base.command(zeta_base, eta)

    def twist(self, u, eta):
        v, w = self.base.twist(u, eta)
        return v + matvec(rotation_rpy(*eta[3:]).T, self.current.velocity(self.t)), w

    def step(self, u, dt):
        self.base.step(u, dt)
        self.t += dt

    def constraints(self, eta):
        return self.base.constraints(eta)

    def actuator_limits(self):
        return self.base.actuator_limits()


class _Wrapped(BaseModel):
    def __init__(self, base: BaseModel, current: Current | None, noise: float, bias, seed: int):
        self.base = base
        self.name = f"{base.name}+{type(self).__name__}"
        self.axes = base.axes
        self.actuator_names = base.actuator_names
        self.current = current
        if not math.isfinite(noise) or noise < 0:
            raise InvalidArgumentError("noise must be finite and >= 0 [m/s or rad/s]")
        self.noise = noise
        self.bias = np.zeros(6) if bias is None else np.asarray(bias, dtype=float)
        if self.bias.shape != (6,) or not np.isfinite(self.bias).all():
            raise InvalidArgumentError("bias: expected 6 finite values, body [v_x, v_y, v_z, w_x, w_y, w_z]")
        self.seed = seed
        self.reset()

    def reset(self):
        self.base.reset()
        self.t = 0.0
        self.nu = np.zeros(6)  # body [v; w] relative to the water
        self.eta = np.zeros(6)
        self.rng = np.random.default_rng(self.seed)

    def command(self, zeta_base, eta):
        self.u = self.base.command(zeta_base, eta)
        return self.u

    def _water_body(self, eta):
        if self.current is None:
            return np.zeros(3)
        return matvec(rotation_rpy(*eta[3:]).T, self.current.velocity(self.t))

    def twist(self, u, eta):
        self.eta = np.asarray(eta, dtype=float)  # the simulator calls twist, then step
        v = self.nu[:3] + self._water_body(eta)
        return v, self.nu[3:].copy()


class FirstOrderLag(_Wrapped):
    """First-order velocity loop per body DOF around a kinematic base model.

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

    def step(self, u, dt):
        v_cmd, w_cmd = self.base.twist(u, self.eta)
        target = np.concatenate([v_cmd, w_cmd])
        measured = self.nu + self.bias + (self.rng.normal(0, self.noise, 6) if self.noise else 0.0)
        # Exact discretisation of the lag for a held set-point.
        alpha = 1.0 - np.array([math.exp(-dt / tau) for tau in self.tau])  # the C library's exp: every machine alike
        self.nu = self.nu + alpha * (target - measured)
        self.base.step(u, dt)
        self.t += dt


class MassDampingThrusters(_Wrapped):
    """Rigid-body dynamics of a thruster vehicle per controlled DOF, driven by a PI velocity
    controller through the thruster allocation.

    ``m nu_dot = B u - d nu`` (``nu`` relative to the water), with ``u`` the allocation of
    ``tau_des = d nu_cmd + m kp (nu_cmd - nu_meas) + m ki int(nu_cmd - nu_meas)``, saturated by the
    vehicle. ``mass`` [kg or kg m^2] and ``damping`` per controlled DOF (``damping`` defaults to
    the vehicle's).
    """

    def __init__(self, vehicle: ThrusterVehicle, mass, damping=None, kp=2.0, ki=0.5, noise=0.0, bias=None,
                 current=None, seed=0):
        n = len(vehicle.axes)
        self.mass = np.broadcast_to(np.asarray(mass, dtype=float), (n,)).copy()
        self.d = vehicle.damping.copy() if damping is None else np.broadcast_to(np.asarray(damping, dtype=float), (n,)).copy()
        if np.any(self.mass <= 0) or np.any(self.d <= 0) or not (np.isfinite(self.mass).all() and np.isfinite(self.d).all()):
            raise InvalidArgumentError("mass and damping must be finite and > 0, one per controlled DOF")
        self.kp, self.ki = float(kp), float(ki)
        self.index = [{"x": 0, "y": 1, "z": 2, "roll": 3, "pitch": 4, "yaw": 5}[a] for a in vehicle.axes]
        super().__init__(vehicle, current, noise, bias, seed)

    def reset(self):
        super().reset()
        self.integral = np.zeros(len(self.index))
        self.nu_cmd = np.zeros(len(self.index))
        self.u = np.zeros(len(self.base.actuator_names))

    def command(self, zeta_base, eta):
        v, w = self.base.twist(self.base.command(zeta_base, eta), eta)  # the kinematic set-point
        self.nu_cmd = np.concatenate([v, w])[self.index]
        return self.u

    def step(self, u, dt):
        nu = self.nu[self.index]
        measured = nu + self.bias[self.index] + (self.rng.normal(0, self.noise, len(nu)) if self.noise else 0.0)
        err = self.nu_cmd - measured
        self.integral += err * dt
        tau_des = self.d * self.nu_cmd + self.mass * (self.kp * err + self.ki * self.integral)
        self.u = self.base.allocate(tau_des)
        tau = self.base.generalized_force(self.u)
        nu = nu + dt * (tau - self.d * nu) / self.mass
        self.nu[self.index] = nu
        self.t += dt
