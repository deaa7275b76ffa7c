#pragma once

/// @file
/// @brief What the text readers and writers share: whole-file reads and writes, strict number
/// parsing, shortest round-trip number printing, and quoting fields for messages.

#include <array>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <optional>
#include <string>
#include <string_view>
#include <system_error>

#include <duet/core/error.hpp>

namespace duet::detail {

/// The text of a field for a message: quoted, and cut after 40 characters.
inline std::string quoted_field(std::string_view field) {
  if (field.size() > 40) return "'" + std::string(field.substr(0, 40)) + "…'";
  return "'" + std::string(field) + "'";
}

/// Reads a whole file as bytes; throws InvalidArgument naming `where` and the path if it is
/// not a regular file or cannot be read. `expected` says what it should be ("a CSV file").
inline std::string read_text_file(const std::filesystem::path& path, const char* where,
                                  std::string_view expected) {
  std::error_code ec;
  require(std::filesystem::is_regular_file(path, ec), where, "'", path.string(),
          "' is not a readable file (expected ", expected, ")");
  std::ifstream in(path, std::ios::binary);
  require(in.is_open(), where, "cannot open '", path.string(), "' (expected ", expected, ")");
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  require(!in.bad(), where, "reading '", path.string(), "' failed");
  return text;
}

/// Writes `text` to `path`, creating or replacing it; throws InvalidArgument naming `where`
/// and the path if it cannot be written.
inline void write_text_file(const std::filesystem::path& path, std::string_view text,
                            const char* where) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  require(out.is_open(), where, "cannot open '", path.string(),
          "' for writing (expected a writable path)");
  out.write(text.data(), static_cast<std::streamsize>(text.size()));
  out.close();
  require(!out.fail(), where, "writing '", path.string(), "' failed");
}

/// Parses a double that fills `field` and is finite (`std::from_chars`: no spaces, no `+`);
/// nullopt otherwise.
inline std::optional<double> finite_number(std::string_view field) {
  double value = 0.0;
  const char* last = field.data() + field.size();
  const auto [ptr, ec] = std::from_chars(field.data(), last, value);
  if (field.empty() || ec != std::errc() || ptr != last || !std::isfinite(value))
    return std::nullopt;
  return value;
}

/// Appends the shortest text that reads back as exactly `value` (`std::to_chars`).
inline void append_shortest(std::string& out, double value) {
  std::array<char, 32> buffer{};
  const auto result = std::to_chars(buffer.data(), buffer.data() + buffer.size(), value);
  out.append(buffer.data(), result.ptr);
}

}  // namespace duet::detail
