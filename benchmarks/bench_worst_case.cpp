// Worst-case cycle times over 10^6 cycles per case (median, p99, p99.9, maximum), written as
// JSON for benchmarks/RESULTS.md:
//   - problem (2) (10-DOF mobile manipulator, pose + 7 joint limits + obstacle) with every set
//     task active, discrete switching, against continuous switching with every set task in its
//     transition band (distinct weights: the layer-cake blend runs t + 1 configurations), and the
//     growth with the number of tasks in transition;
//   - the cost of the exact (SVD) path: the same pose task at a well-conditioned configuration
//     (certified fast path) and at a singular one (the exact path on every level).
//
//   bench_worst_case [--cycles N] [--json FILE]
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
  std::string name;
  double median, p99, p999, max;
  int transitions, configurations;
  std::string methods;
};

double percentile(std::vector<double>& v, double p) {
  const auto k = static_cast<std::ptrdiff_t>(p * static_cast<double>(v.size() - 1));
  std::nth_element(v.begin(), v.begin() + k, v.end());
  return v[static_cast<std::size_t>(k)];
}

// One case: a controller and the state it is timed at (within 1e-8 of q, so that every task
// keeps its state).
struct Case {
  std::string name;
  std::shared_ptr<TaskPriority> ctrl;
  Vector6d eta;
  std::vector<Eigen::VectorXd> qs;
  std::vector<double> t;
};

Case makeCase(const std::string& name, std::shared_ptr<TaskPriority> ctrl, const Vector6d& eta,
              const Eigen::VectorXd& q) {
  Case c{name, std::move(ctrl), eta, {}, {}};
  for (int k = 0; k < 64; ++k) c.qs.push_back(q + Eigen::VectorXd::Constant(q.size(), 1e-8 * k));
  for (int k = 0; k < 1000; ++k) c.ctrl->update(eta, c.qs[static_cast<std::size_t>(k & 63)]);  // warm up
  return c;
}

void run(Case& c, long cycles, Eigen::VectorXd& zeta) {
  for (long k = 0; k < cycles; ++k) {
    const auto t0 = std::chrono::steady_clock::now();
    c.ctrl->update(c.eta, c.qs[static_cast<std::size_t>(k & 63)], zeta);
    const auto t1 = std::chrono::steady_clock::now();
    c.t.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
  }
}

Figures figures(Case& c) {
  const RecursiveSolver& solver = c.ctrl->solver();
  Figures f{c.name, 0, 0, 0, 0, solver.transitions(), solver.configurations(), ""};
  for (int i = 0; i < solver.numTasks(); ++i) f.methods += "-ces"[static_cast<int>(solver.method(i))];
  f.max = *std::max_element(c.t.begin(), c.t.end());
  f.p999 = percentile(c.t, 0.999);
  f.p99 = percentile(c.t, 0.99);
  f.median = percentile(c.t, 0.5);
  std::printf("%-34s median %6.2f us  p99 %6.2f  p99.9 %6.2f  max %7.2f  transitions %d  solves %d  paths %s\n",
              f.name.c_str(), f.median, f.p99, f.p999, f.max, f.transitions, f.configurations, f.methods.c_str());
  return f;
}

// Problem (2) at a state where joint j sits at `depth(j)` inside its upper limit and the obstacle
// at `obstacle_distance` from the tip.
struct Placed {
  bench::Problem p;
  std::shared_ptr<tasks::Obstacle> obstacle;
};
Placed placed(const std::vector<double>& depth, double obstacle_distance) {
  Placed s{bench::mobile10(), nullptr};
  for (int j = 0; j < 7; ++j) s.p.q[j] = s.p.model->joint(j).upper - depth[static_cast<std::size_t>(j)];
  KinematicsData data(*s.p.model);
  computeKinematics(*s.p.model, data, s.p.eta, s.p.q);
  s.obstacle = std::static_pointer_cast<tasks::Obstacle>(s.p.tasks[7]);
  s.obstacle->setCenter(data.T_world_tip.translation() + obstacle_distance * Eigen::Vector3d(0.6, 0.0, 0.8));
  return s;
}

}  // namespace

