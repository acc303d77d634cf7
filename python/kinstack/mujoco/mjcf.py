"""Robots written for MuJoCo: ``Robot.from_mjcf(path, tip, base=...)``.

MuJoCo compiles the MJCF file (includes, defaults, ``euler``/``axisangle``/``xyaxes``
orientations and the compiler's angle units all resolved by MuJoCo itself); kinstack reads the
compiled body tree from the root body to ``tip``: each body's placement in its parent
(``body_pos``, ``body_quat``) and each joint's position and axis in its body (``jnt_pos``,
``jnt_axis``). They become the URDF kinstack's loader reads: a joint at ``jnt_pos`` in its body
turns the body about (or slides it along) its axis through that point, which URDF writes as the
joint's origin at the point and a fixed joint back to the body's frame. Several joints in one
body follow one another through intermediate links. A free joint on the root body is the
floating base (kinstack's virtual base joints, ``base``); ball joints and free joints further
down are refused with a named error. Links are named after the bodies, so ``frame_pose(...,
"body")`` is MuJoCo's body frame.
"""

from __future__ import annotations


from pathlib import Path

import numpy as np

from kinstack._core import InvalidArgumentError
from kinstack.mujoco.model import _mujoco


def _rpy(q) -> tuple:
    """URDF's roll, pitch, yaw (R = Rz Ry Rx) of the unit quaternion (w, x, y, z)."""
    from kinstack.geometry import rpy_from_rotation

    mj = _mujoco()
    R = np.zeros(9)
    mj.mju_quat2Mat(R, np.asarray(q, dtype=float))
    return tuple(rpy_from_rotation(R.reshape(3, 3)))


def _num(x) -> str:
    return repr(float(x))  # the shortest text that reads back as the same double


def _origin(pos, quat=(1.0, 0.0, 0.0, 0.0)) -> str:
    r = _rpy(quat)
    return f'<origin xyz="{_num(pos[0])} {_num(pos[1])} {_num(pos[2])}" rpy="{_num(r[0])} {_num(r[1])} {_num(r[2])}"/>'


def _chain(mj, model, tip: str, path: Path) -> list[int]:
    tip_id = mj.mj_name2id(model, mj.mjtObj.mjOBJ_BODY, tip)
    if tip_id < 0:
        names = [mj.mj_id2name(model, mj.mjtObj.mjOBJ_BODY, b) for b in range(1, model.nbody)]
        raise InvalidArgumentError(f"{path}: no body {tip!r}; its bodies: {', '.join(n for n in names if n)}")
    chain = [tip_id]
    while model.body_parentid[chain[-1]] != 0:
        chain.append(int(model.body_parentid[chain[-1]]))
    return chain[::-1]


def _name(mj, model, b: int) -> str:
    return mj.mj_id2name(model, mj.mjtObj.mjOBJ_BODY, b) or f"body{b}"


def urdf_of_mjcf(path, tip: str) -> tuple[str, bool, np.ndarray]:
    """The URDF text of the chain from the MJCF file's root body to ``tip``, whether its root
    body has a free joint (a floating base), and the root body's placement in the world (4 x 4;
    the mount of a fixed root)."""
    mj = _mujoco()
    path = Path(path)
    try:
        model = mj.MjModel.from_xml_path(str(path))
    except Exception as e:  # MuJoCo raises ValueError with its parser's or compiler's message
        raise InvalidArgumentError(f"{path}: MuJoCo cannot load the MJCF file: {e}") from None
    chain = _chain(mj, model, tip, path)
    lines = [f'<robot name="{path.stem}">']
    floating = False
    parent = None
    for b in chain:
        name = _name(mj, model, b)
        joints = [j for j in range(model.njnt) if model.jnt_bodyid[j] == b]
        free = [j for j in joints if int(model.jnt_type[j]) == int(mj.mjtJoint.mjJNT_FREE)]
        if free and parent is not None:
            raise InvalidArgumentError(f"{path}: body {name!r} has a free joint below the root; only the root may float")
        if free:
            floating, joints = True, []
        _link(lines, name, model, b)
        if parent is None:
            parent = name
            continue
        parent = _joints(lines, mj, model, path, parent, name, b, joints)
    lines.append("</robot>")
    R = np.zeros(9)
    mj.mju_quat2Mat(R, np.asarray(model.body_quat[chain[0]], dtype=float))
    placement = np.eye(4)
    placement[:3, :3], placement[:3, 3] = R.reshape(3, 3), model.body_pos[chain[0]]
    return "\n".join(lines), floating, placement


