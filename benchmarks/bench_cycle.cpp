// One control cycle (TaskPriority::update: kinematics, every task's Jacobian and activation,
// the recursion) with Google Benchmark, plus per-cycle percentiles (median, p99) written as
// JSON for benchmarks/RESULTS.md. With --benchmark_repetitions=N (run.sh: 3, randomly
// interleaved) the JSON holds the medians over the repetitions of each one's median and p99,
// so that a burst of load from elsewhere on a shared machine moves one repetition only.
//
//   bench_cycle [--json FILE] [google benchmark flags]
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cstring>
#include <fstream>
#include <map>

#include "problems.hpp"

namespace {

// name -> one vector of per-cycle times [us] per repetition
std::map<std::string, std::vector<std::vector<double>>> g_samples;

void runCycles(benchmark::State& state, bench::Problem p, const std::string& name) {
  kinstack::TaskPriority ctrl(p.model, p.tasks);
  // Vary the state a little so that nothing is cached between cycles.
  std::vector<Eigen::VectorXd> qs;
  for (int k = 0; k < 64; ++k) qs.push_back(p.q + Eigen::VectorXd::Constant(p.q.size(), 1e-4 * k));
  auto& runs = g_samples[name];
  runs.emplace_back();
  auto& samples = runs.back();
  samples.reserve(static_cast<std::size_t>(state.max_iterations));
  std::size_t k = 0;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    const Eigen::VectorXd& zeta = ctrl.update(p.eta, qs[k++ & 63]);
    const auto t1 = std::chrono::steady_clock::now();
    benchmark::DoNotOptimize(zeta.data());
    samples.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
  }
  state.counters["active_tasks"] = ctrl.activations().cwiseAbs().sum();
}

void BM_Flagship(benchmark::State& s) { runCycles(s, bench::flagship(), "flagship"); }
void BM_Mobile10(benchmark::State& s) { runCycles(s, bench::mobile10(), "mobile10"); }
void BM_Uvms(benchmark::State& s) { runCycles(s, bench::uvms(), "uvms"); }
void BM_Mobile10PeerTasks(benchmark::State& s) { runCycles(s, bench::mobile10PeerTasks(), "mobile10_peer_tasks"); }
void BM_ScaleDof(benchmark::State& s) {
  runCycles(s, bench::randomChain(static_cast<int>(s.range(0)), 3), "dof_" + std::to_string(s.range(0)));
}
void BM_ScaleTasks(benchmark::State& s) {
  runCycles(s, bench::randomChain(20, static_cast<int>(s.range(0))), "tasks_" + std::to_string(s.range(0)));
}

BENCHMARK(BM_Flagship)->Iterations(50000);
BENCHMARK(BM_Mobile10)->Iterations(50000);
BENCHMARK(BM_Uvms)->Iterations(50000);
BENCHMARK(BM_Mobile10PeerTasks)->Iterations(50000);
BENCHMARK(BM_ScaleDof)->Arg(6)->Arg(10)->Arg(15)->Arg(20)->Arg(30)->Arg(40)->Arg(60)->Iterations(5000);
BENCHMARK(BM_ScaleTasks)->Arg(1)->Arg(2)->Arg(4)->Arg(6)->Arg(8)->Arg(10)->Arg(12)->Iterations(5000);

double percentile(std::vector<double> v, double p) {
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(p * static_cast<double>(v.size() - 1))];
}

// Median over the repetitions of the p-th percentile of each.
double overRuns(const std::vector<std::vector<double>>& runs, double p) {
  std::vector<double> per_run;
  for (const auto& r : runs) per_run.push_back(percentile(r, p));
  return percentile(per_run, 0.5);
}

}  // namespace

int main(int argc, char** argv) {
  std::string json;
  std::vector<char*> args;
  for (int i = 0; i < argc; ++i) {
    if (std::strcmp(argv[i], "--json") == 0 && i + 1 < argc) {
      json = argv[++i];
    } else {
      args.push_back(argv[i]);
    }
  }
  int n = static_cast<int>(args.size());
  benchmark::Initialize(&n, args.data());
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  if (!json.empty()) {
    std::ofstream out(json);
    out << "{\n";
    bool first = true;
    for (const auto& [name, runs] : g_samples) {
      std::size_t total = 0;
      for (const auto& r : runs) total += r.size();
      out << (first ? "" : ",\n") << "  \"" << name << "\": {\"median_us\": " << overRuns(runs, 0.5)
          << ", \"p99_us\": " << overRuns(runs, 0.99) << ", \"samples\": " << total
          << ", \"repetitions\": " << runs.size() << "}";
      first = false;
    }
    out << "\n}\n";
  }
  return 0;
}
