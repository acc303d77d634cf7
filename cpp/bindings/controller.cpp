// Python binding of the solver (kinstack.solve) and the controller (kinstack.TaskPriority).
#include "bindings.hpp"

namespace kinstack {
namespace bindings {

namespace {

const char* statusName(Status s) {
  switch (s) {
    case Status::Ok: return "ok";
    case Status::RankDeficient: return "rank_deficient";
    case Status::Saturated: return "saturated";
    case Status::RankDeficientAndSaturated: return "rank_deficient_and_saturated";
    case Status::InvalidInput: return "invalid_input";
    case Status::NonFiniteResult: return "non_finite_result";
  }
  return "unknown";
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
    as.push_back(t[2].cast<double>());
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

}  // namespace

void bindController(py::module_& m) {
  m.def("solve", &solveStack, py::arg("tasks"), py::arg("damping") = 0.0, py::arg("tolerance") = 1e-6, R"doc(
The extended recursive task-priority algorithm (lecture 4, section 1.4) on explicit tasks.

Args:
    tasks: sequence of ``(J, xdot, a)`` in priority order (first = highest), ``J`` of shape
        ``(m_i, n)``, ``xdot`` ``(m_i,)``, activation ``a`` (0 omits the task).
    damping: lambda >= 0. 0: Moore-Penrose pseudo-inverse from the SVD. > 0: damped least
        squares ``V diag(s / (s^2 + lambda^2)) U^T`` in the velocity update, while the null-space
        projector stays exact.
    tolerance: singular values <= tolerance count as zero (default 1e-6).

Returns:
    ``zeta`` (n,) with ``zeta_i = zeta_(i-1) + pinv(J_i P_(i-1)) (a_i xdot_i - J_i zeta_(i-1))``,
    ``P_i = P_(i-1) - pinv(J_i P_(i-1)) J_i P_(i-1)``.
)doc");

  py::classh<TaskPriority>(m, "TaskPriority", R"doc(
Task-priority controller of a robot.

Args:
    robot: a :class:`kinstack.Robot` (its model is shared, not copied).
    tasks: tasks in priority order (first = highest); set tasks (joint limits, obstacles) belong
        at the top.
    damping: lambda >= 0 of the velocity update (see :func:`kinstack.solve`).
    max_velocity: None, one bound for every DOF or one per DOF ([rad/s] or [m/s]); when any
        component of zeta would exceed its bound, zeta is scaled down uniformly, which keeps its
        direction and the priorities.
    tolerance: singular values <= tolerance count as zero.

Each :meth:`update` refreshes every task's Jacobian, desired velocity and activation from the
current state, then runs the recursion.
)doc")
      .def(py::init([](const std::shared_ptr<Robot>& robot, const std::vector<std::shared_ptr<tasks::Task>>& tasks,
                       double damping, const py::object& max_velocity, double tolerance) {
             if (!robot) throw InvalidArgument("robot must be a kinstack.Robot, received None");
             ControllerOptions o;
             o.damping = damping;
             o.tolerance = tolerance;
             if (!max_velocity.is_none()) {
               if (py::isinstance<py::float_>(max_velocity) || py::isinstance<py::int_>(max_velocity)) {
                 o.max_velocity = Eigen::VectorXd::Constant(1, max_velocity.cast<double>());
               } else {
                 o.max_velocity = vectorX(max_velocity, "max_velocity", robot->model().dof());
               }
             }
             return std::make_shared<TaskPriority>(robot->modelPtr(), tasks, o);
           }),
           py::arg("robot"), py::arg("tasks"), py::arg("damping") = 0.0, py::arg("max_velocity") = py::none(),
           py::arg("tolerance") = 1e-6, py::keep_alive<1, 2>())
      .def(
          "update",
          [](TaskPriority& c, const Array& eta, const Array& q) {
            const auto e = vectorView(eta, "eta", 6);
            const auto qq = vectorView(q, "q", c.model().nJoints());
            return Eigen::VectorXd(c.update(e, qq));
          },
          py::arg("eta"), py::arg("q"), R"doc(
One control cycle.

Args:
    eta: (6,) measured base pose [m, rad]. q: (n_joints,) measured joint positions.

Returns:
    zeta (dof,): base rates in ``robot.base_axes`` order, then joint rates.
)doc")
      .def_property_readonly("activations", [](const TaskPriority& c) { return c.activations(); },
                             "Activation of each task after the last update.")
      .def_property_readonly("zeta", [](const TaskPriority& c) { return c.zeta(); }, "zeta of the last update.")
      .def_property_readonly("status", [](const TaskPriority& c) { return statusName(c.status()); },
                             "Outcome of the last update: 'ok', 'rank_deficient', 'saturated', ...")
      .def_property_readonly("velocity_scale", &TaskPriority::velocityScale,
                             "Uniform scale (<= 1) applied by max_velocity in the last update.")
      .def_property_readonly("tasks", &TaskPriority::tasks, "The tasks, in priority order.")
      .def_property_readonly("dof", [](const TaskPriority& c) { return c.model().dof(); })
      .def_property("damping", [](const TaskPriority& c) { return c.options().damping; }, &TaskPriority::setDamping)
      .def("reset", &TaskPriority::reset, "Clear the hysteresis state of every task and the last command.");
}

}  // namespace bindings
}  // namespace kinstack
