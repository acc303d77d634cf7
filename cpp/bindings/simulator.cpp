// kinstack._core.sim: the simulator's base models and closed loop (kinstack::sim, the installed
// C++ library) for kinstack.sim.simulate, its one loop. The series are numpy arrays that Python
// allocates (in memory or mapped from disk): this file checks their dtypes and shapes and hands
// their memory to sim::ClosedLoop, which writes one row per control step and allocates nothing.
// Events run in Python between calls of run().
#include <Eigen/SVD>
#include <cstdint>
#include <limits>
#include <memory>
#include <optional>
#include <utility>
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

/// The slots (sim::axisSlot) of base axis names; InvalidArgument for an unknown one.
std::vector<int> axisSlots(const std::vector<std::string>& axes) {
  std::vector<int> slots;
  for (const auto& a : axes) {
    const int s = sim::axisSlot(a);
    if (s < 0) throw InvalidArgument("unknown base axis '" + a + "' (roll, pitch, yaw, x, y, z)");
    slots.push_back(s);
  }
  return slots;
}

/// A base model written in Python as a plant of the C++ loop (the loop runs with the GIL held).
/// What the Python methods return is checked here, so that a wrong shape or a NaN is an error
/// that names the model and the method, not a corrupted run.
class PythonModelPlant final : public BasePlant {
 public:
  PythonModelPlant(py::object model, std::vector<int> slots, int n_actuators)
      : BasePlant(std::move(slots), n_actuators), model_(std::move(model)) {
    if (n_actuators < 0) throw InvalidArgument("PythonModelPlant: n_actuators must be >= 0");
  }
  void command(const double* z, const Vector6d& eta, Eigen::Ref<Eigen::VectorXd> u) override {
    const Eigen::VectorXd zeta_base = Eigen::Map<const Eigen::VectorXd>(z, nBase());
    u = checked(model_.attr("command")(zeta_base, eta), "command()", nActuators());
  }
  void twist(const Eigen::VectorXd& u, const Vector6d& eta, Eigen::Vector3d& v, Eigen::Vector3d& w) override {
    const py::object r = model_.attr("twist")(u, eta);
    if (!py::isinstance<py::tuple>(r) || py::len(r) != 2) {
      throw InvalidArgument(what("twist()") + " must return a pair (v_body, w_body), received " + std::string(py::repr(r)));
    }
    const py::tuple t = r.cast<py::tuple>();
    v = checked(t[0], "twist(): v_body", 3);
    w = checked(t[1], "twist(): w_body", 3);
  }
  void step(const Eigen::VectorXd& u, double dt) override { model_.attr("step")(u, dt); }
  void reset() override { model_.attr("reset")(); }

 private:
  std::string what(const std::string& method) const {
    return "base model " + std::string(py::str(py::type::handle_of(model_).attr("__name__"))) + "." + method;
  }
  Eigen::VectorXd checked(const py::handle& value, const std::string& method, Eigen::Index size) const {
    const std::string name = what(method);
    const Eigen::VectorXd x = vectorX(py::reinterpret_borrow<py::object>(value), name.c_str(), size);
    if (!x.allFinite()) throw InvalidArgument(name + " returned a non-finite value");
    return x;
  }
  py::object model_;
};

/// A whole-robot plant written in Python (kinstack.mujoco's MuJoCo plant) for the C++ loop:
/// `command(zeta, eta, q) -> u` and `advance(u, dt, states)`, which writes the state measured
/// after each plant step into the rows of `states` (a view of the loop's buffer). Both are
/// checked here: the actuator count, the states' finiteness (a diverged physics step is an error
/// that names the plant, never a NaN run).
class PythonRobotPlant final : public sim::RobotPlant {
 public:
  PythonRobotPlant(py::object plant, int n_actuators) : plant_(std::move(plant)), n_actuators_(n_actuators) {
    if (n_actuators < 0) throw InvalidArgument("PythonRobotPlant: n_actuators must be >= 0");
  }
  int nActuators() const override { return n_actuators_; }
  void command(const Eigen::VectorXd& zeta, const Vector6d& eta, const Eigen::VectorXd& q,
               Eigen::Ref<Eigen::VectorXd> u) override {
    const std::string name = what("command()");
    const Eigen::VectorXd x = vectorX(plant_.attr("command")(zeta, eta, q), name.c_str(), n_actuators_);
    if (!x.allFinite()) throw InvalidArgument(name + " returned a non-finite value");
    u = x;
  }
  void advance(const Eigen::VectorXd& u, double dt, Eigen::Ref<sim::StateRows> states) override {
    // A view of the loop's buffer (no copy): the plant writes the rows in place.
    const py::capsule owner(states.data(), [](void*) {});
    py::array_t<double> view({states.rows(), states.cols()}, {states.outerStride() * static_cast<py::ssize_t>(sizeof(double)),
                                                               static_cast<py::ssize_t>(sizeof(double))},
                             states.data(), owner);
    states.setConstant(std::numeric_limits<double>::quiet_NaN());
    plant_.attr("advance")(u, dt, view);
    if (!states.allFinite()) {
      throw InvalidArgument(what("advance()") + " left a non-finite or unwritten state (the physics step diverged?)");
    }
  }