int main(int argc, char** argv) {
  long cycles = 1000000;
  std::string json, only;  // --case NAME: time that case alone (for profiling)
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--cycles") == 0 && i + 1 < argc) cycles = std::atol(argv[++i]);
    if (std::strcmp(argv[i], "--json") == 0 && i + 1 < argc) json = argv[++i];
    if (std::strcmp(argv[i], "--case") == 0 && i + 1 < argc) only = argv[++i];
  }
  std::vector<Case> cases;
  // Joint-limit band: activation 0.1, deactivation 0.2 from the limit; obstacle band 0.35-0.45 [m].
  const std::vector<double> active(7, 0.05), in_band{0.11, 0.125, 0.14, 0.155, 0.17, 0.18, 0.19};
  auto controller = [](const Placed& s, Switching mode) {
    ControllerOptions o;
    o.switching = mode;
    return std::make_shared<TaskPriority>(s.p.model, s.p.tasks, o);
  };
  {
    Placed s = placed(active, 0.3);
    cases.push_back(makeCase("discrete_all_set_tasks_active", controller(s, Switching::Discrete), s.p.eta, s.p.q));
  }
  for (int t = 1; t <= 8; ++t) {
    // t tasks in transition: the first t of (7 joint limits, obstacle) in their bands, the others active.
    std::vector<double> depth = active;
    for (int j = 0; j < std::min(t, 7); ++j) depth[static_cast<std::size_t>(j)] = in_band[static_cast<std::size_t>(j)];
    Placed s = placed(depth, t == 8 ? 0.40 : 0.3);
    cases.push_back(makeCase("continuous_" + std::to_string(t) + "_in_transition", controller(s, Switching::Continuous),
                             s.p.eta, s.p.q));
  }
  {
    // The same 8 tasks in transition with the weights in the reverse stack order.
    std::vector<double> depth(in_band.rbegin(), in_band.rend());
    Placed s = placed(depth, 0.36);
    cases.push_back(makeCase("continuous_8_reverse_order", controller(s, Switching::Continuous), s.p.eta, s.p.q));
  }
  {
    bench::Problem p = bench::mobile10();
    cases.push_back(makeCase("typical_discrete", std::make_shared<TaskPriority>(p.model, p.tasks), p.eta, p.q));
    // Exact path: the pose task alone, well conditioned, then at a singular arm configuration
    // (elbow stretched, wrist axes aligned), and the whole stack there.
    // (A task serves one controller: each controller gets its own problem's tasks.)
    Eigen::VectorXd singular = Eigen::VectorXd::Zero(7);
    singular[0] = 0.3;
    bench::Problem p1 = bench::mobile10(), p3 = bench::mobile10();
    cases.push_back(makeCase("pose_well_conditioned",
                             std::make_shared<TaskPriority>(p1.model, std::vector<TaskPriority::TaskPtr>{p1.tasks.back()}),
                             p.eta, p.q));
    cases.push_back(makeCase("pose_singular",
                             std::make_shared<TaskPriority>(p3.model, std::vector<TaskPriority::TaskPtr>{p3.tasks.back()}),
                             p.eta, singular));
    bench::Problem p2 = bench::mobile10();
    cases.push_back(makeCase("stack_singular", std::make_shared<TaskPriority>(p2.model, p2.tasks), p2.eta, singular));
  }
  // Rounds over every case in turn, so that load from elsewhere on the machine spreads evenly.
  const int rounds = 20;
  Eigen::VectorXd zeta(10);
  if (!only.empty()) {
    cases.erase(std::remove_if(cases.begin(), cases.end(), [&](const Case& c) { return c.name != only; }), cases.end());
  }
  for (auto& c : cases) c.t.reserve(static_cast<std::size_t>(cycles));
  for (int r = 0; r < rounds; ++r) {
    for (auto& c : cases) run(c, cycles / rounds, zeta);
  }
  std::vector<Figures> all;
  for (auto& c : cases) all.push_back(figures(c));
  const double base = all[0].median;
  std::printf("worst continuous / discrete (median): %.2f\n",
              std::max_element(all.begin() + 1, all.begin() + 10,
                               [](const Figures& a, const Figures& b) { return a.median < b.median; })->median / base);
  if (!json.empty()) {
    std::ofstream out(json);
    out << "{\n  \"cycles\": " << cycles << ",\n  \"cases\": {\n";
    for (std::size_t i = 0; i < all.size(); ++i) {
      const Figures& f = all[i];
      out << "    \"" << f.name << "\": {\"median_us\": " << f.median << ", \"p99_us\": " << f.p99
          << ", \"p999_us\": " << f.p999 << ", \"max_us\": " << f.max << ", \"transitions\": " << f.transitions
          << ", \"solves\": " << f.configurations << ", \"paths\": \"" << f.methods << "\"}"
          << (i + 1 < all.size() ? ",\n" : "\n");
    }
    out << "  }\n}\n";
  }
  return 0;
}
