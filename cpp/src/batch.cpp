#include "kinstack/batch.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <mutex>
#include <string>
#include <system_error>
#include <thread>

#include "kinstack/checks.hpp"
#include "kinstack/errors.hpp"
#include "kinstack/integration.hpp"
#include "kinstack/tasks/base_heading.hpp"
#include "kinstack/tasks/base_position.hpp"
#include "kinstack/tasks/field_of_view.hpp"
#include "kinstack/tasks/joint_position.hpp"
#include "kinstack/tasks/obstacle.hpp"
#include "kinstack/tasks/orientation.hpp"
#include "kinstack/tasks/pose.hpp"
#include "kinstack/tasks/position.hpp"
#include "kinstack/tasks/posture.hpp"
#include "kinstack/tasks/reach.hpp"

namespace kinstack {

/// A fixed set of threads that run one job at a time over the rows [0, n). The rows are taken in
/// blocks from a shared counter by the caller and the workers alike, so that a thread the machine
/// preempts (or rows whose set tasks are active, which cost more) does not hold the others up; a
/// row's result does not depend on which thread computes it. A job is a function pointer and a
/// context (no std::function, which may allocate per call).
///
/// A rollout calls the pool in quick succession (update, integrate, update, ...): a worker that
/// has finished a job watches for the next one for a short while (kSpin) before it sleeps, so
/// that the next call does not pay for waking it (tens of microseconds on a virtual machine, as
/// long as a whole call on 64 rows); the caller likewise watches for the workers to finish
/// before it sleeps.
class WorkerPool {
 public:
  using Job = void (*)(void* context, int begin, int end);

  explicit WorkerPool(int threads) : threads_(threads) {
    try {
      workers_.reserve(static_cast<std::size_t>(threads - 1));
      for (int i = 1; i < threads; ++i) workers_.emplace_back([this] { work(); });
    } catch (const std::system_error& e) {
      stop();
      throw Error("Batch: could not start " + std::to_string(threads) + " threads: " + e.what());
    }
  }
  ~WorkerPool() { stop(); }

  int threads() const { return threads_; }

  void run(Job job, void* context, int n) {
    // Below a few rows per thread, waking the workers costs more than it saves.
    if (threads_ == 1 || n < 2 * kMinBlock) {
      job(context, 0, n);
      return;
    }
    // About eight blocks per thread: enough to balance, few enough that the counter is cold.
    const int block = std::max(kMinBlock, n / (8 * threads_));
    {
      std::lock_guard<std::mutex> lock(mutex_);
      job_ = job;
      context_ = context;
      n_ = n;
      block_ = block;
      next_.store(0, std::memory_order_relaxed);
      pending_.store(threads_ - 1, std::memory_order_relaxed);
      generation_.fetch_add(1, std::memory_order_release);  // publishes the job to watching workers
    }
    start_.notify_all();  // and to sleeping ones
    takeBlocks(job, context, n, block);
    if (watch([this] { return pending_.load(std::memory_order_acquire) == 0; })) return;
    std::unique_lock<std::mutex> lock(mutex_);
    done_.wait(lock, [this] { return pending_.load(std::memory_order_acquire) == 0; });
  }

 private:
  static constexpr int kMinBlock = 8;
  /// How long a thread watches for what it waits for before it sleeps.
  static constexpr std::chrono::microseconds kSpin{200};

  // Polls `ready` for up to kSpin; true once it holds.
  template <typename Ready>
  static bool watch(Ready ready) {
    const auto until = std::chrono::steady_clock::now() + kSpin;
    for (int i = 1;; ++i) {
      if (ready()) return true;
      if (i % 64 == 0 && std::chrono::steady_clock::now() > until) return ready();
#if defined(__x86_64__) || defined(__i386__)
      __builtin_ia32_pause();
#elif defined(__aarch64__)
      asm volatile("yield");
#endif
    }
  }

