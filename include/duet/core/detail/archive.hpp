#pragma once

/// @file
/// @brief The byte archive behind duet's model files (@ref page_model_files): a Writer that
/// appends little-endian bytes and a Reader that checks every field before it allocates,
/// sharing one call syntax so each class writes one `serialize` member for both directions.

#include <duet/core/error.hpp>
#include <duet/core/types.hpp>

#include <Eigen/Core>

#include <array>
#include <bit>
#include <cmath>
#include <concepts>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

namespace duet::detail {

/// FNV-1a, 64 bits, over `bytes` (the model file's checksum).
inline std::uint64_t fnv1a64(std::span<const std::uint8_t> bytes) noexcept {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  for (const std::uint8_t b : bytes) {
    h ^= b;
    h *= 0x100000001b3ULL;
  }
  return h;
}

/// The name of a type as the compiler spells it (for messages).
template <class T>
std::string type_name() {
#if defined(__clang__) || defined(__GNUC__)
  const std::string_view f = __PRETTY_FUNCTION__;
  const std::size_t at = f.find("T = ");
  if (at == std::string_view::npos) return std::string(f);
  std::string_view rest = f.substr(at + 4);
  const std::size_t end = rest.find_first_of(";]");
  return std::string(rest.substr(0, end));
#else
  return "an unnamed type";
#endif
}

/// The type signature a class writes into a model file: `T::serial_signature()` when the
/// class composes others (templates), else `T::serial_name`.
template <class T>
std::string signature() {
  if constexpr (requires { T::serial_signature(); })
    return T::serial_signature();
  else
    return std::string(T::serial_name);
}

/// A `double` field that may hold NaN or an infinity (a report's "not measured", a limit's
/// "unbounded"); a plain `double` field must be finite.
struct AnyDouble {
  double& value;  ///< the field
};

/// A list of doubles that may hold NaN or infinities (a report's loss curve).
struct AnyDoubles {
  std::vector<double>& values;  ///< the field
};

/// A field of an enumeration with `count` enumerators 0 … count − 1, stored as an int32.
template <class E>
struct EnumField {
  E& value;           ///< the field
  std::int32_t count; ///< number of enumerators
};

/// Wraps an enumeration field of `count` enumerators for an archive.
template <class E>
EnumField<E> enumeration(E& value, std::int32_t count) noexcept {
  return {value, count};
}

class Writer;
class Reader;

/// Appends little-endian fields to a byte vector. Saving a class calls its `serialize` member
/// through a const_cast; serialize members only read their fields when `Archive::loading` is
/// false.
class Writer {
 public:
  static constexpr bool loading = false;  ///< this archive writes

  /// Appends to `out`.
  explicit Writer(std::vector<std::uint8_t>& out) noexcept : out_(&out) {}

  /// Writes every field in order.
  template <class... Ts>
  void operator()(const Ts&... fields) {
    (write(fields), ...);
  }

  /// A check made only while loading: nothing to do here.
  template <class... Parts>
  void check(bool, const Parts&...) const noexcept {}
  /// A validation run only while loading: nothing to do here.
  template <class F>
  void validate(F&&) const noexcept {}

  /// Appends an unsigned integer of `bytes` bytes, least significant first.
  void put(std::uint64_t v, int bytes) {
    for (int i = 0; i < bytes; ++i) out_->push_back(static_cast<std::uint8_t>(v >> (8 * i)));
  }
  /// Appends raw bytes.
  void put_bytes(std::string_view s) { out_->insert(out_->end(), s.begin(), s.end()); }
  /// @return the bytes written so far.
  [[nodiscard]] std::size_t offset() const noexcept { return out_->size(); }

