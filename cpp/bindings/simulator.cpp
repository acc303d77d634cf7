// kinstack._core.sim: the closed loop of kinstack.sim.simulate in C++ (its fast path).
//
// ClosedLoop::run does, for control steps k0..k1-1, exactly what the Python loop of
// kinstack/sim.py does per step (the reference, which stays for Python base models): the
// controller's update, the base model's command, one row of every time series, the goal
// switching, then the plant sub-steps (the base model's twist and step, the exact SE(3) pose
// update, the joints, the worst margins and clearances). Events run in Python between calls.
// The series are numpy arrays that Python allocates (in memory or mapped from disk); nothing is
// allocated per step.
#include <Eigen/SVD>
#include <cmath>
#include <limits>
#include <memory>
#include <vector>

#include "base_plants.hpp"
#include "bindings.hpp"
#include "kinstack/tasks/obstacle.hpp"
#include "kinstack/tasks/pose.hpp"
#include "kinstack/tasks/position.hpp"
#include "kinstack/tasks/scalar_set_task.hpp"

namespace kinstack {
namespace bindings {

namespace {

using plants::BasePlant;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

Eigen::Matrix3d skew(const Eigen::Vector3d& x) {
  Eigen::Matrix3d K;
  K << 0, -x[2], x[1], x[2], 0, -x[0], -x[1], x[0], 0;
  return K;
}

/// sim.rpy_from_rotation: roll, pitch, yaw with yaw kept within pi of `yaw_hint`.
Eigen::Vector3d rpyNear(const Eigen::Matrix3d& R, double yaw_hint) {
  const double pitch = std::atan2(-R(2, 0), std::hypot(R(0, 0), R(1, 0)));
  const double roll = std::atan2(R(2, 1), R(2, 2));
  double yaw = std::atan2(R(1, 0), R(0, 0));
  const double two_pi = 2 * M_PI;
  yaw += two_pi * std::nearbyint((yaw_hint - yaw) / two_pi);  // Python's round: half to even
  return {roll, pitch, yaw};
}

/// sim.integrate_pose: the pose after dt under a constant body twist, with the SE(3)
/// exponential (R' = R exp([w] dt), p' = p + R V(w dt) v dt).
void integratePose(Vector6d& eta, const Eigen::Vector3d& v, const Eigen::Vector3d& w, double dt) {
  using plants::matmul;
  using plants::matvec;
  const Eigen::Matrix3d R = rotationFromRpy(eta[3], eta[4], eta[5]);
  const Eigen::Vector3d phi = w * dt;
  const double a = plants::norm(phi);
  const Eigen::Matrix3d K = skew(phi);
  const Eigen::Matrix3d I = Eigen::Matrix3d::Identity();
  Eigen::Matrix3d V, E;
  if (a < 1e-9) {
    V = I + 0.5 * K;
  } else {
    V = I + (1 - std::cos(a)) / std::pow(a, 2.0) * K + matmul((a - std::sin(a)) / std::pow(a, 3.0) * K, K);
  }
  if (a < 1e-12) {  // sim.exp_so3 of phi (whose norm is a)
    E = I + K;
  } else {
    E = I + std::sin(a) / a * K + matmul((1 - std::cos(a)) / std::pow(a, 2.0) * K, K);
  }
  const Eigen::Vector3d dp = matvec(matmul(R, V), v) * dt;
  eta.head<3>() += dp;
  eta.tail<3>() = rpyNear(matmul(R, E), eta[5]);
}

/// A writeable C-contiguous numpy array of the expected dtype and shape (steps, cols...). The
/// array itself goes into `held`, so that its memory outlives the loop even when the dict's entry
/// is replaced or deleted afterwards (the dict alone would not keep it).
template <typename T>
T* seriesData(const py::dict& arrays, const char* name, py::ssize_t steps, py::ssize_t cols,
              std::vector<py::array>& held) {
  if (!arrays.contains(name)) throw InvalidArgument(std::string("ClosedLoop: the series '") + name + "' is missing");
  py::object obj = arrays[name];
  if (!py::isinstance<py::array_t<T>>(obj)) {
    throw InvalidArgument(std::string("ClosedLoop: the series '") + name + "' has the wrong dtype");
  }
  py::array a = obj.cast<py::array>();
  const bool shape_ok = cols < 0 ? a.ndim() == 1 && a.shape(0) == steps
                                 : a.ndim() == 2 && a.shape(0) == steps && a.shape(1) == cols;
  if (!shape_ok) {
    throw ShapeError(std::string("ClosedLoop: the series '") + name + "' has shape " + shapeString(a) +
                     ", expected (" + std::to_string(steps) + (cols < 0 ? "" : ", " + std::to_string(cols)) + ")");
  }
  if (!a.writeable() || !(a.flags() & py::array::c_style)) {
    throw InvalidArgument(std::string("ClosedLoop: the series '") + name + "' must be writeable and C-contiguous");
  }
  held.push_back(a);
  return static_cast<T*>(a.mutable_data());
}

template <typename Vec>
void putRow(double* series, py::ssize_t k, const Vec& v) {
  double* row = series + k * static_cast<py::ssize_t>(v.size());
  for (Eigen::Index i = 0; i < v.size(); ++i) row[i] = v[i];
}

}  // namespace

/// The closed loop of one simulate() call: its state (eta, q, the goal being tracked) and the
/// arrays it writes into, one row per control step.
class ClosedLoop {
 public:
  ClosedLoop(std::shared_ptr<TaskPriority> controller, const Array& eta0, const Array& q0, py::ssize_t steps,
             double control_rate, int substeps, const py::dict& arrays, std::shared_ptr<tasks::Task> goal_task,
             const Array& goals, std::vector<bool> goal_position_only, double goal_tolerance,
             std::shared_ptr<MultiRateScheduler> scheduler)
      : c_(std::move(controller)),
        scheduler_(std::move(scheduler)),
        goal_task_(std::move(goal_task)),
        steps_(steps),
        control_rate_(control_rate),
        substeps_(substeps),
        goal_tolerance_(goal_tolerance),
        goal_position_only_(std::move(goal_position_only)) {
    if (!c_) throw InvalidArgument("ClosedLoop: controller is None");
    if (scheduler_ && &scheduler_->controller() != c_.get()) {
      throw InvalidArgument("ClosedLoop: the scheduler runs another controller");
    }
    const RobotModel& model = c_->model();
    nb_ = model.nBase();
    nj_ = model.nJoints();
    dof_ = model.dof();
    const auto& tasks = c_->tasks();
    nt_ = static_cast<int>(tasks.size());
    if (!(control_rate > 0) || substeps < 1) throw InvalidArgument("ClosedLoop: control_rate > 0 and substeps >= 1");
    eta_ = vectorView(eta0, "eta0", 6);
    q_ = vectorView(q0, "q0", nj_);
    lower_.resize(nj_);
    upper_.resize(nj_);
    for (int i = 0; i < nj_; ++i) {
      lower_[i] = model.joint(i).lower;
      upper_[i] = model.joint(i).upper;
    }
    for (int i = 0; i < nt_; ++i) {
      const tasks::Task* t = tasks[static_cast<std::size_t>(i)].get();
      equality_.push_back(dynamic_cast<const tasks::EqualityTask*>(t) != nullptr);
      scalar_.push_back(dynamic_cast<const tasks::ScalarSetTask*>(t));
      if (const auto* o = dynamic_cast<const tasks::Obstacle*>(t)) obstacles_.push_back(o);
      any_set_ = any_set_ || t->kind() == tasks::Task::Kind::Set;
    }
    if (goal_task_) {
      position_goal_ = std::dynamic_pointer_cast<tasks::Position>(goal_task_);
      pose_goal_ = std::dynamic_pointer_cast<tasks::Pose>(goal_task_);
      const MatrixMap g = matrixView(goals, "goals", -1, 16);
      goals_ = g;
      if (goals_.rows() > 0 && !position_goal_ && !pose_goal_) {
        throw InvalidArgument("ClosedLoop: a goal task with goals must be a Position or Pose task");
      }
      if (static_cast<std::size_t>(goals_.rows()) != goal_position_only_.size()) {
        throw ShapeError("ClosedLoop: one goal_position_only flag per goal");
      }
    }
    const py::ssize_t nt = nt_, nj = nj_;
    t_ = seriesData<double>(arrays, "t", steps, -1, held_);
    eta_s_ = seriesData<double>(arrays, "eta", steps, 6, held_);
    q_s_ = seriesData<double>(arrays, "q", steps, nj, held_);
    zeta_s_ = seriesData<double>(arrays, "zeta", steps, dof_, held_);
    errors_s_ = seriesData<double>(arrays, "task_errors", steps, nt, held_);
    act_s_ = seriesData<double>(arrays, "activations", steps, nt, held_);
    tip_s_ = seriesData<double>(arrays, "tip", steps, 3, held_);
    clear_s_ = seriesData<double>(arrays, "clearances", steps, static_cast<py::ssize_t>(obstacles_.size()), held_);
    limit_s_ = seriesData<double>(arrays, "limit_margins", steps, nj, held_);
    goal_err_s_ = seriesData<double>(arrays, "goal_error", steps, -1, held_);
    goal_idx_s_ = seriesData<std::int64_t>(arrays, "goal_index", steps, -1, held_);
    ranks_s_ = seriesData<std::int64_t>(arrays, "task_ranks", steps, nt, held_);
    resid_s_ = seriesData<double>(arrays, "task_residuals", steps, nt, held_);
    minsv_s_ = seriesData<double>(arrays, "task_min_singular_values", steps, nt, held_);
    defic_s_ = seriesData<bool>(arrays, "task_deficient", steps, nt, held_);
    dropped_s_ = seriesData<bool>(arrays, "task_dropped", steps, nt, held_);
    margins_s_ = seriesData<double>(arrays, "task_margins", steps, nt, held_);
    values_s_ = seriesData<double>(arrays, "task_values", steps, nt, held_);
    zeta_.resize(dof_);
    qdot_.resize(nj_);
    margin_.resize(nj_);
    task_margin_.resize(nt_);
    sub_margin_.resize(nt_);
    clr_.resize(static_cast<Eigen::Index>(obstacles_.size()));
  }

