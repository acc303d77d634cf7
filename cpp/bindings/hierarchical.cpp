// Python binding of the hierarchical QP on explicit rows (kinstack.HierarchicalSolver).
#include <cmath>
#include <string>
#include <vector>

#include "bindings.hpp"

namespace kinstack {
namespace bindings {

namespace {

// The rows of one solve, copied and checked with messages that name the level and row.
struct HqpInput {
  Eigen::VectorXd lower0, upper0;
  std::vector<Eigen::MatrixXd> A;
  std::vector<Eigen::VectorXd> lower, upper;
  std::vector<HqpLevel> levels;
};

void checkInterval(double lo, double hi, const std::string& what) {
  if (std::isnan(lo) || std::isnan(hi)) throw NonFiniteError(what + ": a bound is NaN");
  if (lo > hi) {
    throw InvalidArgument(what + ": lower bound " + std::to_string(lo) + " > upper bound " + std::to_string(hi));
  }
  if (lo == INFINITY || hi == -INFINITY) throw InvalidArgument(what + ": the interval is empty (an infinite bound on the wrong side)");
}

HqpInput hqpInput(const HierarchicalSolver& s, const py::object& lower, const py::object& upper, const py::sequence& levels) {
  HqpInput in;
  const Eigen::Index n = s.dof();
  in.lower0 = vectorX(lower, "lower", n);
  in.upper0 = vectorX(upper, "upper", n);
  for (Eigen::Index j = 0; j < n; ++j) checkInterval(in.lower0[j], in.upper0[j], "bound on zeta[" + std::to_string(j) + "]");
  if (static_cast<int>(py::len(levels)) != s.numLevels()) {
    throw ShapeError("solve: expected " + std::to_string(s.numLevels()) + " levels (the solver's level_rows), received " +
                     std::to_string(py::len(levels)));
  }
  in.A.resize(py::len(levels));
  in.lower.resize(py::len(levels));
  in.upper.resize(py::len(levels));
  for (std::size_t k = 0; k < py::len(levels); ++k) {
    const std::string what = "level " + std::to_string(k + 1);
    py::object item = levels[k];
    if (!py::isinstance<py::sequence>(item) || py::len(item) != 3) throw InvalidArgument(what + ": expected an (A, lower, upper) tuple");
    py::sequence t = item.cast<py::sequence>();
    const int m = s.levelRows(static_cast<int>(k) + 1);
    in.A[k] = matrixX(t[0], (what + " A").c_str(), m, n);
    in.lower[k] = vectorX(t[1], (what + " lower").c_str(), m);
    in.upper[k] = vectorX(t[2], (what + " upper").c_str(), m);
    checks::finite((what + " A").c_str(), in.A[k]);
    for (int r = 0; r < m; ++r) {
      const std::string row = what + " row " + std::to_string(r);
      checkInterval(in.lower[k][r], in.upper[k][r], row);
      if (in.lower[k][r] == in.upper[k][r] && !std::isfinite(in.lower[k][r])) {
        throw NonFiniteError(row + ": an equality row needs a finite value");
      }
    }
  }
  for (std::size_t k = 0; k < in.A.size(); ++k) in.levels.push_back(HqpLevel{&in.A[k], &in.lower[k], &in.upper[k]});
  return in;
}

int levelIndex(const HierarchicalSolver& s, int level) {
  if (level < 0 || level > s.numLevels()) {
    throw InvalidArgument("level " + std::to_string(level) + " is out of range (0 to " + std::to_string(s.numLevels()) +
                          "; 0 is the bounds on zeta)");
  }
  return level;
}

}  // namespace

void bindHierarchical(py::module_& m) {
  struct Solver {
    HierarchicalSolver solver;
    Status status = Status::Ok;
  };
  py::class_<Solver>(m, "HierarchicalSolver", R"doc(
Strict priorities over equalities and inequalities: the hierarchical QP on explicit rows.

Unknowns ``zeta`` (``dof``). Level 0, hard: ``lower <= zeta <= upper``. Level ``k >= 1``:
``lower_k <= A_k zeta <= upper_k`` (``lower == upper``: an equality row; ``+-inf``: no bound on that
side). Solved lexicographically: level ``k`` minimises the squared violation of its rows among the
``zeta`` that keep every level above at its optimum; last, ``zeta`` is the minimum-norm vector
among the optima. Only level 0 is hard, so the problem is never infeasible.

A primal active-set method whose equality subproblem is the lecture's recursion
(:func:`kinstack.solve`), warm-started from the previous solve's working set. This is the solver
behind ``TaskPriority(..., solver="hqp")``; on its own it takes rows built by the caller.

Args:
    dof: number of unknowns (>= 1).
    level_rows: rows of each level below level 0 (each >= 0).
    tolerance: singular values <= tolerance count as zero (rank decision), default 1e-6.
    max_iterations: active-set iterations per solve before status ``"iteration_limit"``.
)doc")
      .def(py::init([](int dof, const std::vector<int>& level_rows, double tolerance, int max_iterations) {
             HqpOptions o;
             o.tolerance = tolerance;
             o.max_iterations = max_iterations;
             return new Solver{HierarchicalSolver(dof, level_rows, o)};
           }),
           py::arg("dof"), py::arg("level_rows"), py::arg("tolerance") = 1e-6, py::arg("max_iterations") = 200)
      .def(
          "solve",
          [](Solver& s, const py::object& lower, const py::object& upper, const py::sequence& levels) {
            HqpInput in = hqpInput(s.solver, lower, upper, levels);
            Eigen::VectorXd zeta(s.solver.dof());
            s.status = s.solver.solve(in.lower0, in.upper0, in.levels.data(), zeta);
            if (isFailure(s.status)) throw Error(std::string("HierarchicalSolver.solve failed: ") + statusString(s.status));
            return zeta;
          },
          py::arg("lower"), py::arg("upper"), py::arg("levels"), R"doc(
Solves the hierarchy; returns ``zeta`` (dof,).

Args:
    lower, upper: (dof,) bounds on ``zeta`` (level 0, hard).
    levels: one ``(A, lower, upper)`` per level in priority order, ``A`` of shape ``(m_k, dof)``.

Raises ShapeError for a wrong shape, InvalidArgumentError for ``lower > upper`` (naming the level
and row), NonFiniteError for a NaN or infinite ``A``. ``status`` tells whether the iteration
limit was reached (then ``zeta`` is the last iterate: the bounds hold, no inequality it met is
violated).
)doc")
      .def_property_readonly("status", [](const Solver& s) { return std::string(statusName(s.status)); },
                             "Status of the last solve: ``ok``, ``rank_deficient`` or ``iteration_limit``.")
      .def_property_readonly("iterations", [](const Solver& s) { return s.solver.iterations(); },
                             "Active-set iterations (recursions) of the last solve.")
      .def_property_readonly("dof", [](const Solver& s) { return s.solver.dof(); })
      .def_property_readonly("num_levels", [](const Solver& s) { return s.solver.numLevels(); })
      .def(
          "slack_norm",
          [](const Solver& s, int level) { return s.solver.slackNorm(levelIndex(s.solver, level)); }, py::arg("level"),
          "``|w_k|``: how far ``zeta`` violates level ``k``'s rows (0: all met; level 0 is always 0).")
      .def(
          "active_inequalities",
          [](const Solver& s, int level) { return s.solver.activeInequalities(levelIndex(s.solver, level)); },
          py::arg("level"), "Inequality rows of level ``k`` held at a bound (level 0: bounds on ``zeta``).")
      .def(
          "rank", [](const Solver& s, int level) {
            return s.solver.rank(levelIndex(s.solver, level));
          },
          py::arg("level"), "Rank of level ``k``'s held rows in what the levels above leave.")
      .def(
          "row_state",
          [](const Solver& s, int level, int row) {
            const int k = levelIndex(s.solver, level);
            if (row < 0 || row >= s.solver.levelRows(k)) {
              throw InvalidArgument("row_state: row " + std::to_string(row) + " is out of range for level " +
                                    std::to_string(k) + " (" + std::to_string(s.solver.levelRows(k)) + " rows)");
            }
            return s.solver.rowState(k, row);
          },
          py::arg("level"), py::arg("row"), "-1 held at its lower bound, +1 at its upper, 2 an equality, 0 free.")
      .def("reset_working_set", [](Solver& s) { s.solver.resetWorkingSet(); },
           "Forgets the working set: the next solve starts cold.");
}

}  // namespace bindings
}  // namespace kinstack
