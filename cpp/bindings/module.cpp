#include "bindings.hpp"

#include <climits>

namespace kinstack {
namespace bindings {

std::string shapeString(const py::array& a) {
  if (a.ndim() == 0) return "a single number (shape ())";
  std::string s = "(";
  for (py::ssize_t i = 0; i < a.ndim(); ++i) {
    s += std::to_string(a.shape(i));
    if (a.ndim() == 1 || i + 1 < a.ndim()) s += i + 1 < a.ndim() ? ", " : ",";
  }
  return s + ")";
}

namespace {
// The shape check of both vectorView overloads; `a` holds float64 data, C-contiguous.
VectorMap checkedVector(const py::array& a, const char* what, Eigen::Index expected) {
  if (a.ndim() != 1 || (expected >= 0 && a.shape(0) != expected)) {
    const std::string exp = expected >= 0 ? "(" + std::to_string(expected) + ",)" : "(n,)";
    throw ShapeError(std::string(what) + ": expected shape " + exp + ", received " + shapeString(a));
  }
  return VectorMap(static_cast<const double*>(a.data()), a.shape(0));
}
}  // namespace

VectorMap vectorView(const Array& a, const char* what, Eigen::Index expected) { return checkedVector(a, what, expected); }

VectorMap vectorView(const InArray& in, const char* what, Eigen::Index expected) {
  return checkedVector(in.array(), what, expected);
}

py::array_t<double> newArray(Eigen::Index rows, Eigen::Index cols) {
  // Straight through numpy's C API: array_t's constructor builds shape and stride vectors on
  // the heap first (about 50 ns per call here), the Eigen caster a heap copy and a capsule.
  const auto& api = py::detail::npy_api::get();
  Py_intptr_t dims[2] = {static_cast<Py_intptr_t>(rows), static_cast<Py_intptr_t>(cols)};
  PyObject* descr = api.PyArray_DescrFromType_(py::detail::npy_api::NPY_DOUBLE_);
  PyObject* raw = api.PyArray_NewFromDescr_(api.PyArray_Type_, descr, cols < 0 ? 1 : 2, dims, nullptr, nullptr, 0, nullptr);
  if (raw == nullptr) throw py::error_already_set();
  return py::reinterpret_steal<py::array_t<double>>(raw);
}

py::array_t<double> vectorResult(const Eigen::VectorXd& v, const OutArray& out_arg) {
  const py::object& out = out_arg.obj;
  if (out.is_none()) {
    py::array_t<double> result = newArray(v.size());
    std::copy(v.data(), v.data() + v.size(), result.mutable_data());
    return result;
  }
  if (!Array::check_(out)) {
    throw InvalidArgument("out: expected a C-contiguous numpy array of float64, received an object of type " +
                          std::string(py::str(py::type::handle_of(out).attr("__name__"))) +
                          (py::isinstance<py::array>(out) ? " (dtype " + std::string(py::str(out.attr("dtype"))) + ")" : ""));
  }
  auto a = py::reinterpret_borrow<py::array_t<double>>(out);
  if (a.ndim() != 1 || a.shape(0) != v.size()) {
    throw ShapeError("out: expected shape (" + std::to_string(v.size()) + ",), received " + shapeString(a));
  }
  if (!a.writeable()) throw InvalidArgument("out: the array is read-only");
  std::copy(v.data(), v.data() + v.size(), a.mutable_data());
  return a;
}

MatrixMap matrixView(const Array& a, const char* what, Eigen::Index rows, Eigen::Index cols) {
  if (a.ndim() != 2 || (rows >= 0 && a.shape(0) != rows) || (cols >= 0 && a.shape(1) != cols)) {
    const std::string r = rows >= 0 ? std::to_string(rows) : "m";
    const std::string c = cols >= 0 ? std::to_string(cols) : "n";
    throw ShapeError(std::string(what) + ": expected shape (" + r + ", " + c + "), received " + shapeString(a));
  }
  return MatrixMap(a.data(), a.shape(0), a.shape(1));
}

void rejectComplex(py::handle src, const char* what) {
  // numpy would cast a complex value to float64 by dropping its imaginary part (a warning at most).
  bool complex = PyComplex_Check(src.ptr());
  const auto& api = py::detail::npy_api::get();
  if (!complex && api.PyArray_Check_(src.ptr())) {
    complex = py::detail::array_descriptor_proxy(py::detail::array_proxy(src.ptr())->descr)->kind == 'c';
  } else if (!complex && (PyList_Check(src.ptr()) || PyTuple_Check(src.ptr()))) {
    const py::object inferred = py::reinterpret_steal<py::object>(api.PyArray_FromAny_(src.ptr(), nullptr, 0, 0, 0, nullptr));
    if (!inferred) {
      PyErr_Clear();
      return;  // not an array of numbers: the conversion says so
    }
    complex = py::detail::array_descriptor_proxy(py::detail::array_proxy(inferred.ptr())->descr)->kind == 'c';
  }
  if (complex) {
    throw InvalidArgument(std::string(what) + ": expected real numbers, received complex values (pass .real explicitly "
                          "if the imaginary part is meant to be dropped)");
  }
}

Array asArray(const py::object& obj, const char* what) {
  rejectComplex(obj, what);
  Array a = Array::ensure(obj);
  if (!a) {
    PyErr_Clear();
    throw InvalidArgument(std::string(what) + ": expected an array of numbers, received an object of type " +
                          std::string(py::str(py::type::handle_of(obj).attr("__name__"))));
  }
  return a;
}

Eigen::Vector3d vector3(const py::object& obj, const char* what) { return vectorView(asArray(obj, what), what, 3); }

tasks::FrameRef frameRef(const py::object& frame, const char* what, const tasks::FrameRef& none_value) {
  if (frame.is_none()) return none_value;
  if (py::isinstance<py::str>(frame)) return tasks::FrameRef(frame.cast<std::string>());
  long long value = 0;
  if (indexValue(frame, value)) {
    if (value < 0 || value > 1000000) {
      throw InvalidArgument(std::string(what) + ": frame index must be between 0 and the number of frames - 1, received " +
                            std::string(py::str(frame)));
    }
    return tasks::FrameRef(static_cast<int>(value));
  }
  throw InvalidArgument(std::string(what) + ": a frame is a link name (str) or an index in frame_names (int), received " +
                        std::string(py::repr(frame)));
}

bool indexValue(const py::handle& obj, long long& value) {
  if (PyBool_Check(obj.ptr()) || !PyIndex_Check(obj.ptr())) return false;
  const py::object index = py::reinterpret_steal<py::object>(PyNumber_Index(obj.ptr()));
  if (!index) throw py::error_already_set();
  value = PyLong_AsLongLong(index.ptr());
  if (PyErr_Occurred()) PyErr_Clear();  // overflow: value is -1; report it out of range
  if (value == -1 && !py::int_(index).equal(py::int_(-1))) value = LLONG_MAX;
  return true;
}

double activationValue(const py::handle& obj, const char* what) {
  // bool is an int in Python; str would convert through float(), which is not meant here.
  const bool number = PyFloat_Check(obj.ptr()) || PyLong_Check(obj.ptr()) ||
                      (py::isinstance<py::array>(obj) && py::reinterpret_borrow<py::array>(obj).ndim() == 0 &&
                       py::reinterpret_borrow<py::array>(obj).dtype().kind() != 'U' &&
                       py::reinterpret_borrow<py::array>(obj).dtype().kind() != 'O') ||
                      (PyNumber_Check(obj.ptr()) && !PyUnicode_Check(obj.ptr()) && !PyBytes_Check(obj.ptr()) &&
                       !py::isinstance<py::array>(obj) && PyObject_HasAttrString(obj.ptr(), "__float__"));
  if (!number) {
    throw InvalidArgument(std::string(what) + " must be a real number, received an object of type " +
                          Py_TYPE(obj.ptr())->tp_name);
  }
  const double v = PyFloat_AsDouble(obj.ptr());
  if (v == -1.0 && PyErr_Occurred()) {
    PyErr_Clear();
    throw InvalidArgument(std::string(what) + " must be a real number, received " + std::string(py::str(obj)));
  }
  return v;
}

Eigen::VectorXd vectorX(const py::object& obj, const char* what, Eigen::Index expected) {
  return vectorView(asArray(obj, what), what, expected);
}

Eigen::MatrixXd matrixX(const py::object& obj, const char* what, Eigen::Index rows, Eigen::Index cols) {
  return matrixView(asArray(obj, what), what, rows, cols);
}

std::vector<BaseAxis> parseBase(const py::object& base) {
  if (py::isinstance<py::str>(base)) return baseAxesFromPreset(base.cast<std::string>());
  if (!py::isinstance<py::sequence>(base)) {
    throw InvalidArgument("base must be a preset name or a sequence of axis names, received an object of type " +
                          std::string(py::str(py::type::handle_of(base).attr("__name__"))));
  }
  std::vector<std::string> names;
  for (const auto& item : base.cast<py::sequence>()) {
    if (!py::isinstance<py::str>(item)) {
      throw InvalidArgument("base axis names must be strings, received " + std::string(py::repr(item)));
    }
    names.push_back(item.cast<std::string>());
  }
  return baseAxesFromNames(names);
}

void registerErrors(py::module_& m) {
  auto make = [&m](const char* name, const char* doc, py::tuple bases) {
    const std::string qualified = std::string("kinstack.") + name;
    PyObject* type = PyErr_NewExceptionWithDoc(qualified.c_str(), doc, bases.ptr(), nullptr);
    if (!type) throw py::error_already_set();
    // The module holds one reference; the translator keeps the other for the
    // life of the process (no static py::object, which would be destroyed
    // after the interpreter).
    m.attr(name) = py::reinterpret_borrow<py::object>(type);
    return type;
  };
  auto h = [](PyObject* o) { return py::handle(o); };
  static PyObject* error = make("Error", "Root of every error kinstack raises.", py::make_tuple(h(PyExc_Exception)));
  static PyObject* file_error =
      make("FileError", "A file could not be opened or read.", py::make_tuple(h(error), h(PyExc_OSError)));
  static PyObject* model_error = make(
      "ModelError", "Invalid robot description: malformed URDF, unknown link, unsupported joint, no degree of freedom.",
      py::make_tuple(h(error), h(PyExc_ValueError)));
  static PyObject* invalid = make("InvalidArgumentError",
                                   "Invalid argument: unknown name, inconsistent thresholds, value out of range.",
                                   py::make_tuple(h(error), h(PyExc_ValueError)));
  static PyObject* shape = make("ShapeError", "An array has the wrong shape.", py::make_tuple(h(invalid)));
  static PyObject* nonfinite = make("NonFiniteError", "An input contains NaN or infinity.", py::make_tuple(h(invalid)));

  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const NonFiniteError& e) {
      PyErr_SetString(nonfinite, e.what());
    } catch (const ShapeError& e) {
      PyErr_SetString(shape, e.what());
    } catch (const InvalidArgument& e) {
      PyErr_SetString(invalid, e.what());
    } catch (const ModelError& e) {
      PyErr_SetString(model_error, e.what());
    } catch (const FileError& e) {
      // OSError(errno, strerror, filename) would need an errno; the message names the file.
      PyErr_SetString(file_error, e.what());
    } catch (const Error& e) {
      PyErr_SetString(error, e.what());
    }
  });
}

}  // namespace bindings
}  // namespace kinstack