def _link(lines, name, model, b) -> None:
    m = float(model.body_mass[b])
    if m > 0:
        i = model.body_inertia[b]
        ipos = model.body_ipos[b]
        lines.append(f'  <link name="{name}"><inertial>{_origin(ipos, model.body_iquat[b])}<mass value="{_num(m)}"/>'
                     f'<inertia ixx="{_num(i[0])}" ixy="0" ixz="0" iyy="{_num(i[1])}" iyz="0" izz="{_num(i[2])}"/></inertial></link>')
    else:
        lines.append(f'  <link name="{name}"/>')


def _joints(lines, mj, model, path, parent: str, name: str, b: int, joints: list) -> str:
    """The URDF joints that place body ``b`` (``name``) in ``parent``: its placement, then each
    of its joints about its point, then back to the body's frame."""
    pos, quat = model.body_pos[b], model.body_quat[b]
    if not joints:
        lines.append(f'  <joint name="{name}_fixed" type="fixed"><parent link="{parent}"/><child link="{name}"/>'
                     f'{_origin(pos, quat)}</joint>')
        return name
    here, frame = parent, (pos, quat)  # the body's frame in `here` before its joints move it
    for k, j in enumerate(joints):
        kind = int(model.jnt_type[j])
        hinge, slide = int(mj.mjtJoint.mjJNT_HINGE), int(mj.mjtJoint.mjJNT_SLIDE)
        jname = mj.mj_id2name(model, mj.mjtObj.mjOBJ_JOINT, j) or f"{name}_joint{k}"
        if kind not in (hinge, slide):
            raise InvalidArgumentError(f"{path}: joint {jname!r} of body {name!r} is a ball joint; kinstack's chains "
                                       "take hinge and slide joints")
        # The joint's point and axis in the body frame (MuJoCo), as a URDF joint origin at that
        # point (in the body's unmoved frame) and an axis.
        p, a = model.jnt_pos[j], model.jnt_axis[j]
        R = np.zeros(9)
        mj.mju_quat2Mat(R, np.asarray(frame[1], dtype=float))
        R = R.reshape(3, 3)
        at = np.asarray(frame[0]) + R @ p
        child = f"{name}__{jname}" if k < len(joints) - 1 or np.any(p != 0) else name
        lines.append(f'  <link name="{child}"/>' if child != name else "")
        urdf_kind = "prismatic" if kind == slide else (
            "revolute" if model.jnt_limited[j] else "continuous")
        limit = ""
        if model.jnt_limited[j] or urdf_kind == "prismatic":
            lo, hi = (model.jnt_range[j] if model.jnt_limited[j] else (-1e9, 1e9))
            effort = float(np.max(np.abs(model.jnt_actfrcrange[j]))) if model.jnt_actfrclimited[j] else 0.0
            limit = f'<limit lower="{_num(lo)}" upper="{_num(hi)}" effort="{_num(effort)}" velocity="0"/>'
        lines.append(f'  <joint name="{jname}" type="{urdf_kind}"><parent link="{here}"/><child link="{child}"/>'
                     f'{_origin(at, frame[1])}<axis xyz="{_num(a[0])} {_num(a[1])} {_num(a[2])}"/>{limit}</joint>')
        here, frame = child, (-p, (1.0, 0.0, 0.0, 0.0))  # the next joint and the body from this joint's point
        if child == name:
            return name
    lines.append(f'  <joint name="{name}_frame" type="fixed"><parent link="{here}"/><child link="{name}"/>'
                 f'{_origin(frame[0])}</joint>')
    return name


def robot_from_mjcf(path, tip: str, base=None, root=None):
    """A :class:`kinstack.Robot` from an MJCF file (see the module's description). ``base``: the
    base preset or axes (default: ``"floating"`` when the root body has a free joint, else
    ``"fixed"``)."""
    from kinstack._core import Robot

    text, floating, placement = urdf_of_mjcf(path, tip)
    # A floating root's frame is the base frame; a fixed one sits where MuJoCo places it in the world.
    mount = None if floating else placement
    robot = Robot.from_urdf_string(text, tip, root=root, base=base if base is not None else ("floating" if floating else "fixed"),
                                   mount=mount)
    robot.mjcf_path = str(Path(path).resolve())
    return robot



