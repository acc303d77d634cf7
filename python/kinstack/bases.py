"""Mobile base models (lecture 4, section 2.1): locomotion from the controller's commands to
actuators, and from actuators to the body velocity the base really gets.

The controller commands the base part of ``zeta`` in ``robot.base_axes`` order: rates of the
controlled RPY angles [rad/s], then body-frame linear velocities [m/s]. Every model here

* ``command(zeta_base, eta)`` turns that into actuator commands (wheel speeds, thrusts, ...),
  saturated to the actuator limits;
* ``twist(u, eta)`` gives the body twist the base achieves with commands ``u``:
  ``(v_body [m/s], w_body [rad/s])``, both in body axes;
* ``step(u, dt)`` advances internal state (the car's steering angle);
* ``reset()`` returns to the initial state;
* ``constraints(eta)`` (non-holonomic bases) gives the Pfaffian matrix ``A(q)`` with
  ``A(q) q_dot = 0``.

Each class holds its parameters (checked here, with errors that name them) and its ``plant``, the
C++ model of ``kinstack::sim`` (``cpp/include/kinstack/sim/``) that does the arithmetic and holds
the state: the same code runs in the simulator's loop, in a C++ program and when a script calls
these methods. A model written in Python (a subclass of :class:`BaseModel` that overrides
``command``, ``twist``, ``step`` or ``reset``) runs in the same loop, which calls its methods.
Changing a parameter of a model builds its plant again (its state starts afresh).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from kinstack._core import InvalidArgumentError
from kinstack._core import sim as _sim
from kinstack.geometry import rpy_rates_to_body_rates

ANGLE_AXES = ("roll", "pitch", "yaw")
LINEAR_AXES = ("x", "y", "z")
_BODY_DOF = {"x": 0, "y": 1, "z": 2, "roll": 3, "pitch": 4, "yaw": 5}  # body DOF index of an axis: [v; w]


def desired_body_twist(axes, zeta_base, eta):
    """The body twist the controller asks for: uncontrolled rates and velocities are zero."""
    rates = np.zeros(3)
    v = np.zeros(3)
    for axis, value in zip(axes, zeta_base):
        if axis in ANGLE_AXES:
            rates[ANGLE_AXES.index(axis)] = value
        else:
            v[LINEAR_AXES.index(axis)] = value
    return v, rpy_rates_to_body_rates(eta[3], eta[4], rates)


def quasi_velocities(axes, v_body, w_body, eta) -> np.ndarray:
    """The base quasi-velocities (``axes`` order) of a measured body twist: the inverse of
    :func:`desired_body_twist` on the controlled axes (RPY rates from the body rates, body-frame
    linear velocities); e.g. the measured base velocity for a two-pass arm update."""
    roll, pitch = eta[3], eta[4]
    sr, cr, cp, tp = math.sin(roll), math.cos(roll), math.cos(pitch), math.tan(pitch)
    p, q, r = w_body
    rates = {"roll": p + (sr * q + cr * r) * tp, "pitch": cr * q - sr * r, "yaw": (sr * q + cr * r) / cp}
    linear = dict(zip(LINEAR_AXES, v_body))
    return np.array([rates[a] if a in rates else linear[a] for a in axes])


def _check_positive(name: str, value: float) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float, np.floating, np.integer)):
        raise InvalidArgumentError(f"{name} must be a number, received {value!r}")
    value = float(value)
    if not math.isfinite(value) or value <= 0:
        raise InvalidArgumentError(f"{name} must be finite and > 0, received {value}")
    return value


def _as_array(value, name: str) -> np.ndarray:
    try:
        return np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise InvalidArgumentError(f"{name}: expected numbers, received {value!r}") from None


_PLANT_METHODS = ("command", "twist", "step", "reset")


class BaseModel:
    """Interface of a base model; see the module docstring.

    A subclass written in Python overrides ``command`` and ``twist`` (and ``step`` and ``reset``
    when it has state); a shipped model builds its C++ plant in :meth:`_make_plant`.
    """

    name = "base"
    axes: tuple[str, ...] = ()
    actuator_names: tuple[str, ...] = ()

    def _make_plant(self):
        """The C++ plant (``kinstack._core.sim.BasePlant``) of this model's parameters, or None
        for a model written in Python."""
        return None

    def _parameters(self) -> tuple[str, ...]:
        """The attributes the plant is built from (a change builds it again)."""
        return tuple(f.name for f in dataclasses.fields(self)) if dataclasses.is_dataclass(self) else ()

    def _build(self) -> None:
        self.__dict__["_plant"] = self._make_plant()

    def __setattr__(self, name, value):
        object.__setattr__(self, name, value)
        if "_plant" in self.__dict__ and name in self._parameters():
            self._check()
            self._build()

    def _check(self) -> None:
        """Checks the parameters (InvalidArgumentError naming the one at fault)."""

    @property
    def plant(self):
        """The C++ model that does this model's arithmetic and holds its state (None for a model
        written in Python)."""
        if "_plant" not in self.__dict__:
            self._build()
        return self.__dict__["_plant"]

    def reset(self) -> None:
        """Clears internal state."""
        if self.plant is not None:
            self.plant.reset()

    def command(self, zeta_base: np.ndarray, eta: np.ndarray) -> np.ndarray:
        if self.plant is None:
            raise NotImplementedError(f"{type(self).__name__} must define command(zeta_base, eta)")
        return self.plant.command(zeta_base, eta)

    def twist(self, u: np.ndarray, eta: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        if self.plant is None:
            raise NotImplementedError(f"{type(self).__name__} must define twist(u, eta)")
        return self.plant.twist(u, eta)

    def step(self, u: np.ndarray, dt: float) -> None:
        """Advances internal state by dt [s] under commands u."""
        if self.plant is not None:
            self.plant.step(u, dt)

    def constraints(self, eta: np.ndarray):
        """Pfaffian constraint matrix A(q), or None for holonomic bases."""
        return None

    def actuator_limits(self) -> np.ndarray:
        """The bound on each actuator command (units of the command; inf where none)."""
        return np.full(len(self.actuator_names), np.inf)

    def __getstate__(self):  # (pickling: the plant is rebuilt from the parameters, with its state)
        state = dict(self.__dict__)
        plant = state.pop("_plant", None)
        if plant is not None:
            state["_plant_state"] = np.array(plant.state)
        return state

    def __setstate__(self, state):
        plant_state = state.pop("_plant_state", None)
        self.__dict__.update(state)
        if plant_state is not None:
            self.plant.set_state(plant_state)

    def check_axes(self, robot_axes) -> None:
        if tuple(robot_axes) != tuple(self.axes):
            raise InvalidArgumentError(
                f"base model {self.name!r} controls the axes {self.axes}, but the robot's base axes are "
                f"{tuple(robot_axes)}; build the robot with base={self.axes!r}"
            )


def runs_natively(model: BaseModel) -> bool:
    """Whether the loop can step ``model``'s C++ plant directly: it has one, and ``command``,
    ``twist``, ``step`` and ``reset`` are kinstack's own (neither a subclass written elsewhere nor
    the object itself replaces one)."""
    if model.plant is None or any(name in vars(model) for name in _PLANT_METHODS):
        return False
    for name in _PLANT_METHODS:
        owner = next(c for c in type(model).__mro__ if name in vars(c))
        if owner.__module__ not in _NATIVE_MODULES:
            return False
    return True


_NATIVE_MODULES = ("kinstack.bases", "kinstack.dynamics")


def loop_plant(model: BaseModel, through_python: bool = False):
    """The plant the simulator's C++ loop steps for ``model``: its own C++ plant, or, for a model
    written in Python (or with ``through_python``), a ``PythonModelPlant`` that calls its methods."""
    if not through_python and runs_natively(model):
        return model.plant
    return _sim.PythonModelPlant(model, list(model.axes), len(model.actuator_names))


class FixedBase(BaseModel):
    """No base motion (a fixed-base arm)."""

    name = "fixed"

    def _make_plant(self):
        return _sim.FixedPlant()


def _check_limit(name: str, value) -> None:
    if not (isinstance(value, (int, float)) and not isinstance(value, bool) and value > 0):
        raise InvalidArgumentError(f"{name} must be > 0 (inf for none), received {value!r}")


@dataclass
class Floating(BaseModel):
    """An ideal free-floating base, 6 controlled DOF: the body gets the twist the controller
    commands (an arm on a free-flying or well-controlled floating vehicle, before its dynamics
    matter). Actuators are the body twist ``(vx, vy, vz)`` [m/s] and ``(wx, wy, wz)`` [rad/s],
    body axes, limited to ``max_linear`` and ``max_angular`` (uniform scaling; unlimited by
    default). Written in Python: the model a subclass of :class:`BaseModel` can start from.
    """

    max_linear: float = math.inf
    max_angular: float = math.inf
    name = "floating"
    axes = ("yaw", "pitch", "roll", "x", "y", "z")
    actuator_names = ("vx", "vy", "vz", "wx", "wy", "wz")

    def __post_init__(self):
        self._check()
        self._build()

    def _check(self):
        for k in ("max_linear", "max_angular"):
            _check_limit(k, getattr(self, k))

    def command(self, zeta_base, eta):
        v, w = desired_body_twist(self.axes, np.asarray(zeta_base, dtype=float), eta)
        u = np.concatenate([v, w])
        ratio = np.max(np.abs(u) / self.actuator_limits())
        return u / ratio if ratio > 1.0 else u

    def twist(self, u, eta):
        return np.array(u[:3], dtype=float), np.array(u[3:], dtype=float)

    def actuator_limits(self):
        return np.array([self.max_linear] * 3 + [self.max_angular] * 3, dtype=float)


class _Native(BaseModel):
    """A model with a C++ plant: __post_init__ checks the parameters and builds it."""

    def __post_init__(self):
        self._check()
        self._build()


@dataclass
class Girona500(_Native):
    """Holonomic AUV, 4 controlled DOF: surge, sway, heave [m/s] and heading rate [rad/s].

    Roll and pitch are not controlled: the vehicle is passively stable in them, so they keep
    their trim (measured) values, which still enter the kinematics through eta. Actuators are the
    set-points ``(u, v, w, yaw_rate)`` of the vehicle's own velocity controller, limited to
    ``max_linear`` [m/s] and ``max_yaw_rate`` [rad/s] (uniform scaling); with non-zero trim the
    heading rate maps to the body rates ``E(roll, pitch) [0, 0, yaw_rate]``.
    """

    max_linear: float = 1.0
    max_yaw_rate: float = 0.6
    name = "girona500"
    axes = ("yaw", "x", "y", "z")
    actuator_names = ("u", "v", "w", "yaw_rate")

    def _check(self):
        _check_positive("max_linear", self.max_linear)
        _check_positive("max_yaw_rate", self.max_yaw_rate)

    def _make_plant(self):
        return _sim.Girona500Plant(self.max_linear, self.max_yaw_rate)

    def actuator_limits(self):
        return np.array([self.max_linear] * 3 + [self.max_yaw_rate])


@dataclass
class Multirotor(_Native):
    """Velocity-controlled multirotor (a quadcopter with a small arm; world z up), 4 controlled
    DOF: the velocity in the heading frame (x forward and y left, level; z up) [m/s] and the yaw
    rate [rad/s], the set-points of the vehicle's own velocity loop (``max_speed`` horizontal,
    ``max_vertical_speed``, ``max_yaw_rate``; uniform scaling).

    Roll and pitch are not commanded: the vehicle tilts to accelerate. The velocity follows its
    set-point as a first-order lag (``velocity_time_constant`` [s]); the horizontal acceleration
    ``a`` (heading frame) asks for ``pitch = atan(a_x / g)``, ``roll = -atan(a_y / g)`` (at most
    ``max_tilt`` [rad]), which the attitude follows with ``attitude_time_constant`` [s]. The tilt
    reaches the kinematics through ``eta``, as the lecture's uncontrolled angles do.
    """

    max_speed: float = 1.5
    max_vertical_speed: float = 1.0
    max_yaw_rate: float = 1.0
    max_tilt: float = 0.35
    velocity_time_constant: float = 0.4
    attitude_time_constant: float = 0.1
    gravity: float = 9.81
    name = "multirotor"
    axes = ("yaw", "x", "y", "z")
    actuator_names = ("v_forward", "v_left", "v_up", "yaw_rate")

    def _check(self):
        for n in ("max_speed", "max_vertical_speed", "max_yaw_rate", "max_tilt", "velocity_time_constant",
                  "attitude_time_constant", "gravity"):
            _check_positive(n, getattr(self, n))
        if self.max_tilt >= math.pi / 2:
            raise InvalidArgumentError(f"max_tilt must be below pi/2 rad, received {self.max_tilt}")

    def _make_plant(self):
        return _sim.MultirotorPlant(self.max_speed, self.max_vertical_speed, self.max_yaw_rate, self.max_tilt,
                                    self.velocity_time_constant, self.attitude_time_constant, self.gravity)

    @property
    def velocity(self) -> np.ndarray:
        """The vehicle's velocity, world axes [m/s]."""
        return self.plant.velocity

    def actuator_limits(self):
        return np.array([self.max_speed, self.max_speed, self.max_vertical_speed, self.max_yaw_rate])


