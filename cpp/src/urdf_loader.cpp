// URDF -> KDL::Tree -> KDL::Chain -> RobotModel.
//
// Debian's kdl_parser pulls in ROS 1, so the urdfdom model is converted to a
// KDL tree here (revolute, continuous, prismatic and fixed joints). KDL then
// extracts the chain between any two links, also when `root` is not an
// ancestor of `tip`, and the chain is flattened into kinstack's joint list.
#include <console_bridge/console.h>

#include <sys/stat.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <map>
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

// The URDF's links, depth first from the root, as KDL segments: iteration, not recursion, so
// that a long chain cannot overflow the stack (checkTree has ruled out cycles).
void addChildren(const urdf::LinkConstSharedPtr& root, KDL::Tree& tree) {
  std::vector<urdf::LinkConstSharedPtr> pending{root};
  while (!pending.empty()) {
    const urdf::LinkConstSharedPtr link = pending.back();
    pending.pop_back();
    for (const auto& child : link->child_links) {
      const urdf::Joint& j = *child->parent_joint;
      KDL::Segment seg(child->name, toKdlJoint(j), toKdl(j.parent_to_joint_origin_transform));
      tree.addSegment(seg, link->name);
      pending.push_back(child);
    }
  }
}

// A URDF's joints must form a tree: a joint whose parent is its child, a link with two parents
// or a cycle gets a ModelError naming them. Checked on urdfdom's parsed joints, not on the text,
// so that spacing, entities (`&#108;1`) or comments cannot hide an edge; urdfdom itself accepts a
// cycle that leaves a root, and the chain builder would then walk it forever.
void checkTree(const urdf::ModelInterface& model, const std::string& source) {
  struct Edge {
    std::string joint, parent, child;
  };
  std::vector<Edge> edges;
  for (const auto& kv : model.joints_) {
    if (kv.second) edges.push_back({kv.first, kv.second->parent_link_name, kv.second->child_link_name});
  }
  std::map<std::string, const Edge*> parent_of;
  for (const Edge& e : edges) {
    if (e.parent == e.child) {
      throw ModelError("URDF " + source + ": joint '" + e.joint + "' connects link '" + e.child +
                       "' to itself; a URDF's joints must form a tree");
    }
    const auto [it, fresh] = parent_of.emplace(e.child, &e);
    if (!fresh) {
      throw ModelError("URDF " + source + ": link '" + e.child + "' has two parents, '" + it->second->parent +
                       "' (joint '" + it->second->joint + "') and '" + e.parent + "' (joint '" + e.joint +
                       "'); a URDF's joints must form a tree");
    }
  }
  // Every link has at most one parent now; walking up from each must end at a root.
  std::map<std::string, int> state;  // 1 on the current walk, 2 known to reach a root
  for (const auto& start : parent_of) {
    std::vector<std::string> walk;
    std::string link = start.first;
    while (true) {
      int& st = state[link];
      if (st == 2) break;
      if (st == 1) {  // back on this walk: a cycle, from `link` round to it again
        std::string cycle = "'" + link + "'";
        for (auto w = std::find(walk.begin(), walk.end(), link) + 1; w != walk.end(); ++w) cycle += " -> '" + *w + "'";
        throw ModelError("URDF " + source + ": the joints form a cycle through the links " + cycle + " -> '" + link +
                         "'; a URDF's joints must form a tree");
      }
      st = 1;
      walk.push_back(link);
      const auto up = parent_of.find(link);
      if (up == parent_of.end()) break;
      link = up->second->parent;
    }
    for (const std::string& w : walk) state[w] = 2;
  }
}

// XML nesting deeper than this is refused before parsing (a URDF needs about four levels; the
// XML parser recurses once per level).
constexpr int kMaxXmlDepth = 100;
// A URDF larger than this is refused (the shipped robots are a few kB).
constexpr std::size_t kMaxUrdfBytes = std::size_t(64) << 20;
// More links than this are refused before parsing: urdfdom links a chain's links by shared_ptr
// and frees them recursively, one stack frame per link, so a chain of 200,000 links overflows an
// 8 MB stack (SIGSEGV) when a parse fails. Real robots have a few hundred links.
constexpr std::size_t kMaxUrdfLinks = 30000;

// Every `<link` in the text: at least the number of link elements (a link element's tag can be
// spelled no other way; comments and longer names only add to the count).
void checkLinkCount(const std::string& xml, const std::string& source) {
  std::size_t count = 0;
  for (std::size_t at = xml.find("<link"); at != std::string::npos; at = xml.find("<link", at + 5)) {
    if (++count > kMaxUrdfLinks) {
      throw ModelError("URDF " + source + " has more than " + std::to_string(kMaxUrdfLinks) +
                       " links; real robots have a few hundred");
    }
  }
}