 private:
  std::string what(const std::string& method) const {
    return "plant " + std::string(py::str(py::type::handle_of(plant_).attr("__name__"))) + "." + method;
  }
  py::object plant_;
  int n_actuators_;
};

/// A Python callable step(eta, q) -> zeta in place of the controller's update.
class PythonControlStep final : public sim::ControlStep {
 public:
  explicit PythonControlStep(py::object fn) : fn_(std::move(fn)) {}
  void compute(const Vector6d& eta, const Eigen::VectorXd& q, Eigen::VectorXd& zeta) override {
    const Eigen::VectorXd z = vectorX(fn_(eta, q), "step(eta, q)", zeta.size());
    if (!z.allFinite()) throw InvalidArgument("step(eta, q) returned a non-finite zeta");
    zeta = z;
  }

 private:
  py::object fn_;
};

/// A writeable, C-contiguous float64 numpy array of at least `size` entries: its data pointer.
double* engineArray(const py::object& obj, const char* what, py::ssize_t size) {
  if (!py::isinstance<py::array_t<double>>(obj)) throw InvalidArgument(std::string("EngineStepper: ") + what + " must be a float64 array");
  py::array a = obj.cast<py::array>();
  if (!a.writeable() || !(a.flags() & py::array::c_style) || a.size() < size) {
    throw InvalidArgument(std::string("EngineStepper: ") + what + " must be writeable, C-contiguous, of at least " +
                          std::to_string(size) + " entries");
  }
  return static_cast<double*>(a.mutable_data());
}

/// sim::EngineStepper over a MuJoCo model and data of kinstack.mujoco: the engine's arrays (numpy
/// views of its data) and objects are held here, so that they outlive the stepper.
class PyEngineStepper {
 public:
  PyEngineStepper(std::uintptr_t step, const py::object& model, const py::object& data, std::uintptr_t model_address,
                  std::uintptr_t data_address, const py::object& qpos, const py::object& qvel, const py::object& wrench,
                  const py::object& sensordata, int base_qpos, int base_qvel, bool planar, std::vector<int> joint_qpos,
                  sim::VehicleForces forces, const std::vector<std::pair<int, int>>& contacts, const Array& fixed_eta,
                  const py::object& warned, const py::object& actuator_force, const py::object& ctrl)
      : held_{model, data, qpos, qvel, wrench, sensordata, warned, actuator_force, ctrl} {
    sim::EngineState st;
    st.qpos = engineArray(qpos, "qpos", 1);
    st.qvel = engineArray(qvel, "qvel", 1);
    st.vehicle_wrench = wrench.is_none() ? nullptr : engineArray(wrench, "vehicle wrench", 6);
    st.sensordata = sensordata.is_none() ? nullptr : engineArray(sensordata, "sensordata", 1);
    st.warned = warned.is_none() ? nullptr : engineArray(warned, "warned", 1);
    st.n_actuators = actuator_force.is_none() ? 0 : static_cast<int>(py::len(actuator_force));
    st.actuator_force = actuator_force.is_none() ? nullptr : engineArray(actuator_force, "actuator_force", st.n_actuators);
    st.ctrl = ctrl.is_none() ? nullptr : engineArray(ctrl, "ctrl", st.n_actuators);
    const py::ssize_t nq = py::len(qpos), nv = py::len(qvel), ns = sensordata.is_none() ? 0 : py::len(sensordata);
    if (base_qpos >= 0 && !planar && (base_qpos + 7 > nq || base_qvel < 0 || base_qvel + 6 > nv)) {
      throw InvalidArgument("EngineStepper: the free joint's addresses are outside qpos or qvel");
    }
    if (base_qpos >= 0 && planar && base_qpos + 3 > nq) {
      throw InvalidArgument("EngineStepper: the planar joints' addresses are outside qpos");
    }
    st.planar = planar;
    for (const int j : joint_qpos) {
      if (j < 0 || j >= nq) throw InvalidArgument("EngineStepper: a joint's qpos address is outside qpos");
    }
    std::vector<sim::ContactWatch> watches;
    for (const auto& [found, dist] : contacts) {
      if (found < 0 || found >= ns || dist < 0 || dist >= ns) throw InvalidArgument("EngineStepper: a contact sensor is outside sensordata");
      sim::ContactWatch w;
      w.found = found;
      w.dist = dist;
      watches.push_back(w);
    }
    st.base_qpos = base_qpos;
    st.base_qvel = base_qvel;
    st.joint_qpos = std::move(joint_qpos);
    stepper_ = std::make_shared<sim::EngineStepper>(
        reinterpret_cast<sim::EngineStepFunction>(step), reinterpret_cast<const void*>(model_address),
        reinterpret_cast<void*>(data_address), std::move(st), std::move(forces), std::move(watches),
        vectorView(fixed_eta, "fixed_eta", 6));
  }

