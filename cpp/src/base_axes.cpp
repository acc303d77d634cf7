#include "kinstack/base_axes.hpp"

#include "kinstack/errors.hpp"

namespace kinstack {
namespace {
constexpr std::array<const char*, 6> kAxisNames{"yaw", "pitch", "roll", "x", "y", "z"};
constexpr std::array<const char*, 5> kPresets{"fixed", "unicycle", "planar", "girona500", "floating"};

std::string joinNames(const char* const* begin, const char* const* end) {
  std::string out;
  for (auto it = begin; it != end; ++it) {
    if (!out.empty()) out += ", ";
    out += '"';
    out += *it;
    out += '"';
  }
  return out;
}
}  // namespace

const char* baseAxisName(BaseAxis axis) { return kAxisNames[static_cast<std::size_t>(axis)]; }

const std::array<const char*, 5>& baseAxisPresets() { return kPresets; }

BaseAxis parseBaseAxis(const std::string& name) {
  for (std::size_t i = 0; i < kAxisNames.size(); ++i) {
    if (name == kAxisNames[i]) return static_cast<BaseAxis>(i);
  }
  throw InvalidArgument("unknown base axis \"" + name + "\"; valid axes: " +
                        joinNames(kAxisNames.data(), kAxisNames.data() + kAxisNames.size()));
}

std::vector<BaseAxis> baseAxesFromPreset(const std::string& preset) {
  using A = BaseAxis;
  if (preset == "fixed") return {};
  if (preset == "unicycle") return {A::Yaw, A::X};
  if (preset == "planar") return {A::Yaw, A::X, A::Y};
  if (preset == "girona500") return {A::Yaw, A::X, A::Y, A::Z};
  if (preset == "floating") return {A::Yaw, A::Pitch, A::Roll, A::X, A::Y, A::Z};
  throw InvalidArgument("unknown base preset \"" + preset + "\"; valid presets: " +
                        joinNames(kPresets.data(), kPresets.data() + kPresets.size()) +
                        " (or a sequence of axis names)");
}

std::vector<BaseAxis> baseAxesFromNames(const std::vector<std::string>& names) {
  std::vector<BaseAxis> axes;
  axes.reserve(names.size());
  for (const auto& n : names) {
    const BaseAxis a = parseBaseAxis(n);
    if (!axes.empty() && static_cast<int>(a) <= static_cast<int>(axes.back())) {
      std::string got;
      for (const auto& m : names) got += (got.empty() ? "" : ", ") + m;
      throw InvalidArgument("base axes must be distinct and in the canonical order yaw, pitch, roll, x, y, z; got (" +
                            got + ")");
    }
    axes.push_back(a);
  }
  return axes;
}

}  // namespace kinstack
