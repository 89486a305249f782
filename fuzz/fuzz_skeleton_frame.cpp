// The live frame decoder: decodeSkeletonFrame never throws (its faults are FrameFault values; an allocation
// failure aside). A frame it accepts is encoded again, and the message decoded from that must be accepted
// and equal (encode and decode agree on every field).
#include <string>
#include <string_view>

#include "fuzz_support.hpp"
#include "riskspace/skeleton_stream.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using riskspace::FrameFault;
  const std::string_view message(reinterpret_cast<const char*>(data), size);
  riskspace::SkeletonFrame f;
  std::string detail;
  const FrameFault fault = riskspace::decodeSkeletonFrame(message, f, &detail);
  RISKSPACE_FUZZ_CHECK(fault >= FrameFault::None && fault < FrameFault::Count);
  riskspace::SkeletonFrame g;
  RISKSPACE_FUZZ_CHECK(riskspace::decodeSkeletonFrame(message, g, nullptr) == fault);  // the same without detail
  if (fault != FrameFault::None) {
    RISKSPACE_FUZZ_CHECK(!detail.empty());
    return 0;
  }
  const std::string again = riskspace::encodeSkeletonFrame(f);  // an InputError here escapes: a finding
  riskspace::SkeletonFrame h;
  RISKSPACE_FUZZ_CHECK(riskspace::decodeSkeletonFrame(again, h, &detail) == FrameFault::None);
  RISKSPACE_FUZZ_CHECK(h.body_id == f.body_id && h.frame == f.frame && h.sensor_time == f.sensor_time);
  RISKSPACE_FUZZ_CHECK((h.sent_time == f.sent_time) || (h.sent_time != h.sent_time && f.sent_time != f.sent_time));
  for (int i = 0; i < riskspace::kHumanJoints; ++i) {
    const auto k = static_cast<std::size_t>(i);
    RISKSPACE_FUZZ_CHECK(h.state[k] == f.state[k]);
    RISKSPACE_FUZZ_CHECK(h.position[k] == f.position[k]);
  }
  return 0;
}