// Frees urdfdom's model without recursion: a link holds its children by shared_ptr, so freeing a
// long chain from its root would recurse once per link.
struct FlatRelease {
  urdf::ModelInterfaceSharedPtr model;
  ~FlatRelease() {
    if (!model) return;
    for (auto& kv : model->links_) {
      if (!kv.second) continue;
      kv.second->child_links.clear();
      kv.second->child_joints.clear();
    }
  }
};

void checkXmlDepth(const std::string& xml, const std::string& source) {
  int depth = 0;
  for (std::size_t i = 0; i < xml.size(); ++i) {
    if (xml[i] != '<') continue;
    auto skipTo = [&](const char* end) {
      const std::size_t at = xml.find(end, i);
      i = at == std::string::npos ? xml.size() : at + std::strlen(end) - 1;
    };
    if (xml.compare(i, 4, "<!--") == 0) {
      skipTo("-->");
    } else if (xml.compare(i, 9, "<![CDATA[") == 0) {
      skipTo("]]>");
    } else if (xml.compare(i, 2, "<?") == 0 || xml.compare(i, 2, "<!") == 0) {
      skipTo(">");
    } else if (xml.compare(i, 2, "</") == 0) {
      // Never below zero: stray closing tags must not pay for deeper nesting later (the parser
      // pops at most one level per closing tag, and none at the top), so the count stays at or
      // above the parser's true depth for any byte sequence.
      if (depth > 0) --depth;
      skipTo(">");
    } else {
      // An opening tag: up to its '>' outside quotes; "/>" closes it at once.
      char quote = 0;
      std::size_t j = i + 1;
      for (; j < xml.size(); ++j) {
        if (quote) {
          if (xml[j] == quote) quote = 0;
        } else if (xml[j] == '"' || xml[j] == '\'') {
          quote = xml[j];
        } else if (xml[j] == '>') {
          break;
        }
      }
      if (j >= xml.size() || xml[j - 1] != '/') ++depth;
      i = j;
      if (depth > kMaxXmlDepth) {
        throw ModelError("URDF " + source + ": XML nested more than " + std::to_string(kMaxXmlDepth) +
                         " elements deep; a URDF needs only a few levels");
      }
    }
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
  if (!uj.limits) return;
  if (uj.type != urdf::Joint::CONTINUOUS) {
    j.lower = uj.limits->lower;
    j.upper = uj.limits->upper;
  }
  if (uj.limits->velocity != 0.0) j.max_velocity = uj.limits->velocity;  // (0: none given; a negative one is refused)
}

}  // namespace