@dataclass
class Mecanum(_Native):
    """Holonomic mecanum base with four Swedish wheels (order FL, FR, RL, RR), 3 DOF.

    Wheel angular speeds [rad/s] from the body twist ``(v_x, v_y, w_z)``:
    ``w_i = (v_x -+ v_y -+ (lx + ly) w_z) / r`` (the usual 45-degree roller layout), where ``lx``
    and ``ly`` are the half wheel base and half track [m] and ``r`` the wheel radius [m].
    """

    wheel_radius: float = 0.05
    half_length: float = 0.228
    half_width: float = 0.158
    max_wheel_speed: float = 20.0
    name = "mecanum"
    axes = ("yaw", "x", "y")
    actuator_names = ("wheel_fl", "wheel_fr", "wheel_rl", "wheel_rr")

    def _check(self):
        for n in ("wheel_radius", "half_length", "half_width", "max_wheel_speed"):
            _check_positive(n, getattr(self, n))

    def _make_plant(self):
        return _sim.MecanumPlant(self.wheel_radius, self.half_length, self.half_width, self.max_wheel_speed)

    @property
    def inverse(self) -> np.ndarray:
        """Wheel speeds [rad/s] from ``(v_x, v_y, w_z)``: the 4 x 3 map."""
        return self.plant.inverse_map

    @property
    def forward(self) -> np.ndarray:
        """``(v_x, v_y, w_z)`` from wheel speeds: the 3 x 4 pseudo-inverse of :attr:`inverse`."""
        return self.plant.forward_map

    def wheel_speeds(self, vx, vy, wz):
        return self.inverse @ np.array([vx, vy, wz])

    def actuator_limits(self):
        return np.full(4, self.max_wheel_speed)


