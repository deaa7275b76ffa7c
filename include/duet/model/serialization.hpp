#pragma once

/// @file
/// @brief Model files: duet::save and duet::load a learned duet::InteractionModel (or any of
/// its parts) in a versioned, little-endian, checksummed binary format (@ref page_model_files).

#include <duet/core/detail/archive.hpp>
#include <duet/core/error.hpp>
#include <duet/model/detail/filter_registry.hpp>

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <span>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

#if __has_include(<unistd.h>)
#include <unistd.h>
#endif

namespace duet {

/// @brief The version of the model file format this library writes and reads.
/// @ingroup io
inline constexpr std::uint32_t model_format_version = 3;

/// @brief Types duet::save and duet::load accept: every reducer, mapper and expander of the
/// library, duet::Windowed of a serialisable mapper, the frame filters JointLimits,
/// MovingMean and OneEuro, a duet::FilterChain of them, duet::AnyFrameFilter; the trajectory
/// filters Denoise, Arcs, Anticipation, SecondaryAction, Sadness, Happiness and Anger, a
/// duet::TrajectoryChain of them, duet::AnyTrajectoryFilter; the posture filter Exaggeration,
/// a duet::PostureChain of them, duet::AnyPostureFilter; and a duet::InteractionModel composed
/// of such parts.
///
/// A type qualifies when it is default-constructible, names itself (a `serial_name`, or a
/// `serial_signature()` for templates) and has a `serialize(Archive&)` member template that
/// lists its fields for both directions (see @ref page_model_files).
/// @tparam T the type to check
/// @ingroup io
template <class T>
concept Serializable = detail::Archivable<T>;

namespace detail {

/// The 8 bytes every model file starts with.
inline constexpr std::string_view model_magic{"DUETMDL\0", 8};
/// Longest type signature a file may carry.
inline constexpr std::uint64_t max_signature_length = 4096;

}  // namespace detail

/// @brief Writes a model (or a model part) into bytes, in the format of @ref page_model_files.
/// @tparam T a duet::Serializable type
/// @param model the object to write
/// @return the file's bytes
/// @throws duet::InvalidArgument if it holds a filter that cannot be written (a user's type
///         inside a duet::AnyFrameFilter, duet::AnyTrajectoryFilter or duet::AnyPostureFilter),
///         naming its type
/// @par Complexity
/// O(size of the model).
/// @ingroup io
template <Serializable T>
[[nodiscard]] std::vector<std::uint8_t> to_bytes(const T& model) {
  std::vector<std::uint8_t> out;
  detail::Writer w(out);
  w.put_bytes(detail::model_magic);
  w.put(model_format_version, 4);
  w.put(0, 4);  // flags: none defined
  const std::string signature = detail::signature<T>();
  w.put(signature.size(), 8);
  w.put_bytes(signature);
  const std::size_t length_at = out.size();
  w.put(0, 8);  // payload length, patched below
  const std::size_t payload_at = out.size();
  w(model);
  const std::uint64_t length = out.size() - payload_at;
  for (int i = 0; i < 8; ++i)
    out[length_at + static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(length >> (8 * i));
  w.put(detail::fnv1a64(out), 8);
  return out;
}

/// @brief Reads a model (or a model part) from bytes written by duet::to_bytes.
///
/// Checks, in order: the magic number, the format version, the flags, the signature's
/// length, the payload's length against the bytes present, the checksum, the type signature
/// against T's, and then every field as it is read (lengths before allocating, numbers
/// finite, enumerations in range, each part's settings and the sizes that must agree). The
/// payload must be read exactly to its end.
/// @tparam T the duet::Serializable type the file must hold
/// @param bytes the file's bytes
/// @param source the name used in messages (a file path, or "<memory>")
/// @return the object; it answers bit for bit as the one written
/// @throws duet::FormatError naming `source` and the byte offset of the first problem
/// @par Complexity
/// O(size of the file), plus rebuilding the search trees of neighbour-based parts.
/// @ingroup io
template <Serializable T>
[[nodiscard]] T from_bytes(std::span<const std::uint8_t> bytes,
                           std::string_view source = "<memory>") {
  detail::Reader header(bytes, source);
  const std::string magic = header.get_bytes(8, "the magic number");
  if (magic != detail::model_magic)
    header.fail_at(0, "not a duet model file (the magic number is wrong; expected \"DUETMDL\")");
  const auto version = static_cast<std::uint32_t>(header.get(4, "the format version"));
  if (version != model_format_version)
    header.fail_at(8, "format version ", version, " (expected ", model_format_version, ")");
  const std::uint64_t flags = header.get(4, "the flags");
  if (flags != 0) header.fail_at(12, "flags are ", flags, " (expected 0)");
  const std::uint64_t signature_length = header.get(8, "the signature length");
  if (signature_length > detail::max_signature_length)
    header.fail_at(16, "signature length ", signature_length, " (expected at most ",
                   detail::max_signature_length, ")");
  const std::string signature = header.get_bytes(signature_length, "the type signature");
  const std::size_t length_at = header.offset();
  const std::uint64_t length = header.get(8, "the payload length");
  if (header.remaining() < 8 || length != header.remaining() - 8)
    header.fail_at(length_at, "payload length ", length, " but the file has ",
                   header.remaining(), " bytes after it (expected the payload and an 8-byte "
                   "checksum; truncated or oversized)");
  const std::size_t payload_at = header.offset();
  const std::size_t checksum_at = payload_at + static_cast<std::size_t>(length);
  std::uint64_t stored = 0;
  for (int i = 0; i < 8; ++i)
    stored |= static_cast<std::uint64_t>(bytes[checksum_at + static_cast<std::size_t>(i)])
              << (8 * i);
  if (stored != detail::fnv1a64(bytes.first(checksum_at)))
    header.fail_at(checksum_at, "checksum mismatch (the file is corrupt)");
  const std::string expected = detail::signature<T>();
  if (signature != expected)
    header.fail_at(24, "the file holds a ", signature, " (expected ", expected, ")");
  detail::Reader payload(bytes.subspan(payload_at, static_cast<std::size_t>(length)), source,
                         payload_at);
  T model;
  payload(model);
  if (payload.remaining() != 0)
    payload.fail(payload.remaining(), " bytes left over after the ", expected,
                 " (expected none)");
  return model;
}

/// @brief Writes a model file atomically: to a temporary file beside `path`, flushed to disk,
/// then renamed over `path`, so a reader sees the old file or the new one, never half of one.
/// @tparam T a duet::Serializable type
/// @param model the object to write
/// @param path the file to write
/// @throws duet::InvalidArgument as duet::to_bytes
/// @throws duet::Error naming the path if the file cannot be written
/// @ingroup io
template <Serializable T>
void save(const T& model, const std::filesystem::path& path) {
  const std::vector<std::uint8_t> bytes = to_bytes(model);
  std::filesystem::path temporary = path;
  temporary += ".tmp";
  const auto fail = [&](const char* what) {
    std::error_code ignored;
    std::filesystem::remove(temporary, ignored);
    throw Error(detail::message("save: ", what, " \"", temporary.string(), "\" for \"",
                                path.string(), "\""));
  };
  std::FILE* file = std::fopen(temporary.string().c_str(), "wb");
  if (file == nullptr) fail("cannot create");
  const bool written = std::fwrite(bytes.data(), 1, bytes.size(), file) == bytes.size() &&
                       std::fflush(file) == 0
#if __has_include(<unistd.h>)
                       && ::fsync(::fileno(file)) == 0
#endif
      ;
  if (std::fclose(file) != 0 || !written) fail("cannot write");
  std::error_code error;
  std::filesystem::rename(temporary, path, error);
  if (error) fail("cannot rename");
}

/// @brief Reads a model file written by duet::save.
/// @tparam T the duet::Serializable type the file must hold
/// @param path the file
/// @return the object; it answers bit for bit as the one saved
/// @throws duet::Error naming the path if the file cannot be read
/// @throws duet::FormatError naming the path and the byte offset if it is malformed
///         (see duet::from_bytes)
/// @ingroup io
template <Serializable T>
[[nodiscard]] T load(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(detail::message("load: cannot open \"", path.string(), "\""));
  std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)),
                                  std::istreambuf_iterator<char>());
  if (in.bad()) throw Error(detail::message("load: cannot read \"", path.string(), "\""));
  return from_bytes<T>(bytes, path.string());
}

}  // namespace duet
