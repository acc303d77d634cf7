"""Mobile base models (lecture 4, section 2.1): locomotion from the controller's commands to
actuators, and from actuators to the body velocity the base really gets.

The controller commands the base part of ``zeta`` in ``robot.base_axes`` order: rates of the
controlled RPY angles [rad/s], then body-frame linear velocities [m/s]. Every model here

* ``command(zeta_base, eta)`` turns that into actuator commands (wheel speeds, thrusts, ...),
  saturated to the actuator limits;
* ``twist(u, eta)`` gives the body twist the base achieves with commands ``u``:
  ``(v_body [m/s], w_body [rad/s])``, both in body axes;
* ``step(u, dt)`` advances internal state (the car's steering angle);
* ``constraints(eta)`` (non-holonomic bases) gives the Pfaffian matrix ``A(q)`` with
  ``A(q) q_dot = 0``.

The simulator integrates the pose from the body twist with the exact rotation update.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from kinstack._core import InvalidArgumentError
from kinstack.fixed_order import matmul, matvec, norm, pinv

ANGLE_AXES = ("roll", "pitch", "yaw")
LINEAR_AXES = ("x", "y", "z")


def rpy_rates_to_body_rates(roll: float, pitch: float, rates: np.ndarray) -> np.ndarray:
    """Body angular velocity [p, q, r] from RPY rates [roll_dot, pitch_dot, yaw_dot] for
    R = Rz(yaw) Ry(pitch) Rx(roll)."""
    sr, cr, sp, cp = math.sin(roll), math.cos(roll), math.sin(pitch), math.cos(pitch)
    dr, dp, dy = rates
    return np.array([dr - sp * dy, cr * dp + sr * cp * dy, -sr * dp + cr * cp * dy])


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


def _scale_to_limits(u: np.ndarray, limits: np.ndarray) -> np.ndarray:
    """Scales u uniformly so that |u_i| <= limits_i (keeps the direction)."""
    ratio = np.max(np.abs(u) / limits) if len(u) else 0.0
    return u / ratio if ratio > 1.0 else u


class BaseModel:
    """Interface of a base model; see the module docstring."""

    name = "base"
    axes: tuple[str, ...] = ()
    actuator_names: tuple[str, ...] = ()

    def reset(self) -> None:
        """Clears internal state."""

    def command(self, zeta_base: np.ndarray, eta: np.ndarray) -> np.ndarray:
        raise NotImplementedError

    def twist(self, u: np.ndarray, eta: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        raise NotImplementedError

    def step(self, u: np.ndarray, dt: float) -> None:
        """Advances internal state by dt [s] under commands u."""

    def constraints(self, eta: np.ndarray):
        """Pfaffian constraint matrix A(q), or None for holonomic bases."""
        return None

    def actuator_limits(self) -> np.ndarray:
        """The bound on each actuator command (units of the command; inf where none)."""
        return np.full(len(self.actuator_names), np.inf)

    def check_axes(self, robot_axes) -> None:
        if tuple(robot_axes) != tuple(self.axes):
            raise InvalidArgumentError(
                f"base model {self.name!r} controls the axes {self.axes}, but the robot's base axes are "
                f"{tuple(robot_axes)}; build the robot with base={self.axes!r}"
            )


class FixedBase(BaseModel):
    """No base motion (a fixed-base arm)."""

    name = "fixed"

    def command(self, zeta_base, eta):
        return np.zeros(0)

    def twist(self, u, eta):
        return np.zeros(3), np.zeros(3)


@dataclass
class Floating(BaseModel):
    """An ideal free-floating base, 6 controlled DOF: the body gets the twist the controller
    commands (an arm on a free-flying or well-controlled floating vehicle, before its dynamics
    matter). Actuators are the body twist ``(vx, vy, vz)`` [m/s] and ``(wx, wy, wz)`` [rad/s],
    body axes, limited to ``max_linear`` and ``max_angular`` (uniform scaling; unlimited by
    default)."""

    max_linear: float = math.inf
    max_angular: float = math.inf
    name = "floating"
    axes = ("yaw", "pitch", "roll", "x", "y", "z")
    actuator_names = ("vx", "vy", "vz", "wx", "wy", "wz")

    def __post_init__(self):
        for k in ("max_linear", "max_angular"):
            v = getattr(self, k)
            if not (isinstance(v, (int, float)) and not isinstance(v, bool) and v > 0):
                raise InvalidArgumentError(f"{k} must be > 0 (inf for none), received {v!r}")

    def command(self, zeta_base, eta):
        v, w = desired_body_twist(self.axes, np.asarray(zeta_base, dtype=float), eta)
        return _scale_to_limits(np.concatenate([v, w]), self.actuator_limits())

    def twist(self, u, eta):
        return np.array(u[:3], dtype=float), np.array(u[3:], dtype=float)

    def actuator_limits(self):
        return np.array([self.max_linear] * 3 + [self.max_angular] * 3, dtype=float)


@dataclass
class Girona500(BaseModel):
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

    def __post_init__(self):
        _check_positive("max_linear", self.max_linear)
        _check_positive("max_yaw_rate", self.max_yaw_rate)

    def command(self, zeta_base, eta):
        u = np.asarray(zeta_base, dtype=float)[[1, 2, 3, 0]]  # (yaw, x, y, z) -> (u, v, w, yaw_rate)
        return _scale_to_limits(u, np.array([self.max_linear] * 3 + [self.max_yaw_rate]))

    def twist(self, u, eta):
        return np.array(u[:3]), rpy_rates_to_body_rates(eta[3], eta[4], np.array([0.0, 0.0, u[3]]))

    def actuator_limits(self):
        return np.array([self.max_linear] * 3 + [self.max_yaw_rate])


@dataclass
class Multirotor(BaseModel):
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

    def __post_init__(self):
        for n in ("max_speed", "max_vertical_speed", "max_yaw_rate", "max_tilt", "velocity_time_constant",
                  "attitude_time_constant", "gravity"):
            _check_positive(n, getattr(self, n))
        if self.max_tilt >= math.pi / 2:
            raise InvalidArgumentError(f"max_tilt must be below pi/2 rad, received {self.max_tilt}")
        self.reset()

    def reset(self):
        self.velocity = np.zeros(3)  # world frame [m/s]
        self._eta = np.zeros(6)

    @staticmethod
    def _heading(yaw):
        c, s = math.cos(yaw), math.sin(yaw)
        return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])

    def command(self, zeta_base, eta):
        from kinstack.geometry import rotation_rpy

        v_body, _ = desired_body_twist(self.axes, zeta_base, eta)
        v_heading = matvec(matmul(self._heading(eta[5]).T, rotation_rpy(*eta[3:])), v_body)
        u = np.array([v_heading[0], v_heading[1], v_heading[2], zeta_base[0]])
        # Scale the horizontal speed, the vertical speed and the yaw rate to their limits at once.
        horizontal = math.hypot(u[0], u[1])
        scale = min(1.0, self.max_speed / horizontal if horizontal > 0 else 1.0,
                    self.max_vertical_speed / abs(u[2]) if u[2] else 1.0, self.max_yaw_rate / abs(u[3]) if u[3] else 1.0)
        return u * scale

    def _targets(self, u, eta):
        v_set = matvec(self._heading(eta[5]), u[:3])
        accel = matvec(self._heading(eta[5]).T, (v_set - self.velocity) / self.velocity_time_constant)
        pitch = float(np.clip(math.atan2(accel[0], self.gravity), -self.max_tilt, self.max_tilt))
        roll = float(np.clip(-math.atan2(accel[1], self.gravity), -self.max_tilt, self.max_tilt))
        return v_set, roll, pitch

    def twist(self, u, eta):
        from kinstack.geometry import rotation_rpy

        self._eta = np.array(eta, dtype=float)
        _, roll, pitch = self._targets(u, eta)
        rates = np.array([(roll - eta[3]) / self.attitude_time_constant, (pitch - eta[4]) / self.attitude_time_constant, u[3]])
        return matvec(rotation_rpy(*eta[3:]).T, self.velocity), rpy_rates_to_body_rates(eta[3], eta[4], rates)

    def step(self, u, dt):
        v_set, _, _ = self._targets(u, self._eta)
        self.velocity = self.velocity + (v_set - self.velocity) * min(1.0, dt / self.velocity_time_constant)

    def actuator_limits(self):
        return np.array([self.max_speed, self.max_speed, self.max_vertical_speed, self.max_yaw_rate])


@dataclass
class Mecanum(BaseModel):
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

    def __post_init__(self):
        for n in ("wheel_radius", "half_length", "half_width", "max_wheel_speed"):
            _check_positive(n, getattr(self, n))
        k = self.half_length + self.half_width
        with np.errstate(over="ignore"):  # a tiny radius overflows; refused just below
            self.inverse = np.array([[1, -1, -k], [1, 1, k], [1, 1, -k], [1, -1, k]]) / self.wheel_radius
        if not np.isfinite(self.inverse).all() or np.abs(self.inverse).max() > 1e12:
            raise InvalidArgumentError(
                f"mecanum geometry (wheel_radius {self.wheel_radius}, half_length {self.half_length}, "
                f"half_width {self.half_width}) gives a degenerate wheel matrix"
            )
        self.forward = pinv(self.inverse)

    def wheel_speeds(self, vx, vy, wz):
        return matvec(self.inverse, np.array([vx, vy, wz]))

    def command(self, zeta_base, eta):
        v, w = desired_body_twist(self.axes, zeta_base, eta)
        return _scale_to_limits(self.wheel_speeds(v[0], v[1], w[2]), np.full(4, self.max_wheel_speed))

    def actuator_limits(self):
        return np.full(4, self.max_wheel_speed)

    def twist(self, u, eta):
        vx, vy, wz = matvec(self.forward, u)
        return np.array([vx, vy, 0.0]), np.array([0.0, 0.0, wz])


@dataclass
class Unicycle(BaseModel):
    """Non-holonomic unicycle, q = [x, y, theta]: forward speed v [m/s] and turn rate w [rad/s].

    Constraint (no lateral motion): ``[sin(theta), -cos(theta), 0] q_dot = 0``.
    """

    max_speed: float = 0.5
    max_turn_rate: float = 1.5
    name = "unicycle"
    axes = ("yaw", "x")
    actuator_names = ("v", "w")

    def __post_init__(self):
        _check_positive("max_speed", self.max_speed)
        _check_positive("max_turn_rate", self.max_turn_rate)

    def command(self, zeta_base, eta):
        v, w = desired_body_twist(self.axes, zeta_base, eta)
        return _scale_to_limits(np.array([v[0], w[2]]), np.array([self.max_speed, self.max_turn_rate]))

    def twist(self, u, eta):
        return np.array([u[0], 0.0, 0.0]), np.array([0.0, 0.0, u[1]])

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

    def __post_init__(self):
        _check_positive("track", self.track)
        _check_positive("max_wheel_speed", self.max_wheel_speed)

    def wheel_speeds(self, v: float, w: float) -> np.ndarray:
        return np.array([v - w * self.track / 2, v + w * self.track / 2])

    def body_speeds(self, v1: float, v2: float) -> tuple[float, float]:
        return (v1 + v2) / 2, (v2 - v1) / self.track

    def turning_radius(self, v1: float, v2: float) -> float:
        """Signed radius [m] of the path of the axle centre (inf when going straight)."""
        if v2 == v1:
            return math.inf
        return self.track / 2 * (v1 + v2) / (v2 - v1)

    def command(self, zeta_base, eta):
        v, w = desired_body_twist(self.axes, zeta_base, eta)
        return _scale_to_limits(self.wheel_speeds(v[0], w[2]), np.full(2, self.max_wheel_speed))

    def actuator_limits(self):
        return np.full(2, self.max_wheel_speed)

    def twist(self, u, eta):
        v, w = self.body_speeds(u[0], u[1])
        return np.array([v, 0.0, 0.0]), np.array([0.0, 0.0, w])


@dataclass
class CarLike(BaseModel):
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
    steering: float = field(default=0.0, init=False)

    def __post_init__(self):
        for n in ("wheelbase", "max_speed", "max_steering", "max_steering_rate", "min_speed"):
            _check_positive(n, getattr(self, n))

    def reset(self):
        self.steering = 0.0

    def actuator_limits(self):
        return np.array([self.max_speed, self.max_steering])

    def command(self, zeta_base, eta):
        v, w = desired_body_twist(self.axes, zeta_base, eta)
        speed = float(np.clip(v[0], -self.max_speed, self.max_speed))
        if abs(speed) > self.min_speed:
            alpha = math.atan(self.wheelbase * w[2] / speed)
        else:
            alpha = self.steering
        return np.array([speed, float(np.clip(alpha, -self.max_steering, self.max_steering))])

    def step(self, u, dt):
        change = np.clip(u[1] - self.steering, -self.max_steering_rate * dt, self.max_steering_rate * dt)
        self.steering += float(change)

    def twist(self, u, eta):
        return np.array([u[0], 0.0, 0.0]), np.array([0.0, 0.0, u[0] * math.tan(self.steering) / self.wheelbase])

    def constraints(self, eta):
        th, a, L = eta[5], self.steering, self.wheelbase
        return np.array(
            [[math.sin(th), -math.cos(th), 0.0, 0.0], [math.sin(th + a), -math.cos(th + a), -L * math.cos(a), 0.0]]
        )


class ThrusterVehicle(BaseModel):
    """Redundant vehicle: more thrusters than controlled DOF.

    Each thruster ``i`` at body position ``p_i`` [m] pushing along the unit vector ``d_i`` gives
    the column ``[d_i; p_i x d_i]`` of the 6 x n thruster configuration matrix ``B`` (forces [N],
    torques [N m] per unit command). The controlled DOF select rows of ``B`` (``x, y, z`` forces,
    ``yaw`` torque). At the velocity level each DOF is a linear damper, ``tau = D nu``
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
            if a not in ("yaw", "pitch", "roll", "x", "y", "z"):
                raise InvalidArgumentError(f"thruster vehicles control yaw, pitch, roll, x, y, z; axis {a!r} is not one of them")
        if len(thrusters) <= len(self.axes):
            raise InvalidArgumentError(
                f"a redundant vehicle needs more thrusters ({len(thrusters)}) than controlled DOF ({len(self.axes)})"
            )
        self.actuator_names = tuple(t[0] for t in thrusters)
        cols = []
        for name, pos, direction in thrusters:
            d = _as_array(direction, f"thruster {name!r} direction")
            if d.shape != (3,) or not np.isfinite(d).all() or norm(d) < 1e-9:
                raise InvalidArgumentError(f"thruster {name!r}: direction must be a non-zero 3-vector")
            d = d / norm(d)
            p = _as_array(pos, f"thruster {name!r} position")
            if p.shape != (3,) or not np.isfinite(p).all():
                raise InvalidArgumentError(f"thruster {name!r}: position must be a finite 3-vector")
            cols.append(np.concatenate([d, np.cross(p, d)]))
        self.B_full = np.array(cols).T  # 6 x n
        self.rows = [{"x": 0, "y": 1, "z": 2, "roll": 3, "pitch": 4, "yaw": 5}[a] for a in self.axes]
        self.B = self.B_full[self.rows]
        self.damping = np.full(len(self.axes), 40.0) if damping is None else _as_array(damping, "damping")
        if self.damping.shape != (len(self.axes),) or not np.all(self.damping > 0) or not np.isfinite(self.damping).all():
            raise InvalidArgumentError(f"damping: expected {len(self.axes)} positive values, one per controlled DOF")
        self.weights = np.ones(len(thrusters)) if weights is None else _as_array(weights, "weights")
        if self.weights.shape != (len(thrusters),) or not np.all(self.weights > 0) or not np.isfinite(self.weights).all():
            raise InvalidArgumentError(f"weights: expected {len(thrusters)} positive values, one per thruster")
        self.max_thrust = _check_positive("max_thrust", max_thrust)
        self.healthy = np.ones(len(thrusters), dtype=bool)
        self._update_allocation()
        if np.linalg.matrix_rank(self.B) < len(self.axes):
            raise InvalidArgumentError("the thrusters cannot actuate every controlled DOF (B has too low a rank)")

    def _update_allocation(self):
        Winv = np.diag(np.where(self.healthy, 1.0 / self.weights, 0.0))
        self.allocation = matmul(matmul(Winv, self.B.T), pinv(matmul(matmul(self.B, Winv), self.B.T)))

    def reset(self):
        self.healthy[:] = True
        self._update_allocation()

    def fail(self, index: int) -> None:
        """Thruster ``index`` stops; the allocation is redone over the remaining ones."""
        if not 0 <= index < len(self.healthy):
            raise InvalidArgumentError(f"thruster index {index} out of range (0 to {len(self.healthy) - 1})")
        self.healthy[index] = False
        self._update_allocation()

    def allocate(self, tau: np.ndarray) -> np.ndarray:
        """Thruster commands for the generalised force tau (controlled rows), saturated."""
        u = matvec(self.allocation, tau)
        return _scale_to_limits(u, np.full(len(u), self.max_thrust))

    def actuator_limits(self):
        return np.full(len(self.actuator_names), self.max_thrust)

    def generalized_force(self, u: np.ndarray) -> np.ndarray:
        return matvec(self.B, np.asarray(u) * self.healthy)

    def command(self, zeta_base, eta):
        v, w = desired_body_twist(self.axes, zeta_base, eta)
        # Body velocities: the roll, pitch and yaw rows of B are torques about the body axes, so
        # their velocities are the body rates (p, q, r).
        nu = np.array([{"x": v[0], "y": v[1], "z": v[2], "roll": w[0], "pitch": w[1], "yaw": w[2]}[a] for a in self.axes])
        return self.allocate(self.damping * nu)

    def twist(self, u, eta):
        nu = self.generalized_force(u) / self.damping
        v, w = np.zeros(3), np.zeros(3)
        for a, value in zip(self.axes, nu):
            if a in ("roll", "pitch", "yaw"):
                w[("roll", "pitch", "yaw").index(a)] = value
            else:
                v["xyz".index(a)] = value
        return v, w


from kinstack.thruster_layouts import THRUSTER_LAYOUTS  # noqa: E402 (kinstack.bases' name since 0.1)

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