  void run(double dt, const py::object& states) {
    if (!py::isinstance<py::array_t<double>>(states)) throw InvalidArgument("EngineStepper.run: states must be a float64 array");
    py::array a = states.cast<py::array>();
    if (a.ndim() != 2 || !a.writeable() || !(a.flags() & py::array::c_style)) {
      throw InvalidArgument("EngineStepper.run: states must be a writeable C-contiguous 2-D array");
    }
    Eigen::Map<sim::StateRows> rows(static_cast<double*>(a.mutable_data()), a.shape(0), a.shape(1));
    stepper_->run(dt, rows);
  }

  py::list contacts() const {
    py::list out;
    for (const auto& c : stepper_->contacts()) out.append(py::make_tuple(c.first_step, c.steps, c.max_penetration));
    return out;
  }
  Eigen::VectorXd eta() { return stepper_->eta(); }
  Eigen::VectorXd peakForce() const { return stepper_->peakForce(); }
  double time() const { return stepper_->time(); }
  long steps() const { return stepper_->steps(); }
  double engineSeconds() const { return stepper_->engineSeconds(); }
  void setYaw(double yaw) { stepper_->setYaw(yaw); }
  const std::shared_ptr<sim::EngineStepper>& stepper() const { return stepper_; }

 private:
  std::vector<py::object> held_;
  std::shared_ptr<sim::EngineStepper> stepper_;
};

/// sim::EnginePlant over a PyEngineStepper and the engine's ctrl and actuator_force arrays (held).
class PyEnginePlant final : public sim::RobotPlant {
 public:
  PyEnginePlant(const std::shared_ptr<PyEngineStepper>& stepper, std::shared_ptr<BasePlant> base, const std::string& drive,
                std::vector<int> arm, std::vector<int> base_ids, std::vector<int> base_dof, const Eigen::MatrixXd& map,
                const py::object& ctrl, const Vector6d& velocity_gain)
      : stepper_(stepper), ctrl_(ctrl) {
    if (!stepper) throw InvalidArgument("EnginePlant: stepper is None");
    static const std::pair<const char*, sim::BaseDrive> kDrives[] = {{"none", sim::BaseDrive::None},
                                                                     {"thrusters", sim::BaseDrive::Thrusters},
                                                                     {"base_twist", sim::BaseDrive::BaseTwist},
                                                                     {"rotors", sim::BaseDrive::Rotors},
                                                                     {"linear", sim::BaseDrive::Linear}};
    sim::EnginePlant::Actuators a;
    bool known = false;
    for (const auto& [name, value] : kDrives) {
      if (drive == name) a.drive = value, known = true;
    }
    if (!known) {
      throw InvalidArgument("EnginePlant: drive must be none, thrusters, base_twist, rotors or linear, received '" +
                            drive + "'");
    }
    a.arm = std::move(arm);
    a.base = std::move(base_ids);
    a.base_dof = std::move(base_dof);
    a.map = map;
    a.velocity_gain = velocity_gain;
    const py::ssize_t nu = py::len(ctrl);
    plant_.emplace(stepper->stepper(), std::move(base), std::move(a), engineArray(ctrl, "ctrl", nu), static_cast<int>(nu));
  }
  int nActuators() const override { return plant_->nActuators(); }
  void command(const Eigen::VectorXd& zeta, const Vector6d& eta, const Eigen::VectorXd& q,
               Eigen::Ref<Eigen::VectorXd> u) override {
    plant_->command(zeta, eta, q, u);
  }
  void advance(const Eigen::VectorXd& u, double dt, Eigen::Ref<sim::StateRows> states) override {
    plant_->advance(u, dt, states);
  }

 private:
  std::shared_ptr<PyEngineStepper> stepper_;
  py::object ctrl_;
  std::optional<sim::EnginePlant> plant_;
};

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
    // The loop runs the controller's update: no other update may run meanwhile. A Python step
    // runs the update itself, which takes the guard at each call.
    std::optional<UpdateGuard> guard;
    if (!python_step_) guard.emplace(loop_.controller());
    loop_.run(plant, k0, k1, actuators);
  }

  /// The same with a whole-robot plant (a physics engine).
  void runRobot(sim::RobotPlant& plant, py::ssize_t k0, py::ssize_t k1, const py::dict& arrays) {
    std::vector<py::array> held;
    double* actuators = seriesData<double>(arrays, "actuators", loop_.steps(), plant.nActuators(), held);
    std::optional<UpdateGuard> guard;
    if (!python_step_) guard.emplace(loop_.controller());
    loop_.run(plant, k0, k1, actuators);
  }

  /// A Python callable step(eta, q) -> zeta in place of the controller's update, or None.
  void setStep(const py::object& fn) {
    python_step_ = !fn.is_none();
    loop_.setControlStep(python_step_ ? std::make_shared<PythonControlStep>(fn) : nullptr);
  }

  Eigen::VectorXd eta() const { return loop_.eta(); }
  Eigen::VectorXd q() const { return loop_.q(); }
  long long goalIndex() const { return loop_.goalIndex(); }
  double hold() const { return loop_.hold(); }

 private:
  sim::ClosedLoop loop_;
  bool python_step_ = false;
  std::vector<py::array> held_;  // the series written into, alive as long as the loop
};

}  // namespace