  void takeBlocks(Job job, void* context, int n, int block) {
    for (;;) {
      const int begin = next_.fetch_add(block, std::memory_order_relaxed);
      if (begin >= n) return;
      job(context, begin, std::min(n, begin + block));
    }
  }

  void work() {
    unsigned long seen = 0;
    for (;;) {
      auto news = [&] { return stop_.load(std::memory_order_acquire) || generation_.load(std::memory_order_acquire) != seen; };
      if (!watch(news)) {
        std::unique_lock<std::mutex> lock(mutex_);
        start_.wait(lock, news);
      }
      if (stop_.load(std::memory_order_acquire)) return;
      Job job = nullptr;
      void* context = nullptr;
      int n = 0, block = 0;
      {
        std::lock_guard<std::mutex> lock(mutex_);
        seen = generation_.load(std::memory_order_relaxed);
        job = job_;
        context = context_;
        n = n_;
        block = block_;
      }
      takeBlocks(job, context, n, block);
      if (pending_.fetch_sub(1, std::memory_order_acq_rel) == 1) {
        std::lock_guard<std::mutex> lock(mutex_);  // (the caller may be between its check and its sleep)
        done_.notify_one();
      }
    }
  }

  void stop() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stop_.store(true, std::memory_order_release);
    }
    start_.notify_all();
    for (auto& t : workers_) {
      if (t.joinable()) t.join();
    }
  }

  int threads_;
  std::vector<std::thread> workers_;
  std::mutex mutex_;
  std::condition_variable start_, done_;
  Job job_ = nullptr;
  void* context_ = nullptr;
  int n_ = 0, block_ = 0;
  std::atomic<int> pending_{0};
  std::atomic<int> next_{0};
  std::atomic<unsigned long> generation_{0};
  std::atomic<bool> stop_{false};
};

namespace {

int threadCount(int threads) {
  if (threads < 0) throw InvalidArgument("Batch: threads must be >= 1, or 0 for the machine's cores; received " + std::to_string(threads));
  if (threads > 0) return threads;
  return std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
}

// One call at a time on a batch: the copies' workspaces serve one call (another thread's call
// is refused, not interleaved).
class CallGuard {
 public:
  CallGuard(std::atomic<bool>& busy, const char* what) : busy_(busy) {
    if (busy_.exchange(true)) {
      throw InvalidArgument(std::string(what) + ": another call on this batch is under way (from another thread); "
                            "a batch serves one call at a time: use one batch per thread");
    }
  }
  ~CallGuard() { busy_.store(false); }
  CallGuard(const CallGuard&) = delete;
  CallGuard& operator=(const CallGuard&) = delete;

 private:
  std::atomic<bool>& busy_;
};

}  // namespace

Batch::Batch(RobotModelPtr model, const std::vector<TaskPtr>& tasks, int n, const ControllerOptions& options, int threads)
    : model_(std::move(model)), tasks_(tasks) {
  if (!model_) throw InvalidArgument("Batch: the model is null");
  if (n < 1) throw InvalidArgument("Batch: the number of copies n must be >= 1, received " + std::to_string(n));
  const int workers = threadCount(threads);
  for (std::size_t k = 0; k < tasks_.size(); ++k) {
    if (!tasks_[k]) throw InvalidArgument("Batch: task " + std::to_string(k) + " is null");
  }
  copies_.reserve(static_cast<std::size_t>(n));
  std::vector<TaskPtr> stack(tasks_.size());
  for (int i = 0; i < n; ++i) {
    for (std::size_t k = 0; k < tasks_.size(); ++k) stack[k] = tasks_[k]->clone();
    copies_.push_back(std::make_unique<TaskPriority>(model_, stack, options));
  }
  status_.assign(static_cast<std::size_t>(n), Status::Ok);
  pool_ = std::make_unique<WorkerPool>(std::min(workers, n));
}

Batch::~Batch() = default;

