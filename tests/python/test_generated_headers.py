"""Generated C++ headers (``kinstack export-model``) on hostile names: whatever a URDF's link and
joint names or its file name hold, the header compiles in every C++ mode (C++11 to C++20, with
``-trigraphs``), runs no code of theirs, and rebuilds the names byte for byte; the function name
refuses keywords, reserved and macro names.

The C++11 and C++14 builds use a stand-in for ``kinstack/robot_model.hpp`` (kinstack itself is
C++17) that records what the generated function builds, so the generated text itself is what is
compiled in the older modes; C++17 and C++20 compile against kinstack's own headers too."""

from __future__ import annotations

import re
import shutil
import subprocess
import sys
from pathlib import Path
from xml.sax.saxutils import quoteattr

import pytest

import kinstack

ROOT = Path(__file__).resolve().parents[2]

# Each one ends a string literal, a comment or a line in some mode, or smuggles a directive.
HOSTILE = [
    'a??/"; int injected = puts("INJECTED CODE RAN"); //',   # ??/ is a backslash under -trigraphs
    'b\\"); puts("INJECTED CODE RAN"); ("',
    'c\r#define kinstack_models int\r',                      # GCC ends a line at a lone CR
    'd\n__attribute__((constructor)) static void f() { puts("INJECTED CODE RAN"); }',
    'e??= ??( ??) ??< ??> ??\' ??! ??- */ /* // \\',
    'f_Gelenk_ü_关节_🤖',
    'g\t\x01\x7f',
]

STUB = r"""
#pragma once
#include <Eigen/Geometry>
#include <string>
#include <utility>
#include <vector>
namespace kinstack {
enum class BaseAxis { Yaw, Pitch, Roll, X, Y, Z };
struct JointModel { enum class Type { Revolute, Prismatic }; std::string name; Type type; Eigen::Isometry3d T_prev_joint;
                    Eigen::Vector3d axis; double lower, upper, max_velocity; };
struct FrameModel { std::string name; int parent_joint; Eigen::Isometry3d T_parent_frame; };
struct RobotModel {
  RobotModel(std::vector<BaseAxis>, const Eigen::Isometry3d&, std::vector<JointModel> j, const Eigen::Isometry3d&,
             std::string r, std::string t, std::vector<FrameModel> f)
      : joints(std::move(j)), root(std::move(r)), tip(std::move(t)), frames(std::move(f)) {}
  std::vector<JointModel> joints; std::string root, tip; std::vector<FrameModel> frames;
};
}  // namespace kinstack
"""

MAIN = r"""
#include <cstdio>
#include <string>
#include "model.hpp"
static void put(const std::string& s) {  // hex, so that any byte survives the trip to Python
  for (unsigned char c : s) std::printf("%02x", c);
  std::printf("\n");
}
int main() {
  const kinstack::RobotModel m = kinstack_models::hostile_model();
  for (const auto& j : m.joints) put(j.name);
  for (const auto& f : m.frames) put(f.name);
  put(m.root);
  put(m.tip);
  return 0;
}
"""


def xml_name(s: str) -> str:
    # Line breaks and tabs as character references: the XML parser would normalise them otherwise.
    return quoteattr(s).replace("\r", "&#13;").replace("\n", "&#10;").replace("\t", "&#9;")


def hostile_urdf() -> tuple[str, list[str], list[str]]:
    links = ["root"] + [f"L{i}{s}" for i, s in enumerate(HOSTILE)]
    joints = [f"J{i}{s}" for i, s in enumerate(HOSTILE)]
    body = "".join(f"<link name={xml_name(x)}/>" for x in links)
    for i, j in enumerate(joints):
        body += (f'<joint name={xml_name(j)} type="revolute"><parent link={xml_name(links[i])}/>'
                 f'<child link={xml_name(links[i + 1])}/><axis xyz="0 0 1"/>'
                 '<limit lower="-1" upper="1" effort="1" velocity="1"/></joint>')
    return f'<robot name="hostile">{body}</robot>', links, joints


def compiler():
    gxx = shutil.which("g++")
    assert gxx, "g++ is needed (scripts/bootstrap.sh installs it)"
    return gxx


