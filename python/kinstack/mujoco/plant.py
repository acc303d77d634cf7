"""The MuJoCo plant of the closed loop (``kinstack::sim::ClosedLoop`` through
``kinstack._core.sim.EnginePlant``, all in C++): per control step, the base model's command (its
allocation) and the arm's joint rates become MuJoCo's actuator controls; per plant step
(``kinstack::sim::EngineStepper``), the water's forces, one ``mj_step``, MuJoCo's contact sensors
and the measured state in kinstack's conventions.

State: ``eta = [x, y, z, roll, pitch, yaw]`` of the URDF's root link (the free joint's position
and the Z-Y-X angles of its quaternion, the yaw unwrapped to stay continuous), ``q`` the
controller's joints from ``qpos``.
"""

from __future__ import annotations

import numpy as np

from kinstack._core import InvalidArgumentError
from kinstack.dynamics import kinematic_model, water_current
from kinstack.mujoco.model import RobotScene, _mujoco


def _planar_qpos(scene: RobotScene) -> int:
    """The qpos address of a planar base's joints (x, then y, then yaw)."""
    mj = _mujoco()
    return int(scene.model.jnt_qposadr[mj.mj_name2id(scene.model, mj.mjtObj.mjOBJ_JOINT, "kinstack_x")])


def set_state(scene: RobotScene, qpos, eta, q) -> None:
    """MuJoCo's qpos for kinstack's state (eta, q): a planar base's x, y, yaw, a free base's
    position and the quaternion of R = Rz(yaw) Ry(pitch) Rx(roll), the controller's joints."""
    mj = _mujoco()
    if scene.planar:
        a = _planar_qpos(scene)
        qpos[a:a + 3] = np.asarray(eta)[[0, 1, 5]]
    elif scene.free:
        from kinstack.geometry import rotation_rpy

        quat = np.zeros(4)
        mj.mju_mat2Quat(quat, rotation_rpy(*eta[3:]).reshape(9))
        qpos[:3], qpos[3:7] = eta[:3], quat
    qpos[scene.joint_qpos] = q


# MuJoCo's warnings (a diverged step): collected here, where MuJoCo's own handler would append
# them to MUJOCO_LOG.TXT in the working folder, and raised as the run's error.
_WARNINGS: list[str] = []
_WARNED = np.zeros(1)  # set by the handler; the C++ steps stop at once when it is (EngineState.warned)


def _collect_warning(message) -> None:
    _WARNINGS.append(str(message).strip())
    _WARNED[0] = 1.0


def _capture_warnings(mj) -> None:
    if mj.get_mju_user_warning() is not _collect_warning:
        mj.set_mju_user_warning(_collect_warning)


def _step_address(mj) -> int:
    """The address of MuJoCo's C function mj_step, in the library the mujoco package loaded."""
    import ctypes
    from pathlib import Path

    libs = sorted(Path(mj.__file__).parent.glob("libmujoco.so*")) + sorted(Path(mj.__file__).parent.glob("libmujoco*.dylib"))
    if not libs:
        raise InvalidArgumentError(f"cannot find MuJoCo's shared library beside {mj.__file__}")
    return ctypes.cast(ctypes.CDLL(str(libs[0])).mj_step, ctypes.c_void_p).value