@dataclass
class Unicycle(_Native):
    """Non-holonomic unicycle, q = [x, y, theta]: forward speed v [m/s] and turn rate w [rad/s].

    Constraint (no lateral motion): ``[sin(theta), -cos(theta), 0] q_dot = 0``.
    """

    max_speed: float = 0.5
    max_turn_rate: float = 1.5
    name = "unicycle"
    axes = ("yaw", "x")
    actuator_names = ("v", "w")

    def _check(self):
        _check_positive("max_speed", self.max_speed)
        _check_positive("max_turn_rate", self.max_turn_rate)

    def _make_plant(self):
        return _sim.UnicyclePlant(self.max_speed, self.max_turn_rate)

    def actuator_limits(self):
        return np.array([self.max_speed, self.max_turn_rate])

    def constraints(self, eta):
        th = eta[5]
        return np.array([[math.sin(th), -math.cos(th), 0.0]])


@dataclass
class DifferentialDrive(Unicycle):
    """Differential drive: two wheels ``track`` [m] apart, rim speeds v1 (left), v2 (right) [m/s].

    The lecture's relations: ``theta_dot = (v2 - v1) / L``, forward speed ``(v1 + v2) / 2``,
    turning radius ``R = L/2 (v1 + v2) / (v2 - v1)``; special cases ``v1 = v2`` (straight,
    R = inf), ``v1 = -v2`` (turn on the spot, R = 0, ``theta_dot = 2 v2 / L``), ``v1 = 0``
    (pivot about the left wheel, R = L/2, ``theta_dot = v2 / L``).
    """

    track: float = 0.23
    max_wheel_speed: float = 0.7
    name = "differential_drive"
    actuator_names = ("v_left", "v_right")

    def _check(self):
        _check_positive("track", self.track)
        _check_positive("max_wheel_speed", self.max_wheel_speed)

    def _make_plant(self):
        return _sim.UnicyclePlant(self.max_wheel_speed, self.max_wheel_speed, self.track)

    def wheel_speeds(self, v: float, w: float) -> np.ndarray:
        return np.array([v - w * self.track / 2, v + w * self.track / 2])

    def body_speeds(self, v1: float, v2: float) -> tuple[float, float]:
        """Forward speed [m/s] and turn rate [rad/s] of rim speeds v1 (left), v2 (right) [m/s]."""
        v, w = self.plant.twist([v1, v2], np.zeros(6))
        return float(v[0]), float(w[2])

    def turning_radius(self, v1: float, v2: float) -> float:
        """Signed radius [m] of the path of the axle centre (inf when going straight)."""
        if v2 == v1:
            return math.inf
        return self.track / 2 * (v1 + v2) / (v2 - v1)

    def actuator_limits(self):
        return np.full(2, self.max_wheel_speed)