RobotModel RobotModel::fromUrdfString(const std::string& xml, const std::string& tip, const std::string& root,
                                      const std::vector<BaseAxis>& base_axes, const std::string& source,
                                      const Eigen::Isometry3d& mount) {
  if (xml.size() > kMaxUrdfBytes) {
    throw ModelError("URDF " + source + " has " + std::to_string(xml.size()) + " bytes, more than the " +
                     std::to_string(kMaxUrdfBytes) + " accepted");
  }
  checkXmlDepth(xml, source);
  checkLinkCount(xml, source);
  const auto urdf_model = parseCapturing(xml, source);
  const FlatRelease release{urdf_model};
  checkTree(*urdf_model, source);
  for (const auto& [name, j] : urdf_model->joints_) {  // before KDL normalises a zero axis into NaN
    const urdf::Vector3& p = j->parent_to_joint_origin_transform.position;
    for (const double v : {p.x, p.y, p.z}) {
      if (!std::isfinite(v) || std::abs(v) > 1e6) {
        throw ModelError("URDF " + source + ": joint '" + name + "' has an origin offset of " + std::to_string(v) +
                         " m; offsets must be finite and at most 1e6 m");
      }
    }
    if (j->type == urdf::Joint::REVOLUTE || j->type == urdf::Joint::CONTINUOUS || j->type == urdf::Joint::PRISMATIC) {
      const double n = std::sqrt(j->axis.x * j->axis.x + j->axis.y * j->axis.y + j->axis.z * j->axis.z);
      if (!std::isfinite(n) || n < 1e-12) {
        throw ModelError("URDF " + source + ": joint '" + name + "' has a zero or non-finite axis (" +
                         std::to_string(j->axis.x) + ", " + std::to_string(j->axis.y) + ", " + std::to_string(j->axis.z) + ")");
      }
    }
  }
  // A root link called "world" joined to the robot by one fixed joint (the UR5 and xArm of
  // example-robot-data) is the world's frame, not a link of the robot: the chain starts at its
  // child, placed by that joint as a fixed mount, so that no link frame takes the world's name.
  Eigen::Isometry3d mount_root = mount;
  std::string default_root = urdf_model->getRoot()->name;
  if (root.empty() && default_root == "world" && tip != "world") {
    const urdf::LinkConstSharedPtr world = urdf_model->getRoot();
    if (world->child_joints.size() == 1 && world->child_joints[0]->type == urdf::Joint::FIXED) {
      default_root = world->child_joints[0]->child_link_name;
      mount_root = mount * toEigen(toKdl(world->child_joints[0]->parent_to_joint_origin_transform));
    }
  }
  const std::string root_name = root.empty() ? default_root : root;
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
  // Every link the chain reaches is a frame, carried by the last movable joint before it.
  std::vector<FrameModel> frames{{root_name, -1, Eigen::Isometry3d::Identity()}};
  auto addFrame = [&](const std::string& link, const Eigen::Isometry3d& T) {
    frames.push_back({link, static_cast<int>(joints.size()) - 1, T});
  };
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
      addFrame(seg.getName(), carry);
      continue;
    }
    if (kj.getType() == KDL::Joint::Fixed) {
      carry = carry * toEigen(seg.pose(0.0));
      addFrame(seg.getName(), carry);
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
    addFrame(seg.getName(), carry);
  }
  if (frames.back().name != tip) addFrame(tip, carry);
  // Links hung from a chain link by fixed joints only (a camera, a sensor or thruster mount) are
  // rigid with it: frames too, listed after their chain link (before the tip, which stays last).
  std::set<std::string> on_chain;
  for (const auto& f : frames) on_chain.insert(f.name);
  std::vector<FrameModel> all;
  std::vector<FrameModel> tip_branches;
  for (std::size_t k = 0; k < frames.size(); ++k) {
    const bool is_tip = k + 1 == frames.size();
    if (!is_tip) all.push_back(frames[k]);
    std::vector<std::pair<urdf::LinkConstSharedPtr, Eigen::Isometry3d>> stack{{urdf_model->getLink(frames[k].name), frames[k].T_parent_frame}};
    std::vector<FrameModel> found;
    while (!stack.empty()) {
      const auto [link, T] = stack.back();
      stack.pop_back();
      for (const auto& child : link->child_links) {
        const auto& j = child->parent_joint;
        if (!j || j->type != urdf::Joint::FIXED || on_chain.count(child->name)) continue;
        const Eigen::Isometry3d Tc = T * toEigen(toKdl(j->parent_to_joint_origin_transform));
        found.push_back({child->name, frames[k].parent_joint, Tc});
        stack.push_back({child, Tc});
      }
    }
    std::sort(found.begin(), found.end(), [](const FrameModel& a, const FrameModel& b) { return a.name < b.name; });
    for (auto& f : found) (is_tip ? tip_branches : all).push_back(std::move(f));
  }
  for (auto& f : tip_branches) all.push_back(std::move(f));
  all.push_back(frames.back());
  if (!mount_root.isApprox(Eigen::Isometry3d::Identity(), 0.0)) {
    // The root link sits at `mount` in the body: the body-fixed frames move with it, and the body
    // frame itself becomes frame 0.
    for (auto& f : all) {
      if (f.parent_joint == -1) f.T_parent_frame = mount_root * f.T_parent_frame;
    }
    const std::string body = urdf_model->getLink("body") ? "vehicle_body" : "body";
    all.insert(all.begin(), FrameModel{body, -1, Eigen::Isometry3d::Identity()});
    if (joints.empty()) carry = mount_root * carry;  // base-only chain: the tip hangs from the body
  }
  const Eigen::Isometry3d T_body_root = joints.empty() ? Eigen::Isometry3d::Identity() : mount_root;  // before the move
  RobotModel model(base_axes, T_body_root, std::move(joints), carry, root_name, tip, std::move(all));
  model.loaded_from_urdf_ = true;
  return model;
}

RobotModel RobotModel::fromUrdfFile(const std::string& path, const std::string& tip, const std::string& root,
                                    const std::vector<BaseAxis>& base_axes, const Eigen::Isometry3d& mount) {
  // Regular files only, of a bounded size: a directory, a FIFO (which would block) or a device
  // such as /dev/zero (which never ends) gets a FileError naming it.
  if (path.find('\0') != std::string::npos) {
    throw FileError("URDF file path contains a NUL character: '" + path.substr(0, path.find('\0')) + "\\0...'");
  }
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) {
    throw FileError("URDF file '" + path + "' cannot be opened (missing or unreadable)");
  }
  if (S_ISDIR(st.st_mode)) throw FileError("URDF file '" + path + "' is a directory, not a file");
  if (!S_ISREG(st.st_mode)) {
    throw FileError("URDF file '" + path + "' is not a regular file (a device, FIFO or socket)");
  }
  if (static_cast<std::size_t>(st.st_size) > kMaxUrdfBytes) {
    throw FileError("URDF file '" + path + "' has " + std::to_string(st.st_size) + " bytes, more than the " +
                    std::to_string(kMaxUrdfBytes) + " accepted");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    throw FileError("URDF file '" + path + "' cannot be opened (missing or unreadable)");
  }
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw FileError("URDF file '" + path + "' could not be read");
  return fromUrdfString(text.str(), tip, root, base_axes, "'" + path + "'", mount);
}

}  // namespace kinstack
