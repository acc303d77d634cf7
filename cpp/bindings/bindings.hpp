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

/// A float64 array argument of the loop functions. Borrowed as it is when it already is a
/// C-contiguous float64 numpy array (what a control loop passes: no copy, no new object, about
/// 0.1 us less per argument than array_t's conversion), converted like `Array` otherwise.
struct InArray {
  // A plain object, not py::array: py::array's default constructor (run for every caster)
  // allocates an empty numpy array.
  py::object obj;
  const py::array& array() const { return reinterpret_cast<const py::array&>(obj); }
  const double* data() const { return static_cast<const double*>(array().data()); }
};

/// The optional `out` argument of the loop functions (checked by vectorResult).
struct OutArray {
  py::object obj;
};

using VectorMap = Eigen::Map<const Eigen::VectorXd>;
using RowMatrixXd = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using MatrixMap = Eigen::Map<const RowMatrixXd>;

std::string shapeString(const py::array& a);

/// A 1-D view of `a`; ShapeError unless its shape is (expected,)
/// (expected < 0: any length).
VectorMap vectorView(const Array& a, const char* what, Eigen::Index expected);
VectorMap vectorView(const InArray& a, const char* what, Eigen::Index expected);

/// A 2-D view of `a`; ShapeError unless its shape is (rows, cols) (negative:
/// any size in that dimension).
MatrixMap matrixView(const Array& a, const char* what, Eigen::Index rows, Eigen::Index cols);

/// Views of a state (eta, q) for `model`, with ShapeError naming the wrong one.
struct StateView {
  VectorMap eta, q;
};
inline StateView stateView(const RobotModel& model, const InArray& eta, const InArray& q) {
  return {vectorView(eta, "eta", 6), vectorView(q, "q", model.nJoints())};
}

/// A new numpy array holding `v` (cheaper than the Eigen caster's heap copy and capsule), or,
/// when `out` is given, `v` written into it: `out` must be a writeable C-contiguous float64
/// array of shape (size,) (ShapeError / InvalidArgument otherwise), and is returned.
py::array_t<double> vectorResult(const Eigen::VectorXd& v, const OutArray& out);

/// A new C-contiguous (rows, cols) numpy array holding `m`, made the same cheap way.
template <typename Derived>
py::array_t<double> matrixResult(const Eigen::MatrixBase<Derived>& m);

/// A new numpy array of the given shape (1 or 2 dimensions), uninitialised.
py::array_t<double> newArray(Eigen::Index rows, Eigen::Index cols = -1);

template <typename Derived>
py::array_t<double> matrixResult(const Eigen::MatrixBase<Derived>& m) {
  py::array_t<double> a = newArray(m.rows(), m.cols());
  Eigen::Map<RowMatrixXd>(a.mutable_data(), m.rows(), m.cols()) = m;
  return a;
}

/// Base axes from a preset name or a sequence of axis names.
std::vector<BaseAxis> parseBase(const py::object& base);

void registerErrors(py::module_& m);
void bindRobot(py::module_& m);
void bindTasks(py::module_& m);
void bindShapes(py::module_& m);
void bindWholeBodyTasks(py::module_& tasks);
void bindController(py::module_& m);
void bindSimulator(py::module_& m);
void bindGeometry(py::module_& m);
void bindCommandCycle(py::module_& m);  // after bindSimulator (sim.BasePlant)
void bindBatch(py::module_& m);  // after bindController
void bindHierarchical(py::module_& m);

/// A Status as Python names it (TaskPriority.status): "ok", "rank_deficient", ...
const char* statusName(Status s);

/// TaskPriority's keyword options as ControllerOptions (InvalidArgument naming a bad one); the
/// one reading of them for TaskPriority and Batch.
ControllerOptions controllerOptions(const Robot& robot, double damping, const py::object& max_velocity, double tolerance,
                                    const std::string& switching, const std::string& saturation,
                                    const std::string& solver = "recursive", const py::object& max_acceleration = py::none(),
                                    double dt = 0.0);

