#include "kinstack/model_export.hpp"

#include <cctype>
#include <cmath>
#include <cstdio>
#include <set>
#include <sstream>

#include "kinstack/errors.hpp"

namespace kinstack {
namespace {

std::string number(double v) {
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";  // `inf` is a constant of the generated function
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  std::string s(buf);
  if (s.find_first_of(".eE") == std::string::npos) s += ".0";
  return s;
}

// A string literal that means the same in every C and C++ mode: everything but letters, digits,
// '_' and ' ' as a three-digit octal escape. So no quote, backslash or newline can end it, no
// trigraph (`??/` is a backslash under -trigraphs and before C++17) can form, and no UTF-8 byte
// depends on the source character set; three digits never swallow the character after them.
std::string quoted(const std::string& s) {
  std::string out = "\"";
  for (unsigned char c : s) {
    if (std::isalnum(c) || c == '_' || c == ' ') {
      out += static_cast<char>(c);
    } else {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\%03o", c);
      out += buf;
    }
  }
  return out + "\"";
}

// Text for a `//` comment: printable ASCII only, without backslashes (one at the end of a line
// splices the next line into the comment) and without '?' (`??/` is a trigraph backslash). Every
// other byte, a carriage return included (GCC ends a line at a lone one), becomes '_'.
std::string commentText(const std::string& s) {
  std::string out;
  for (unsigned char c : s) out += (c >= 0x20 && c < 0x7f && c != '\\' && c != '?') ? static_cast<char>(c) : '_';
  return out;
}

std::string pose(const Eigen::Isometry3d& T) {
  std::string s = "pose({";
  const Eigen::Matrix3d R = T.linear();
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) s += number(R(i, j)) + ", ";
  }
  s += number(T.translation().x()) + ", " + number(T.translation().y()) + ", " + number(T.translation().z()) + "})";
  return s;
}

std::string vector3(const Eigen::Vector3d& v) {
  return "Eigen::Vector3d(" + number(v.x()) + ", " + number(v.y()) + ", " + number(v.z()) + ")";
}

// Names a generated function may not take: the keywords and alternative tokens of C and C++ (up
// to C++23 and C23), the macros and macro-like names of the C and C++ standard libraries and of
// GCC's GNU modes, and the names the generated function itself uses.
const std::set<std::string>& forbiddenNames() {
  static const std::set<std::string> names = {
      // C++ keywords (C++20/23 included) and alternative tokens
      "alignas", "alignof", "and", "and_eq", "asm", "auto", "bitand", "bitor", "bool", "break", "case", "catch",
      "char", "char8_t", "char16_t", "char32_t", "class", "compl", "concept", "const", "consteval", "constexpr",
      "constinit", "const_cast", "continue", "co_await", "co_return", "co_yield", "decltype", "default", "delete",
      "do", "double", "dynamic_cast", "else", "enum", "explicit", "export", "extern", "false", "float", "for",
      "friend", "goto", "if", "inline", "int", "long", "mutable", "namespace", "new", "noexcept", "not", "not_eq",
      "nullptr", "operator", "or", "or_eq", "private", "protected", "public", "register", "reinterpret_cast",
      "requires", "return", "short", "signed", "sizeof", "static", "static_assert", "static_cast", "struct",
      "switch", "template", "this", "thread_local", "throw", "true", "try", "typedef", "typeid", "typename",
      "union", "unsigned", "using", "virtual", "void", "volatile", "wchar_t", "while", "xor", "xor_eq",
      // identifiers with a special meaning, and C keywords that are not C++'s
      "final", "override", "import", "module", "restrict", "typeof", "typeof_unqual", "fortran",
      // macros and macro-like names of the standard libraries and of GNU modes
      "assert", "errno", "offsetof", "setjmp", "longjmp", "va_arg", "va_copy", "va_end", "va_start", "stdin",
      "stdout", "stderr", "math_errhandling", "linux", "unix", "i386", "defined", "main", "std", "posix",
      // what the generated header and function name themselves
      "kinstack", "kinstack_models", "Eigen", "BaseAxis", "FrameModel", "JointModel", "RobotModel", "inf", "pose",
      "joints", "frames"};
  return names;
}

// Why `name` cannot name the generated function, or "" when it can.
std::string nameProblem(const std::string& name) {
  if (name.empty()) return "it is empty";
  if (name.size() > 200) return "it is longer than 200 characters";
  if (std::isdigit(static_cast<unsigned char>(name[0]))) return "it starts with a digit";
  for (unsigned char c : name) {
    if (!((c < 0x80 && std::isalnum(c)) || c == '_')) return "only ASCII letters, digits and '_' are allowed";
  }
  if (name[0] == '_') return "names starting with '_' are reserved for the implementation";
  if (name.find("__") != std::string::npos) return "names containing '__' are reserved for the implementation";
  if (forbiddenNames().count(name)) return "it is a C or C++ keyword or a reserved or macro name";
  bool lower = false;
  for (unsigned char c : name) lower = lower || std::islower(c);
  if (!lower) return "a name without lowercase letters may be a macro (NULL, EOF, INFINITY, ...)";
  return "";
}