 private:
  template <class T>
  void write(const T& x) {
    if constexpr (std::same_as<T, bool>) {
      put(x ? 1U : 0U, 1);
    } else if constexpr (std::is_integral_v<T>) {
      put(static_cast<std::uint64_t>(static_cast<std::make_unsigned_t<T>>(x)),
          static_cast<int>(sizeof(T)));
    } else if constexpr (std::same_as<T, double>) {
      put(std::bit_cast<std::uint64_t>(x), 8);
    } else if constexpr (std::same_as<T, AnyDouble>) {
      put(std::bit_cast<std::uint64_t>(x.value), 8);
    } else if constexpr (std::same_as<T, AnyDoubles>) {
      put(x.values.size(), 8);
      for (const double v : x.values) put(std::bit_cast<std::uint64_t>(v), 8);
    } else if constexpr (requires { x.count; x.value; }) {  // EnumField
      put(static_cast<std::uint32_t>(static_cast<std::int32_t>(x.value)), 4);
    } else if constexpr (std::same_as<T, std::string>) {
      put(x.size(), 8);
      put_bytes(x);
    } else if constexpr (std::same_as<T, std::vector<bool>>) {
      put(x.size(), 8);
      for (const bool b : x) put(b ? 1U : 0U, 1);
    } else if constexpr (requires { typename T::value_type; x.size(); x.begin(); } &&
                         !std::derived_from<T, Eigen::EigenBase<T>>) {
      if constexpr (!requires { std::tuple_size<T>::value; }) put(x.size(), 8);  // vector
      for (const auto& e : x) write(e);
    } else if constexpr (requires { x.has_value(); *x; }) {  // optional
      put(x.has_value() ? 1U : 0U, 1);
      if (x) write(*x);
    } else if constexpr (std::derived_from<T, Eigen::EigenBase<T>>) {
      put(static_cast<std::uint64_t>(x.rows()), 8);
      put(static_cast<std::uint64_t>(x.cols()), 8);
      for (Index j = 0; j < x.cols(); ++j)
        for (Index i = 0; i < x.rows(); ++i) write(x(i, j));
    } else {
      const_cast<T&>(x).serialize(*this);  // NOLINT: serialize only reads while saving
    }
  }

  std::vector<std::uint8_t>* out_;
};

/// Reads the fields a Writer wrote, from a span, checking each before it is used: lengths
/// against the bytes left (before any allocation), doubles finite unless marked AnyDouble,
/// bools 0 or 1, enumerations in range. Every failure is a duet::FormatError naming the
/// source and the byte offset of the field.
class Reader {
 public:
  static constexpr bool loading = true;  ///< this archive reads
  /// Deepest nesting of type-erased filters a file may hold (a fuzzer's deep chain must not
  /// overflow the stack).
  static constexpr int max_depth = 32;

  /// Reads `bytes`, whose first byte is at `base` in `source` (a file path or "<memory>").
  Reader(std::span<const std::uint8_t> bytes, std::string_view source, std::size_t base = 0)
      : bytes_(bytes), source_(source), base_(base) {}

  /// Reads every field in order.
  template <class... Ts>
  void operator()(Ts&&... fields) {
    (read(fields), ...);
  }

  /// Throws a FormatError at the current offset unless `condition` holds.
  template <class... Parts>
  void check(bool condition, const Parts&... parts) const {
    if (!condition) fail(parts...);
  }
  /// Runs `f` (a class's own validation); a duet::Error it throws becomes a FormatError at
  /// the current offset carrying its message.
  template <class F>
  void validate(F&& f) const {
    try {
      std::forward<F>(f)();
    } catch (const FormatError&) {
      throw;
    } catch (const Error& e) {
      fail(e.what());
    }
  }
  /// Throws FormatError "<source>: byte <offset>: <parts>".
  template <class... Parts>
  [[noreturn]] void fail(const Parts&... parts) const {
    fail_at(offset(), parts...);
  }
  /// Throws FormatError "<source>: byte <at>: <parts>".
  template <class... Parts>
  [[noreturn]] void fail_at(std::size_t at, const Parts&... parts) const {
    throw FormatError(message(source_, ": byte ", at, ": ", parts...));
  }