  /// Control steps [k0, k1) with base model `plant`; the actuator series must have the plant's
  /// number of actuators as columns.
  void run(BasePlant& plant, py::ssize_t k0, py::ssize_t k1, const py::dict& arrays) {
    if (k0 < 0 || k1 > steps_ || k0 > k1) throw InvalidArgument("ClosedLoop.run: steps out of range");
    if (plant.nBase() != nb_) {
      throw InvalidArgument("ClosedLoop.run: the base model has " + std::to_string(plant.nBase()) + " axes, the robot " +
                            std::to_string(nb_));
    }
    std::vector<py::array> held;  // this call's actuator series, alive for the call
    double* act_s = seriesData<double>(arrays, "actuators", steps_, plant.nActuators(), held);
    u_.resize(plant.nActuators());
    const double dt = 1.0 / (control_rate_ * substeps_);
    for (py::ssize_t k = k0; k < k1; ++k) {
      const double t = static_cast<double>(k) / control_rate_;
      {
        const UpdateGuard guard(*c_);
        zeta_ = scheduler_ ? scheduler_->step(eta_, q_) : c_->update(eta_, q_);
      }
      plant.command(zeta_.data(), eta_, u_);
      const Eigen::Vector3d tip = c_->data().T_world_tip.translation();
      double goal_err = kNaN;
      if (goal_task_) {
        const Eigen::VectorXd& e = goal_task_->error();
        goal_err = plants::norm(e.head(std::min<Eigen::Index>(3, e.size())));
      }
      t_[k] = t;
      putRow(eta_s_, k, eta_);
      putRow(q_s_, k, q_);
      putRow(zeta_s_, k, zeta_);
      putRow(act_s, k, u_);
      const auto& tasks = c_->tasks();
      for (int i = 0; i < nt_; ++i) {
        errors_s_[k * nt_ + i] = equality_[i] ? plants::norm(tasks[static_cast<std::size_t>(i)]->error()) : kNaN;
      }
      putRow(act_s_, k, c_->activations());
      putRow(tip_s_, k, tip);
      for (std::size_t j = 0; j < obstacles_.size(); ++j) {
        clr_[static_cast<Eigen::Index>(j)] = plants::norm(Eigen::Vector3d(tip - obstacles_[j]->center())) - obstacles_[j]->radius();
      }
      margin_ = (q_ - lower_).cwiseMin(upper_ - q_);
      if (any_set_) c_->margins(eta_, q_, task_margin_);
      for (int i = 0; i < nt_; ++i) values_s_[k * nt_ + i] = scalar_[i] ? scalar_[i]->value() : kNaN;
      goal_err_s_[k] = goal_err;
      goal_idx_s_[k] = goal_index_;
      const auto& levels = c_->report();
      for (int i = 0; i < nt_; ++i) {
        const LevelReport& r = levels[static_cast<std::size_t>(i)];
        ranks_s_[k * nt_ + i] = r.rank;
        resid_s_[k * nt_ + i] = r.residual;
        minsv_s_[k * nt_ + i] = r.min_singular_value;
        // A level that saturation="priority" dropped is the cut, not a level lost to a conflict.
        const bool dropped = r.saturation == LevelSaturation::Dropped;
        dropped_s_[k * nt_ + i] = dropped;
        defic_s_[k * nt_ + i] = r.active && !dropped && r.method != LevelMethod::Skipped && r.rank < std::min(r.rows, dof_);
      }
      if (goal_task_ && goal_index_ + 1 < goals_.rows()) {
        hold_ = goal_err < goal_tolerance_ ? hold_ + 1.0 / control_rate_ : 0.0;
        if (hold_ >= 0.5) {
          ++goal_index_;
          setGoal(goal_index_);
          hold_ = 0.0;
        }
      }
      qdot_ = zeta_.tail(nj_);
      for (int s = 0; s < substeps_; ++s) {
        plant.twist(u_, eta_, v_, w_);
        plant.step(u_, dt);
        integratePose(eta_, v_, w_, dt);
        q_ = q_ + qdot_ * dt;
        margin_ = margin_.cwiseMin((q_ - lower_).cwiseMin(upper_ - q_));
        if (any_set_) {
          c_->margins(eta_, q_, sub_margin_);
          for (int i = 0; i < nt_; ++i) task_margin_[i] = std::fmin(task_margin_[i], sub_margin_[i]);
        }
        if (!obstacles_.empty()) {
          // margins() computed the kinematics of this state (there always is a set task here)
          const Eigen::Vector3d p = c_->marginsData().T_world_tip.translation();
          for (std::size_t j = 0; j < obstacles_.size(); ++j) {
            const auto jj = static_cast<Eigen::Index>(j);
            clr_[jj] = std::min(clr_[jj], plants::norm(Eigen::Vector3d(p - obstacles_[j]->center())) - obstacles_[j]->radius());
          }
        }
      }
      putRow(clear_s_, k, clr_);
      putRow(limit_s_, k, margin_);
      if (any_set_) {
        putRow(margins_s_, k, task_margin_);
      } else {
        for (int i = 0; i < nt_; ++i) margins_s_[k * nt_ + i] = kNaN;
      }
    }
  }

