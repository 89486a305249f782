#include "riskspace/errors.hpp"

#include <filesystem>
#include <fstream>
#include <sstream>
#include <utility>


namespace riskspace {
namespace {

std::string formatInputError(const std::string& source, int line, const std::string& field,
                             const std::string& value, const std::string& problem) {
  std::ostringstream msg;
  msg << source;
  if (line > 0) msg << ':' << line;
  msg << ": ";
  if (!field.empty()) msg << field << ": ";
  msg << problem;
  if (!value.empty()) msg << " (value: '" << printable(value) << "')";
  return msg.str();
}

// The length of the UTF-8 sequence starting at text[i], or 0 when it is not valid there.
std::size_t utf8Length(std::string_view text, std::size_t i) noexcept {
  const auto b = [&](std::size_t k) { return static_cast<unsigned char>(text[k]); };
  const unsigned char c = b(i);
  std::size_t n = 0;
  std::uint32_t cp = 0;
  if (c < 0x80) return 1;
  if ((c & 0xE0) == 0xC0) n = 2, cp = c & 0x1F;
  else if ((c & 0xF0) == 0xE0) n = 3, cp = c & 0x0F;
  else if ((c & 0xF8) == 0xF0) n = 4, cp = c & 0x07;
  else return 0;
  if (i + n > text.size()) return 0;
  for (std::size_t k = 1; k < n; ++k) {
    if ((b(i + k) & 0xC0) != 0x80) return 0;
    cp = (cp << 6) | (b(i + k) & 0x3F);
  }
  static constexpr std::uint32_t kMin[5] = {0, 0, 0x80, 0x800, 0x10000};
  if (cp < kMin[n] || cp > 0x10FFFF || (cp >= 0xD800 && cp <= 0xDFFF)) return 0;
  return n;
}

}  // namespace

bool isValidUtf8(std::string_view text) noexcept {
  for (std::size_t i = 0; i < text.size();) {
    const std::size_t n = utf8Length(text, i);
    if (n == 0) return false;
    i += n;
  }
  return true;
}

void requireUtf8Text(std::string_view text, const std::string& source) {
  for (std::size_t i = 0; i < text.size();) {
    const std::size_t n = utf8Length(text, i);
    if (n == 0) {
      int line = 1;
      for (std::size_t k = 0; k < i; ++k) line += text[k] == '\n';
      const std::size_t from = i >= 8 ? i - 8 : 0;
      throw InputError(source, line, "text", printable(text.substr(from, 24), 60),
                       "not valid UTF-8 (byte " + std::to_string(i) + "); riskspace reads UTF-8 text (convert it, e.g. iconv -f latin1 -t utf-8)");
    }
    i += n;
  }
}

std::string printable(std::string_view text, std::size_t max_chars) {
  std::string out;
  for (std::size_t i = 0; i < text.size();) {
    if (out.size() >= max_chars) {
      out += "...";
      break;
    }
    const std::size_t n = utf8Length(text, i);
    const auto c = static_cast<unsigned char>(text[i]);
    if (n == 0 || (n == 1 && (c < 0x20 || c == 0x7F) && c != '\t')) {
      static const char* hex = "0123456789abcdef";
      out += "\\x";
      out += hex[c >> 4];
      out += hex[c & 15];
      ++i;
    } else {
      out.append(text.substr(i, n));
      i += n;
    }
  }
  return out;
}

std::string readInputFile(const std::string& path, const std::string& field, std::uintmax_t max_bytes) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);
  if (!fs::exists(st)) throw InputError(path, 0, field, path, "cannot open the file: no such file");
  if (fs::is_directory(st)) throw InputError(path, 0, field, path, "is a folder, not a file");
  if (!fs::is_regular_file(st))
    throw InputError(path, 0, field, path, "is not a regular file (a device, FIFO or socket); riskspace reads files only");
  const std::uintmax_t size = fs::file_size(path, ec);
  if (ec) throw InputError(path, 0, field, path, "cannot read its size: " + ec.message());
  if (size > max_bytes)
    throw InputError(path, 0, field, path,
                     "the file has " + std::to_string(size) + " bytes, more than the " + std::to_string(max_bytes) +
                         " riskspace reads for it (docs/reliability.md)");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, 0, field, path, "cannot open the file");
  std::string text(static_cast<std::size_t>(size), '\0');
  in.read(text.data(), static_cast<std::streamsize>(size));
  if (static_cast<std::uintmax_t>(in.gcount()) != size && !in.eof())
    throw InputError(path, 0, field, path, "cannot read the file");
  text.resize(static_cast<std::size_t>(in.gcount()));
  return text;
}

InputError::InputError(std::string source, int line, std::string field, std::string value,
                       std::string problem)
    : Error(formatInputError(source, line, field, value, problem)),
      source_(std::move(source)),
      line_(line),
      field_(std::move(field)),
      value_(std::move(value)),
      problem_(std::move(problem)) {}

}  // namespace riskspace
