#pragma once

// Test-only: where the real recordings of ../shared/data live, and what a test does when
// they are missing (DESIGN.md, "Reference data").
//
// The data may not be copied into the repository, so tests that need it look for the folder:
//   1. the environment variable DUET_DATA, if set and not empty;
//   2. else the macro DUET_DATA_DEFAULT, if the build defines it (as a string literal, e.g.
//      target_compile_definitions(... PRIVATE DUET_DATA_DEFAULT="${DUET_DATA_DEFAULT}") with
//      the path tests/CMakeLists.txt computes beside the checkout);
//   3. else "../shared/data" relative to the current directory, if that folder exists;
//   4. else /work/shared/data.
// A test whose data is missing skips itself (GTEST_SKIP) with a message naming the folder
// it looked in, unless the environment variable DUET_REQUIRE_DATA is set to anything but ""
// or "0" (.ci/run sets DUET_REQUIRE_DATA=1): then it fails instead.
//
// Usage, in a TEST body or a fixture's SetUp (the macro returns from the enclosing function,
// so it cannot work from inside a helper called by the test):
//   const std::filesystem::path folder = support::reference_data("hhi/data4");
//   DUET_REQUIRE_REFERENCE_DATA(folder);

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <system_error>

namespace support {

/// The root of the reference data, chosen as described at the top of this file.
inline std::filesystem::path reference_data_root() {
  if (const char* env = std::getenv("DUET_DATA"); env != nullptr && *env != '\0')
    return std::filesystem::path(env);
#ifdef DUET_DATA_DEFAULT
  return std::filesystem::path(DUET_DATA_DEFAULT);
#else
  std::error_code ignored;
  const std::filesystem::path beside = std::filesystem::path("..") / "shared" / "data";
  if (std::filesystem::is_directory(beside, ignored)) return beside;
  return std::filesystem::path("/work/shared/data");
#endif
}

/// The path `sub` (e.g. "hhi/data4") inside the reference data root.
inline std::filesystem::path reference_data(std::string_view sub) {
  return reference_data_root() / std::filesystem::path(sub);
}

/// True when DUET_REQUIRE_DATA asks missing data to fail the test rather than skip it.
inline bool reference_data_required() {
  const char* env = std::getenv("DUET_REQUIRE_DATA");
  return env != nullptr && std::string_view(env) != "" && std::string_view(env) != "0";
}

/// Empty if `path` exists; otherwise the message to skip or fail with, naming the path.
inline std::optional<std::string> missing_reference_data(const std::filesystem::path& path) {
  std::error_code ignored;
  if (std::filesystem::exists(path, ignored)) return std::nullopt;
  return "reference data not found at '" + path.string() +
         "' (set DUET_DATA to the folder holding the shared recordings, e.g. the checkout's "
         "../shared/data)";
}

}  // namespace support

/// Skips the current test when `path` does not exist, or fails it under DUET_REQUIRE_DATA=1.
/// Use it directly in a TEST body or SetUp(): GTEST_SKIP and FAIL return from that function.
#define DUET_REQUIRE_REFERENCE_DATA(path)                                               \
  do {                                                                                  \
    if (const std::optional<std::string> duet_missing_ =                                \
            ::support::missing_reference_data(path)) {                                  \
      if (::support::reference_data_required())                                         \
        FAIL() << *duet_missing_ << "; DUET_REQUIRE_DATA is set, so this is a failure"; \
      else                                                                              \
        GTEST_SKIP() << *duet_missing_;                                                 \
    }                                                                                   \
  } while (false)
