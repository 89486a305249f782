// The Universal Robots RTDE decoders: the input is a byte stream as it arrives from the controller (or a
// client), cut into packages by frameRtde; each package's payload goes through every decoder. Decoders are
// noexcept: the checks are memory safety (the sanitizers), that views point into the payload, and that a
// decoded package encodes to the same bytes.
#include <array>
#include <cstring>
#include <span>
#include <string_view>

#include "fuzz_support.hpp"
#include "riskspace/ur_protocol.hpp"

namespace {

using namespace riskspace::ur;

bool inside(std::string_view v, std::span<const std::uint8_t> payload) {
  const auto* b = reinterpret_cast<const char*>(payload.data());
  return v.empty() || (v.data() >= b && v.data() + v.size() <= b + payload.size());
}

// The package `pkg` (header included) is what `encoded` (its encoding from the decoded values) wrote.
bool same(std::span<const std::uint8_t> pkg, std::span<const std::uint8_t> buffer, std::size_t encoded) {
  return encoded == pkg.size() && std::memcmp(buffer.data(), pkg.data(), encoded) == 0;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static std::array<std::uint8_t, kRtdeMaxPackageSize> buffer;
  std::span<const std::uint8_t> stream(data, size);
  while (true) {
    RtdeHeader h;
    const Framing framing = frameRtde(stream, h);
    if (framing != Framing::Complete) break;
    RISKSPACE_FUZZ_CHECK(h.size >= kRtdeHeaderSize && h.size <= stream.size());
    const std::span<const std::uint8_t> pkg = stream.first(h.size);
    const std::span<const std::uint8_t> payload = rtdePayload(stream, h);
    RISKSPACE_FUZZ_CHECK(payload.data() == stream.data() + kRtdeHeaderSize && payload.size() == h.size - kRtdeHeaderSize);
    const auto type = static_cast<RtdePackageType>(h.type);
    const std::span<std::uint8_t> out(buffer);

    std::uint16_t version = 0;
    if (decodeRequestProtocolVersion(payload, version) && type == RtdePackageType::RequestProtocolVersion)
      RISKSPACE_FUZZ_CHECK(same(pkg, out, encodeRequestProtocolVersion(out, version)));
    bool accepted = false;
    if (decodeAcceptAnswer(payload, accepted) && isRtdePackageType(h.type))
      RISKSPACE_FUZZ_CHECK(same(pkg, out, encodeAcceptAnswer(out, type, accepted)));
    UrcontrolVersion uv;
    if (decodeUrcontrolVersionAnswer(payload, uv) && type == RtdePackageType::GetUrcontrolVersion)
      RISKSPACE_FUZZ_CHECK(same(pkg, out, encodeUrcontrolVersionAnswer(out, uv)));
    double frequency = 0.0;
    std::string_view names;
    if (decodeSetupOutputs(payload, frequency, names)) {
      RISKSPACE_FUZZ_CHECK(inside(names, payload) && !names.empty() && names.size() <= kRtdeMaxNamesLength);
      if (type == RtdePackageType::SetupOutputs && std::memcmp(&frequency, payload.data(), 8) == 0 && frequency == frequency)
        RISKSPACE_FUZZ_CHECK(same(pkg, out, encodeSetupOutputs(out, frequency, names)));
    }
    if (decodeSetupInputs(payload, names)) {
      RISKSPACE_FUZZ_CHECK(inside(names, payload) && !names.empty() && names.size() <= kRtdeMaxNamesLength);
      if (type == RtdePackageType::SetupInputs) RISKSPACE_FUZZ_CHECK(same(pkg, out, encodeSetupInputs(out, names)));
    }
    std::uint8_t recipe_id = 0;
    std::string_view types;
    if (decodeSetupAnswer(payload, recipe_id, types)) {
      RISKSPACE_FUZZ_CHECK(inside(types, payload));
      if (isRtdePackageType(h.type)) RISKSPACE_FUZZ_CHECK(same(pkg, out, encodeSetupAnswer(out, type, recipe_id, types)));
      RtdeRecipe recipe;
      if (parseRecipeTypes(types, recipe_id, recipe)) {
        RISKSPACE_FUZZ_CHECK(recipe.count >= 1 && recipe.count <= RtdeRecipe::kMaxFields && recipe.id == recipe_id);
        std::size_t offset = 1;
        for (int i = 0; i < recipe.count; ++i) {
          RISKSPACE_FUZZ_CHECK(recipe.offsets[static_cast<std::size_t>(i)] == offset);
          offset += rtdeFieldSize(recipe.types[static_cast<std::size_t>(i)]);
        }
        RISKSPACE_FUZZ_CHECK(recipe.payload_size == offset);
        (void)recipe.complete();
      }
    }
    RtdeTextMessage text;
    if (decodeTextMessage(payload, text)) {
      RISKSPACE_FUZZ_CHECK(inside(text.message, payload) && inside(text.source, payload));
      if (type == RtdePackageType::TextMessage)
        RISKSPACE_FUZZ_CHECK(same(pkg, out, encodeTextMessage(out, text.message, text.source, text.level)));
    }
    if (!payload.empty()) {
      UrStateData state;
      if (decodeStateData(payload, payload[0], state) && type == RtdePackageType::DataPackage)
        RISKSPACE_FUZZ_CHECK(same(pkg, out, encodeStateData(out, payload[0], state)));
    }
    stream = stream.subspan(h.size);
  }
  return 0;
}
