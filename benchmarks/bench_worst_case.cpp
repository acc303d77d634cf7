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

// Times `cycles` updates at states that stay within 1e-6 of q (so every task keeps its state).
Figures measure(const std::string& name, TaskPriority& ctrl, const Vector6d& eta, const Eigen::VectorXd& q,
                long cycles) {
  std::vector<Eigen::VectorXd> qs;
  for (int k = 0; k < 64; ++k) qs.push_back(q + Eigen::VectorXd::Constant(q.size(), 1e-8 * k));
  for (int k = 0; k < 1000; ++k) ctrl.update(eta, qs[static_cast<std::size_t>(k & 63)]);  // warm up
  std::vector<double> t(static_cast<std::size_t>(cycles));
  Eigen::VectorXd zeta(ctrl.model().dof());
  for (long k = 0; k < cycles; ++k) {
    const auto t0 = std::chrono::steady_clock::now();
    ctrl.update(eta, qs[static_cast<std::size_t>(k & 63)], zeta);
    const auto t1 = std::chrono::steady_clock::now();
    t[static_cast<std::size_t>(k)] = std::chrono::duration<double, std::micro>(t1 - t0).count();
  }
  Figures f{name, 0, 0, 0, 0, ctrl.solver().transitions(), ctrl.solver().configurations(), ""};
  for (int i = 0; i < ctrl.solver().numTasks(); ++i) f.methods += "-ces"[static_cast<int>(ctrl.solver().method(i))];
  f.max = *std::max_element(t.begin(), t.end());
  f.p999 = percentile(t, 0.999);
  f.p99 = percentile(t, 0.99);
  f.median = percentile(t, 0.5);
  std::printf("%-34s median %6.2f us  p99 %6.2f  p99.9 %6.2f  max %7.2f  transitions %d  solves %d  paths %s\n",
              name.c_str(), f.median, f.p99, f.p999, f.max, f.transitions, f.configurations, f.methods.c_str());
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
  std::string json;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--cycles") == 0 && i + 1 < argc) cycles = std::atol(argv[++i]);
    if (std::strcmp(argv[i], "--json") == 0 && i + 1 < argc) json = argv[++i];
  }
  std::vector<Figures> all;
  // Joint-limit band: activation 0.1, deactivation 0.2 from the limit; obstacle band 0.35-0.45 [m].
  const std::vector<double> active(7, 0.05), in_band{0.11, 0.125, 0.14, 0.155, 0.17, 0.18, 0.19};
  {
    Placed s = placed(active, 0.3);
    TaskPriority ctrl(s.p.model, s.p.tasks);
    all.push_back(measure("discrete_all_set_tasks_active", ctrl, s.p.eta, s.p.q, cycles));
  }
  for (int t = 1; t <= 8; ++t) {
    // t tasks in transition: the first t of (7 joint limits, obstacle) in their bands, the others active.
    std::vector<double> depth = active;
    for (int j = 0; j < std::min(t, 7); ++j) depth[static_cast<std::size_t>(j)] = in_band[static_cast<std::size_t>(j)];
    Placed s = placed(depth, t == 8 ? 0.40 : 0.3);
    ControllerOptions o;
    o.switching = Switching::Continuous;
    TaskPriority ctrl(s.p.model, s.p.tasks, o);
    all.push_back(measure("continuous_" + std::to_string(t) + "_in_transition", ctrl, s.p.eta, s.p.q, cycles));
  }
  {
    bench::Problem p = bench::mobile10();
    TaskPriority ctrl(p.model, p.tasks);
    all.push_back(measure("typical_discrete", ctrl, p.eta, p.q, cycles));
  }
  {
    // Exact path: the pose task alone, well conditioned, then at a singular arm configuration
    // (elbow stretched, wrist axes aligned).
    bench::Problem p = bench::mobile10();
    std::vector<TaskPriority::TaskPtr> pose{p.tasks.back()};
    TaskPriority ctrl(p.model, pose);
    all.push_back(measure("pose_well_conditioned", ctrl, p.eta, p.q, cycles));
    Eigen::VectorXd singular = Eigen::VectorXd::Zero(7);
    singular[0] = 0.3;
    TaskPriority ctrl2(p.model, pose);
    all.push_back(measure("pose_singular", ctrl2, p.eta, singular, cycles));
    TaskPriority ctrl3(p.model, p.tasks);
    all.push_back(measure("stack_singular", ctrl3, p.eta, singular, cycles));
  }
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