class MujocoPlant:
    """The whole robot in MuJoCo, as the closed loop's plant (``command``/``advance``, the
    protocol of ``kinstack._core.sim.PythonRobotPlant``).

    Args:
        scene: the :class:`kinstack.mujoco.RobotScene` (:func:`kinstack.mujoco.build_scene`).
        robot: the :class:`kinstack.Robot` the controller runs (its base axes and joints).
        base: the base model; its ``command`` turns the base part of zeta into the actuator
            commands (thrusts [N] of a thruster vehicle, body velocities of the others), its
            ``twist`` gives the body twist an autopilot tracks; a failed thruster gets no thrust.
        eta0, q0: the initial state.
    """

    def __init__(self, scene: RobotScene, robot, base, eta0, q0):
        mj = _mujoco()
        _capture_warnings(mj)
        self.mj, self.scene, self.robot = mj, scene, robot
        self.base = kinematic_model(base)
        self.current = scene.options.water_current or water_current(base)
        self.model = scene.model
        self.data = mj.MjData(self.model)
        self.n_base = len(robot.base_axes)
        self.n_actuators = len(self.base.actuator_names)
        self._thruster = scene.kind == "thrusters"
        self.loop_seconds = 0.0  # wall time of the closed loop's runs over this plant (kinstack.sim adds it up)
        self._reset(np.asarray(eta0, dtype=float), np.asarray(q0, dtype=float))

    def _reset(self, eta0, q0) -> None:
        mj, d, s = self.mj, self.data, self.scene
        mj.mj_resetData(self.model, d)
        if q0.shape != (len(s.joint_qpos),):
            raise InvalidArgumentError(f"q0: expected {len(s.joint_qpos)} joints, received shape {q0.shape}")
        if eta0.shape != (6,) or not np.isfinite(eta0).all() or not np.isfinite(q0).all():
            raise InvalidArgumentError(f"eta0 and q0 must be finite, eta0 of shape (6,); received {eta0.shape}")
        set_state(s, d.qpos, eta0, q0)
        mj.mj_forward(self.model, d)
        self.stepper = self._stepper(eta0)
        self._native = self.native()

    def _planar_qpos(self) -> int:
        return _planar_qpos(self.scene)

    def _stepper(self, eta0):
        """The C++ steps (kinstack._core.sim.EngineStepper) over this model and data."""
        from kinstack._core import sim as _sim

        s, m, d = self.scene, self.model, self.data
        forces = _sim.VehicleForces()
        forces.water = bool(s.water)
        forces.linear, forces.quadratic = s.damping_linear, s.damping_quadratic
        forces.center_of_mass = np.asarray(m.body_ipos[s.vehicle], dtype=float)
        if self.current is not None:
            forces.current = self.current.native
        if s.kind == "multirotor":
            forces.rotors = self._rotor_loop()
        wrench = d.xfrc_applied[s.vehicle] if s.free else None
        sensors = [(found, dist) for _, _, found, dist in s.contact_sensors]
        _WARNINGS.clear()
        _WARNED[0] = 0.0
        stepper = _sim.EngineStepper(_step_address(self.mj), m, d, m._address, d._address, d.qpos, d.qvel, wrench,
                                  d.sensordata if m.nsensordata else None,
                                  self._planar_qpos() if s.planar else 0 if s.free else -1, 0 if s.free else -1, s.planar,
                                  [int(a) for a in s.joint_qpos], forces, sensors, eta0, _WARNED,
                                  d.actuator_force if m.nu else None, d.ctrl if m.nu else None)
        stepper.set_yaw(float(eta0[5]))
        return stepper

    def _rotor_loop(self):
        """The multirotor's flight controller (kinstack._core.sim.RotorLoop) over this model."""
        from kinstack._core import sim as _sim

        from kinstack.mujoco.model import rotor_mixer

        s, m = self.scene, self.model
        core = self.base
        loop = _sim.RotorLoop()
        loop.enabled = True
        loop.ctrl = [int(a) for a in s.base_actuators]
        loop.mixer = rotor_mixer(s.options)
        loop.max_thrust = float(m.actuator_ctrlrange[s.base_actuators[0], 1])
        loop.mass = float(m.body_subtreemass[s.vehicle])
        loop.gravity = float(np.linalg.norm(m.opt.gravity))
        loop.velocity_time_constant = float(core.velocity_time_constant)
        loop.integral_time = 4.0 * loop.velocity_time_constant  # (the PI's zero a quarter of the loop's bandwidth)
        loop.attitude_integral_time = 4.0 / s.options.attitude_frequency  # (the PID stays stable above 1 / (2 w))
        loop.max_tilt = float(core.max_tilt)
        # the yaw-rate loop's gain: the vehicle's yaw inertia over half the attitude loop's period
        loop.yaw_gain = float(2.0 * m.body_inertia[s.vehicle][2] * s.options.attitude_frequency)
        loop.kp, loop.kd = s.attitude_gains[:, 0], s.attitude_gains[:, 1]
        return loop

    def native(self):
        """The plant the C++ loop steps (``kinstack._core.sim.EnginePlant``): the base model's C++
        plant (or the adapter of a model written in Python) for its commands, this stepper for the
        plant steps. Built again after an event, which may have rebuilt the base model's plant."""
        from kinstack._core import sim as _sim
        from kinstack.bases import loop_plant

        s, d = self.scene, self.data
        mapping = np.zeros((0, 0))
        if s.kind == "fixed":
            drive, plant, base_ids, dof = "none", None, [], []
        elif s.wheel_map is not None:  # wheel speeds from the commands
            drive, plant, base_ids, dof, mapping = "linear", loop_plant(self.base), list(s.base_actuators), [], s.wheel_map
        elif self._thruster:
            drive, plant, base_ids, dof = "thrusters", loop_plant(self.base), list(s.base_actuators), []
        elif s.kind == "multirotor":  # its set-points go to the stepper's flight controller, which flies the rotors
            drive, plant, base_ids, dof = "rotors", loop_plant(self.base), list(s.base_actuators), []
        else:
            drive, plant, base_ids, dof = "base_twist", loop_plant(self.base), list(s.base_actuators), list(s.autopilot_dof)
        return _sim.EnginePlant(self.stepper, plant, drive, [int(a) for a in s.arm_actuators], [int(a) for a in base_ids],
                             [int(k) for k in dof], np.asarray(mapping, dtype=float), d.ctrl,
                             np.asarray(s.options.thruster_velocity_gain, dtype=float))

    # -- the plant's two steps (in C++: EnginePlant) ------------------------------------
    def command(self, zeta, eta, q) -> np.ndarray:
        """The base model's commands for zeta's base part (the loop's actuator series); MuJoCo's
        controls get the arm's joint rates and the thrusts or the autopilot's velocities."""
        return np.asarray(self._native.command(np.asarray(zeta, float), np.asarray(eta, float), np.asarray(q, float)))

    def advance(self, u, dt: float, states) -> None:
        """``len(states)`` MuJoCo steps (the model's timestep must be dt); row s of ``states``
        receives [eta, q] after step s. MuJoCo's warnings (a diverged step) are errors."""
        if abs(self.model.opt.timestep - dt) > 1e-12 * max(1.0, dt):
            raise InvalidArgumentError(f"the MuJoCo model steps {self.model.opt.timestep} s, the loop {dt} s")
        try:
            self._native.advance(np.zeros(self.n_actuators) if u is None else np.asarray(u, float), dt, states)
        finally:
            self.raise_warnings()

    # -- what the run saw -----------------------------------------------------------------
    @property
    def time(self) -> float:
        """The simulated time [s]."""
        return self.stepper.time

    def eta(self) -> np.ndarray:
        """[x, y, z, roll, pitch, yaw] of the base from qpos (the yaw continuous across +-pi)."""
        return np.asarray(self.stepper.eta())

    def peak_efforts(self) -> dict:
        """The largest actuator force over the run's plant steps: the arm's joint torques [N m]
        (``arm``) and the thrusts [N] or the autopilot's forces [N] and torques [N m] (``base``),
        each the largest over its actuators (None when there are none)."""
        s = self.scene

        force = np.asarray(self.stepper.peak_force)

        def peak(ids):
            return float(force[ids].max()) if len(ids) else None

        return {"arm": peak(s.arm_actuators), "base": peak(s.base_actuators)}

    def joint_efforts(self) -> dict:
        """Each arm joint's servo: its largest torque over the run [N m], its effort limit [N m]
        (None: unlimited) and its gain [N m s/rad]."""
        mj = _mujoco()
        s, m = self.scene, self.model
        force = np.asarray(self.stepper.peak_force)
        out = {}
        for a in s.arm_actuators:
            name = mj.mj_id2name(m, mj.mjtObj.mjOBJ_ACTUATOR, int(a)).removeprefix("servo:")
            limited = bool(m.actuator_forcelimited[a])
            out[name] = {"peak": float(force[a]), "limit": float(m.actuator_forcerange[a, 1]) if limited else None,
                         "gain": float(m.actuator_gainprm[a, 0])}
        return out

    def contacts(self) -> list[dict]:
        """Every pair of geoms that touched: names, kind (``"robot-obstacle"`` or
        ``"robot-self"``), first time [s], plant steps in contact, deepest penetration [m], and
        ``at_start``: in contact from the first step (the model's geometry, not the run's doing)."""
        dt = float(self.model.opt.timestep)
        out = []
        # (a sensor reads the contacts at the start of the step that counted it: step `first` of
        # the run, 1-based, starts at (first - 1) dt)
        for (names, kind, _, _), (first, steps, depth) in zip(self.scene.contact_sensors, self.stepper.contacts()):
            if steps:
                # in contact from the first step: the model's own geometry (two meshes that touch
                # in the initial pose), not something the run did
                out.append({"geoms": list(names), "kind": kind, "first_time": (first - 1) * dt, "steps": int(steps),
                            "max_penetration": float(depth), "at_start": int(first) == 1})
        return sorted(out, key=lambda e: (e["first_time"], e["geoms"]))

    def raise_warnings(self) -> None:
        """An error naming MuJoCo's warning, if it gave one (a diverged step: MuJoCo resets its
        data then, so the run stops here)."""
        if not _WARNINGS:
            return
        mj, d = self.mj, self.data
        names = {mj.mjtWarning.mjWARN_BADQACC: "the accelerations diverged (an unstable gain or timestep?)",
                 mj.mjtWarning.mjWARN_BADQPOS: "the positions became non-finite",
                 mj.mjtWarning.mjWARN_BADQVEL: "the velocities became non-finite",
                 mj.mjtWarning.mjWARN_CONTACTFULL: "the contact buffer is full",
                 mj.mjtWarning.mjWARN_CNSTRFULL: "the constraint buffer is full"}
        what = [text + ": " for w, text in names.items() if d.warning[int(w)].number > 0][:1]
        message = _WARNINGS[-1]
        _WARNINGS.clear()
        raise InvalidArgumentError(f"MuJoCo at t = {self.time:.4f} s: {''.join(what)}(MuJoCo: {message}); lower "
                                   "mujoco.joint_gain or the damping, or raise simulation.plant_rate")


def contacts_along(scene: RobotScene, eta, q, t) -> list[dict]:
    """MuJoCo's contacts along a recorded trajectory (any run's ``log.eta``, ``log.q``,
    ``log.t``, the kinematic plant's too): the robot posed at each row, MuJoCo's collision
    detection run (``mj_forward``), its contact sensors read. An independent check of the
    clearances that kinstack's own geometry computed for that run (at the rows' times only)."""
    mj = _mujoco()
    m = scene.model
    d = mj.MjData(m)
    eta, q, t = np.asarray(eta, float), np.asarray(q, float), np.asarray(t, float)
    seen = {}
    for k in range(len(t)):
        set_state(scene, d.qpos, eta[k], q[k])
        mj.mj_forward(m, d)
        for i, (names, kind, found, dist) in enumerate(scene.contact_sensors):
            if d.sensordata[found] > 0:
                e = seen.setdefault(i, {"geoms": list(names), "kind": kind, "first_time": float(t[k]), "steps": 0,
                                        "max_penetration": 0.0, "at_start": k == 0})
                e["steps"] += 1
                e["max_penetration"] = max(e["max_penetration"], -float(d.sensordata[dist]))
    return sorted(seen.values(), key=lambda e: (e["first_time"], e["geoms"]))
