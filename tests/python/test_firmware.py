"""The firmware path: a model exported as C++ (no URDF at run time), kinstack::core
built and installed without urdfdom or KDL, a consumer that links kinstack::core alone, and the
same firmware loop cross-compiled for 64-bit ARM and run under qemu, giving the native build's
commands to 1e-12.

The builds are real CMake builds in build/firmware-tests (kept between runs, so a second run only
relinks); the ARM half needs Debian's g++-aarch64-linux-gnu and qemu-user, which
`scripts/bootstrap.sh --test` installs. Missing, it skips on a developer's machine and fails where
KINSTACK_REQUIRE_TEST_DEPS=1 (CI)."""

from __future__ import annotations

import os
import re
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

import kinstack
from kinstack.cli import main as cli

ROOT = Path(__file__).resolve().parents[2]
WORK = ROOT / "build" / "firmware-tests"
TOOLCHAIN = ROOT / "cmake" / "toolchains" / "aarch64-linux-gnu.cmake"
FIRMWARE = ROOT / "examples" / "firmware"


def run(*cmd, **kw):
    done = subprocess.run([str(c) for c in cmd], capture_output=True, text=True, **kw)
    assert done.returncode == 0, f"$ {' '.join(map(str, cmd))}\n{done.stdout[-3000:]}\n{done.stderr[-3000:]}"
    return done.stdout


def require_tools(*tools):
    missing = [t for t in tools if shutil.which(t) is None]
    if missing:
        message = f"{', '.join(missing)} not installed (scripts/bootstrap.sh --test installs g++-aarch64-linux-gnu, qemu-user)"
        if os.environ.get("KINSTACK_REQUIRE_TEST_DEPS") == "1":
            pytest.fail(message, pytrace=False)
        pytest.skip(message)


def build_core(name, *options):
    """Configures, builds and installs kinstack::core alone (KINSTACK_WITH_URDF=OFF, KINSTACK_WITH_SIM=OFF);
    returns the prefix."""
    build, prefix = WORK / name / "build", WORK / name / "prefix"
    run("cmake", "-S", ROOT, "-B", build, "-DCMAKE_BUILD_TYPE=Release", "-DKINSTACK_WITH_URDF=OFF", "-DKINSTACK_WITH_SIM=OFF",
        "-DKINSTACK_BUILD_TESTS=OFF", "-DKINSTACK_BUILD_EXAMPLES=OFF", *options)
    log = run("cmake", "--build", build, "-j2")
    run("cmake", "--install", build, "--prefix", prefix)
    # find_package leaves <Package>_DIR in the cache: none for KDL or urdfdom.
    assert not re.search(r"^\w*(kdl|urdfdom)\w*_DIR", (build / "CMakeCache.txt").read_text(), re.I | re.M), \
        "the URDF-free build looked for KDL or urdfdom"
    return prefix, log


def build_firmware(name, prefix, *options):
    """Builds examples/firmware as an outside consumer of the installed package; returns the program."""
    build = WORK / name / "firmware"
    run("cmake", "-S", FIRMWARE, "-B", build, "-DCMAKE_BUILD_TYPE=Release", f"-DCMAKE_PREFIX_PATH={prefix}",
        "-DCMAKE_EXPORT_COMPILE_COMMANDS=ON", *options)
    run("cmake", "--build", build)
    return build / "firmware_loop"


def link_line(build: Path) -> str:
    """The consumer's link command: link.txt with Makefiles, its statement in build.ninja with Ninja."""
    link = build / "CMakeFiles" / "firmware_loop.dir" / "link.txt"
    if link.is_file():
        return link.read_text()
    return "\n".join(line for line in (build / "build.ninja").read_text().splitlines()
                     if line.startswith(("build firmware_loop:", "  LINK_")))


def commands(output: str) -> np.ndarray:
    rows = [line.split() for line in output.splitlines() if line and not line.startswith("#")]
    return np.array(rows, dtype=float)