void bindSimulator(py::module_& root) {
  using namespace sim;
  py::module_ m = root.def_submodule(
      "sim", "The simulator's fast path (kinstack.sim): base models and the closed loop in C++. Used by kinstack.sim.simulate.");

  py::classh<BasePlant>(m, "BasePlant", R"doc(
A base model of kinstack::sim in C++, the one implementation of its arithmetic: ``command``,
``twist``, ``step``, ``reset``, and ``state`` / ``set_state`` (a flat vector) for the models that
carry state. The classes of :mod:`kinstack.bases` and :mod:`kinstack.dynamics` hold one each
(their ``plant``); :class:`PythonModelPlant` runs a model written in Python.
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
          "commanded_twist",
          [](const BasePlant& p, const py::object& zeta_base, const py::object& eta) {
            const Eigen::VectorXd z = vectorX(zeta_base, "zeta_base", p.nBase());
            Eigen::Vector3d v, w;
            p.commandedTwist(z.data(), vectorX(eta, "eta", 6), v, w);
            return py::make_tuple(v, w);
          },
          py::arg("zeta_base"), py::arg("eta"),
          "The body twist (v [m/s], w [rad/s], body axes) the base part of zeta asks for: the controlled body "
          "velocities, the rates of the controlled RPY angles as body rates, the rest zero.")
      .def(
          "step", [](BasePlant& p, const py::object& u, double dt) { p.step(vectorX(u, "u", p.nActuators()), dt); },
          py::arg("u"), py::arg("dt"))
      .def("reset", &BasePlant::reset)
      .def_property_readonly("state", &BasePlant::state)
      .def("set_state", [](BasePlant& p, const py::object& s) { p.setState(vectorX(s, "state", p.state().size())); })
      .def_property_readonly("n_actuators", &BasePlant::nActuators)
      .def_property_readonly("n_base", &BasePlant::nBase);

  py::classh<FixedPlant, BasePlant>(m, "FixedPlant").def(py::init<>());
  py::classh<Girona500Plant, BasePlant>(m, "Girona500Plant")
      .def(py::init<double, double>(), py::arg("max_linear"), py::arg("max_yaw_rate"));
  py::classh<MultirotorPlant, BasePlant>(m, "MultirotorPlant")
      .def(py::init([](double max_speed, double max_vertical_speed, double max_yaw_rate, double max_tilt,
                       double velocity_time_constant, double attitude_time_constant, double gravity) {
             return std::make_shared<MultirotorPlant>(MultirotorPlant::Params{
                 max_speed, max_vertical_speed, max_yaw_rate, max_tilt, velocity_time_constant, attitude_time_constant, gravity});
           }),
           py::arg("max_speed"), py::arg("max_vertical_speed"), py::arg("max_yaw_rate"), py::arg("max_tilt"),
           py::arg("velocity_time_constant"), py::arg("attitude_time_constant"), py::arg("gravity"))
      .def_property_readonly("velocity", [](const MultirotorPlant& p) { return Eigen::Vector3d(p.velocity()); });
  py::classh<MecanumPlant, BasePlant>(m, "MecanumPlant")
      .def(py::init<double, double, double, double>(), py::arg("wheel_radius"), py::arg("half_length"),
           py::arg("half_width"), py::arg("max_wheel_speed"))
      .def_property_readonly("inverse_map", [](const MecanumPlant& p) { return Eigen::MatrixXd(p.inverseMap()); })
      .def_property_readonly("forward_map", [](const MecanumPlant& p) { return Eigen::MatrixXd(p.forwardMap()); });
  py::classh<UnicyclePlant, BasePlant>(m, "UnicyclePlant", "A unicycle (track 0: actuators v, w) or a differential drive (track > 0: rim speeds).")
      .def(py::init([](double limit0, double limit1, double track) {
             if (!(track >= 0)) throw InvalidArgument("UnicyclePlant: track must be >= 0 (0: a unicycle)");
             return std::make_shared<UnicyclePlant>(limit0, limit1, track);
           }),
           py::arg("limit0"), py::arg("limit1"), py::arg("track") = 0.0);
  py::classh<CarLikePlant, BasePlant>(m, "CarLikePlant")
      .def(py::init([](double wheelbase, double max_speed, double max_steering, double max_steering_rate, double min_speed) {
             return std::make_shared<CarLikePlant>(
                 CarLikePlant::Params{wheelbase, max_speed, max_steering, max_steering_rate, min_speed});
           }),
           py::arg("wheelbase"), py::arg("max_speed"), py::arg("max_steering"), py::arg("max_steering_rate"),
           py::arg("min_speed"))
      .def_property_readonly("steering", &CarLikePlant::steering);
  py::classh<ThrusterPlant, BasePlant>(m, "ThrusterPlant")
      .def(py::init([](const std::vector<std::string>& axes, const py::object& positions, const py::object& directions,
                       const py::object& damping, const py::object& weights, double max_thrust) {
             const std::vector<int> slots = axisSlots(axes);
             const Eigen::MatrixXd P = matrixX(positions, "thruster positions", 3, -1);
             const Eigen::MatrixXd D = matrixX(directions, "thruster directions", 3, P.cols());
             return std::make_shared<ThrusterPlant>(slots, P, D, vectorX(damping, "damping", static_cast<Eigen::Index>(axes.size())),
                                                    vectorX(weights, "weights", P.cols()), max_thrust);
           }),
           py::arg("axes"), py::arg("positions"), py::arg("directions"), py::arg("damping"), py::arg("weights"),
           py::arg("max_thrust"))
      .def("fail", &ThrusterPlant::fail, py::arg("index"))
      .def(
          "allocate",
          [](const ThrusterPlant& p, const py::object& tau) {
            Eigen::VectorXd u(p.nActuators());
            p.allocate(vectorX(tau, "tau", p.nBase()), u);
            return u;
          },
          py::arg("tau"))
      .def(
          "generalized_force",
          [](ThrusterPlant& p, const py::object& u) {
            Eigen::VectorXd tau(p.nBase());
            p.generalizedForce(vectorX(u, "u", p.nActuators()), tau);
            return tau;
          },
          py::arg("u"))
      .def_property_readonly("configuration", [](const ThrusterPlant& p) { return p.configuration(); })
      .def_property_readonly("full_configuration", [](const ThrusterPlant& p) { return p.fullConfiguration(); })
      .def_property_readonly("allocation", [](const ThrusterPlant& p) { return p.allocation(); })
      .def_property_readonly("healthy", [](const ThrusterPlant& p) { return p.healthy(); })
      .def_property_readonly("damping", [](const ThrusterPlant& p) { return p.damping(); });

  py::classh<WaterCurrent>(m, "WaterCurrent", "c(t) = steady + amplitude / n sum_k sin(2 pi t / T_k + phase_(axis, k)), world axes [m/s].")
      .def(py::init([](const py::object& steady, double amplitude, const py::object& periods, const py::object& phases) {
             WaterCurrent c;
             c.steady = vector3(steady, "current.steady");
             c.amplitude = amplitude;
             c.periods = vectorX(periods, "current.gust_periods", -1);
             c.phases = matrixX(phases, "current.phases", 3, c.periods.size());
             return c;
           }),
           py::arg("steady"), py::arg("amplitude"), py::arg("periods"), py::arg("phases"))
      .def("velocity", &WaterCurrent::velocity, py::arg("t"));
  auto currentOrNone = [](const std::shared_ptr<WaterCurrent>& c) { return c ? *c : WaterCurrent{}; };
  auto notNull = [](const std::shared_ptr<BasePlant>& inner, const char* what) {
    if (!inner) throw InvalidArgument(std::string(what) + ": the wrapped plant is None");
    return inner;
  };
  py::classh<InCurrentPlant, BasePlant>(m, "InCurrentPlant")
      .def(py::init([notNull](const std::shared_ptr<BasePlant>& inner, const WaterCurrent& current) {
             return std::make_shared<InCurrentPlant>(notNull(inner, "InCurrentPlant"), current);
           }),
           py::arg("inner"), py::arg("current"))
      .def_property_readonly("time", &InCurrentPlant::time);
  py::classh<DynamicsPlant, BasePlant>(m, "DynamicsPlant")
      .def_property_readonly("velocity", [](const DynamicsPlant& p) { return Vector6d(p.velocity()); })
      .def_property_readonly("last_pose", [](const DynamicsPlant& p) { return Vector6d(p.lastPose()); })
      .def_property_readonly("time", &DynamicsPlant::time)
      .def(
          "set_noise", [](DynamicsPlant& p, const py::object& rows) { p.setNoise(matrixX(rows, "noise rows", -1, -1)); },
          py::arg("rows"), "The velocity feedback noise of the coming plant steps, one row per step.");
  py::classh<FirstOrderLagPlant, DynamicsPlant>(m, "FirstOrderLagPlant")
      .def(py::init([notNull, currentOrNone](const std::shared_ptr<BasePlant>& inner, const py::object& tau, double noise,
                                             const py::object& bias, const std::shared_ptr<WaterCurrent>& current) {
             return std::make_shared<FirstOrderLagPlant>(notNull(inner, "FirstOrderLagPlant"), vectorX(tau, "time_constants", 6),
                                                         noise, vectorX(bias, "bias", 6), current != nullptr, currentOrNone(current));
           }),
           py::arg("inner"), py::arg("time_constants"), py::arg("noise"), py::arg("bias"), py::arg("current"));
  py::classh<MassDampingPlant, DynamicsPlant>(m, "MassDampingPlant")
      .def(py::init([currentOrNone](const std::shared_ptr<ThrusterPlant>& vehicle, const std::vector<int>& index,
                                    const py::object& mass, const py::object& damping, double kp, double ki, double noise,
                                    const py::object& bias, const std::shared_ptr<WaterCurrent>& current) {
             if (!vehicle) throw InvalidArgument("MassDampingPlant: the vehicle must be a ThrusterPlant");
             for (const int i : index) {
               if (i < 0 || i > 5) throw InvalidArgument("MassDampingPlant: index entries are body DOF 0..5");
             }
             const auto n = static_cast<Eigen::Index>(index.size());
             return std::make_shared<MassDampingPlant>(vehicle, index, vectorX(mass, "mass", n), vectorX(damping, "damping", n),
                                                       kp, ki, noise, vectorX(bias, "bias", 6), current != nullptr,
                                                       currentOrNone(current));
           }),
           py::arg("vehicle"), py::arg("index"), py::arg("mass"), py::arg("damping"), py::arg("kp"), py::arg("ki"),
           py::arg("noise"), py::arg("bias"), py::arg("current"))
      .def_property_readonly("integral", [](const MassDampingPlant& p) { return p.integral(); })
      .def_property_readonly("commanded_velocity", [](const MassDampingPlant& p) { return p.commandedVelocity(); })
      .def_property_readonly("thrusts", [](const MassDampingPlant& p) { return p.thrusts(); });

  py::classh<PythonModelPlant, BasePlant>(m, "PythonModelPlant", R"doc(
A base model written in Python, as a plant of the C++ loop: each ``command``, ``twist``, ``step``
and ``reset`` calls the Python object's method (at Python speed), and checks what it returns
(the actuator count, a pair of 3-vectors, finite values).
)doc")
      .def(py::init([](py::object model, const std::vector<std::string>& axes, int n_actuators) {
             return std::make_shared<PythonModelPlant>(std::move(model), axisSlots(axes), n_actuators);
           }),
           py::arg("model"), py::arg("axes"), py::arg("n_actuators"));

  m.def(
      "pinv", [](const py::object& A, double rcond) {
        const Eigen::MatrixXd M = matrixX(A, "pinv: A", -1, -1);
        checks::finite("pinv: A", M);
        return pseudoInverse(M, rcond);
      },
      py::arg("A"), py::arg("rcond") = 1e-15, R"doc(
Moore-Penrose pseudo-inverse of ``A`` (singular values above ``rcond`` times the largest kept),
by Eigen's Jacobi SVD, as the base models compute their fixed matrices: the same bits on every
x86-64 CPU, where numpy's ``linalg.pinv`` follows the LAPACK kernel of the machine.
)doc");

  py::classh<RobotPlant>(m, "RobotPlant", R"doc(
A plant that simulates the whole robot, base and arm, and measures its state (a physics engine):
the closed loop takes the state it measures after each plant step (``kinstack::sim::RobotPlant``).
)doc")
      .def_property_readonly("n_actuators", &RobotPlant::nActuators)
      .def(
          "command",
          [](RobotPlant& p, const Eigen::VectorXd& zeta, const Vector6d& eta, const Eigen::VectorXd& q) {
            Eigen::VectorXd u(p.nActuators());
            p.command(zeta, eta, q, u);
            return u;
          },
          py::arg("zeta"), py::arg("eta"), py::arg("q"), "The actuator commands for zeta at the measured state (eta, q).")
      .def(
          "advance",
          [](RobotPlant& p, const Eigen::VectorXd& u, double dt, const py::object& states) {
            if (!py::isinstance<py::array_t<double>>(states)) throw InvalidArgument("RobotPlant.advance: states must be a float64 array");
            py::array a = states.cast<py::array>();
            if (a.ndim() != 2 || !a.writeable() || !(a.flags() & py::array::c_style)) {
              throw InvalidArgument("RobotPlant.advance: states must be a writeable C-contiguous 2-D array");
            }
            Eigen::Map<sim::StateRows> rows(static_cast<double*>(a.mutable_data()), a.shape(0), a.shape(1));
            p.advance(u, dt, rows);
          },
          py::arg("u"), py::arg("dt"), py::arg("states"),
          "len(states) plant steps of dt [s] under u; row s of states receives [eta, q] after step s.");

  py::classh<PythonRobotPlant, RobotPlant>(m, "PythonRobotPlant", R"doc(
A whole-robot plant written in Python: ``plant.command(zeta, eta, q)`` returns the actuator
commands (``n_actuators`` of them) for the controller's zeta at the measured state;
``plant.advance(u, dt, states)`` runs ``len(states)`` plant steps of ``dt`` [s] under ``u`` and
writes the state measured after each, ``[eta (6), q]``, into the rows of ``states``. Both are
checked (count, finite values; errors name the plant and the method).
)doc")
      .def(py::init([](py::object plant, int n_actuators) {
             return std::make_shared<PythonRobotPlant>(std::move(plant), n_actuators);
           }),
           py::arg("plant"), py::arg("n_actuators"));

  py::class_<VehicleForces>(m, "VehicleForces", "The forces on a vehicle that a physics engine does not model (sim::VehicleForces).")
      .def(py::init<>())
      .def_readwrite("water", &VehicleForces::water)
      .def_readwrite("linear", &VehicleForces::linear)
      .def_readwrite("quadratic", &VehicleForces::quadratic)
      .def_readwrite("center_of_mass", &VehicleForces::center_of_mass)
      .def_property(
          "current", [](const VehicleForces& f) { return f.current ? std::make_shared<WaterCurrent>(*f.current) : nullptr; },
          [](VehicleForces& f, const std::shared_ptr<WaterCurrent>& c) { f.current = c; })
      .def_readwrite("rotors", &VehicleForces::rotors);

  py::class_<sim::RotorLoop>(m, "RotorLoop", R"doc(
A multirotor's flight controller before every engine step (sim::RotorLoop): set-points (forward,
left, up [m/s] in the heading frame, yaw rate [rad/s]) -> acceleration (a PI loop:
velocity_time_constant and integral_time [s]) -> tilt within max_tilt [rad] and collective thrust -> roll/pitch PID (kp, kd, attitude_integral_time [s])
and a yaw-rate loop (yaw_gain [N m s/rad]) -> rotor thrusts = mixer @ [thrust; torques], each in
[0, max_thrust] [N], written to the engine's ctrl at the indices ``ctrl``. A z-up world.
)doc")
      .def(py::init<>())
      .def_readwrite("enabled", &sim::RotorLoop::enabled)
      .def_readwrite("ctrl", &sim::RotorLoop::ctrl)
      .def_readwrite("mixer", &sim::RotorLoop::mixer)
      .def_readwrite("max_thrust", &sim::RotorLoop::max_thrust)
      .def_readwrite("mass", &sim::RotorLoop::mass)
      .def_readwrite("gravity", &sim::RotorLoop::gravity)
      .def_readwrite("velocity_time_constant", &sim::RotorLoop::velocity_time_constant)
      .def_readwrite("integral_time", &sim::RotorLoop::integral_time)
      .def_readwrite("attitude_integral_time", &sim::RotorLoop::attitude_integral_time)
      .def_readwrite("max_tilt", &sim::RotorLoop::max_tilt)
      .def_readwrite("yaw_gain", &sim::RotorLoop::yaw_gain)
      .def_readwrite("kp", &sim::RotorLoop::kp)
      .def_readwrite("kd", &sim::RotorLoop::kd);

  py::classh<PyEngineStepper>(m, "EngineStepper", R"doc(
The plant steps of a physics engine in C++ (kinstack.mujoco's: ``mj_step`` by its address, and
numpy views of the engine's ``qpos``, ``qvel``, the vehicle's ``xfrc_applied`` row and
``sensordata``): before each step the forces of :class:`VehicleForces`, after it the state
``[eta, q]``, the contact sensors ``(found, dist)`` indices of sensordata and the peak of
``actuator_force``; it stops once ``warned[0]`` is set (by the engine's warning handler). For kinstack.mujoco;
wrong addresses crash the process.
)doc")
      .def(py::init<std::uintptr_t, const py::object&, const py::object&, std::uintptr_t, std::uintptr_t, const py::object&,
                    const py::object&, const py::object&, const py::object&, int, int, bool, std::vector<int>, VehicleForces,
                    const std::vector<std::pair<int, int>>&, const Array&, const py::object&, const py::object&,
                    const py::object&>(),
           py::arg("step"), py::arg("model"), py::arg("data"), py::arg("model_address"), py::arg("data_address"),
           py::arg("qpos"), py::arg("qvel"), py::arg("wrench"), py::arg("sensordata"), py::arg("base_qpos"),
           py::arg("base_qvel"), py::arg("planar"), py::arg("joint_qpos"), py::arg("forces"), py::arg("contacts"), py::arg("fixed_eta"),
           py::arg("warned") = py::none(), py::arg("actuator_force") = py::none(), py::arg("ctrl") = py::none())
      .def("run", &PyEngineStepper::run, py::arg("dt"), py::arg("states"),
           "len(states) engine steps of dt [s]; row s of states receives [eta, q] after step s.")
      .def("contacts", &PyEngineStepper::contacts, "(first step or -1, steps in contact, deepest penetration [m]) per contact sensor")
      .def("eta", &PyEngineStepper::eta)
      .def_property_readonly("peak_force", &PyEngineStepper::peakForce, "The largest absolute force of each engine actuator so far.")
      .def("set_yaw", &PyEngineStepper::setYaw, py::arg("yaw"))
      .def_property_readonly("time", &PyEngineStepper::time)
      .def_property_readonly("steps", &PyEngineStepper::steps)
      .def_property_readonly("engine_seconds", &PyEngineStepper::engineSeconds,
                             "Wall time [s] spent inside the engine's step function so far.");

  py::classh<PyEnginePlant, RobotPlant>(m, "EnginePlant", R"doc(
The whole robot in a physics engine as the closed loop's plant, in C++ end to end
(``sim::EnginePlant``): per control step the base model's C++ plant turns the base part of zeta
into its commands, which reach the engine's base actuators as ``drive`` says (``"thrusters"``:
the thrusts, a failed thruster giving nothing; ``"base_twist"``: an autopilot's velocity targets,
the base model's body twist for them, body DOF ``base_dof``; ``"rotors"``: the set-points of
the stepper's rotor loop (a multirotor, :class:`RotorLoop`); ``"linear"``: ``map @ u``, a wheeled base's wheel speeds [rad/s]; ``"none"``: a fixed
base), and the joint rates the servos ``arm``; then the stepper's
plant steps. ``ctrl`` is a numpy view of the engine's array. ``velocity_gain`` (body [v; w],
[N s/m] x3, [N m s/rad] x3; ``"thrusters"`` only) closes a velocity loop on the engine's measured
body twist: thrusts = allocation(D nu_cmd + K (nu_cmd - nu)); zero: the open-loop allocation.
)doc")
      .def(py::init<const std::shared_ptr<PyEngineStepper>&, std::shared_ptr<BasePlant>, const std::string&, std::vector<int>,
                    std::vector<int>, std::vector<int>, const Eigen::MatrixXd&, const py::object&, const Vector6d&>(),
           py::arg("stepper"), py::arg("base"), py::arg("drive"), py::arg("arm"), py::arg("base_actuators"),
           py::arg("base_dof"), py::arg("map"), py::arg("ctrl"), py::arg("velocity_gain") = Vector6d::Zero());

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
      .def("run", &PyClosedLoop::runRobot, py::arg("plant"), py::arg("k0"), py::arg("k1"), py::arg("arrays"),
           "Control steps k0 .. k1 - 1 with a whole-robot plant (a RobotPlant): the loop takes its measured states.")
      .def("set_step", &PyClosedLoop::setStep, py::arg("step"),
           "A callable step(eta, q) -> zeta that runs at each control step in place of the controller's update (None: the update).")
      .def_property_readonly("eta", &PyClosedLoop::eta)
      .def_property_readonly("q", &PyClosedLoop::q)
      .def_property_readonly("goal_index", &PyClosedLoop::goalIndex)
      .def_property_readonly("hold", &PyClosedLoop::hold);

  py::classh<sim::GoalSwitch>(m, "GoalSwitch", R"doc(
A run's goals in turn on its goal task (kinstack::sim::GoalSwitch, the simulator loop's own): the
first set at once, the next once the task's position error has stayed below ``tolerance`` [m] for
``hold`` [s]; a position-only goal of a Pose task keeps its orientation target. The ROS 2 node
switches goals with it.

