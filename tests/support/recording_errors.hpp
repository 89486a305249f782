// The InputError a reader throws for a text, for the readers' bad-input tests.
#pragma once

#include <gtest/gtest.h>

#include <string>

#include "riskspace/errors.hpp"
#include "riskspace/human_recording.hpp"

namespace riskspace::test {

/// The InputError readRecordingText throws for `text` (fails the test when none); its source must be `source`.
inline InputError recordingErrorOf(const std::string& text, const std::string& source, const RecordingOptions& o = {}) {
  try {
    readRecordingText(text, source, o);
  } catch (const InputError& e) {
    EXPECT_EQ(e.source(), source);
    return e;
  }
  ADD_FAILURE() << "no error for " << source;
  return InputError(source, 0, "", "", "no error");
}

}  // namespace riskspace::test
