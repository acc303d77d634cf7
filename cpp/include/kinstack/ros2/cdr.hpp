// CDR, the serialization of ROS 2 (DDS) messages, for the few fixed layouts a control cycle
// exchanges with a robot's drivers: a sensor_msgs/JointState's positions read in place, and
// commands (std_msgs/Float64MultiArray, geometry_msgs/Twist) written in place. No ROS package
// is needed: the bytes are what rmw_fastrtps publishes and takes (little-endian plain CDR, a
// 4-byte encapsulation header, every field aligned to its size counted from the byte after it).
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

namespace kinstack {
namespace ros2 {
namespace cdr {

/// A message whose serialized form is a fixed head and then `size()` float64 values:
/// serialized once, its values rewritten in place each cycle (no message object, no allocation).
class Float64Message {
 public:
  /// The most values a message holds (a command of a robot's joints or thrusters is far fewer;
  /// the bound keeps a wrong count from allocating gigabytes).
  static constexpr int kMaxValues = 1 << 20;
  /// std_msgs/Float64MultiArray with an empty layout and `n` values (0 <= n <= kMaxValues).
  static Float64Message float64MultiArray(int n);
  /// geometry_msgs/Twist: linear x, y, z then angular x, y, z.
  static Float64Message twist();

  int size() const { return n_; }
  /// Sets value i (0 <= i < size()).
  void set(int i, double value);
  void setZero();
  double value(int i) const;
  /// The serialized message (encapsulation header first).
  const std::vector<std::uint8_t>& bytes() const { return bytes_; }

 private:
  Float64Message(std::vector<std::uint8_t> head, int n);
  std::vector<std::uint8_t> bytes_;
  std::size_t offset_;  // of the first value
  int n_;
};

/// The positions of a sensor_msgs/JointState read in place from its CDR bytes, when its names
/// are, byte for byte, those of the message learn() was given: a driver's usual stream, where a
/// client library's conversion of every name string would otherwise be most of a cycle.
///
/// Layout: header.stamp (int32 sec, uint32 nanosec), header.frame_id (uint32 length counting
/// its NUL, the bytes), name (uint32 count; each string a uint32 length and bytes, aligned to
/// 4), position (uint32 count, float64 values aligned to 8), velocity, effort.
class JointStatePositions {
 public:
  /// Learns `data`'s name sequence and that slot i of read()'s output takes the message's
  /// position order[i]. False (nothing learned) for bytes that are not a little-endian JointState
  /// with as many positions as names, or an order index outside them.
  bool learn(const std::uint8_t* data, std::size_t size, const std::vector<int>& order);
  /// q[i] = position[order[i]] when `data`'s names are the learned ones (q of size
  /// order.size()); false, q untouched, for any other message (other names or their order, a
  /// big-endian sender, a position count other than the name count, a buffer that ends inside the
  /// positions or before the velocity and effort sequences are whole: what rclpy refuses). Allocates
  /// nothing.
  bool read(const std::uint8_t* data, std::size_t size, Eigen::Ref<Eigen::VectorXd> q) const;
  /// Why `data` is not a whole little-endian sensor_msgs/JointState (its header, names and three
  /// float64 sequences each within the buffer), or nullptr when it is one. Checked before a
  /// client library's deserializer, which refuses such bytes with an exception and a line on
  /// stderr per message: any participant on the domain can publish any bytes. Allocates nothing.
  static const char* malformed(const std::uint8_t* data, std::size_t size);
  /// Whether a name sequence was learned.
  bool learned() const { return count_ >= 0; }
  /// The size of read()'s output.
  int slots() const { return static_cast<int>(order_.size()); }

 private:
  // The learned name sequence (its count first) and, in it, the spans that carry data: the
  // alignment padding between the strings is not compared (CDR leaves it unspecified, and a
  // sender's holds whatever was in its memory).
  std::vector<std::uint8_t> names_;
  std::vector<std::pair<std::size_t, std::size_t>> spans_;  // (offset, length) in names_
  std::vector<int> order_;
  long count_ = -1;  // the learned number of names (and of positions)
};

}  // namespace cdr
}  // namespace ros2
}  // namespace kinstack