  /// @return an unsigned integer of `bytes` bytes, least significant first.
  std::uint64_t get(int bytes, const char* what) {
    need(static_cast<std::size_t>(bytes), what);
    std::uint64_t v = 0;
    for (int i = 0; i < bytes; ++i) v |= static_cast<std::uint64_t>(bytes_[at_ + static_cast<std::size_t>(i)]) << (8 * i);
    at_ += static_cast<std::size_t>(bytes);
    return v;
  }
  /// @return `n` raw bytes as a string (n checked against the bytes left first).
  std::string get_bytes(std::uint64_t n, const char* what) {
    need(n, what);
    std::string s(reinterpret_cast<const char*>(bytes_.data() + at_), static_cast<std::size_t>(n));
    at_ += static_cast<std::size_t>(n);
    return s;
  }
  /// Throws unless `n` more bytes are left.
  void need(std::uint64_t n, const char* what) const {
    if (n > remaining())
      fail("truncated: ", what, " needs ", n, " bytes but only ", remaining(), " are left");
  }
  /// @return the bytes not yet read.
  [[nodiscard]] std::size_t remaining() const noexcept { return bytes_.size() - at_; }
  /// @return the file offset of the next byte.
  [[nodiscard]] std::size_t offset() const noexcept { return base_ + at_; }
  /// @return the source named in messages.
  [[nodiscard]] std::string_view source() const noexcept { return source_; }

  /// Counts one more level of nesting; throws past max_depth.
  void enter() {
    if (++depth_ > max_depth) fail("filters nested deeper than ", max_depth, " levels");
  }
  /// Leaves a level of nesting.
  void leave() noexcept { --depth_; }

  /// Reads a length field of elements of at least `min_bytes` bytes each, checked against
  /// the bytes left.
  std::size_t length(std::size_t min_bytes, const char* what) {
    const std::size_t at = offset();
    const std::uint64_t n = get(8, what);
    if (min_bytes > 0 && n > remaining() / min_bytes)
      fail_at(at, what, " has length ", n, " but only ", remaining(),
              " bytes are left (expected at most ", remaining() / min_bytes, ")");
    return static_cast<std::size_t>(n);
  }

 private:
  template <class T>
  static constexpr std::size_t min_bytes() {
    if constexpr (std::is_arithmetic_v<T>) return sizeof(T);
    else if constexpr (std::same_as<T, std::string>) return 8;
    else if constexpr (std::derived_from<T, Eigen::EigenBase<T>>) return 16;
    else return 1;
  }

  double read_double(bool finite, const char* what) {
    const std::size_t at = offset();
    const double v = std::bit_cast<double>(get(8, what));
    if (finite && !std::isfinite(v)) fail_at(at, what, " is ", v, " (expected a finite number)");
    return v;
  }

  template <class T>
  void read(T& x) {
    if constexpr (std::same_as<T, bool>) {
      const std::size_t at = offset();
      const std::uint64_t v = get(1, "a flag");
      if (v > 1) fail_at(at, "a flag is ", v, " (expected 0 or 1)");
      x = v == 1;
    } else if constexpr (std::is_integral_v<T>) {
      x = static_cast<T>(static_cast<std::make_unsigned_t<T>>(get(static_cast<int>(sizeof(T)), "an integer")));
    } else if constexpr (std::same_as<T, double>) {
      x = read_double(true, "a number");
    } else if constexpr (std::same_as<T, AnyDouble>) {
      x.value = read_double(false, "a number");
    } else if constexpr (std::same_as<T, AnyDoubles>) {
      const std::size_t n = length(8, "a list of numbers");
      x.values.assign(n, 0.0);
      for (double& v : x.values) v = read_double(false, "a number");
    } else if constexpr (requires { x.count; x.value; }) {  // EnumField
      const std::size_t at = offset();
      const auto v = static_cast<std::int32_t>(static_cast<std::uint32_t>(get(4, "an enumeration")));
      if (v < 0 || v >= x.count)
        fail_at(at, "an enumeration is ", v, " (expected 0 to ", x.count - 1, ")");
      x.value = static_cast<std::remove_reference_t<decltype(x.value)>>(v);
    } else if constexpr (std::same_as<T, std::string>) {
      const std::size_t n = length(1, "a string");
      x = get_bytes(n, "a string");
    } else if constexpr (std::same_as<T, std::vector<bool>>) {
      const std::size_t n = length(1, "a list of flags");
      x.assign(n, false);
      for (std::size_t i = 0; i < n; ++i) {
        bool b = false;
        read(b);
        x[i] = b;
      }
    } else if constexpr (requires { std::tuple_size<T>::value; x.begin(); }) {  // array
      for (auto& e : x) read(e);
    } else if constexpr (requires { typename T::value_type; x.resize(1); x.begin(); } &&
                         !std::derived_from<T, Eigen::EigenBase<T>>) {  // vector
      using E = typename T::value_type;
      const std::size_t n = length(min_bytes<E>(), "a list");
      x.clear();
      x.resize(n);
      for (auto& e : x) read(e);
    } else if constexpr (requires { x.has_value(); x.emplace(); }) {  // optional
      bool has = false;
      read(has);
      x.reset();
      if (has) read(x.emplace());
    } else if constexpr (std::derived_from<T, Eigen::EigenBase<T>>) {
      read_matrix(x);
    } else {
      x.serialize(*this);
    }
  }