namespace {
namespace py = pybind11;

// `Cls.__new__(Cls)` without `__init__` would make an instance whose C++ object does not exist,
// and any method called on it would read or write memory it does not own. So `__new__` of every
// class bound here refuses to run for the bound class itself (TypeError); construction (`Cls(...)`
// goes through the type's tp_new slot, not through the `__new__` attribute) and Python
// subclasses (custom tasks, built by pybind11's own tp_new) are unchanged.
PyObject* refuseBareNew(PyObject*, PyObject* args, PyObject* kwargs) {
  if (PyTuple_GET_SIZE(args) < 1 || !PyType_Check(PyTuple_GET_ITEM(args, 0))) {
    PyErr_SetString(PyExc_TypeError, "__new__(cls, ...): cls must be a class");
    return nullptr;
  }
  auto* cls = reinterpret_cast<PyTypeObject*>(PyTuple_GET_ITEM(args, 0));
  const py::detail::type_info* info = py::detail::get_type_info(cls);
  if (info == nullptr || info->type == cls) {
    PyErr_Format(PyExc_TypeError,
                 "%s.__new__() alone makes an object without its C++ state; create it with %s(...) instead "
                 "(copying and pickling are not supported either)",
                 cls->tp_name, cls->tp_name);
    return nullptr;
  }
  const py::object rest = py::reinterpret_steal<py::object>(PyTuple_GetSlice(args, 1, PyTuple_GET_SIZE(args)));
  return py::detail::pybind11_object_new(cls, rest.ptr(), kwargs);
}

PyMethodDef refuse_bare_new_def = {"__new__", reinterpret_cast<PyCFunction>(reinterpret_cast<void (*)()>(&refuseBareNew)),
                                   METH_VARARGS | METH_KEYWORDS,
                                   "Refused: create the object by calling its class (see the class's docstring)."};

// Installs refuseBareNew as `__new__` of every class bound in `m` and its submodules. Written into
// the type's dict directly (not setattr, which would also reroute the tp_new slot through it).
void guardBareNew(const py::module_& m, const py::object& function) {
  for (const auto& item : py::reinterpret_borrow<py::dict>(m.attr("__dict__"))) {
    const py::handle value = item.second;
    if (py::isinstance<py::module_>(value)) {
      guardBareNew(py::reinterpret_borrow<py::module_>(value), function);
      continue;
    }
    if (!PyType_Check(value.ptr()) || py::hasattr(value, "__members__")) continue;  // not a class, or an enum
    auto* type = reinterpret_cast<PyTypeObject*>(value.ptr());
    const py::detail::type_info* info = py::detail::get_type_info(type);
    if (info == nullptr || info->type != type) continue;
    if (PyDict_SetItemString(type->tp_dict, "__new__", function.ptr()) != 0) throw py::error_already_set();
    PyType_Modified(type);
  }
}

}  // namespace

PYBIND11_MODULE(_core, m) {
  m.doc() = "kinstack native core: robot models, kinematics and the task-priority solver.";
  m.attr("__version__") = KINSTACK_VERSION;
  kinstack::bindings::registerErrors(m);
  kinstack::bindings::bindRobot(m);
  kinstack::bindings::bindShapes(m);
  kinstack::bindings::bindTasks(m);
  kinstack::bindings::bindController(m);
  kinstack::bindings::bindBatch(m);
  kinstack::bindings::bindHierarchical(m);
  kinstack::bindings::bindGeometry(m);
  kinstack::bindings::bindSimulator(m);
  kinstack::bindings::bindCommandCycle(m);
  guardBareNew(m, py::reinterpret_steal<py::object>(PyCFunction_NewEx(&refuse_bare_new_def, nullptr, nullptr)));
}