Args:
    goal_task: the Position or Pose task, or None (nothing to switch).
    goals: (n, 16) homogeneous transforms, row-major (kinstack.sim's goal rows).
    position_only: one flag per goal.
)doc")
      .def(py::init([](std::shared_ptr<tasks::Task> task, const Array& goals, std::vector<bool> position_only,
                       double tolerance, double hold) {
             sim::GoalSequence g = goalSequence(std::move(task), goals, std::move(position_only), tolerance);
             g.hold = hold;
             return std::make_shared<sim::GoalSwitch>(std::move(g));
           }),
           py::arg("goal_task").none(true), py::arg("goals"), py::arg("position_only"), py::arg("tolerance"),
           py::arg("hold") = 0.5)
      .def("advance", &sim::GoalSwitch::advance, py::arg("goal_error"), py::arg("dt"),
           "After a control step of ``dt`` [s] whose goal error is ``goal_error`` [m]: the time within tolerance and, "
           "past the hold time, the next goal.")
      .def_property_readonly("error", &sim::GoalSwitch::error,
                             "The goal task's position error now [m] (NaN without a goal task).")
      .def_property_readonly("index", &sim::GoalSwitch::index, "The goal the task holds now.")
      .def_property_readonly(
          "goal_count", [](const sim::GoalSwitch& g) { return g.goals().goals.size(); }, "How many goals it switches between.")
      .def_property_readonly("hold", &sim::GoalSwitch::hold, "How long [s] the error has been within tolerance.");
}

}  // namespace bindings
}  // namespace kinstack
