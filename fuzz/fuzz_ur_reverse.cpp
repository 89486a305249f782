// The reverse interface (the robot program's command messages) and the URScript address finder: the input,
// in 32-byte pieces, through decodeReverseMessage (a message it decodes with a mode encodes to the same bytes
// when its values fit), and, as program text, through findReverseAddress.
#include <array>
#include <cstring>
#include <span>
#include <string>
#include <string_view>

#include "fuzz_support.hpp"
#include "riskspace/ur_protocol.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace riskspace::ur;
  for (std::size_t at = 0; at + kReverseMessageSize <= size; at += kReverseMessageSize) {
    const std::span<const std::uint8_t, kReverseMessageSize> in(data + at, kReverseMessageSize);
    ReverseMessage m;
    if (!decodeReverseMessage(in, m)) {
      RISKSPACE_FUZZ_CHECK(!isControlMode(m.mode));
      continue;
    }
    std::array<std::uint8_t, kReverseMessageSize> out{};
    RISKSPACE_FUZZ_CHECK(encodeReverseMessage(m, out));
    RISKSPACE_FUZZ_CHECK(std::memcmp(out.data(), in.data(), kReverseMessageSize) == 0);
  }
  const std::string_view program(reinterpret_cast<const char*>(data), size);
  std::string host;
  int port = 0;
  if (findReverseAddress(program, host, port)) {
    RISKSPACE_FUZZ_CHECK(port >= 1 && port <= 65535 && !host.empty());
    RISKSPACE_FUZZ_CHECK(program.find(host) != std::string_view::npos);
  }
  return 0;
}
