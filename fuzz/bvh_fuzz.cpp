// libFuzzer target for the BVH reader (duet::parse_bvh). Seeds: the real CMU files in
// $DUET_DATA/cmu (passed as a second, read-only corpus folder; never copied here).
//
// Malformed input must end in a duet::Error; anything else (another exception, a crash,
// undefined behaviour, a leak) escapes and fails the run. Input the parser accepts must
// also survive a write and a second read unchanged, bit for bit.

#include <duet/io/bvh.hpp>

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <string>
#include <string_view>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  duet::Bvh bvh;
  try {
    bvh = duet::parse_bvh(text, "<fuzz>");
  } catch (const duet::Error&) {
    return 0;
  }
  const std::string written = duet::to_bvh(bvh.hierarchy, bvh.motion);
  const duet::Bvh again = duet::parse_bvh(written, "<fuzz: written>");
  const duet::Matrix& a = bvh.motion.frames;
  const duet::Matrix& b = again.motion.frames;
  if (!(again.hierarchy == bvh.hierarchy) || a.rows() != b.rows() || a.cols() != b.cols() ||
      (a.size() > 0 &&
       std::memcmp(a.data(), b.data(), sizeof(double) * static_cast<std::size_t>(a.size())) != 0) ||
      again.motion.frame_period != bvh.motion.frame_period ||
      again.motion.channels != bvh.motion.channels)
    std::abort();
  return 0;
}