// One update at a time per controller. A controller's workspace serves one cycle; with a custom
// Python task, another thread (or compute() itself) can call update while a cycle is under way
// (the interpreter switches threads inside compute). The bindings hold the GIL whenever they
// look at this list, so it needs no lock of its own; it never allocates after its first use.
class UpdateGuard {
 public:
  explicit UpdateGuard(const TaskPriority& c) : c_(&c) {
    auto& busy = list();
    if (std::find(busy.begin(), busy.end(), c_) != busy.end()) {
      throw InvalidArgument(
          "this controller is already running an update (called again from a task's compute(), or from another "
          "thread); a controller serves one update at a time: use one controller per thread");
    }
    busy.push_back(c_);
  }
  ~UpdateGuard() {
    auto& busy = list();
    busy.erase(std::find(busy.begin(), busy.end(), c_));
  }
  UpdateGuard(const UpdateGuard&) = delete;
  UpdateGuard& operator=(const UpdateGuard&) = delete;

 private:
  static std::vector<const TaskPriority*>& list() {
    static std::vector<const TaskPriority*> busy = [] {
      std::vector<const TaskPriority*> v;
      v.reserve(64);
      return v;
    }();
    return busy;
  }
  const TaskPriority* c_;
};

/// `obj` as an integer index (int or numpy integer, not bool): true and `value` set, or false
/// when it is no integer. An integer beyond long long reads as LLONG_MAX / LLONG_MIN.
bool indexValue(const py::handle& obj, long long& value);

/// An activation returned by Python code: a real number (float, int, numpy scalar or 0-d
/// array); InvalidArgument naming `what` and the type received otherwise (str, None, arrays).
double activationValue(const py::handle& obj, const char* what);

/// A link frame given as a name (str) or an index (int) in Robot.frame_names; None gives
/// `none_value` (the tip, for the tasks). InvalidArgument naming `what` otherwise.
tasks::FrameRef frameRef(const py::object& frame, const char* what, const tasks::FrameRef& none_value = tasks::FrameRef::tip());

/// Eigen copies of a numpy input, with kinstack's shape messages.
Eigen::Vector3d vector3(const py::object& obj, const char* what);
Eigen::VectorXd vectorX(const py::object& obj, const char* what, Eigen::Index expected);
Eigen::MatrixXd matrixX(const py::object& obj, const char* what, Eigen::Index rows, Eigen::Index cols);
/// Throws InvalidArgument when `src` holds complex numbers (a complex scalar, array or list),
/// which numpy's conversion to float64 would truncate to their real part.
void rejectComplex(py::handle src, const char* what);

}  // namespace bindings
}  // namespace kinstack

namespace pybind11 {
namespace detail {
template <>
struct type_caster<kinstack::bindings::InArray> {
  PYBIND11_TYPE_CASTER(kinstack::bindings::InArray, const_name("numpy.typing.ArrayLike"));
  // array_t::check_ builds a dtype and compares descriptors on every call (~0.15 us); reading
  // the type number, byte order and flags straight from the array object is what it decides.
  static bool plainFloat64(handle src) {
    const auto& api = npy_api::get();
    if (!api.PyArray_Check_(src.ptr())) return false;
    const auto* arr = array_proxy(src.ptr());
    const auto* descr = array_descriptor_proxy(arr->descr);
#if defined(__BYTE_ORDER__) && __BYTE_ORDER__ == __ORDER_BIG_ENDIAN__
    constexpr char kForeign = '<';
#else
    constexpr char kForeign = '>';
#endif
    constexpr int kFlags = npy_api::NPY_ARRAY_C_CONTIGUOUS_ | npy_api::NPY_ARRAY_ALIGNED_;
    return descr->type_num == npy_api::NPY_DOUBLE_ && descr->byteorder != kForeign && (arr->flags & kFlags) == kFlags;
  }
  bool load(handle src, bool convert) {
    using kinstack::bindings::Array;
    if (plainFloat64(src)) {
      value.obj = reinterpret_borrow<object>(src);
      return true;
    }
    if (!convert || src.is_none()) return false;  // None is no array of numbers (numpy would make it NaN)
    kinstack::bindings::rejectComplex(src, "array argument");
    Array converted = Array::ensure(src);
    if (!converted) {
      PyErr_Clear();
      return false;
    }
    value.obj = std::move(converted);
    return true;
  }
};
template <>
struct type_caster<kinstack::bindings::OutArray> {
  PYBIND11_TYPE_CASTER(kinstack::bindings::OutArray, const_name("numpy.typing.NDArray[numpy.float64] | None"));
  bool load(handle src, bool) {
    value.obj = reinterpret_borrow<object>(src);
    return true;
  }
};
}  // namespace detail
}  // namespace pybind11