@dataclass
class CarLike(_Native):
    """Car-like, rear-wheel drive, q = [x_R, y_R, theta, alpha] (rear-axle centre, steering).

    ``x_R_dot = v cos(theta)``, ``y_R_dot = v sin(theta)``, ``theta_dot = v tan(alpha) / L``.
    A car has no independent yaw rate: the controller's yaw-rate command ``psi_dot`` becomes the
    steering angle that would produce it at the commanded speed, ``alpha = atan(L psi_dot / v)``,
    limited to ``max_steering`` [rad] and reached at ``max_steering_rate`` [rad/s]. Below
    ``min_speed`` [m/s] the steering is held (turning on the spot is impossible), so the arm and
    the forward motion must do the work. Constraints, as in the lecture:
    ``[sin th, -cos th, 0, 0] q_dot = 0`` and ``[sin(th+a), -cos(th+a), -L cos a, 0] q_dot = 0``.
    """

    wheelbase: float = 0.5
    max_speed: float = 0.5
    max_steering: float = 0.6
    max_steering_rate: float = 1.0
    min_speed: float = 0.02
    name = "car_like"
    axes = ("yaw", "x")
    actuator_names = ("v", "steering")

    def _check(self):
        for n in ("wheelbase", "max_speed", "max_steering", "max_steering_rate", "min_speed"):
            _check_positive(n, getattr(self, n))

    def _make_plant(self):
        return _sim.CarLikePlant(self.wheelbase, self.max_speed, self.max_steering, self.max_steering_rate, self.min_speed)

    @property
    def steering(self) -> float:
        """The steering angle [rad]."""
        return self.plant.steering

    def actuator_limits(self):
        return np.array([self.max_speed, self.max_steering])

    def constraints(self, eta):
        th, a, L = eta[5], self.steering, self.wheelbase
        return np.array(
            [[math.sin(th), -math.cos(th), 0.0, 0.0], [math.sin(th + a), -math.cos(th + a), -L * math.cos(a), 0.0]]
        )


