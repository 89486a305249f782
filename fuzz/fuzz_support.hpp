// What every fuzz target shares: a reader may refuse its input only with a riskspace::Error (InputError,
// ...). Anything else escapes LLVMFuzzerTestOneInput: a std::exception of another kind ends the program
// through std::terminate (libFuzzer reports the abort as a crash and saves the input), as do a crash, a
// sanitizer report, a hang (-timeout) or an allocation beyond -rss_limit_mb / -malloc_limit_mb.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "riskspace/errors.hpp"

namespace riskspace::fuzz {

/// The input as text (any bytes, NUL included).
inline std::string text(const std::uint8_t* data, std::size_t size) {
  return std::string(reinterpret_cast<const char*>(data), size);
}

/// Runs `f`; a riskspace::Error is the reader refusing the input (fine), every other exception escapes.
/// With RISKSPACE_FUZZ_VERBOSE set in the environment, the error is printed (to see what a seed reaches).
template <class F>
void refuseOnlyWithError(F&& f) {
  static const bool verbose = std::getenv("RISKSPACE_FUZZ_VERBOSE") != nullptr;
  try {
    f();
    if (verbose) std::fprintf(stderr, "fuzz: accepted\n");
  } catch (const riskspace::Error& e) {
    if (verbose) std::fprintf(stderr, "fuzz: refused: %s\n", e.what());
  }
}

/// A property that must hold; a finding (abort, the input saved) when it does not.
#define RISKSPACE_FUZZ_CHECK(cond)                                                               \
  do {                                                                                           \
    if (!(cond)) {                                                                               \
      std::fprintf(stderr, "%s:%d: fuzz check failed: %s\n", __FILE__, __LINE__, #cond);         \
      std::abort();                                                                              \
    }                                                                                            \
  } while (0)

}  // namespace riskspace::fuzz
