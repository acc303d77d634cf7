// Python binding of kinstack.Batch: n copies of one stack, updated in one call with the GIL released.
#include <string>

#include "bindings.hpp"

namespace kinstack {
namespace bindings {

namespace {

std::string shapeText(std::initializer_list<Eigen::Index> dims) {
  std::string s = "(";
  for (Eigen::Index d : dims) s += std::to_string(d) + ", ";
  s.resize(s.size() - 2);
  return s + (dims.size() == 1 ? ",)" : ")");
}

// An (n, cols) float64 input as a C-contiguous array (converted, a copy, when it is not one).
Array rowsArgument(const py::object& obj, const char* what, Eigen::Index n, Eigen::Index cols) {
  rejectComplex(obj, what);
  Array a = Array::ensure(obj);
  if (!a) {
    PyErr_Clear();
    throw InvalidArgument(std::string(what) + " must be an array of numbers, received an object of type " +
                          std::string(py::str(py::type::of(obj).attr("__name__"))));
  }
  if (a.ndim() != 2 || a.shape(0) != n || a.shape(1) != cols) {
    throw ShapeError(std::string(what) + ": expected shape " + shapeText({n, cols}) + ", received " + shapeString(a));
  }
  return a;
}

Eigen::Map<const BatchArray> rowsOf(const Array& a) { return {a.data(), a.shape(0), a.shape(1)}; }

// The `out` array given (checked: writeable, C-contiguous float64 of shape (n, cols)) or a new one.
py::array_t<double> outArray(const py::object& out, const char* what, Eigen::Index n, Eigen::Index cols) {
  if (out.is_none()) return newArray(n, cols);
  if (!py::isinstance<py::array_t<double>>(out)) {
    throw InvalidArgument(std::string(what) + " must be a float64 numpy array");
  }
  auto a = py::reinterpret_borrow<py::array_t<double>>(out);
  if (!(a.flags() & py::array::c_style) || !a.writeable() || a.dtype().kind() != 'f' || a.itemsize() != 8) {
    throw InvalidArgument(std::string(what) + " must be a writeable C-contiguous float64 array");
  }
  if (a.ndim() != 2 || a.shape(0) != n || a.shape(1) != cols) {
    throw ShapeError(std::string(what) + ": expected shape " + shapeText({n, cols}) + ", received " + shapeString(a));
  }
  return a;
}

Eigen::Map<BatchArray> mutableRowsOf(py::array_t<double>& a) { return {a.mutable_data(), a.shape(0), a.shape(1)}; }

int taskOf(const Batch& b, const py::object& task) {
  long long i = 0;
  if (indexValue(task, i)) {
    if (i < 0 || i >= b.nTasks()) {
      throw InvalidArgument("Batch: task index " + std::to_string(i) + " is out of range (0 to " + std::to_string(b.nTasks() - 1) + ")");
    }
    return static_cast<int>(i);
  }
  if (py::isinstance<tasks::Task>(task)) {
    const auto* t = task.cast<const tasks::Task*>();
    for (int k = 0; k < b.nTasks(); ++k) {
      if (b.tasks()[static_cast<std::size_t>(k)].get() == t) return k;
    }
    throw InvalidArgument("Batch: task '" + t->name() + "' is not one of the tasks the batch was made from");
  }
  throw InvalidArgument("Batch: a task is given as one of the tasks the batch was made from or its index, received an object of type " +
                        std::string(py::str(py::type::of(task).attr("__name__"))));
}

}  // namespace

void bindBatch(py::module_& m) {
  py::class_<Batch>(m, "Batch", R"doc(
``n`` independent copies of one priority stack on one shared robot model, updated in one call.

Args:
    robot: a :class:`kinstack.Robot` (its model is shared by every copy, not copied).
    tasks: the stack, as for :class:`kinstack.TaskPriority`; every task is cloned for every
        copy (its target, gains, thresholds and rates; the shapes of clearances are shared, so
        moving one moves it in every copy), the given objects stay
        unbound and can serve a controller of their own. A task written in Python cannot be
        cloned (InvalidArgumentError).
    n: the number of copies (>= 1).
    threads: worker threads (>= 1), or None for the machine's cores; never more than ``n``.
    damping, max_velocity, tolerance, switching, saturation: as for :class:`kinstack.TaskPriority`,
        the same for every copy.

Each copy is a :class:`kinstack.TaskPriority` of its own (:meth:`controller`), so row ``i`` of
:meth:`update` is, bit for bit, what that controller returns for row ``i`` of the state, whatever
the number of threads. The work runs in C++ on a pool of threads with the GIL released; nothing is
allocated per call when ``out`` is given.
)doc")
      .def(py::init([](const std::shared_ptr<Robot>& robot, const std::vector<std::shared_ptr<tasks::Task>>& tasks, int n,
                       const py::object& threads, double damping, const py::object& max_velocity, double tolerance,
                       const std::string& switching, const std::string& saturation, const std::string& solver,
                       const py::object& max_acceleration, double dt) {
             if (!robot) throw InvalidArgument("robot must be a kinstack.Robot, received None");
             const ControllerOptions o = controllerOptions(*robot, damping, max_velocity, tolerance, switching, saturation,
                                                           solver, max_acceleration, dt);
             int workers = 0;
             if (!threads.is_none()) {
               long long t = 0;
               if (!indexValue(threads, t) || t < 1 || t > 4096) {
                 throw InvalidArgument("Batch: threads must be an integer from 1 to 4096, or None for the machine's cores; received " +
                                       std::string(py::repr(threads)));
               }
               workers = static_cast<int>(t);
             }
             return std::make_unique<Batch>(robot->modelPtr(), tasks, n, o, workers);
           }),
           py::arg("robot"), py::arg("tasks"), py::arg("n"), py::kw_only(), py::arg("threads") = py::none(),
           py::arg("damping") = 0.0, py::arg("max_velocity") = py::none(), py::arg("tolerance") = 1e-6,
           py::arg("switching") = "discrete", py::arg("saturation") = "uniform", py::arg("solver") = "recursive",
           py::arg("max_acceleration") = py::none(), py::arg("dt") = 0.0)
      .def_property_readonly("n", &Batch::size, "The number of copies.")
      .def("__len__", &Batch::size)
      .def_property_readonly("threads", &Batch::threads, "The number of threads of the pool.")
      .def_property_readonly("dof", &Batch::dof)
      .def_property_readonly("tasks", &Batch::tasks, "The tasks the copies were cloned from (stack order).")
      .def(
          "update",
          [](Batch& b, const py::object& eta, const py::object& q, const py::object& out) {
            const Array e = rowsArgument(eta, "Batch.update eta", b.size(), 6);
            const Array j = rowsArgument(q, "Batch.update q", b.size(), b.model().nJoints());
            py::array_t<double> z = outArray(out, "Batch.update out", b.size(), b.dof());
            auto zeta = mutableRowsOf(z);
            {
              py::gil_scoped_release release;
              b.update(rowsOf(e), rowsOf(j), zeta);
            }
            return z;
          },
          py::arg("eta"), py::arg("q"), py::arg("out") = py::none(), R"doc(
One control cycle of every copy.

Args:
    eta: ``(n, 6)`` base poses [m, rad], one row per copy. q: ``(n, n_joints)`` joint positions.
    out: optional writeable C-contiguous float64 ``(n, dof)`` array to write zeta into (and return).

Returns:
    zeta ``(n, dof)``. A row whose update fails (a NaN in its state) is zero and its
    :attr:`status` negative; the other rows are unaffected.
)doc")
      .def(
          "integrate",
          [](Batch& b, const py::object& eta, const py::object& q, const py::object& zeta, double dt) {
            const Array e = rowsArgument(eta, "Batch.integrate eta", b.size(), 6);
            const Array j = rowsArgument(q, "Batch.integrate q", b.size(), b.model().nJoints());
            const Array z = rowsArgument(zeta, "Batch.integrate zeta", b.size(), b.dof());
            py::array_t<double> e_out = newArray(b.size(), 6), q_out = newArray(b.size(), b.model().nJoints());
            auto eo = mutableRowsOf(e_out), qo = mutableRowsOf(q_out);
            {
              py::gil_scoped_release release;
              b.integrate(rowsOf(e), rowsOf(j), rowsOf(z), dt, eo, qo);
            }
            return py::make_tuple(e_out, q_out);
          },
          py::arg("eta"), py::arg("q"), py::arg("zeta"), py::arg("dt"), R"doc(
The state of every copy after ``dt`` [s] of constant ``zeta`` (the robot's own integration,
:meth:`kinstack.Robot.integrate`, row by row on the pool).

Returns:
    ``(eta, q)``: ``(n, 6)`` and ``(n, n_joints)``. A row with a non-finite entry is returned
    unchanged (its update has failed already: see :attr:`status`).
)doc")
      .def(
          "set_targets",
          [](Batch& b, const py::object& task, const py::object& values) {
            const int k = taskOf(b, task);
            const std::array<int, 2> shape = b.targetShape(k);
            const std::string what = "Batch.set_targets for task '" + b.tasks()[static_cast<std::size_t>(k)]->name() + "'";
            if (shape[0] == 0) b.setTargets(k, BatchArray(b.size(), 0));  // the named error
            rejectComplex(values, what.c_str());
            Array a = Array::ensure(values);
            if (!a) {
              PyErr_Clear();
              throw InvalidArgument(what + ": expected an array of numbers");
            }
            const Eigen::Index n = b.size();
            bool ok = false;
            std::string expected;
            if (shape[0] == 1) {  // a number per copy: (n,) or (n, 1)
              ok = (a.ndim() == 1 && a.shape(0) == n) || (a.ndim() == 2 && a.shape(0) == n && a.shape(1) == 1);
              expected = shapeText({n});
            } else if (shape[1] == 0) {
              ok = a.ndim() == 2 && a.shape(0) == n && a.shape(1) == shape[0];
              expected = shapeText({n, shape[0]});
            } else {
              ok = a.ndim() == 3 && a.shape(0) == n && a.shape(1) == shape[0] && a.shape(2) == shape[1];
              expected = shapeText({n, shape[0], shape[1]});
            }
            if (!ok) throw ShapeError(what + ": expected shape " + expected + ", received " + shapeString(a));
            const Eigen::Map<const BatchArray> rows(a.data(), n, static_cast<Eigen::Index>(a.size()) / n);
            b.setTargets(k, rows);
          },
          py::arg("task"), py::arg("values"), R"doc(
Sets one task's target for every copy, one row per copy.

Args:
    task: one of the tasks the batch was made from, or its index in the stack.
    values: ``Position``, ``BasePosition``, ``FieldOfView``, ``Reach``: ``(n, 3)`` [m] (world);
        ``Obstacle``: its centre, ``(n, 3)`` [m]; ``Pose``: ``(n, 4, 4)`` homogeneous matrices;
        ``Orientation``: ``(n, 3, 3)`` rotations; ``Posture``: ``(n, n_joints)``;
        ``JointPosition``, ``BaseHeading``: ``(n,)``.

Every row is checked (finite; a rotation) before any copy changes: an error names the row and
leaves every target as it was.
)doc")
      .def(
          "reset",
          [](Batch& b, const py::object& mask) {
            if (mask.is_none()) return b.reset();
            py::array m = py::array::ensure(mask);
            if (!m || m.ndim() != 1 || m.shape(0) != b.size() || m.dtype().kind() != 'b') {
              throw ShapeError("Batch.reset mask: expected a boolean array of shape " + shapeText({b.size()}) + ", received " +
                               (m ? shapeString(m) + " of dtype " + std::string(py::str(m.dtype())) : std::string("no array")));
            }
            auto flags = py::array_t<bool, py::array::c_style | py::array::forcecast>::ensure(m);
            for (int i = 0; i < b.size(); ++i) {
              if (flags.data()[i]) b.reset(i);
            }
          },
          py::arg("mask") = py::none(),
          "Clears the copies where ``mask`` ``(n,)`` is true (all copies without a mask): hysteresis, last command, status.")
      .def_property_readonly(
          "status",
          [](const Batch& b) {
            py::array_t<std::int8_t> s(b.size());
            for (int i = 0; i < b.size(); ++i) s.mutable_data()[i] = static_cast<std::int8_t>(b.status()[static_cast<std::size_t>(i)]);
            return s;
          },
          R"doc(``(n,)`` int8: each copy's status code after the last update (``kinstack.Batch.STATUS``
names them: 0 ok, 1 rank_deficient, 2 saturated, 3 both; negative: a failed row, zero command).)doc")
      .def_property_readonly(
          "activations",
          [](const Batch& b) {
            py::array_t<double> a = newArray(b.size(), b.nTasks());
            auto rows = mutableRowsOf(a);
            b.activations(rows);
            return a;
          },
          "``(n, tasks)``: every task's activation in every copy after the last update.")
      .def(
          "errors",
          [](const Batch& b, const py::object& task) {
            const int k = taskOf(b, task);
            py::array_t<double> e = newArray(b.size(), b.tasks()[static_cast<std::size_t>(k)]->dim());
            auto rows = mutableRowsOf(e);
            b.errors(k, rows);
            return e;
          },
          py::arg("task"),
          R"doc(``(n, dim)``: the error of ``task`` (its stack index or the task itself) in every copy after
the last update: ``sigma_d - sigma`` for an equality task (a ``Pose``: position [m], then
orientation [rad], world frame), the signed distance to the border of its safe set for a set task.
A rollout reads it to see which copies have reached their goal.)doc")
      .def(
          "controller", [](Batch& b, int i) -> TaskPriority& { return b.controller(i); }, py::arg("i"),
          py::return_value_policy::reference_internal,
          "Copy ``i``'s :class:`kinstack.TaskPriority` (its report, remedies, weights), owned by the batch.");
  py::dict names;
  for (Status s : {Status::Ok, Status::RankDeficient, Status::Saturated, Status::RankDeficientAndSaturated, Status::InvalidInput,
                   Status::NonFiniteResult}) {
    names[py::int_(static_cast<int>(s))] = py::str(statusName(s));
  }
  m.attr("Batch").attr("STATUS") = names;
}

}  // namespace bindings
}  // namespace kinstack
