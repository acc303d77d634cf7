// kinstack._core.sim: the simulator's base models and closed loop (kinstack::sim, the installed
// C++ library) for kinstack.sim.simulate, its fast path. The series are numpy arrays that Python
// allocates (in memory or mapped from disk): this file checks their dtypes and shapes and hands
// their memory to sim::ClosedLoop, which writes one row per control step and allocates nothing.
// Events run in Python between calls of run().
#include <Eigen/SVD>
#include <memory>
#include <vector>

#include "bindings.hpp"
#include "kinstack/sim.hpp"

namespace kinstack {
namespace bindings {

namespace {

using sim::BasePlant;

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

sim::GoalSequence goalSequence(std::shared_ptr<tasks::Task> task, const Array& goals, std::vector<bool> position_only,
                               double tolerance) {
  sim::GoalSequence g;
  if (!task) return g;
  const MatrixMap rows = matrixView(goals, "goals", -1, 16);
  for (Eigen::Index i = 0; i < rows.rows(); ++i) {
    Eigen::Matrix4d M;
    for (int r = 0; r < 4; ++r) {
      for (int c = 0; c < 4; ++c) M(r, c) = rows(i, 4 * r + c);
    }
    g.goals.push_back(M);
  }
  g.task = std::move(task);
  g.position_only = std::move(position_only);
  g.tolerance = tolerance;
  return g;
}

const std::shared_ptr<TaskPriority>& notNone(const std::shared_ptr<TaskPriority>& c) {
  if (!c) throw InvalidArgument("ClosedLoop: controller is None");
  return c;
}

/// sim::ClosedLoop over the numpy arrays of one kinstack.sim.simulate call: the arrays are held
/// here, so that their memory outlives the loop even when the dict's entries are replaced.
class PyClosedLoop {
 public:
  PyClosedLoop(const std::shared_ptr<TaskPriority>& controller, const Array& eta0, const Array& q0, py::ssize_t steps,
               double control_rate, int substeps, const py::dict& arrays, std::shared_ptr<tasks::Task> goal_task,
               const Array& goals, std::vector<bool> goal_position_only, double goal_tolerance,
               std::shared_ptr<MultiRateScheduler> scheduler)
      : loop_(controller, vectorView(eta0, "eta0", 6), vectorView(q0, "q0", notNone(controller)->model().nJoints()), steps,
              control_rate, substeps, goalSequence(std::move(goal_task), goals, std::move(goal_position_only), goal_tolerance),
              std::move(scheduler)) {
    const sim::SeriesColumns& c = loop_.columns();
    const py::ssize_t nt = c.tasks, nj = c.joints;
    sim::Series s;
    s.t = seriesData<double>(arrays, "t", steps, -1, held_);
    s.eta = seriesData<double>(arrays, "eta", steps, 6, held_);
    s.q = seriesData<double>(arrays, "q", steps, nj, held_);
    s.zeta = seriesData<double>(arrays, "zeta", steps, c.dof, held_);
    s.task_errors = seriesData<double>(arrays, "task_errors", steps, nt, held_);
    s.activations = seriesData<double>(arrays, "activations", steps, nt, held_);
    s.tip = seriesData<double>(arrays, "tip", steps, 3, held_);
    s.clearances = seriesData<double>(arrays, "clearances", steps, c.obstacles, held_);
    s.limit_margins = seriesData<double>(arrays, "limit_margins", steps, nj, held_);
    s.goal_error = seriesData<double>(arrays, "goal_error", steps, -1, held_);
    s.goal_index = seriesData<std::int64_t>(arrays, "goal_index", steps, -1, held_);
    s.task_ranks = seriesData<std::int64_t>(arrays, "task_ranks", steps, nt, held_);
    s.task_residuals = seriesData<double>(arrays, "task_residuals", steps, nt, held_);
    s.task_min_singular_values = seriesData<double>(arrays, "task_min_singular_values", steps, nt, held_);
    s.task_deficient = seriesData<bool>(arrays, "task_deficient", steps, nt, held_);
    s.task_dropped = seriesData<bool>(arrays, "task_dropped", steps, nt, held_);
    s.task_margins = seriesData<double>(arrays, "task_margins", steps, nt, held_);
    s.task_values = seriesData<double>(arrays, "task_values", steps, nt, held_);
    loop_.setSeries(s);
  }

  /// Control steps [k0, k1) with `plant`; arrays["actuators"] has the plant's actuators as columns.
  void run(BasePlant& plant, py::ssize_t k0, py::ssize_t k1, const py::dict& arrays) {
    std::vector<py::array> held;  // this call's actuator series, alive for the call
    double* actuators = seriesData<double>(arrays, "actuators", loop_.steps(), plant.nActuators(), held);
    const UpdateGuard guard(loop_.controller());
    loop_.run(plant, k0, k1, actuators);
  }

  Eigen::VectorXd eta() const { return loop_.eta(); }
  Eigen::VectorXd q() const { return loop_.q(); }
  long long goalIndex() const { return loop_.goalIndex(); }
  double hold() const { return loop_.hold(); }

 private:
  sim::ClosedLoop loop_;
  std::vector<py::array> held_;  // the series written into, alive as long as the loop
};

}  // namespace

void bindSimulator(py::module_& root) {
  using namespace sim;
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

  py::classh<PyClosedLoop>(m, "ClosedLoop", R"doc(
The closed loop of one :func:`kinstack.sim.simulate` call in C++: ``run(plant, k0, k1, arrays)``
runs control steps ``k0 .. k1 - 1`` (the Python loop's steps, events excepted: they run in
Python between calls) and writes one row per step into the numpy arrays of ``arrays``.
)doc")
      .def(py::init<const std::shared_ptr<TaskPriority>&, const Array&, const Array&, py::ssize_t, double, int, const py::dict&,
                    std::shared_ptr<tasks::Task>, const Array&, std::vector<bool>, double, std::shared_ptr<MultiRateScheduler>>(),
           py::arg("controller"), py::arg("eta0"), py::arg("q0"), py::arg("steps"), py::arg("control_rate"),
           py::arg("substeps"), py::arg("arrays"), py::arg("goal_task"), py::arg("goals"), py::arg("goal_position_only"),
           py::arg("goal_tolerance"), py::arg("scheduler") = nullptr, py::keep_alive<1, 2>())
      .def("run", &PyClosedLoop::run, py::arg("plant"), py::arg("k0"), py::arg("k1"), py::arg("arrays"))
      .def_property_readonly("eta", &PyClosedLoop::eta)
      .def_property_readonly("q", &PyClosedLoop::q)
      .def_property_readonly("goal_index", &PyClosedLoop::goalIndex)
      .def_property_readonly("hold", &PyClosedLoop::hold);
}

}  // namespace bindings
}  // namespace kinstack
