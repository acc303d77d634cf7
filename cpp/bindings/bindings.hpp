// Helpers shared by the binding files: numpy arrays in, checked against the
// expected shape, with kinstack's error messages.
#pragma once

#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <Eigen/Core>
#include <string>

#include "kinstack/kinstack.hpp"

namespace kinstack {
namespace bindings {

namespace py = pybind11;

using Array = py::array_t<double, py::array::c_style | py::array::forcecast>;
using VectorMap = Eigen::Map<const Eigen::VectorXd>;
using RowMatrixXd = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using MatrixMap = Eigen::Map<const RowMatrixXd>;

std::string shapeString(const py::array& a);

/// A 1-D view of `a`; ShapeError unless its shape is (expected,)
/// (expected < 0: any length).
VectorMap vectorView(const Array& a, const char* what, Eigen::Index expected);

/// A 2-D view of `a`; ShapeError unless its shape is (rows, cols) (negative:
/// any size in that dimension).
MatrixMap matrixView(const Array& a, const char* what, Eigen::Index rows, Eigen::Index cols);

/// Views of a state (eta, q) for `model`, with ShapeError naming the wrong one.
struct StateView {
  VectorMap eta, q;
};
inline StateView stateView(const RobotModel& model, const Array& eta, const Array& q) {
  return {vectorView(eta, "eta", 6), vectorView(q, "q", model.nJoints())};
}

/// Base axes from a preset name or a sequence of axis names.
std::vector<BaseAxis> parseBase(const py::object& base);

void registerErrors(py::module_& m);
void bindRobot(py::module_& m);
void bindTasks(py::module_& m);
void bindController(py::module_& m);

/// Eigen copies of a numpy input, with kinstack's shape messages.
Eigen::Vector3d vector3(const py::object& obj, const char* what);
Eigen::VectorXd vectorX(const py::object& obj, const char* what, Eigen::Index expected);
Eigen::MatrixXd matrixX(const py::object& obj, const char* what, Eigen::Index rows, Eigen::Index cols);

}  // namespace bindings
}  // namespace kinstack