  /// Sets goal `i` on the goal task (sim._set_goal: a position goal keeps a pose's orientation).
  void setGoal(Eigen::Index i) {
    Eigen::Matrix4d M;
    for (int r = 0; r < 4; ++r) {
      for (int col = 0; col < 4; ++col) M(r, col) = goals_(i, 4 * r + col);
    }
    if (pose_goal_) {
      Eigen::Isometry3d T = pose_goal_->target();
      if (goal_position_only_[static_cast<std::size_t>(i)]) {
        T.translation() = M.block<3, 1>(0, 3);
      } else {
        T.matrix() = M;
      }
      pose_goal_->setTarget(T);
    } else {
      position_goal_->setTarget(M.block<3, 1>(0, 3));
    }
  }

  Eigen::VectorXd eta() const { return eta_; }
  Eigen::VectorXd q() const { return q_; }
  long long goalIndex() const { return goal_index_; }
  double hold() const { return hold_; }

 private:
  std::shared_ptr<TaskPriority> c_;
  std::shared_ptr<MultiRateScheduler> scheduler_;  // multi-rate: its step instead of the controller's update
  std::shared_ptr<tasks::Task> goal_task_;
  std::shared_ptr<tasks::Position> position_goal_;
  std::shared_ptr<tasks::Pose> pose_goal_;
  py::ssize_t steps_;
  double control_rate_;
  int substeps_;
  double goal_tolerance_;
  std::vector<bool> goal_position_only_;
  Eigen::Matrix<double, Eigen::Dynamic, 16, Eigen::RowMajor> goals_;
  int nb_ = 0, nj_ = 0, dof_ = 0, nt_ = 0;
  std::vector<bool> equality_;
  std::vector<const tasks::ScalarSetTask*> scalar_;
  std::vector<const tasks::Obstacle*> obstacles_;
  bool any_set_ = false;
  Vector6d eta_;
  Eigen::VectorXd q_, lower_, upper_, zeta_, qdot_, u_, margin_, task_margin_, sub_margin_, clr_;
  Eigen::Vector3d v_, w_;
  long long goal_index_ = 0;
  double hold_ = 0.0;
  std::vector<py::array> held_;  // the series written into, alive as long as the loop
  double *t_, *eta_s_, *q_s_, *zeta_s_, *errors_s_, *act_s_, *tip_s_, *clear_s_, *limit_s_, *goal_err_s_, *resid_s_,
      *minsv_s_, *margins_s_, *values_s_;
  std::int64_t *goal_idx_s_, *ranks_s_;
  bool* defic_s_;
  bool* dropped_s_;
};

void bindSimulator(py::module_& root) {
  using namespace plants;
  py::module_ m = root.def_submodule(
      "sim", "The simulator's fast path (kinstack.sim): base models and the closed loop in C++. Used by kinstack.sim.simulate.");

  py::classh<BasePlant>(m, "BasePlant", R"doc(
A base model of :mod:`kinstack.bases` in C++ (built by ``kinstack.sim`` from the Python object's
parameters and state): the same ``command``, ``twist`` and ``step``, and ``state`` / ``set_state``
for the models that carry state (the car's steering angle; the multirotor's velocity).
)doc")
      .def(
          "command",
          [](BasePlant& p, const py::object& zeta_base, const py::object& eta) {
            const Eigen::VectorXd z = vectorX(zeta_base, "zeta_base", p.nBase());
            const Vector6d e = vectorX(eta, "eta", 6);
            Eigen::VectorXd u(p.nActuators());
            p.command(z.data(), e, u);
            return u;
          },
          py::arg("zeta_base"), py::arg("eta"))
      .def(
          "twist",
          [](BasePlant& p, const py::object& u, const py::object& eta) {
            const Eigen::VectorXd uu = vectorX(u, "u", p.nActuators());
            Eigen::Vector3d v, w;
            p.twist(uu, vectorX(eta, "eta", 6), v, w);
            return py::make_tuple(v, w);
          },
          py::arg("u"), py::arg("eta"))
      .def(
          "step", [](BasePlant& p, const py::object& u, double dt) { p.step(vectorX(u, "u", p.nActuators()), dt); },
          py::arg("u"), py::arg("dt"))
      .def_property_readonly("state", &BasePlant::state)
      .def("set_state", [](BasePlant& p, const py::object& s) { p.setState(vectorX(s, "state", p.state().size())); })
      .def_property_readonly("n_actuators", &BasePlant::nActuators)
      .def(
          "set_noise",
          [](BasePlant& p, const py::object& rows) {
            auto* d = dynamic_cast<DynamicsPlant*>(&p);
            if (d == nullptr) throw InvalidArgument("set_noise: only the dynamics plants draw noise");
            d->setNoise(matrixX(rows, "noise rows", -1, -1));
          },
          py::arg("rows"), "The velocity feedback noise of the coming plant steps, one row per step (drawn in Python).");

  m.def("fixed_base", [] { return std::shared_ptr<BasePlant>(std::make_shared<FixedPlant>()); });
  m.def(
      "girona500",
      [](double max_linear, double max_yaw_rate) {
        return std::shared_ptr<BasePlant>(std::make_shared<Girona500Plant>(max_linear, max_yaw_rate));
      },
      py::arg("max_linear"), py::arg("max_yaw_rate"));
  m.def(
      "multirotor",
      [](double max_speed, double max_vertical_speed, double max_yaw_rate, double max_tilt, double velocity_time_constant,
         double attitude_time_constant, double gravity) {
        return std::shared_ptr<BasePlant>(std::make_shared<MultirotorPlant>(MultirotorPlant::Params{
            max_speed, max_vertical_speed, max_yaw_rate, max_tilt, velocity_time_constant, attitude_time_constant, gravity}));
      },
      py::arg("max_speed"), py::arg("max_vertical_speed"), py::arg("max_yaw_rate"), py::arg("max_tilt"),
      py::arg("velocity_time_constant"), py::arg("attitude_time_constant"), py::arg("gravity"));
  m.def(
      "mecanum",
      [](const py::object& inverse, const py::object& forward, double max_wheel_speed) {
        return std::shared_ptr<BasePlant>(std::make_shared<MecanumPlant>(matrixX(inverse, "inverse", 4, 3),
                                                                         matrixX(forward, "forward", 3, 4), max_wheel_speed));
      },
      py::arg("inverse"), py::arg("forward"), py::arg("max_wheel_speed"));
  m.def(
      "unicycle",
      [](double max_speed, double max_turn_rate) {
        return std::shared_ptr<BasePlant>(std::make_shared<UnicyclePlant>(max_speed, max_turn_rate, 0.0));
      },
      py::arg("max_speed"), py::arg("max_turn_rate"));
  m.def(
      "differential_drive",
      [](double track, double max_wheel_speed) {
        if (!(track > 0)) throw InvalidArgument("differential_drive: track must be > 0");
        return std::shared_ptr<BasePlant>(std::make_shared<UnicyclePlant>(max_wheel_speed, max_wheel_speed, track));
      },
      py::arg("track"), py::arg("max_wheel_speed"));
  m.def(
      "car_like",
      [](double wheelbase, double max_speed, double max_steering, double max_steering_rate, double min_speed) {
        return std::shared_ptr<BasePlant>(std::make_shared<CarLikePlant>(
            CarLikePlant::Params{wheelbase, max_speed, max_steering, max_steering_rate, min_speed}));
      },
      py::arg("wheelbase"), py::arg("max_speed"), py::arg("max_steering"), py::arg("max_steering_rate"),
      py::arg("min_speed"));
  m.def(
      "thrusters",
      [](const std::vector<std::string>& axes, const py::object& B, const py::object& allocation, const py::object& damping,
         const py::object& healthy, double max_thrust) {
        std::vector<int> slots;
        for (const auto& a : axes) {
          const int s = axisSlot(a);
          if (s < 0) throw InvalidArgument("thrusters: unknown axis '" + a + "'");
          slots.push_back(s);
        }
        const auto n = static_cast<Eigen::Index>(axes.size());
        const Eigen::MatrixXd b = matrixX(B, "B", n, -1);
        return std::shared_ptr<BasePlant>(std::make_shared<ThrusterPlant>(
            slots, b, matrixX(allocation, "allocation", b.cols(), n), vectorX(damping, "damping", n),
            vectorX(healthy, "healthy", b.cols()), max_thrust));
      },
      py::arg("axes"), py::arg("B"), py::arg("allocation"), py::arg("damping"), py::arg("healthy"), py::arg("max_thrust"));

  auto waterCurrent = [](const py::object& current) {
    // A kinstack.dynamics.Current (its steady part, gusts and phases), or None.
    WaterCurrent c;
    if (current.is_none()) return c;
    c.steady = vector3(current.attr("steady"), "current.steady");
    c.amplitude = current.attr("gust_amplitude").cast<double>();
    c.periods = vectorX(current.attr("gust_periods"), "current.gust_periods", -1);
    c.phases = matrixX(current.attr("phases"), "current.phases", 3, c.periods.size());
    return c;
  };
  m.def(
      "in_current",
      [waterCurrent](const std::shared_ptr<BasePlant>& inner, const py::object& current) {
        if (!inner) throw InvalidArgument("in_current: the wrapped plant is None");
        return std::shared_ptr<BasePlant>(std::make_shared<InCurrentPlant>(inner, waterCurrent(current)));
      },
      py::arg("inner"), py::arg("current"));
  m.def(
      "first_order_lag",
      [waterCurrent](const std::shared_ptr<BasePlant>& inner, const py::object& tau, double noise, const py::object& bias,
                     const py::object& current) {
        if (!inner) throw InvalidArgument("first_order_lag: the wrapped plant is None");
        return std::shared_ptr<BasePlant>(std::make_shared<FirstOrderLagPlant>(
            inner, vectorX(tau, "time_constants", 6), noise, vectorX(bias, "bias", 6), !current.is_none(), waterCurrent(current)));
      },
      py::arg("inner"), py::arg("time_constants"), py::arg("noise"), py::arg("bias"), py::arg("current"));
  m.def(
      "mass_damping",
      [waterCurrent](const std::shared_ptr<BasePlant>& vehicle, const std::vector<int>& index, const py::object& mass,
                     const py::object& damping, double kp, double ki, double noise, const py::object& bias,
                     const py::object& current) {
        auto thrusters = std::dynamic_pointer_cast<ThrusterPlant>(vehicle);
        if (!thrusters) throw InvalidArgument("mass_damping: the vehicle must be a thrusters plant");
        const auto n = static_cast<Eigen::Index>(index.size());
        for (const int i : index) {
          if (i < 0 || i > 5) throw InvalidArgument("mass_damping: index entries are body DOF 0..5");
        }
        return std::shared_ptr<BasePlant>(std::make_shared<MassDampingPlant>(
            thrusters, index, vectorX(mass, "mass", n), vectorX(damping, "damping", n), kp, ki, noise,
            vectorX(bias, "bias", 6), !current.is_none(), waterCurrent(current)));
      },
      py::arg("vehicle"), py::arg("index"), py::arg("mass"), py::arg("damping"), py::arg("kp"), py::arg("ki"),
      py::arg("noise"), py::arg("bias"), py::arg("current"));
  m.def(
      "pinv",
      [](const py::object& A, double rcond) {
        const Eigen::MatrixXd M = matrixX(A, "pinv: A", -1, -1);
        checks::finite("pinv: A", M);
        if (M.size() == 0) return Eigen::MatrixXd(M.cols(), M.rows());
        const Eigen::JacobiSVD<Eigen::MatrixXd> svd(M, Eigen::ComputeThinU | Eigen::ComputeThinV);
        const Eigen::VectorXd& s = svd.singularValues();
        Eigen::VectorXd inv = Eigen::VectorXd::Zero(s.size());
        for (Eigen::Index i = 0; i < s.size(); ++i) {
          if (s[i] > rcond * s[0]) inv[i] = 1.0 / s[i];
        }
        return Eigen::MatrixXd(svd.matrixV() * inv.asDiagonal() * svd.matrixU().transpose());
      },
      py::arg("A"), py::arg("rcond") = 1e-15, R"doc(
Moore-Penrose pseudo-inverse of ``A`` (singular values above ``rcond`` times the largest kept),
by Eigen's Jacobi SVD: the same bits on every x86-64 CPU, where numpy's ``linalg.pinv`` follows
the LAPACK kernel of the machine. The base models use it for their fixed allocation matrices.
)doc");

  py::classh<ClosedLoop>(m, "ClosedLoop", R"doc(
The closed loop of one :func:`kinstack.sim.simulate` call in C++: ``run(plant, k0, k1, arrays)``
runs control steps ``k0 .. k1 - 1`` (the Python loop's steps, events excepted: they run in
Python between calls) and writes one row per step into the numpy arrays of ``arrays``.
)doc")
      .def(py::init<std::shared_ptr<TaskPriority>, const Array&, const Array&, py::ssize_t, double, int, const py::dict&,
                    std::shared_ptr<tasks::Task>, const Array&, std::vector<bool>, double, std::shared_ptr<MultiRateScheduler>>(),
           py::arg("controller"), py::arg("eta0"), py::arg("q0"), py::arg("steps"), py::arg("control_rate"),
           py::arg("substeps"), py::arg("arrays"), py::arg("goal_task"), py::arg("goals"), py::arg("goal_position_only"),
           py::arg("goal_tolerance"), py::arg("scheduler") = nullptr, py::keep_alive<1, 2>())
      .def("run", &ClosedLoop::run, py::arg("plant"), py::arg("k0"), py::arg("k1"), py::arg("arrays"))
      .def_property_readonly("eta", &ClosedLoop::eta)
      .def_property_readonly("q", &ClosedLoop::q)
      .def_property_readonly("goal_index", &ClosedLoop::goalIndex)
      .def_property_readonly("hold", &ClosedLoop::hold);
}

}  // namespace bindings
}  // namespace kinstack