  template <class M>
  void read_matrix(M& x) {
    using S = typename M::Scalar;
    const std::size_t at = offset();
    const auto rows = static_cast<std::int64_t>(get(8, "a matrix's row count"));
    const auto cols = static_cast<std::int64_t>(get(8, "a matrix's column count"));
    if (rows < 0 || cols < 0) fail_at(at, "a matrix is ", rows, "×", cols, " (expected sizes >= 0)");
    if constexpr (M::RowsAtCompileTime != Eigen::Dynamic)
      if (rows != M::RowsAtCompileTime)
        fail_at(at, "a matrix has ", rows, " rows (expected ", M::RowsAtCompileTime, ")");
    if constexpr (M::ColsAtCompileTime != Eigen::Dynamic)
      if (cols != M::ColsAtCompileTime)
        fail_at(at, "a matrix has ", cols, " columns (expected ", M::ColsAtCompileTime, ")");
    const std::uint64_t left = remaining() / sizeof(S);
    const auto r = static_cast<std::uint64_t>(rows), c = static_cast<std::uint64_t>(cols);
    // An empty matrix's other size, unless fixed by its type (a 0×1 Vector), is bounded by
    // the file too, so no loop or later use runs over a nonsense count.
    constexpr bool rows_fixed = M::RowsAtCompileTime != Eigen::Dynamic;
    constexpr bool cols_fixed = M::ColsAtCompileTime != Eigen::Dynamic;
    if ((r == 0 && !cols_fixed && c > remaining()) || (c == 0 && !rows_fixed && r > remaining()))
      fail_at(at, "an empty ", rows, "×", cols, " matrix has a size beyond the ", remaining(),
              " bytes left");
    if (r != 0 && c > left / r)
      fail_at(at, "a ", rows, "×", cols, " matrix needs more than the ", remaining(),
              " bytes left (expected at most ", left, " values)");
    x.resize(static_cast<Index>(rows), static_cast<Index>(cols));
    for (Index j = 0; j < x.cols(); ++j)
      for (Index i = 0; i < x.rows(); ++i) {
        if constexpr (std::same_as<S, double>) {
          const std::size_t here = offset();
          x(i, j) = std::bit_cast<double>(get(8, "a matrix entry"));
          if (!std::isfinite(x(i, j)))
            fail_at(here, "matrix entry (", i, ", ", j, ") of a ", rows, "×", cols,
                    " matrix is ", x(i, j), " (expected a finite number)");
        } else {
          read(x(i, j));
        }
      }
  }

  std::span<const std::uint8_t> bytes_;
  std::string_view source_;
  std::size_t base_;
  std::size_t at_ = 0;
  int depth_ = 0;
};

/// Types an archive can write and read: a serial name (or signature) and a `serialize`
/// member template for both archives.
template <class T>
concept Archivable = std::default_initializable<T> &&
                     (requires { T::serial_signature(); } || requires { T::serial_name; }) &&
                     requires(T& t, Writer& w, Reader& r) {
  t.serialize(w);
  t.serialize(r);
};

}  // namespace duet::detail