def test_the_shipped_firmware_model_is_what_export_model_writes(tmp_path):
    out = tmp_path / "girona500_arm_model.hpp"
    assert cli(["export-model", "girona500_arm", "--tip", "ee", "--base", "girona500", "--name", "girona500_arm",
                "--out", str(out)]) == 0
    assert out.read_text() == (FIRMWARE / "girona500_arm_model.hpp").read_text(), \
        "examples/firmware/girona500_arm_model.hpp is stale: regenerate it with the command in its header"


def test_export_model_header_states_every_number_exactly_and_refuses_bad_names():
    robot = kinstack.load_robot("youbot")
    text = kinstack.export_model_header(robot, "youbot", "from a test")
    assert "inline kinstack::RobotModel youbot()" in text and "// from a test" in text
    assert "kinstack_models" in text and "BaseAxis::Yaw, BaseAxis::X, BaseAxis::Y" in text
    for name in robot.joint_names + robot.frame_names:
        assert f'"{name}"' in text
    # 17 significant digits: each literal parses back to the double it came from.
    literals = re.findall(r"-?\d+\.\d+(?:e[-+]\d+)?", text)
    assert literals and all(float(repr(float(x))) == float(x) for x in literals)
    for bad in ("", "2arm", "my-arm", "class"):
        with pytest.raises(kinstack.InvalidArgumentError, match="C\\+\\+ identifier"):
            kinstack.export_model_header(robot, bad)


def test_export_model_cli_names_a_missing_link(tmp_path, capsys):
    assert cli(["export-model", "arm7", "--tip", "hand", "--out", str(tmp_path / "x.hpp")]) == 1
    assert "hand" in capsys.readouterr().err
    assert not (tmp_path / "x.hpp").exists()


@pytest.mark.build
def test_core_without_urdf_builds_natively_and_for_arm_and_the_firmware_loop_gives_the_same_commands():
    require_tools("aarch64-linux-gnu-g++", "qemu-aarch64")
    native_prefix, _ = build_core("native")
    arm_prefix, _ = build_core("aarch64", f"-DCMAKE_TOOLCHAIN_FILE={TOOLCHAIN}")
    for prefix in (native_prefix, arm_prefix):
        assert (prefix / "include" / "kinstack" / "task_priority.hpp").is_file()
        libs = sorted(p.name for p in (prefix / "lib").iterdir() if p.name.startswith("libkinstack"))
        assert libs and all(name.startswith("libkinstack_core") for name in libs), libs

    native = build_firmware("native", native_prefix)
    arm = build_firmware("aarch64", arm_prefix, f"-DCMAKE_TOOLCHAIN_FILE={TOOLCHAIN}")
    assert "ARM aarch64" in run("file", arm), "the cross build did not produce an ARM program"
    # The consumer's compile and link lines: Eigen and kinstack's headers, libkinstack_core only.
    for build in (native.parent, arm.parent):
        lines = (build / "compile_commands.json").read_text() + link_line(build)
        assert not re.search(r"kdl|urdf", lines, re.I), lines
        assert "-fno-exceptions" in lines

    env = dict(os.environ, LD_LIBRARY_PATH=str(native_prefix / "lib"))
    native_out = run(native, env=env)
    arm_out = run("qemu-aarch64", "-L", "/usr/aarch64-linux-gnu", arm,
                  env=dict(os.environ, LD_LIBRARY_PATH=str(arm_prefix / "lib")))
    a, b = commands(native_out), commands(arm_out)
    assert a.shape == b.shape and a.shape[0] == 60 and a.shape[1] == 1 + 8  # cycle, then zeta
    np.testing.assert_array_equal(a[:, 0], b[:, 0])
    assert np.max(np.abs(a[:, 1:] - b[:, 1:]) / np.maximum(1.0, np.abs(a[:, 1:]))) <= 1e-12
    assert np.abs(a[:, 1:]).max() > 0.1  # the commands are not all zero
    # The loop reached its goal past the obstacle on both.
    for out in (native_out, arm_out):
        final = re.search(r"final position error (\S+) m, minimum obstacle clearance (\S+) m", out)
        assert final and float(final.group(1)) < 1e-3 and float(final.group(2)) > 0
