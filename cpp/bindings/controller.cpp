// Python binding of the solver (kinstack.solve) and the controller (kinstack.TaskPriority).
#include <algorithm>
#include <cstring>
#include <vector>

#include "bindings.hpp"

namespace kinstack {
namespace bindings {

const char* statusName(Status s) {
  switch (s) {
    case Status::Ok: return "ok";
    case Status::RankDeficient: return "rank_deficient";
    case Status::Saturated: return "saturated";
    case Status::RankDeficientAndSaturated: return "rank_deficient_and_saturated";
    case Status::IterationLimit: return "iteration_limit";
    case Status::InvalidInput: return "invalid_input";
    case Status::NonFiniteResult: return "non_finite_result";
  }
  return "unknown";
}

namespace {


const char* saturationName(LevelSaturation s) {
  return s == LevelSaturation::Scaled ? "scaled" : s == LevelSaturation::Dropped ? "dropped" : "none";
}

// The conflict report as Python sees it: one small object per level, with the task's name.
struct LevelReportView {
  std::string name;
  LevelReport r;
  std::string method;
};

// A task of the controller's stack given as the task object or its index.
int taskIndex(const TaskPriority& c, const py::object& task, const char* what) {
  long long i = 0;
  if (indexValue(task, i)) {
    if (i < 0 || i >= static_cast<long long>(c.tasks().size())) {
      throw InvalidArgument(std::string(what) + ": goal task index " + std::string(py::str(task)) + " is out of range (0 to " +
                            std::to_string(c.tasks().size() - 1) + ")");
    }
    return static_cast<int>(i);
  }
  if (py::isinstance<tasks::Task>(task)) {
    const tasks::Task* t = task.cast<const tasks::Task*>();
    for (std::size_t i = 0; i < c.tasks().size(); ++i) {
      if (c.tasks()[i].get() == t) return static_cast<int>(i);
    }
    throw InvalidArgument(std::string(what) + ": task '" + t->name() + "' is not in this controller's stack");
  }
  throw InvalidArgument(std::string(what) + ": goal_task must be a task of the stack or its index, received an object of type " +
                        std::string(py::str(py::type::of(task).attr("__name__"))));
}

Saturation saturationValue(const std::string& mode) {
  if (mode == "uniform") return Saturation::Uniform;
  if (mode == "priority") return Saturation::Priority;
  throw InvalidArgument("saturation must be \"uniform\" or \"priority\", received \"" + mode + "\"");
}

}  // namespace

namespace {

// A bound given as a number (Python or numpy scalar, 0-d array: one for every DOF) or one per DOF.
Eigen::VectorXd boundsValue(const py::object& value, const char* what, Eigen::Index dof) {
  const bool scalar = PyFloat_Check(value.ptr()) || PyLong_Check(value.ptr()) ||
                      (py::isinstance<py::array>(value) && py::reinterpret_borrow<py::array>(value).ndim() == 0) ||
                      (!py::isinstance<py::sequence>(value) && !py::isinstance<py::array>(value) &&
                       PyNumber_Check(value.ptr()));  // numpy scalars
  return scalar ? Eigen::VectorXd::Constant(1, activationValue(value, what)) : vectorX(value, what, dof);
}

}  // namespace

ControllerOptions controllerOptions(const Robot& robot, double damping, const py::object& max_velocity, double tolerance,
                                    const std::string& switching, const std::string& saturation, const std::string& solver,
                                    const py::object& max_acceleration, double dt) {
  if (switching != "discrete" && switching != "continuous") {
    throw InvalidArgument("switching must be \"discrete\" or \"continuous\", received \"" + switching + "\"");
  }
  ControllerOptions o;
  o.saturation = saturationValue(saturation);
  o.switching = switching == "continuous" ? Switching::Continuous : Switching::Discrete;
  o.damping = damping;
  o.tolerance = tolerance;
  if (solver != "recursive" && solver != "hqp") {
    throw InvalidArgument("solver must be \"recursive\" or \"hqp\", received \"" + solver + "\"");
  }
  o.solver = solver == "hqp" ? SolverKind::Hqp : SolverKind::Recursive;
  o.dt = dt;
  if (!max_acceleration.is_none()) {
    if (o.solver != SolverKind::Hqp) {
      throw InvalidArgument("max_acceleration is a hard bound of solver 'hqp'; the recursion has no acceleration limit");
    }
    o.max_acceleration = boundsValue(max_acceleration, "max_acceleration", robot.model().dof());
  }
  if (py::isinstance<py::str>(max_velocity)) {
    // Each joint's <limit velocity>, none on the base axes.
    if (max_velocity.cast<std::string>() != "urdf") {
      throw InvalidArgument("max_velocity must be a number, one per DOF, None or \"urdf\", received \"" +
                            max_velocity.cast<std::string>() + "\"");
    }
    if (!robot.model().loadedFromUrdf()) {
      throw InvalidArgument("max_velocity=\"urdf\": the robot was not loaded from a URDF, so it has no <limit velocity>");
    }
    o.max_velocity = robot.model().velocityLimits();
  } else if (!max_velocity.is_none()) {
    o.max_velocity = boundsValue(max_velocity, "max_velocity", robot.model().dof());
  }
  return o;
}

namespace {

std::string statusDetail(const TaskPriority& c) {
  std::string s = statusName(c.status());
  const int i = c.firstRankDeficientLevel();
  if (i >= 0 && !isFailure(c.status())) {
    const LevelReport& r = c.report()[static_cast<std::size_t>(i)];
    s += ": first rank-deficient level is task " + std::to_string(i) + " ('" +
         c.tasks()[static_cast<std::size_t>(i)]->name() + "'), rank " + std::to_string(r.rank) + " of " +
         std::to_string(std::min(r.rows, c.model().dof())) + " rows";
  }
  return s;
}

Eigen::VectorXd solveStack(const py::sequence& tasks, double damping, double tolerance) {
  if (py::len(tasks) == 0) throw InvalidArgument("solve: the task list is empty");
  std::vector<Eigen::MatrixXd> Js;
  std::vector<Eigen::VectorXd> xs;
  std::vector<double> as;
  Eigen::Index n = -1;
  for (std::size_t i = 0; i < py::len(tasks); ++i) {
    const std::string what = "task " + std::to_string(i);
    py::object item = tasks[i];
    if (!py::isinstance<py::sequence>(item) || py::len(item) != 3) {
      throw InvalidArgument(what + ": expected a (J, xdot, a) tuple");
    }
    py::sequence t = item.cast<py::sequence>();
    Js.push_back(matrixX(t[0], (what + " J").c_str(), -1, n));
    n = Js.back().cols();
    xs.push_back(vectorX(t[1], (what + " xdot").c_str(), Js.back().rows()));
    as.push_back(activationValue(t[2], (what + " activation").c_str()));
    checks::finite((what + " J").c_str(), Js.back());
    checks::finite((what + " xdot").c_str(), xs.back());
    if (!std::isfinite(as.back())) throw NonFiniteError(what + ": activation must be finite");
  }
  std::vector<int> dims;
  for (const auto& J : Js) dims.push_back(static_cast<int>(J.rows()));
  RecursiveSolver solver(static_cast<int>(n), dims, SolverOptions{damping, tolerance});
  std::vector<TaskTerm> terms(Js.size());
  for (std::size_t i = 0; i < Js.size(); ++i) terms[i] = TaskTerm{&Js[i], &xs[i], as[i]};
  Eigen::VectorXd zeta(n);
  const Status s = solver.solve(terms.data(), zeta);
  if (isFailure(s)) throw Error(std::string("solve failed: ") + statusString(s));
  return zeta;
}

// TaskPriority.update, the call a Python control loop makes every cycle, as a METH_FASTCALL
// method: pybind11's generic dispatcher (argument vectors on the heap, overload and keyword
// resolution) costs about 0.13 us of a 1.2 us cycle. Same arguments, conversions, errors and
// result as the pybind11 methods (update_arm_only, step).
PyObject* updateFastcall(PyObject* self, PyObject* const* args, Py_ssize_t nargs, PyObject* kwnames) {
  try {
    static const char* const kNames[3] = {"eta", "q", "out"};
    PyObject* given[3] = {nullptr, nullptr, nullptr};
    if (nargs > 3) {
      throw py::type_error("update() takes at most 3 arguments (eta, q, out), " + std::to_string(nargs) + " given");
    }
    for (Py_ssize_t i = 0; i < nargs; ++i) given[i] = args[i];
    const Py_ssize_t nkw = kwnames != nullptr ? PyTuple_GET_SIZE(kwnames) : 0;
    for (Py_ssize_t j = 0; j < nkw; ++j) {
      const char* name = PyUnicode_AsUTF8(PyTuple_GET_ITEM(kwnames, j));
      if (name == nullptr) throw py::error_already_set();
      int slot = -1;
      for (int k = 0; k < 3; ++k) {
        if (std::strcmp(name, kNames[k]) == 0) slot = k;
      }
      if (slot < 0) throw py::type_error(std::string("update() got an unexpected keyword argument '") + name + "'");
      if (given[slot] != nullptr) throw py::type_error(std::string("update() got multiple values for argument '") + name + "'");
      given[slot] = args[nargs + j];
    }
    for (int k = 0; k < 2; ++k) {
      if (given[k] == nullptr) throw py::type_error(std::string("update() missing required argument '") + kNames[k] + "'");
    }
    TaskPriority& c = py::cast<TaskPriority&>(py::handle(self));
    py::detail::make_caster<InArray> eta, q;
    for (int k = 0; k < 2; ++k) {
      if (!(k == 0 ? eta : q).load(given[k], true)) {
        throw py::type_error(std::string("update(): ") + kNames[k] + " must be an array of numbers, received an object of type " +
                             Py_TYPE(given[k])->tp_name);
      }
    }
    const StateView st = stateView(c.model(), static_cast<InArray&>(eta), static_cast<InArray&>(q));
    const OutArray out{given[2] != nullptr ? py::reinterpret_borrow<py::object>(given[2]) : py::none()};
    const UpdateGuard guard(c);
    return vectorResult(c.update(st.eta, st.q), out).release().ptr();
  } catch (...) {
    py::detail::try_translate_exceptions();  // kinstack's errors and pybind11's, as in any binding
    return nullptr;
  }
}

// The first line is the signature in pybind11's form, which stub generators read.
PyMethodDef kUpdateDef{
    "update", reinterpret_cast<PyCFunction>(reinterpret_cast<void (*)()>(&updateFastcall)), METH_FASTCALL | METH_KEYWORDS,
    R"doc(update(self, eta: numpy.typing.ArrayLike, q: numpy.typing.ArrayLike, out: numpy.typing.NDArray[numpy.float64] | None = None) -> numpy.typing.NDArray[numpy.float64]

One control cycle.

Args:
    eta: (6,) measured base pose [m, rad]. q: (n_joints,) measured joint positions.
    out: optional (dof,) float64 array to write zeta into (and return), so that a loop
        allocates nothing per cycle.

Returns:
    zeta (dof,): base rates in ``robot.base_axes`` order, then joint rates.
)doc"};

}  // namespace

// A custom task written in Python is kept alive by the controller's C++ shared_ptr (pybind11's
// trampoline life support holds one reference to the Python object for all the C++ copies).
// When that task refers back to its controller (self.ctrl = ...), the cycle runs through C++,
// where Python's garbage collector cannot see it: the controller takes part in GC and reports
// the references its tasks' life support holds, so such cycles are collected.
static void controllerTakesPartInGc(PyHeapTypeObject* heap_type) {
  auto* type = &heap_type->ht_type;
  type->tp_flags |= Py_TPFLAGS_HAVE_GC;
  type->tp_traverse = [](PyObject* self, visitproc visit, void* arg) -> int {
    Py_VISIT(Py_TYPE(self));
    if (!py::detail::is_holder_constructed(self)) return 0;
    const auto& ctrl = py::cast<const TaskPriority&>(py::handle(self));
    for (const auto& task : ctrl.tasks()) {
      if (const auto* life = std::get_deleter<py::detail::smart_holder_type_caster_support::shared_ptr_trampoline_self_life_support>(task)) {
        Py_VISIT(life->self);
      }
    }
    return 0;
  };
  // Nothing to clear here: the cycle breaks where the task's own attributes are cleared.
  type->tp_clear = [](PyObject*) -> int { return 0; };
}

// A scheduler keeps its controller's Python object alive (keep_alive: a strong reference in
// pybind11's patient list). It reports that reference to the garbage collector, so that a cycle
// through it (a custom task that refers to the scheduler) is collected: task -> scheduler ->
// controller -> the task's life support -> task.
static void schedulerTakesPartInGc(PyHeapTypeObject* heap_type) {
  auto* type = &heap_type->ht_type;
  type->tp_flags |= Py_TPFLAGS_HAVE_GC;
  type->tp_traverse = [](PyObject* self, visitproc visit, void* arg) -> int {
    Py_VISIT(Py_TYPE(self));
    int status = 0;
    py::detail::with_internals([&](py::detail::internals& internals) {
      const auto found = internals.patients.find(self);
      if (found == internals.patients.end()) return;
      for (PyObject* patient : found->second) {
        if (patient != nullptr && (status = visit(patient, arg)) != 0) return;
      }
    });
    return status;
  };
  type->tp_clear = [](PyObject*) -> int { return 0; };  // as the controller's
}

void bindController(py::module_& m) {

  m.def("solve", &solveStack, py::arg("tasks"), py::arg("damping") = 0.0, py::arg("tolerance") = 1e-6, R"doc(
The extended recursive task-priority algorithm (lecture 4, section 1.4) on explicit tasks.

Args:
    tasks: sequence of ``(J, xdot, a)`` in priority order (first = highest), ``J`` of shape
        ``(m_i, n)``, ``xdot`` ``(m_i,)``, activation ``a`` (0 omits the task).
    damping: lambda >= 0. 0: Moore-Penrose pseudo-inverse of the truncated SVD. > 0: damped
        least squares ``V_r diag(s / (s^2 + lambda^2)) U_r^T`` over the kept singular values in
        the velocity update, while the null-space projector stays exact (strict priority).
    tolerance: singular values <= tolerance count as zero (default 1e-6).

The rank decision and the result are those of a truncated SVD of each ``J_i P_(i-1)``, to
rounding, at any scale and conditioning (fast Gram-matrix paths are used only where a
rounding-aware certificate proves them exact; otherwise a Jacobi SVD).

Returns:
    ``zeta`` (n,) with ``zeta_i = zeta_(i-1) + pinv(J_i P_(i-1)) (a_i xdot_i - J_i zeta_(i-1))``,
    ``P_i = P_(i-1) - pinv(J_i P_(i-1)) J_i P_(i-1)``.
)doc");

  py::class_<LevelReportView>(m, "LevelReport", R"doc(
One level of the conflict report (:meth:`TaskPriority.report`).

Its fields: ``name`` (the task's name), ``active`` (taken into account: ``a != 0``),
``activation`` (``a`` as returned), ``rows`` (``m``), ``rank`` (rank of ``J P``, 0 when skipped),
``min_singular_value`` (smallest kept singular value of ``J P``; a certified lower bound on the
fast paths), ``requested`` (``(m,)``: ``a xdot``), ``achieved`` (``(m,)``: ``J zeta``),
``residual`` (``norm(requested - achieved)``, 0 when inactive), ``method`` (the solver path:
``"skipped"``, ``"cholesky"``, ``"eigen"`` or ``"svd"``) and ``saturation`` (with
``saturation="priority"``: ``"scaled"`` for the level whose increment was scaled to fit the
velocity bounds, ``"dropped"`` for the active levels below it, left out for the cycle, whose rank 0
is the cut and not a conflict; ``"none"`` otherwise). With ``solver="hqp"`` also ``slack`` (the
violation of the level's rows: equality rows ``norm(J zeta - xdot)``, a set task's damper rows how
far they are outside their bounds) and ``active_inequalities`` (the level's inequality rows held at
a bound); a set task is then ``active`` when it holds one, its ``requested`` is zero and its
``residual`` the slack.
)doc")
      .def_readonly("name", &LevelReportView::name)
      .def_property_readonly("active", [](const LevelReportView& v) { return v.r.active; })
      .def_property_readonly("activation", [](const LevelReportView& v) { return v.r.activation; })
      .def_property_readonly("rows", [](const LevelReportView& v) { return v.r.rows; })
      .def_property_readonly("rank", [](const LevelReportView& v) { return v.r.rank; })
      .def_property_readonly("min_singular_value", [](const LevelReportView& v) { return v.r.min_singular_value; })
      .def_property_readonly("requested", [](const LevelReportView& v) { return v.r.requested; })
      .def_property_readonly("achieved", [](const LevelReportView& v) { return v.r.achieved; })
      .def_property_readonly("residual", [](const LevelReportView& v) { return v.r.residual; })
      .def_readonly("method", &LevelReportView::method)
      .def_property_readonly("saturation", [](const LevelReportView& v) { return saturationName(v.r.saturation); })
      .def_property_readonly("slack", [](const LevelReportView& v) { return v.r.slack; })
      .def_property_readonly("active_inequalities", [](const LevelReportView& v) { return v.r.active_inequalities; })
      .def_property_readonly("deficient", [](const LevelReportView& v) { return v.r.deficient; },
                             "The level lost rank to the levels above (active, solved, rank below its rows and dof): "
                             "the one rule of the log's task_deficient and the node's diagnostics.")
      .def("__repr__", [](const LevelReportView& v) {
        char buf[200];
        std::snprintf(buf, sizeof buf, "active=%s, a=%g, rank=%d/%d, residual=%.3g, path=%s%s%s)", v.r.active ? "True" : "False",
                      v.r.activation, v.r.rank, v.r.rows, v.r.residual, v.method.c_str(),
                      v.r.saturation == LevelSaturation::None ? "" : ", saturation=",
                      v.r.saturation == LevelSaturation::None ? "" : saturationName(v.r.saturation));
        return "LevelReport('" + v.name + "', " + buf;
      });

  py::classh<TaskPriority>(m, "TaskPriority", py::custom_type_setup(&controllerTakesPartInGc), R"doc(
Task-priority controller of a robot.

Args:
    robot: a :class:`kinstack.Robot` (its model is shared, not copied).
    tasks: tasks in priority order (first = highest); set tasks (joint limits, obstacles) belong
        at the top.
    damping: lambda >= 0 of the velocity update (see :func:`kinstack.solve`).
    max_velocity: None, one bound for every DOF, one per DOF ([rad/s] or [m/s]) or ``"urdf"``
        (:meth:`Robot.velocity_limits`: each joint's ``<limit velocity>``, none on the base
        axes; as a scenario's ``max_velocity = "urdf"``); when any component of zeta would exceed its bound, zeta is scaled down uniformly, which keeps its
        direction and the priorities.
    tolerance: singular values <= tolerance count as zero.
    switching: ``"discrete"`` (the lecture's activation functions) or ``"continuous"``: set-task
        activations ramp smoothly (smoothstep) across the band between their activation and
        deactivation thresholds, and with t tasks in transition (``0 < abs(a) < 1``) the command is a
        blend of t + 1 discrete solves (the j most active on, coefficients given by the sorted
        activations), so the command does not jump when a task switches and the cost grows
        linearly with t.
    solver: ``"recursive"`` (default: the lecture's extended recursive algorithm, set tasks switched
        on by their activations, ``max_velocity`` met by scaling) or ``"hqp"`` (the hierarchical
        QP, :class:`kinstack.HierarchicalSolver`: level 0, hard, ``|zeta_j| <= max_velocity_j`` and
        ``|zeta - zeta_prev| <= max_acceleration dt``; each task one level in stack order, an
        equality task ``J zeta = xdot``, a set task its velocity-damper rows
        ``J_sigma zeta >= (rate / band) (edge - sigma)``; solved lexicographically, ``zeta`` the
        minimum-norm vector among the optima; never infeasible, never scaled).
    max_acceleration: ``solver="hqp"`` only: None, one bound or one per DOF ([rad/s^2] or
        [m/s^2]) on ``|zeta - zeta_prev| / dt``, hard; where the previous command lies too far
        outside ``max_velocity`` for both, ``max_velocity`` wins (:attr:`acceleration_overridden`).
    dt: the control period [s] for ``max_acceleration``.
    saturation: what ``max_velocity`` does to a command beyond a bound: ``"uniform"`` (default,
        the whole zeta scaled down; keeps its direction, so a low level that asks for too much
        slows the set tasks' push too) or ``"priority"`` (the levels above the first one whose
        command would exceed a bound keep their solution exactly, that level's increment is
        scaled to fit, the levels below it are dropped for the cycle; see
        :attr:`saturated_level`).

Each :meth:`update` refreshes every task's Jacobian, desired velocity and activation from the
current state, then runs the recursion.
)doc")
      .def(py::init([](const std::shared_ptr<Robot>& robot, const std::vector<std::shared_ptr<tasks::Task>>& tasks,
                       double damping, const py::object& max_velocity, double tolerance, const std::string& switching,
                       const std::string& saturation, const std::string& solver, const py::object& max_acceleration,
                       double dt) {
             if (!robot) throw InvalidArgument("robot must be a kinstack.Robot, received None");
             const ControllerOptions o = controllerOptions(*robot, damping, max_velocity, tolerance, switching, saturation,
                                                           solver, max_acceleration, dt);
             return std::make_shared<TaskPriority>(robot->modelPtr(), tasks, o);
           }),
           py::arg("robot"), py::arg("tasks"), py::arg("damping") = 0.0, py::arg("max_velocity") = py::none(),
           py::arg("tolerance") = 1e-6, py::arg("switching") = "discrete", py::arg("saturation") = "uniform",
           py::arg("solver") = "recursive", py::arg("max_acceleration") = py::none(), py::arg("dt") = 0.0,
           py::keep_alive<1, 2>())
      .def_property_readonly("solver", [](const TaskPriority& c) { return solverKindName(c.options().solver); },
                             "``\"recursive\"`` (the lecture's recursion) or ``\"hqp\"`` (the hierarchical QP).")
      .def_property_readonly(
          "solver_iterations",
          [](const TaskPriority& c) { return c.hierarchicalSolver() ? c.hierarchicalSolver()->iterations() : 1; },
          "``solver='hqp'``: the active-set iterations (recursions) of the last update; 1 for the recursion.")
      .def(
          "set_previous_command",
          [](TaskPriority& c, const Array& zeta) { c.setPreviousCommand(vectorView(zeta, "previous command", c.model().dof())); },
          py::arg("zeta"),
          "The command the next update's ``max_acceleration`` starts from (``zeta`` until then): the measured "
          "velocity when the controller takes over a moving robot.")
      .def_property_readonly("acceleration_overridden", &TaskPriority::accelerationOverridden,
                             "``solver='hqp'`` with ``max_acceleration``: whether ``max_velocity`` won over the "
                             "acceleration bound for some DOF in the last update (the previous command was too far "
                             "outside it).")
      .def_property(
          "saturation",
          [](const TaskPriority& c) { return c.options().saturation == Saturation::Priority ? "priority" : "uniform"; },
          [](TaskPriority& c, const std::string& mode) { c.setSaturation(saturationValue(mode)); },
          "'uniform' (the whole zeta scaled down) or 'priority' (the levels above the first that exceeds a bound keep their solution).")
      .def_property_readonly(
          "saturated_level",
          [](const TaskPriority& c) -> py::object {
            if (c.saturatedLevel() < 0) return py::none();
            return py::int_(c.saturatedLevel());
          },
          "saturation='priority': the index of the level whose increment was scaled in the last update (the levels "
          "below it were dropped), or None.")
      .def_property_readonly("saturated_level_fraction", &TaskPriority::saturatedLevelFraction,
                             "saturation='priority': the fraction in [0, 1] of the saturated level's increment kept.")
      .def_property_readonly("activations", [](const TaskPriority& c) { return c.activations(); },
                             "Activation of each task after the last update.")
      .def(
          "margins",
          [](const TaskPriority& c, const InArray& eta, const InArray& q) {
            const StateView st = stateView(c.model(), eta, q);
            Eigen::VectorXd out(static_cast<Eigen::Index>(c.tasks().size()));
            c.margins(st.eta, st.q, out);
            return vectorResult(out, OutArray{py::none()});
          },
          py::arg("eta"), py::arg("q"), R"doc(
The margin of every task at the state ``(eta, q)``: for a set task the signed distance to the
border of its safe set (>= 0 inside: the joint's distance to its limit, a clearance, altitude
above its minimum, ...), NaN for an equality task. Evaluated without touching the tasks or the
last command, so a simulator can check safety between control steps.

Returns:
    ``(n_tasks,)`` array.
)doc")
      .def_property_readonly("zeta", [](const TaskPriority& c) { return c.zeta(); }, "zeta of the last update.")
      .def_property_readonly("status", [](const TaskPriority& c) { return statusName(c.status()); },
                             "Outcome of the last update: 'ok', 'rank_deficient', 'saturated', ...")
      .def_property_readonly("status_detail", &statusDetail,
                             "The status, and for 'rank_deficient' the first rank-deficient level (task, rank, rows).")
      .def_property_readonly(
          "first_rank_deficient",
          [](const TaskPriority& c) -> py::object {
            if (c.firstRankDeficientLevel() < 0) return py::none();
            return py::int_(c.firstRankDeficientLevel());
          },
          "Index of the first active task that was rank deficient in the last update, or None.")
      .def(
          "report",
          [](const TaskPriority& c) {
            if (!c.hasUpdated()) {
              throw InvalidArgument("report(): no update has run yet (or since reset()); call update(eta, q) first");
            }
            std::vector<LevelReportView> out;
            for (std::size_t i = 0; i < c.report().size(); ++i) {
              out.push_back({c.tasks()[i]->name(), c.report()[i], levelMethodName(c.report()[i].method)});
            }
            return out;
          },
          R"doc(
The conflict report of the last update: one :class:`kinstack.LevelReport` per task, in stack
order, saying what each level asked for (``requested = a xdot``), what it got (``achieved = J
zeta``, with the recursion's command before the uniform velocity scaling), the residual norm, the
rank and smallest kept singular value of ``J P`` and the solver path. A level whose residual is
large while ``rank < rows`` lost to the levels above it. Raises InvalidArgumentError before the
first update (there is no cycle to report).
)doc")
      .def_property_readonly("velocity_scale", &TaskPriority::velocityScale,
                             "Uniform scale (<= 1) applied by max_velocity in the last update.")
      .def_property_readonly("tasks", &TaskPriority::tasks, "The tasks, in priority order.")
      .def_property_readonly("dof", [](const TaskPriority& c) { return c.model().dof(); })
      .def_property("damping", [](const TaskPriority& c) { return c.options().damping; }, &TaskPriority::setDamping)
      .def(
          "update_arm_only",
          [](TaskPriority& c, const InArray& eta, const InArray& q, const OutArray& out, const py::object& base_velocity) {
            const StateView st = stateView(c.model(), eta, q);
            const UpdateGuard guard(c);
            if (base_velocity.is_none()) return vectorResult(c.updateArmOnly(st.eta, st.q), out);
            const Eigen::VectorXd vb = vectorX(base_velocity, "base_velocity", c.model().nBase());
            return vectorResult(c.updateArmWithKnownBase(st.eta, st.q, vb), out);
          },
          py::arg("eta"), py::arg("q"), py::arg("out") = py::none(), py::arg("base_velocity") = py::none(), R"doc(
Multi-rate fast update (lecture 4, section 3.2): the same tasks, refreshed at the measured state,
solved over the arm joints only. The base entries of the result are exactly zero.

Args:
    base_velocity: None (the lecture's: the base treated as fixed), or the base's ``(n_base,)``
        quasi-velocities (the held command, or the measured ones) as a known motion: the two-pass
        scheme, whose arm part together with ``base_velocity`` meets the tasks as a full update.
)doc")
      .def_property(
          "switching",
          [](const TaskPriority& c) { return c.options().switching == Switching::Continuous ? "continuous" : "discrete"; },
          [](TaskPriority& c, const std::string& mode) {
            if (mode != "discrete" && mode != "continuous") {
              throw InvalidArgument("switching must be \"discrete\" or \"continuous\", received \"" + mode + "\"");
            }
            c.setSwitching(mode == "continuous" ? Switching::Continuous : Switching::Discrete);
          },
          "'discrete' (the lecture's activation functions) or 'continuous' (smooth activations; a set task in transition blends the stack solved with it on and off).")
      .def_property("velocity_scale_setting", &TaskPriority::velocityScaleSetting, &TaskPriority::setVelocityScale,
                    "Remedy (a): constant factor in (0, 1] on zeta (slows the whole system down).")
      .def(
          "set_slowdown",
          [](TaskPriority& c, const py::object& goal_task, double distance, double min_scale) {
            c.setSlowdown(DistanceSlowdown{taskIndex(c, goal_task, "set_slowdown"), distance, min_scale});
          },
          py::arg("goal_task"), py::arg("distance"), py::arg("min_scale") = 0.2, R"doc(
Remedy (b): scale zeta by ``min_scale + (1 - min_scale) * min(1, d / distance)``, with ``d`` the
position error [m] of ``goal_task``: a Position or Pose task of the stack, or its index.
)doc")
      .def("clear_slowdown", &TaskPriority::clearSlowdown)
      .def(
          "set_reach_weighting",
          [](TaskPriority& c, const py::object& goal_task, double inner, double outer, double base_weight) {
            c.setReachWeighting(ReachWeighting{taskIndex(c, goal_task, "set_reach_weighting"), inner, outer, base_weight});
          },
          py::arg("goal_task"), py::arg("inner"), py::arg("outer"), py::arg("base_weight") = 100.0, R"doc(
Remedy (c): weighted pseudo-inverse (minimum ``||W^1/2 zeta||``) with the base DOF at weight
``base_weight`` when the goal task's target is within ``inner`` [m] of the arm's first joint, 1 beyond
``outer`` [m], and a smooth blend between, so the arm does the fine work and the base only moves when
it must.
)doc")
      .def("clear_reach_weighting", &TaskPriority::clearReachWeighting)
      .def(
          "set_weights", [](TaskPriority& c, const py::object& w) { c.setWeights(vectorX(w, "weights", c.model().dof())); },
          py::arg("weights"), "Static weights per DOF (> 0) of the weighted pseudo-inverse.")
      .def("clear_weights", &TaskPriority::clearWeights)
      .def_property_readonly("weights", [](const TaskPriority& c) { return c.effectiveWeights(); },
                             "Weights per DOF used in the last update.")
      .def("reset", &TaskPriority::reset, "Clear the hysteresis state of every task and the last command.");
  {
    py::object cls = m.attr("TaskPriority");
    PyObject* descr = PyDescr_NewMethod(reinterpret_cast<PyTypeObject*>(cls.ptr()), &kUpdateDef);
    if (descr == nullptr) throw py::error_already_set();
    py::setattr(cls, "update", py::reinterpret_steal<py::object>(descr));
  }

  py::classh<MultiRateScheduler>(m, "MultiRateScheduler", py::custom_type_setup(&schedulerTakesPartInGc), R"doc(
Multi-rate control (lecture 4, section 3.2): call :meth:`step` at ``arm_rate`` [Hz] with the state
measured at that rate. Every ``arm_rate / full_rate``-th call (the first included) runs the full
update (base and arm); the others run :meth:`TaskPriority.update_arm_only`. The returned command
holds the base part of the last full update and the arm part of the current call.

``arm_tick="locked_base"`` (default, the lecture's) solves the arm for a fixed base and adds the
held base command on top; ``"known_base_motion"`` solves the arm with the held base command as a
known motion (two-pass), so that the whole command meets the tasks.
)doc")
      .def(py::init([](const std::shared_ptr<TaskPriority>& c, double full_rate, double arm_rate, const std::string& arm_tick) {
             if (arm_tick != "locked_base" && arm_tick != "known_base_motion") {
               throw InvalidArgument("arm_tick must be \"locked_base\" or \"known_base_motion\", received \"" + arm_tick + "\"");
             }
             return std::make_shared<MultiRateScheduler>(
                 c, full_rate, arm_rate, arm_tick == "locked_base" ? ArmTick::LockedBase : ArmTick::KnownBaseMotion);
           }),
           py::arg("controller"), py::arg("full_rate"), py::arg("arm_rate"), py::arg("arm_tick") = "locked_base",
           py::keep_alive<1, 2>())
      .def_property_readonly("arm_tick", [](const MultiRateScheduler& s) {
        return s.armTick() == ArmTick::LockedBase ? "locked_base" : "known_base_motion";
      }, "\"locked_base\" (the lecture's) or \"known_base_motion\" (two-pass).")
      .def(
          "step",
          [](MultiRateScheduler& s, const InArray& eta, const InArray& q, const OutArray& out) {
            const StateView st = stateView(s.controller().model(), eta, q);
            const UpdateGuard guard(s.controller());
            return vectorResult(s.step(st.eta, st.q), out);
          },
          py::arg("eta"), py::arg("q"), py::arg("out") = py::none(),
          "One tick: ``zeta`` (dof,), written into ``out`` when given (see :meth:`TaskPriority.update`).")
      .def_property_readonly(
          "controller", [](MultiRateScheduler& s) -> TaskPriority& { return s.controller(); },
          py::return_value_policy::reference_internal, "The controller it runs.")
      .def_property_readonly("full_updates", &MultiRateScheduler::fullUpdates)
      .def_property_readonly("arm_updates", &MultiRateScheduler::armUpdates)
      .def_property_readonly("last_was_full", &MultiRateScheduler::lastWasFull)
      .def_property_readonly("ticks_per_full_update", &MultiRateScheduler::ticksPerFullUpdate)
      .def("reset", &MultiRateScheduler::reset);
}

}  // namespace bindings
}  // namespace kinstack
