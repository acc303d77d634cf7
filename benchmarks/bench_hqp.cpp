// The hierarchical QP's whole control cycle (TaskPriority::update with SolverKind::Hqp:
// kinematics, every task's rows, the active-set solve) against the recursion's, in closed loop:
// each cycle's command is integrated (kinematic plant, dt = 0.01 s) so that the warm start sees
// what a control loop gives it. Episodes of `steps` cycles from the problem's initial state,
// repeated; per-cycle median, p99 and maximum (each the median over three rounds that alternate
// between the cases), and the mean active-set iterations, as JSON for benchmarks/RESULTS.md.
//
//   bench_hqp [--cycles N] [--json FILE]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <string>
#include <vector>

#include "problems.hpp"

namespace {

using namespace kinstack;

struct Figures {
  std::string name, solver;
  double median, p99, max, iterations;
};

double percentile(std::vector<double> v, double p) {
  const auto k = static_cast<std::ptrdiff_t>(p * static_cast<double>(v.size() - 1));
  std::nth_element(v.begin(), v.begin() + k, v.end());
  return v[static_cast<std::size_t>(k)];
}

Figures run(const std::string& name, bench::Problem p, SolverKind solver, long cycles, int steps) {
  ControllerOptions o;
  o.solver = solver;
  o.max_velocity = Eigen::VectorXd::Constant(1, 0.3);
  for (auto& t : p.tasks) t->reset();
  TaskPriority ctrl(p.model, p.tasks, o);
  const double dt = 0.01;
  Eigen::VectorXd eta = p.eta, q = p.q, eta_next(6), q_next(q.size());
  std::vector<double> samples;
  samples.reserve(static_cast<std::size_t>(cycles));
  double iterations = 0.0;
  for (long k = 0; k < cycles; ++k) {
    if (k % steps == 0) {  // a new episode from the initial state
      eta = p.eta;
      q = p.q;
      ctrl.reset();
    }
    const auto t0 = std::chrono::steady_clock::now();
    const Eigen::VectorXd& zeta = ctrl.update(eta, q);
    const auto t1 = std::chrono::steady_clock::now();
    samples.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
    if (ctrl.hierarchicalSolver() != nullptr) iterations += ctrl.hierarchicalSolver()->iterations();
    integrate(*p.model, eta, q, zeta, dt, eta_next, q_next);
    eta = eta_next;
    q = q_next;
  }
  Figures f{name, solverKindName(solver), percentile(samples, 0.5), percentile(samples, 0.99),
            *std::max_element(samples.begin(), samples.end()), iterations / static_cast<double>(cycles)};
  std::printf("%-10s %-9s median %6.2f us  p99 %6.2f us  max %7.2f us  iterations/cycle %.2f\n", f.name.c_str(),
              f.solver.c_str(), f.median, f.p99, f.max, f.iterations);
  return f;
}

}  // namespace

int main(int argc, char** argv) {
  long cycles = 200000;
  std::string json;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--cycles") == 0 && i + 1 < argc) cycles = std::atol(argv[++i]);
    if (std::strcmp(argv[i], "--json") == 0 && i + 1 < argc) json = argv[++i];
  }
  // Three rounds that alternate between the cases; each figure is the median over the rounds (a
  // burst of load from another tenant of this shared machine moves one round only).
  constexpr int kRounds = 3;
  std::vector<std::vector<Figures>> rounds(4);
  for (int round = 0; round < kRounds; ++round) {
    int c = 0;
    for (SolverKind s : {SolverKind::Recursive, SolverKind::Hqp}) {
      rounds[static_cast<std::size_t>(c++)].push_back(run("uvms", bench::uvms(), s, cycles, 2000));
      rounds[static_cast<std::size_t>(c++)].push_back(run("mobile10", bench::mobile10(), s, cycles, 1000));
    }
  }
  std::vector<Figures> all;
  for (auto& r : rounds) {
    Figures f = r[0];
    auto middle = [&](double Figures::*field) {
      std::vector<double> v;
      for (const Figures& x : r) v.push_back(x.*field);
      std::sort(v.begin(), v.end());
      return v[v.size() / 2];
    };
    f.median = middle(&Figures::median);
    f.p99 = middle(&Figures::p99);
    f.max = middle(&Figures::max);
    std::printf("median of %d rounds: %-10s %-9s median %6.2f us  p99 %6.2f us\n", kRounds, f.name.c_str(), f.solver.c_str(),
                f.median, f.p99);
    all.push_back(f);
  }
  if (!json.empty()) {
    std::ofstream out(json);
    out << "{\n  \"cycles\": " << cycles << ",\n  \"rounds\": " << kRounds << ",\n  \"dt\": 0.01,\n  \"cases\": [\n";
    for (std::size_t i = 0; i < all.size(); ++i) {
      const Figures& f = all[i];
      char line[320];
      std::snprintf(line, sizeof line,
                    "    {\"problem\": \"%s\", \"solver\": \"%s\", \"median_us\": %.3f, \"p99_us\": %.3f, \"max_us\": %.3f, "
                    "\"iterations_per_cycle\": %.3f}%s\n",
                    f.name.c_str(), f.solver.c_str(), f.median, f.p99, f.max, f.iterations, i + 1 < all.size() ? "," : "");
      out << line;
    }
    out << "  ]\n}\n";
  }
  return 0;
}
