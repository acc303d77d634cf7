#include "kinstack/ros2/cdr.hpp"

#include <cstring>
#include <stdexcept>

#include "kinstack/errors.hpp"

namespace kinstack {
namespace ros2 {
namespace cdr {

namespace {

constexpr std::uint8_t kLittleEndian[4] = {0, 1, 0, 0};  // CDR_LE, options 0
constexpr std::size_t kOrigin = 4;                       // alignment counts from here

std::size_t align(std::size_t offset, std::size_t n) { return offset + (n - (offset - kOrigin) % n) % n; }

// The uint32 at `offset`, or false when the buffer ends before it.
bool u32(const std::uint8_t* data, std::size_t size, std::size_t offset, std::uint32_t& out) {
  if (offset + 4 > size) return false;
  out = static_cast<std::uint32_t>(data[offset]) | static_cast<std::uint32_t>(data[offset + 1]) << 8 |
        static_cast<std::uint32_t>(data[offset + 2]) << 16 | static_cast<std::uint32_t>(data[offset + 3]) << 24;
  return true;
}

void putU32(std::vector<std::uint8_t>& b, std::uint32_t v) {
  for (int k = 0; k < 4; ++k) b.push_back(static_cast<std::uint8_t>(v >> (8 * k)));
}

bool littleEndian(const std::uint8_t* data, std::size_t size) { return size >= 16 && data[0] == 0 && data[1] == 1; }

// Where the name sequence starts (after header.stamp and header.frame_id), or 0.
std::size_t namesStart(const std::uint8_t* data, std::size_t size) {
  std::uint32_t frame_id = 0;
  if (!u32(data, size, 12, frame_id) || frame_id > size) return 0;
  return align(16 + frame_id, 4);
}

}  // namespace

Float64Message::Float64Message(std::vector<std::uint8_t> head, int n) : bytes_(std::move(head)), n_(n) {
  offset_ = align(bytes_.size(), 8);
  bytes_.resize(offset_ + 8 * static_cast<std::size_t>(n), 0);  // padding zero (CDR leaves it unspecified)
}

Float64Message Float64Message::float64MultiArray(int n) {
  if (n < 0 || n > Float64Message::kMaxValues) {
    throw InvalidArgument("Float64MultiArray: the number of values must be in [0, " +
                          std::to_string(Float64Message::kMaxValues) + "], received " + std::to_string(n));
  }
  std::vector<std::uint8_t> head(kLittleEndian, kLittleEndian + 4);
  putU32(head, 0);  // layout.dim: an empty sequence
  putU32(head, 0);  // layout.data_offset
  putU32(head, static_cast<std::uint32_t>(n));  // data's length (the values align to 8 after it)
  return Float64Message(std::move(head), n);
}

Float64Message Float64Message::twist() { return Float64Message(std::vector<std::uint8_t>(kLittleEndian, kLittleEndian + 4), 6); }

void Float64Message::set(int i, double value) { std::memcpy(bytes_.data() + offset_ + 8 * i, &value, 8); }

void Float64Message::setZero() { std::memset(bytes_.data() + offset_, 0, 8 * static_cast<std::size_t>(n_)); }

double Float64Message::value(int i) const {
  double v;
  std::memcpy(&v, bytes_.data() + offset_ + 8 * i, 8);
  return v;
}

namespace {

using Spans = std::vector<std::pair<std::size_t, std::size_t>>;

// Walks the `count` strings of the name sequence at `start`: the spans that carry data (offsets
// from `start`; the padding between strings left out) and where the sequence ends. False when
// the buffer ends first.
bool nameSpans(const std::uint8_t* data, std::size_t size, std::size_t start, std::uint32_t count, Spans& spans,
               std::size_t& end) {
  spans.assign(1, {0, 4});
  end = start + 4;
  for (std::uint32_t k = 0; k < count; ++k) {
    std::uint32_t length = 0;
    end = align(end, 4);
    if (!u32(data, size, end, length) || length > size) return false;
    if (end == start + spans.back().first + spans.back().second) {
      spans.back().second += 4 + length;  // no padding before this string: one span
    } else {
      spans.emplace_back(end - start, 4 + length);
    }
    end += 4 + length;
  }
  return end <= size;
}

// Where the float64 sequence at `offset` (its uint32 count, then the values aligned to 8) ends,
// or 0 when the buffer ends first. An empty sequence is its count alone, as Fast CDR reads it.
std::size_t float64SequenceEnd(const std::uint8_t* data, std::size_t size, std::size_t offset, std::uint32_t& count) {
  const std::size_t at = align(offset, 4);
  if (!u32(data, size, at, count) || count > size / 8) return 0;
  const std::size_t end = (count ? align(at + 4, 8) : at + 4) + 8 * static_cast<std::size_t>(count);
  return end <= size ? end : 0;
}

// Where the positions (`count` of them) that follow the names ending at `end` start, or 0 when
// they are not `count`, or when they or the velocity and effort sequences after them are not
// whole: what rclpy would refuse to deserialize is refused here too.
std::size_t positionsAt(const std::uint8_t* data, std::size_t size, std::size_t end, std::uint32_t count) {
  std::uint32_t positions = 0, velocities = 0, efforts = 0;
  const std::size_t positions_end = float64SequenceEnd(data, size, end, positions);
  if (positions_end == 0 || positions != count) return 0;
  const std::size_t velocities_end = float64SequenceEnd(data, size, positions_end, velocities);
  if (velocities_end == 0 || float64SequenceEnd(data, size, velocities_end, efforts) == 0) return 0;
  return positions_end - 8 * static_cast<std::size_t>(count);
}

}  // namespace

bool JointStatePositions::learn(const std::uint8_t* data, std::size_t size, const std::vector<int>& order) {
  if (!littleEndian(data, size)) return false;
  const std::size_t start = namesStart(data, size);
  std::uint32_t count = 0;
  if (start == 0 || !u32(data, size, start, count) || count > size) return false;
  Spans spans;
  std::size_t end = 0;
  if (!nameSpans(data, size, start, count, spans, end) || positionsAt(data, size, end, count) == 0) return false;
  for (int i : order) {
    if (i < 0 || static_cast<std::uint32_t>(i) >= count) return false;
  }
  names_.assign(data + start, data + end);
  spans_ = std::move(spans);
  order_ = order;
  count_ = count;
  return true;
}

const char* JointStatePositions::malformed(const std::uint8_t* data, std::size_t size) {
  if (size < 4 || data[0] != 0 || data[1] != 1) return "not a little-endian plain CDR message";
  const std::size_t start = namesStart(data, size);
  std::uint32_t count = 0;
  if (start == 0 || !u32(data, size, start, count)) return "the header ends past the message";
  if (count > size / 4) return "the name count is larger than the message";
  Spans spans;
  std::size_t end = 0;
  if (!nameSpans(data, size, start, count, spans, end)) return "a name ends past the message";
  std::uint32_t n = 0;
  for (const char* what : {"the positions end past the message", "the velocities end past the message",
                           "the efforts end past the message"}) {
    end = float64SequenceEnd(data, size, end, n);
    if (end == 0) return what;
  }
  return nullptr;
}

bool JointStatePositions::read(const std::uint8_t* data, std::size_t size, Eigen::Ref<Eigen::VectorXd> q) const {
  if (count_ < 0 || q.size() != static_cast<Eigen::Index>(order_.size()) || !littleEndian(data, size)) return false;
  const std::size_t start = namesStart(data, size);
  const std::size_t end = start + names_.size();
  if (start == 0 || end > size) return false;
  for (const auto& span : spans_) {
    if (std::memcmp(data + start + span.first, names_.data() + span.first, span.second) != 0) return false;
  }
  const std::size_t values = positionsAt(data, size, end, static_cast<std::uint32_t>(count_));
  if (values == 0) return false;
  for (std::size_t i = 0; i < order_.size(); ++i) std::memcpy(&q[static_cast<Eigen::Index>(i)], data + values + 8 * order_[i], 8);
  return true;
}

}  // namespace cdr
}  // namespace ros2
}  // namespace kinstack