const char* axisEnumerator(BaseAxis a) {
  switch (a) {
    case BaseAxis::Yaw: return "BaseAxis::Yaw";
    case BaseAxis::Pitch: return "BaseAxis::Pitch";
    case BaseAxis::Roll: return "BaseAxis::Roll";
    case BaseAxis::X: return "BaseAxis::X";
    case BaseAxis::Y: return "BaseAxis::Y";
    case BaseAxis::Z: return "BaseAxis::Z";
  }
  return "";
}

}  // namespace

std::string exportModelHeader(const RobotModel& model, const std::string& name, const std::string& provenance) {
  const std::string problem = nameProblem(name);
  if (!problem.empty()) {
    throw InvalidArgument("model export: the name must be a C++ identifier that no C or C++ mode reserves; " +
                          commentText(name.substr(0, 80)) + " is not: " + problem);
  }
  std::ostringstream o;
  o << "// " << name << ": a kinstack::RobotModel built from constants (no URDF at run time).\n";
  std::istringstream lines(provenance);
  for (std::string line; std::getline(lines, line);) o << "// " << commentText(line) << "\n";
  o << "// Generated by kinstack::exportModelHeader; regenerate rather than edit. " << model.nJoints()
    << " joints, " << model.nBase() << " base axes, " << model.nFrames() << " frames, tip '"
    << commentText(model.tipLink()) << "'.\n"
    << "#pragma once\n\n"
    << "#include <kinstack/robot_model.hpp>\n"
    << "#include <limits>\n#include <utility>\n#include <vector>\n\n"
    << "namespace kinstack_models {\n\n"
    << "inline kinstack::RobotModel " << name << "() {\n"
    << "  using kinstack::BaseAxis;\n"
    << "  using kinstack::FrameModel;\n"
    << "  using kinstack::JointModel;\n"
    << "  const double inf = std::numeric_limits<double>::infinity();\n"
    << "  (void)inf;\n"
    << "  // Rotation (row-major) and translation of a fixed transform.\n"
    << "  const auto pose = [](const double (&m)[12]) {\n"
    << "    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();\n"
    << "    T.linear() << m[0], m[1], m[2], m[3], m[4], m[5], m[6], m[7], m[8];\n"
    << "    T.translation() << m[9], m[10], m[11];\n"
    << "    return T;\n"
    << "  };\n";
  o << "  std::vector<JointModel> joints(" << model.nJoints() << ");\n";
  for (int i = 0; i < model.nJoints(); ++i) {
    const JointModel& j = model.joint(i);
    const std::string p = "  joints[" + std::to_string(i) + "].";
    o << p << "name = " << quoted(j.name) << ";\n"
      << p << "type = JointModel::Type::" << (j.type == JointModel::Type::Revolute ? "Revolute" : "Prismatic") << ";\n"
      << p << "T_prev_joint = " << pose(j.T_prev_joint) << ";\n"
      << p << "axis = " << vector3(j.axis) << ";\n"
      << p << "lower = " << number(j.lower) << ";\n"
      << p << "upper = " << number(j.upper) << ";\n"
      << p << "max_velocity = " << number(j.max_velocity) << ";\n";
  }
  o << "  std::vector<FrameModel> frames(" << model.nFrames() << ");\n";
  for (int k = 0; k < model.nFrames(); ++k) {
    const FrameModel& f = model.frames()[static_cast<std::size_t>(k)];
    const std::string p = "  frames[" + std::to_string(k) + "].";
    o << p << "name = " << quoted(f.name) << ";\n"
      << p << "parent_joint = " << f.parent_joint << ";\n"
      << p << "T_parent_frame = " << pose(f.T_parent_frame) << ";\n";
  }
  o << "  return kinstack::RobotModel({";
  for (std::size_t a = 0; a < model.baseAxes().size(); ++a) o << (a ? ", " : "") << axisEnumerator(model.baseAxes()[a]);
  o << "},\n"
    << "                              " << pose(model.T_body_root()) << ",\n"
    << "                              std::move(joints),\n"
    << "                              " << pose(model.T_last_tip()) << ",\n"
    << "                              " << quoted(model.rootLink()) << ", " << quoted(model.tipLink())
    << ", std::move(frames));\n"
    << "}\n\n"
    << "}  // namespace kinstack_models\n";
  return o.str();
}

}  // namespace kinstack
