// URDF -> KDL::Tree -> KDL::Chain -> RobotModel.
//
// Debian's kdl_parser pulls in ROS 1, so the urdfdom model is converted to a
// KDL tree here (revolute, continuous, prismatic and fixed joints). KDL then
// extracts the chain between any two links, also when `root` is not an
// ancestor of `tip`, and the chain is flattened into kinstack's joint list.
#include <console_bridge/console.h>

#include <fstream>
#include <kdl/chain.hpp>
#include <kdl/tree.hpp>
#include <mutex>
#include <set>
#include <sstream>
#include <urdf_parser/urdf_parser.h>

#include "kinstack/errors.hpp"
#include "kinstack/robot_model.hpp"

namespace kinstack {
namespace {

// Collects urdfdom's console_bridge messages so that they end up in the
// exception instead of on stderr.
class CapturingHandler : public console_bridge::OutputHandler {
 public:
  void log(const std::string& text, console_bridge::LogLevel level, const char*, int) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_WARN) {
      if (!text_.empty()) text_ += "; ";
      text_ += text;
    }
  }
  const std::string& text() const { return text_; }

 private:
  std::string text_;
};

std::mutex& consoleMutex() {
  static std::mutex m;
  return m;
}

urdf::ModelInterfaceSharedPtr parseCapturing(const std::string& xml, const std::string& source) {
  std::lock_guard<std::mutex> lock(consoleMutex());
  CapturingHandler handler;
  console_bridge::OutputHandler* previous = console_bridge::getOutputHandler();
  console_bridge::useOutputHandler(&handler);
  urdf::ModelInterfaceSharedPtr model;
  try {
    model = urdf::parseURDF(xml);
  } catch (const std::exception& e) {
    console_bridge::useOutputHandler(previous);
    throw ModelError("URDF " + source + " could not be parsed: " + e.what());
  }
  console_bridge::useOutputHandler(previous);
  if (!model) {
    throw ModelError("URDF " + source + " could not be parsed (malformed XML or invalid URDF)" +
                     (handler.text().empty() ? std::string() : ": " + handler.text()));
  }
  return model;
}

KDL::Frame toKdl(const urdf::Pose& p) {
  double x, y, z, w;
  p.rotation.getQuaternion(x, y, z, w);
  return KDL::Frame(KDL::Rotation::Quaternion(x, y, z, w), KDL::Vector(p.position.x, p.position.y, p.position.z));
}

KDL::Joint toKdlJoint(const urdf::Joint& j) {
  const KDL::Frame F = toKdl(j.parent_to_joint_origin_transform);
  const KDL::Vector axis(j.axis.x, j.axis.y, j.axis.z);
  switch (j.type) {
    case urdf::Joint::REVOLUTE:
    case urdf::Joint::CONTINUOUS:
      return KDL::Joint(j.name, F.p, F.M * axis, KDL::Joint::RotAxis);
    case urdf::Joint::PRISMATIC:
      return KDL::Joint(j.name, F.p, F.M * axis, KDL::Joint::TransAxis);
    default:
      return KDL::Joint(j.name, KDL::Joint::Fixed);
  }
}

void addChildren(const urdf::LinkConstSharedPtr& link, KDL::Tree& tree) {
  for (const auto& child : link->child_links) {
    const urdf::Joint& j = *child->parent_joint;
    KDL::Segment seg(child->name, toKdlJoint(j), toKdl(j.parent_to_joint_origin_transform));
    tree.addSegment(seg, link->name);
    addChildren(child, tree);
  }
}

std::string linkList(const urdf::ModelInterface& model) {
  std::string out;
  for (const auto& kv : model.links_) out += (out.empty() ? "'" : ", '") + kv.first + "'";
  return out;
}

Eigen::Isometry3d toEigen(const KDL::Frame& F) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) T.linear()(r, c) = F.M(r, c);
    T.translation()[r] = F.p(r);
  }
  return T;
}

void setLimits(const urdf::Joint& uj, JointModel& j) {
  if (uj.type != urdf::Joint::CONTINUOUS && uj.limits) {
    j.lower = uj.limits->lower;
    j.upper = uj.limits->upper;
  }
}

}  // namespace