int Batch::threads() const { return pool_->threads(); }

void Batch::checkRows(const char* what, const Eigen::Ref<const BatchArray>& a, Eigen::Index cols) const {
  checks::matrixShape(what, a.rows(), a.cols(), size(), cols);
}

void Batch::update(const Eigen::Ref<const BatchArray>& eta, const Eigen::Ref<const BatchArray>& q,
                   Eigen::Ref<BatchArray> zeta) {
  checkRows("Batch.update eta", eta, 6);
  checkRows("Batch.update q", q, model_->nJoints());
  checks::matrixShape("Batch.update zeta", zeta.rows(), zeta.cols(), size(), dof());
  const CallGuard guard(busy_, "Batch.update");
  call_ = Call{};
  call_.eta = eta.data();
  call_.eta_stride = eta.outerStride();
  call_.q = q.data();
  call_.q_stride = q.outerStride();
  call_.zeta = zeta.data();
  call_.zeta_stride = zeta.outerStride();
  pool_->run(&Batch::updateRows, this, size());
}

void Batch::updateRows(void* self, int begin, int end) {
  Batch& b = *static_cast<Batch*>(self);
  const Call& c = b.call_;
  const Eigen::Index nj = b.model_->nJoints(), dof = b.model_->dof();
  for (int i = begin; i < end; ++i) {
    const Eigen::Map<const Eigen::VectorXd> eta(c.eta + i * c.eta_stride, 6);
    const Eigen::Map<const Eigen::VectorXd> q(c.q + i * c.q_stride, nj);
    Eigen::Map<Eigen::VectorXd> zeta(c.zeta + i * c.zeta_stride, dof);
    b.status_[static_cast<std::size_t>(i)] = b.copies_[static_cast<std::size_t>(i)]->update(eta, q, zeta);
  }
}

int Batch::integrate(const Eigen::Ref<const BatchArray>& eta, const Eigen::Ref<const BatchArray>& q,
                     const Eigen::Ref<const BatchArray>& zeta, double dt, Eigen::Ref<BatchArray> eta_out,
                     Eigen::Ref<BatchArray> q_out) {
  checkRows("Batch.integrate eta", eta, 6);
  checkRows("Batch.integrate q", q, model_->nJoints());
  checkRows("Batch.integrate zeta", zeta, dof());
  checks::matrixShape("Batch.integrate eta_out", eta_out.rows(), eta_out.cols(), size(), 6);
  checks::matrixShape("Batch.integrate q_out", q_out.rows(), q_out.cols(), size(), model_->nJoints());
  if (!std::isfinite(dt) || dt < 0) throw InvalidArgument("Batch.integrate: dt must be finite and >= 0 [s], received " + std::to_string(dt));
  const CallGuard guard(busy_, "Batch.integrate");
  call_ = Call{};
  call_.eta = eta.data();
  call_.eta_stride = eta.outerStride();
  call_.q = q.data();
  call_.q_stride = q.outerStride();
  call_.zeta_in = zeta.data();
  call_.zeta_in_stride = zeta.outerStride();
  call_.eta_out = eta_out.data();
  call_.eta_out_stride = eta_out.outerStride();
  call_.q_out = q_out.data();
  call_.q_out_stride = q_out.outerStride();
  call_.dt = dt;
  refused_.store(0);
  pool_->run(&Batch::integrateRows, this, size());
  return refused_.load();
}