@pytest.fixture(scope="module")
def exported(tmp_path_factory):
    """A hostile robot exported by the command line, from a file whose name is hostile too."""
    work = tmp_path_factory.mktemp("hostile")
    xml, links, joints = hostile_urdf()
    robot = kinstack.Robot.from_urdf_string(xml, links[-1])
    assert robot.joint_names == joints  # the names reach the model unchanged
    urdf = work / 'x\r#define kinstack_models int\r__attribute__((constructor)) static void f(){puts("INJECTED CODE RAN");}??=.urdf'
    urdf.write_text(xml)
    header = work / "model.hpp"
    done = subprocess.run([sys.executable, "-m", "kinstack.cli", "export-model", str(urdf), "--tip", links[-1],
                           "--name", "hostile_model", "--out", str(header)], capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    return work, header, robot


def test_comments_and_strings_of_the_header_hold_only_safe_characters(exported):
    _, header, _ = exported
    text = header.read_bytes().decode("ascii")  # no byte above 0x7f anywhere
    for line in text.split("\n"):
        assert "\r" not in line and "??" not in line, repr(line)
        if line.startswith("//"):
            assert re.fullmatch(r"[\x20-\x7e]*", line) and "\\" not in line and "?" not in line, repr(line)
    # Every string literal: letters, digits, '_', ' ' and three-digit octal escapes only.
    for literal in re.findall(r'"((?:[^"\\]|\\.)*)"', text):
        assert re.fullmatch(r"(?:[A-Za-z0-9_ ]|\\[0-7]{3})*", literal), literal


@pytest.mark.build
@pytest.mark.parametrize("std", ["c++11", "c++14", "c++17", "c++20"])
def test_the_hostile_header_compiles_runs_no_injected_code_and_rebuilds_every_name(exported, std, tmp_path):
    work, header, robot = exported
    (tmp_path / "kinstack").mkdir()
    (tmp_path / "kinstack" / "robot_model.hpp").write_text(STUB)
    shutil.copy(header, tmp_path / "model.hpp")
    (tmp_path / "main.cpp").write_text(MAIN)
    program = tmp_path / "main"
    done = subprocess.run([compiler(), f"-std={std}", "-trigraphs", "-Wall", "-I", str(tmp_path), "-I/usr/include/eigen3",
                           str(tmp_path / "main.cpp"), "-o", str(program)], capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr[-3000:]
    run = subprocess.run([str(program)], capture_output=True, timeout=30)
    assert run.returncode == 0 and b"INJECTED" not in run.stdout + run.stderr
    names = [bytes.fromhex(h).decode("utf-8") for h in run.stdout.decode().split()]
    assert names == robot.joint_names + robot.frame_names + [robot.frame_names[0], robot.frame_names[-1]]


@pytest.mark.build
@pytest.mark.parametrize("std", ["c++17", "c++20"])
def test_the_hostile_header_compiles_against_kinstack_itself(exported, std):
    _, header, _ = exported
    done = subprocess.run([compiler(), f"-std={std}", "-trigraphs", "-fsyntax-only", "-x", "c++",
                           "-I", str(ROOT / "cpp" / "include"), "-I/usr/include/eigen3", str(header)],
                          capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr[-3000:]


@pytest.mark.parametrize("name", [
    "sizeof", "union", "NULL", "errno", "assert", "_Pragma", "__LINE__", "EOF", "INFINITY", "linux", "unix", "and",
    "not_eq", "char8_t", "co_await", "concept", "requires", "restrict", "_Foo", "_x", "a__b", "offsetof", "va_arg",
    "stdin", "main", "std", "kinstack", "inf", "joints", "M_PI", "", "2arm", "my-arm", "arm\n", "ü", "a" * 201,
])
def test_function_names_that_some_c_or_cpp_mode_reserves_are_refused(name):
    robot = kinstack.load_robot("youbot")
    with pytest.raises(kinstack.InvalidArgumentError, match="the name must be a C\\+\\+ identifier"):
        kinstack.export_model_header(robot, name)


def test_a_plain_function_name_still_exports():
    robot = kinstack.load_robot("youbot")
    text = kinstack.export_model_header(robot, "youbot_model_v2", "line one\nline ??/ two\\")
    assert "inline kinstack::RobotModel youbot_model_v2()" in text
    assert "// line one\n// line __/ two_\n" in text  # the provenance sanitised, line by line