RobotModel RobotModel::fromUrdfString(const std::string& xml, const std::string& tip, const std::string& root,
                                      const std::vector<BaseAxis>& base_axes, const std::string& source) {
  const auto urdf_model = parseCapturing(xml, source);
  const std::string root_name = root.empty() ? urdf_model->getRoot()->name : root;
  for (const std::string* name : {&root_name, &tip}) {
    if (!urdf_model->getLink(*name)) {
      throw ModelError("URDF " + source + " has no link '" + *name + "'; its links are: " + linkList(*urdf_model));
    }
  }

  KDL::Tree tree(urdf_model->getRoot()->name);
  addChildren(urdf_model->getRoot(), tree);
  KDL::Chain chain;
  if (!tree.getChain(root_name, tip, chain)) {
    throw ModelError("URDF " + source + ": no chain from link '" + root_name + "' to link '" + tip + "'");
  }

  std::vector<JointModel> joints;
  Eigen::Isometry3d carry = Eigen::Isometry3d::Identity();
  for (unsigned i = 0; i < chain.getNrOfSegments(); ++i) {
    const KDL::Segment& seg = chain.getSegment(i);
    const KDL::Joint& kj = seg.getJoint();
    const auto uj = urdf_model->getJoint(kj.getName());
    if (uj && (uj->type == urdf::Joint::FLOATING || uj->type == urdf::Joint::PLANAR)) {
      throw ModelError("URDF " + source + ": joint '" + kj.getName() + "' on the chain from '" + root_name +
                       "' to '" + tip + "' is of type " + (uj->type == urdf::Joint::FLOATING ? "floating" : "planar") +
                       "; supported types are revolute, continuous, prismatic and fixed");
    }
    if (uj && uj->mimic) {
      throw ModelError("URDF " + source + ": joint '" + kj.getName() + "' is a mimic joint, which is not supported");
    }
    // KDL names a segment after the link it reaches. A segment that reaches
    // the URDF joint's parent link is walked backwards (root below tip): its
    // motion is the inverse, T_child_parent(q) = M(axis, -q) F^-1, with F the
    // joint origin, so it is built from the URDF joint directly.
    const bool reversed = uj && uj->child_link_name != seg.getName();
    if (reversed) {
      const Eigen::Isometry3d F = toEigen(toKdl(uj->parent_to_joint_origin_transform));
      if (kj.getType() != KDL::Joint::Fixed) {
        JointModel j;
        j.name = uj->name;
        j.type = uj->type == urdf::Joint::PRISMATIC ? JointModel::Type::Prismatic : JointModel::Type::Revolute;
        j.T_prev_joint = carry;
        j.axis = -Eigen::Vector3d(uj->axis.x, uj->axis.y, uj->axis.z);
        setLimits(*uj, j);
        joints.push_back(j);
        carry = Eigen::Isometry3d::Identity();
      }
      carry = carry * F.inverse();
      continue;
    }
    if (kj.getType() == KDL::Joint::Fixed) {
      carry = carry * toEigen(seg.pose(0.0));
      continue;
    }
    // KDL: segment pose(q) = joint.pose(q) * f, joint.pose(q) = Trans(o) M(axis, q)
    // with the origin o and the axis in the segment's parent frame.
    const KDL::Frame J0 = kj.pose(0.0);
    JointModel j;
    j.name = kj.getName();
    j.type = kj.getType() == KDL::Joint::TransAxis ? JointModel::Type::Prismatic : JointModel::Type::Revolute;
    j.T_prev_joint = carry * toEigen(J0);
    j.axis = Eigen::Vector3d(kj.JointAxis().x(), kj.JointAxis().y(), kj.JointAxis().z());
    if (uj) setLimits(*uj, j);
    joints.push_back(j);
    carry = toEigen(J0.Inverse() * seg.getFrameToTip());
  }
  return RobotModel(base_axes, Eigen::Isometry3d::Identity(), std::move(joints), carry, root_name, tip);
}

RobotModel RobotModel::fromUrdfFile(const std::string& path, const std::string& tip, const std::string& root,
                                    const std::vector<BaseAxis>& base_axes) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    throw FileError("URDF file '" + path + "' cannot be opened (missing or unreadable)");
  }
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw FileError("URDF file '" + path + "' could not be read");
  return fromUrdfString(text.str(), tip, root, base_axes, "'" + path + "'");
}

}  // namespace kinstack