class ThrusterVehicle(BaseModel):
    """Redundant vehicle: more thrusters than controlled DOF.

    Each thruster ``i`` at body position ``p_i`` [m] pushing along the unit vector ``d_i`` gives
    the column ``[d_i; p_i x d_i]`` of the 6 x n thruster configuration matrix ``B_full`` (forces
    [N], torques [N m] per unit command). The controlled DOF select rows ``B`` of it (``x, y, z``
    forces, ``yaw`` torque). At the velocity level each DOF is a linear damper, ``tau = D nu``
    (``damping`` [N s/m] or [N m s/rad] per controlled DOF), so the demanded generalised force is
    ``tau = D nu_des`` and the allocation is the weighted pseudo-inverse
    ``u = W^-1 B^T (B W^-1 B^T)^+ tau`` over the healthy thrusters (``weights`` W per thruster).
    Commands beyond ``max_thrust`` are scaled down uniformly, which keeps the direction of
    ``tau``. ``fail(i)`` removes thruster i: it produces nothing and the allocation is redone over
    the others.
    """

    name = "thrusters"

    def __init__(self, thrusters, axes=("yaw", "x", "y", "z"), damping=None, weights=None, max_thrust=50.0):
        if isinstance(axes, str) or not all(isinstance(a, str) for a in axes):
            raise InvalidArgumentError(f"axes must be a sequence of axis names, received {axes!r}")
        self.axes = tuple(axes)
        for a in self.axes:
            if a not in _BODY_DOF:
                raise InvalidArgumentError(f"thruster vehicles control yaw, pitch, roll, x, y, z; axis {a!r} is not one of them")
        if len(thrusters) <= len(self.axes):
            raise InvalidArgumentError(
                f"a redundant vehicle needs more thrusters ({len(thrusters)}) than controlled DOF ({len(self.axes)})"
            )
        self.actuator_names = tuple(t[0] for t in thrusters)
        positions, directions = [], []
        for name, pos, direction in thrusters:
            d = _as_array(direction, f"thruster {name!r} direction")
            if d.shape != (3,) or not np.isfinite(d).all() or math.sqrt(float(d @ d)) < 1e-9:
                raise InvalidArgumentError(f"thruster {name!r}: direction must be a non-zero 3-vector")
            p = _as_array(pos, f"thruster {name!r} position")
            if p.shape != (3,) or not np.isfinite(p).all():
                raise InvalidArgumentError(f"thruster {name!r}: position must be a finite 3-vector")
            positions.append(p)
            directions.append(d)
        self.positions, self.directions = np.array(positions).T, np.array(directions).T  # 3 x n, body frame
        self.rows = [_BODY_DOF[a] for a in self.axes]  # the rows of B_full (and body DOF) of the controlled axes
        self.damping = np.full(len(self.axes), 40.0) if damping is None else _as_array(damping, "damping")
        if self.damping.shape != (len(self.axes),) or not np.all(self.damping > 0) or not np.isfinite(self.damping).all():
            raise InvalidArgumentError(f"damping: expected {len(self.axes)} positive values, one per controlled DOF")
        self.weights = np.ones(len(thrusters)) if weights is None else _as_array(weights, "weights")
        if self.weights.shape != (len(thrusters),) or not np.all(self.weights > 0) or not np.isfinite(self.weights).all():
            raise InvalidArgumentError(f"weights: expected {len(thrusters)} positive values, one per thruster")
        self.max_thrust = _check_positive("max_thrust", max_thrust)
        self._build()

    def _parameters(self):
        return ("axes", "positions", "directions", "damping", "weights", "max_thrust")

    def _make_plant(self):
        return _sim.ThrusterPlant(list(self.axes), self.positions, self.directions, self.damping, self.weights,
                                  self.max_thrust)

    @property
    def B_full(self) -> np.ndarray:
        """The 6 x n thruster configuration matrix (rows x, y, z forces [N]; roll, pitch, yaw
        torques [N m])."""
        return self.plant.full_configuration

    @property
    def B(self) -> np.ndarray:
        """The rows of :attr:`B_full` of the controlled DOF (``axes`` order)."""
        return self.plant.configuration

    @property
    def allocation(self) -> np.ndarray:
        """The n x axes allocation matrix over the healthy thrusters."""
        return self.plant.allocation

    @property
    def healthy(self) -> np.ndarray:
        """Which thrusters work (bool per thruster)."""
        return self.plant.healthy != 0.0

    def fail(self, index: int) -> None:
        """Thruster ``index`` stops; the allocation is redone over the remaining ones."""
        if isinstance(index, bool) or not isinstance(index, (int, np.integer)):
            raise InvalidArgumentError(f"thruster index must be an integer, received {index!r}")
        self.plant.fail(int(index))

    def allocate(self, tau: np.ndarray) -> np.ndarray:
        """Thruster commands for the generalised force tau (controlled rows), saturated."""
        return self.plant.allocate(tau)

    def actuator_limits(self):
        return np.full(len(self.actuator_names), self.max_thrust)

    def generalized_force(self, u: np.ndarray) -> np.ndarray:
        """The generalised force of the healthy thrusters, ``B (u * healthy)`` (controlled rows)."""
        return self.plant.generalized_force(u)


BASE_MODELS = {
    "fixed": FixedBase,
    "floating": Floating,
    "girona500": Girona500,
    "multirotor": Multirotor,
    "mecanum": Mecanum,
    "planar": Mecanum,  # the robot's base preset of the same name: yaw, x, y
    "unicycle": Unicycle,
    "differential_drive": DifferentialDrive,
    "car_like": CarLike,
    "thrusters": ThrusterVehicle,
}