void Batch::integrateRows(void* self, int begin, int end) {
  Batch& b = *static_cast<Batch*>(self);
  const Call& c = b.call_;
  const Eigen::Index nj = b.model_->nJoints(), dof = b.model_->dof();
  int refused = 0;
  for (int i = begin; i < end; ++i) {
    const Eigen::Map<const Eigen::VectorXd> eta(c.eta + i * c.eta_stride, 6);
    const Eigen::Map<const Eigen::VectorXd> q(c.q + i * c.q_stride, nj);
    const Eigen::Map<const Eigen::VectorXd> zeta(c.zeta_in + i * c.zeta_in_stride, dof);
    Eigen::Map<Eigen::VectorXd> eta_out(c.eta_out + i * c.eta_out_stride, 6);
    Eigen::Map<Eigen::VectorXd> q_out(c.q_out + i * c.q_out_stride, nj);
    if (!eta.allFinite() || !q.allFinite() || !zeta.allFinite()) {
      // Through unchanged (the same values, also where the outputs are the inputs).
      for (int k = 0; k < 6; ++k) eta_out[k] = eta[k];
      for (Eigen::Index k = 0; k < nj; ++k) q_out[k] = q[k];
      ++refused;
      continue;
    }
    kinstack::integrate(*b.model_, eta, q, zeta, c.dt, eta_out, q_out);
  }
  if (refused > 0) b.refused_.fetch_add(refused);
}

namespace {

enum class Target { None, Point, Centre, Pose, Rotation, Posture, Number };

// What kind of target a task has (the template's type decides for every copy).
Target targetOf(const tasks::Task& t) {
  using namespace tasks;
  if (dynamic_cast<const Position*>(&t) || dynamic_cast<const BasePosition*>(&t) ||
      dynamic_cast<const FieldOfView*>(&t) || dynamic_cast<const Reach*>(&t)) {
    return Target::Point;
  }
  if (dynamic_cast<const Obstacle*>(&t)) return Target::Centre;
  if (dynamic_cast<const Pose*>(&t)) return Target::Pose;
  if (dynamic_cast<const Orientation*>(&t)) return Target::Rotation;
  if (dynamic_cast<const Posture*>(&t)) return Target::Posture;
  if (dynamic_cast<const JointPosition*>(&t) || dynamic_cast<const BaseHeading*>(&t)) return Target::Number;
  return Target::None;
}

using Row = Eigen::Ref<const BatchArray>::ConstRowXpr;

Eigen::Matrix3d rotationOfRow(const Row& r, int stride) {
  Eigen::Matrix3d R;
  for (int a = 0; a < 3; ++a) {
    for (int b = 0; b < 3; ++b) R(a, b) = r(stride * a + b);
  }
  return R;
}

void checkRow(Target kind, const std::string& row, const Row& r) {
  checks::finite(row.c_str(), r);
  if (kind == Target::Pose || kind == Target::Rotation) tasks::checkRotation(row.c_str(), rotationOfRow(r, kind == Target::Pose ? 4 : 3));
  if (kind == Target::Pose && (r(12) != 0.0 || r(13) != 0.0 || r(14) != 0.0 || r(15) != 1.0)) {
    throw InvalidArgument(row + ": the last row of a homogeneous matrix must be [0, 0, 0, 1]");
  }
}

// Row r as the copy's target (checked by checkRow: the setters do not throw).
void applyRow(Target kind, tasks::Task& t, const Row& r) {
  using namespace tasks;
  const Eigen::Vector3d p(r(0), r.size() > 1 ? r(1) : 0.0, r.size() > 2 ? r(2) : 0.0);
  switch (kind) {
    case Target::Point:
      if (auto* x = dynamic_cast<Position*>(&t)) x->setTarget(p);
      if (auto* x = dynamic_cast<BasePosition*>(&t)) x->setTarget(p);
      if (auto* x = dynamic_cast<FieldOfView*>(&t)) x->setTarget(p);
      if (auto* x = dynamic_cast<Reach*>(&t)) x->setTarget(p);
      break;
    case Target::Centre: static_cast<Obstacle&>(t).setCenter(p); break;
    case Target::Pose: {
      Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
      T.linear() = rotationOfRow(r, 4);
      T.translation() = Eigen::Vector3d(r(3), r(7), r(11));
      static_cast<Pose&>(t).setTarget(T);
      break;
    }
    case Target::Rotation: static_cast<Orientation&>(t).setTarget(rotationOfRow(r, 3)); break;
    case Target::Posture: static_cast<Posture&>(t).setTarget(r.transpose()); break;
    case Target::Number:
      if (auto* x = dynamic_cast<JointPosition*>(&t)) x->setTarget(r(0));
      if (auto* x = dynamic_cast<BaseHeading*>(&t)) x->setTarget(r(0));
      break;
    case Target::None: break;
  }
}

}  // namespace

