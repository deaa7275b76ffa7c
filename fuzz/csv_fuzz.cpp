// libFuzzer target for the CSV reader (duet::parse_csv). Seeds: fuzz/corpus/csv/.
//
// Malformed input must end in a duet::Error; anything else (another exception, a crash,
// undefined behaviour, a leak) escapes and fails the run. Input the parser accepts must
// also survive a write and a second read unchanged, bit for bit.

#include <duet/io/csv.hpp>

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <string>
#include <string_view>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  duet::Recording r;
  try {
    r = duet::parse_csv(text, "<fuzz>");
  } catch (const duet::Error&) {
    return 0;
  }
  const duet::Recording again = duet::parse_csv(duet::to_csv(r), "<fuzz: written>");
  if (again.frames.rows() != r.frames.rows() || again.frames.cols() != r.frames.cols() ||
      std::memcmp(again.frames.data(), r.frames.data(),
                  sizeof(double) * static_cast<std::size_t>(r.frames.size())) != 0 ||
      std::memcmp(&again.frame_period, &r.frame_period, sizeof(double)) != 0 ||
      again.channels != r.channels)
    std::abort();
  return 0;
}
