"""Thruster layouts of the shipped robots: for each, the thrusters' (name, position [m] in the
body frame, unit direction in the body frame). The one place these numbers are written:
:class:`kinstack.bases.ThrusterVehicle` allocates over them (``[base] layout = "..."``) and
``urdf/generate.py`` places the thruster links of the URDFs at them (it loads this file by path,
so it imports nothing)."""

_S = 0.7071067811865476
THRUSTER_LAYOUTS = {
    "bluerov2_alpha": [
        ("thruster_hfl", (0.156, -0.111, 0.0), (_S, _S, 0.0)),
        ("thruster_hfr", (0.156, 0.111, 0.0), (_S, -_S, 0.0)),
        ("thruster_hrl", (-0.156, -0.111, 0.0), (_S, -_S, 0.0)),
        ("thruster_hrr", (-0.156, 0.111, 0.0), (_S, _S, 0.0)),
        ("thruster_vfl", (0.12, -0.218, -0.06), (0.0, 0.0, 1.0)),
        ("thruster_vfr", (0.12, 0.218, -0.06), (0.0, 0.0, 1.0)),
        ("thruster_vrl", (-0.12, -0.218, -0.06), (0.0, 0.0, 1.0)),
        ("thruster_vrr", (-0.12, 0.218, -0.06), (0.0, 0.0, 1.0)),
    ],
    "thruster_auv_arm": [
        ("thruster_hfl", (0.5, 0.3, 0.0), (_S, -_S, 0.0)),
        ("thruster_hfr", (0.5, -0.3, 0.0), (_S, _S, 0.0)),
        ("thruster_hrl", (-0.5, 0.3, 0.0), (_S, _S, 0.0)),
        ("thruster_hrr", (-0.5, -0.3, 0.0), (_S, -_S, 0.0)),
        ("thruster_vfl", (0.4, 0.25, -0.1), (0.0, 0.0, 1.0)),
        ("thruster_vfr", (0.4, -0.25, -0.1), (0.0, 0.0, 1.0)),
        ("thruster_vrl", (-0.4, 0.25, -0.1), (0.0, 0.0, 1.0)),
        ("thruster_vrr", (-0.4, -0.25, -0.1), (0.0, 0.0, 1.0)),
    ],
}