const tasks::Task& Batch::taskOf(int task) const {
  if (task < 0 || task >= nTasks()) {
    throw InvalidArgument("Batch: task index " + std::to_string(task) + " is out of range (0 to " + std::to_string(nTasks() - 1) + ")");
  }
  return *tasks_[static_cast<std::size_t>(task)];
}

std::array<int, 2> Batch::targetShape(int task) const {
  switch (targetOf(taskOf(task))) {
    case Target::Point:
    case Target::Centre: return {3, 0};
    case Target::Pose: return {4, 4};
    case Target::Rotation: return {3, 3};
    case Target::Posture: return {model_->nJoints(), 0};
    case Target::Number: return {1, 0};
    case Target::None: break;
  }
  return {0, 0};
}

void Batch::setTargets(int task, const Eigen::Ref<const BatchArray>& values) {
  const std::array<int, 2> shape = targetShape(task);
  const tasks::Task& t = *tasks_[static_cast<std::size_t>(task)];
  const std::string what = "Batch.set_targets for task '" + t.name() + "'";
  const Target kind = targetOf(t);
  if (kind == Target::None) {
    throw InvalidArgument(what + ": the task has no target to set (targets: Position, BasePosition, FieldOfView, Reach, "
                          "the centre of an Obstacle, Pose, Orientation, Posture, JointPosition, BaseHeading)");
  }
  checks::matrixShape(what.c_str(), values.rows(), values.cols(), size(), shape[0] * std::max(1, shape[1]));
  for (Eigen::Index i = 0; i < values.rows(); ++i) checkRow(kind, what + ", row " + std::to_string(i), values.row(i));
  const CallGuard guard(busy_, "Batch.set_targets");
  for (int i = 0; i < size(); ++i) {
    applyRow(kind, *copies_[static_cast<std::size_t>(i)]->tasks()[static_cast<std::size_t>(task)], values.row(i));
  }
}

void Batch::activations(Eigen::Ref<BatchArray> out) const {
  checks::matrixShape("Batch.activations out", out.rows(), out.cols(), size(), nTasks());
  for (int i = 0; i < size(); ++i) out.row(i) = copies_[static_cast<std::size_t>(i)]->activations().transpose();
}

void Batch::errors(int task, Eigen::Ref<BatchArray> out) const {
  const tasks::Task& t = taskOf(task);
  checks::matrixShape("Batch.errors out", out.rows(), out.cols(), size(), t.dim());
  for (int i = 0; i < size(); ++i) {
    out.row(i) = copies_[static_cast<std::size_t>(i)]->tasks()[static_cast<std::size_t>(task)]->error().transpose();
  }
}

void Batch::reset() {
  for (int i = 0; i < size(); ++i) reset(i);
}

void Batch::reset(int i) {
  const CallGuard guard(busy_, "Batch.reset");
  controller(i).reset();
  status_[static_cast<std::size_t>(i)] = Status::Ok;
}

TaskPriority& Batch::controller(int i) {
  if (i < 0 || i >= size()) {
    throw InvalidArgument("Batch: copy " + std::to_string(i) + " is out of range (0 to " + std::to_string(size() - 1) + ")");
  }
  return *copies_[static_cast<std::size_t>(i)];
}

const TaskPriority& Batch::controller(int i) const { return const_cast<Batch*>(this)->controller(i); }

}  // namespace kinstack
