// Errors at the boundary of the library: robot descriptions, scenario files, sensor data.
//
// Only set-up code throws (loaders, builders, parsers). The control cycle never throws; it reports a
// status instead (see the controller headers).
#pragma once

#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <string_view>

namespace riskspace {

/// Base of every exception riskspace throws.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Bad input: names where it is (source file and line when known), which element or field, the
/// offending value and what is wrong with it. what() reads
///   "<source>:<line>: <field>: <problem> (value: '<value>')"
/// with the line and value parts left out when unknown.
class InputError : public Error {
 public:
  InputError(std::string source, int line, std::string field, std::string value, std::string problem);

  const std::string& source() const noexcept { return source_; }
  int line() const noexcept { return line_; }  ///< 1-based; 0 when unknown
  const std::string& field() const noexcept { return field_; }
  const std::string& value() const noexcept { return value_; }
  const std::string& problem() const noexcept { return problem_; }

 private:
  std::string source_;
  int line_;
  std::string field_;
  std::string value_;
  std::string problem_;
};

/// Largest input files riskspace reads (docs/reliability.md): robot descriptions (URDF, SRDF, DH tables,
/// sidecars) and scenarios, recordings, and the files of a run folder.
inline constexpr std::uintmax_t kMaxDescriptionBytes = 64ull << 20;   // 64 MiB
inline constexpr std::uintmax_t kMaxRecordingBytes = 1ull << 30;      // 1 GiB
inline constexpr std::uintmax_t kMaxRunFileBytes = 8ull << 30;        // 8 GiB

/// The whole of an input file. InputError (naming `path` and `field`) when it does not exist, is not a
/// regular file (a folder, a device such as /dev/zero, a FIFO: reading one may never end), is larger than
/// `max_bytes`, or cannot be read.
std::string readInputFile(const std::string& path, const std::string& field, std::uintmax_t max_bytes);

/// Whether `text` is valid UTF-8 (no overlong forms, surrogates or code points above U+10FFFF).
bool isValidUtf8(std::string_view text) noexcept;

/// InputError when `text` (a whole file: URDF, SRDF, YAML) is not valid UTF-8, naming the line and showing
/// the bytes there.
void requireUtf8Text(std::string_view text, const std::string& source);

/// `text` as an error message shows it: bytes that are not printable UTF-8 as \xNN, cut after `max_chars`
/// bytes with "..." appended.
std::string printable(std::string_view text, std::size_t max_chars = 200);

/// A network peer that cannot be reached, or a connection that broke (live runtime: docs/live.md). what()
/// names the address and what happened.
class ConnectionError : public Error {
 public:
  using Error::Error;
};

}  // namespace riskspace
