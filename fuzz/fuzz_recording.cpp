// Human recording readers: readRecordingText with the format forced to RISKSPACE_FUZZ_FORMAT (one target per
// format; `auto` detects it). A recording that reads is written in the plain format and read back (the
// writer's output must be readable, or refused with an InputError, never crash the reader).
#include <string>

#include "fuzz_support.hpp"
#include "riskspace/human_recording.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  riskspace::RecordingOptions options;
  options.format = riskspace::RecordingFormat::RISKSPACE_FUZZ_FORMAT;
  options.frame_rate_hz = 30.0;  // the formats without timestamps need one; the others ignore it
  const std::string text = riskspace::fuzz::text(data, size);
  riskspace::fuzz::refuseOnlyWithError([&] {
    const riskspace::HumanRecording r = riskspace::readRecordingText(text, RISKSPACE_FUZZ_SOURCE_NAME, options);
    if (!r.frames.empty()) {
      const std::string csv = riskspace::writeRiskspaceCsv(r);
      riskspace::RecordingOptions plain;
      plain.format = riskspace::RecordingFormat::RiskspaceCsv;
      riskspace::readRecordingText(csv, "fuzz_written.csv", plain);
    }
  });
  return 0;
}
