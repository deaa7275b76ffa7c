#pragma once

/// @file
/// @brief duet::SqliteStore: the behavior database of thesis 6.4 (behaviors and learned models
/// by unique name) in one SQLite file. Optional part: target `duet::store`, links SQLite 3.

#include <duet/core/error.hpp>
#include <duet/core/recording.hpp>
#include <duet/core/types.hpp>
#include <duet/model/serialization.hpp>

#include <sqlite3.h>

#include <algorithm>
#include <bit>
#include <chrono>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <functional>
#include <limits>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace duet {

/// @defgroup store Behavior store
/// @brief The SQLite behavior database (thesis 6.4): recorded behaviors and learned models by
/// name, in one file (see @ref page_store).

/// @brief What a behavior's frames are (thesis 6.4: "human motion data or robot joint angles").
/// @ingroup store
enum class BehaviorType {
  HumanMotion,  ///< a person's recorded motion (stored as 0)
  RobotJoints,  ///< robot joint angles (stored as 1)
};

/// @brief One stored behavior: a named recording plus the optional pelvis trajectory that a
/// visualisation needs to place the body (thesis 6.4).
///
/// The store keeps the pelvis data as given and does not interpret it: positions are 3×T
/// (x, y, z per frame); rotations are either 3×T Euler angles (in the order and unit of their
/// source, e.g. a BVH root's Zrotation Xrotation Yrotation in degrees) or 4×T unit quaternions
/// (w, x, y, z). T is always the frame count of `motion`.
/// @ingroup store
struct Behavior {
  std::string name;                             ///< unique name, non-empty, no NUL byte
  BehaviorType type = BehaviorType::HumanMotion;  ///< human motion or robot joint angles
  Recording motion;                             ///< frames (D×T), frame period, channel names, layout
  std::optional<Matrix> pelvis_positions;       ///< 3×T pelvis positions, if recorded
  std::optional<Matrix> pelvis_rotations;       ///< 3×T Euler angles or 4×T quaternions, if recorded
};

/// @brief What duet::SqliteStore::list() reports about one behavior, without its frames.
/// @ingroup store
struct BehaviorInfo {
  std::string name;                             ///< the behavior's unique name
  BehaviorType type = BehaviorType::HumanMotion;  ///< human motion or robot joint angles
  Index channels = 0;                           ///< D, rows of the frames
  Index frames = 0;                             ///< T, columns of the frames
  double frame_period = 0.0;                    ///< seconds between frames
};

/// @brief SQLite could not do what was asked: the file cannot be opened or created, stays
/// locked by another connection beyond the busy timeout, is read-only, the disk is full, or an
/// I/O error occurred. The message names the file and gives SQLite's own message and code.
/// (A file that is not a duet store, or holds corrupt data, is a duet::FormatError instead.)
/// @ingroup store
class StoreError : public Error {
 public:
  using Error::Error;
};

/// @brief How duet::SqliteStore::open() opens a file.
/// @ingroup store
struct SqliteStoreOptions {
  /// how long a statement waits for another connection's lock before it fails with
  /// duet::StoreError; ≥ 0
  std::chrono::milliseconds busy_timeout{5000};
  /// open without write access: the file must exist and be a store; pushes and drops fail
  /// with duet::StoreError
  bool read_only = false;
};

/// @brief What a push does when the name is already taken.
/// @ingroup store
enum class OnDuplicate {
  Refuse,   ///< throw duet::InvalidArgument and leave the stored one as it was (the default)
  Replace,  ///< replace the stored one, in the same transaction as the new one's insert
};

/// @brief Where inside its transaction a push calls the hook of
/// duet::SqliteStore::set_push_hook().
/// @ingroup store
enum class PushStage {
  Behavior,  ///< after the `behaviors` row (frames and pelvis data) is inserted
  Channels,  ///< after the channel names are inserted (also when there are none); last before COMMIT
  Model,     ///< after a `models` row is inserted (push_model()); the last step before COMMIT
};

namespace detail {

/// The `PRAGMA application_id` of a duet store: the bytes "duet".
inline constexpr std::int32_t store_application_id = 0x64756574;
/// The `PRAGMA user_version` of the schema this header reads and writes.
inline constexpr std::int32_t store_schema_version = 1;

/// The schema, one statement per table (sqlite_master keeps this text verbatim, and
/// SqliteStore::open compares it).
inline constexpr const char* store_tables[][2] = {
    {"behaviors",
     "CREATE TABLE behaviors (\n"
     "  id            INTEGER PRIMARY KEY,\n"
     "  name          TEXT    NOT NULL UNIQUE CHECK (typeof(name) = 'text' AND length(name) > 0),\n"
     "  type          INTEGER NOT NULL CHECK (type IN (0, 1)),\n"
     "  layout        INTEGER NOT NULL CHECK (layout IN (0, 1)),\n"
     "  channels      INTEGER NOT NULL CHECK (typeof(channels) = 'integer' AND channels > 0),\n"
     "  frames        INTEGER NOT NULL CHECK (typeof(frames) = 'integer' AND frames > 0),\n"
     "  frame_period  REAL    NOT NULL CHECK (frame_period > 0),\n"
     "  data          BLOB    NOT NULL\n"
     "                CHECK (typeof(data) = 'blob' AND length(data) = 8 * channels * frames),\n"
     "  pelvis_positions BLOB CHECK (pelvis_positions IS NULL OR\n"
     "                (typeof(pelvis_positions) = 'blob' AND length(pelvis_positions) = 24 * frames)),\n"
     "  pelvis_rotation_rows INTEGER CHECK (pelvis_rotation_rows IS NULL OR pelvis_rotation_rows IN (3, 4)),\n"
     "  pelvis_rotations BLOB CHECK ((pelvis_rotations IS NULL AND pelvis_rotation_rows IS NULL) OR\n"
     "                (typeof(pelvis_rotations) = 'blob' AND\n"
     "                 length(pelvis_rotations) = 8 * pelvis_rotation_rows * frames))\n"
     ")"},
    {"channels",
     "CREATE TABLE channels (\n"
     "  behavior  INTEGER NOT NULL REFERENCES behaviors (id) ON DELETE CASCADE,\n"
     "  position  INTEGER NOT NULL CHECK (position >= 0),\n"
     "  name      TEXT    NOT NULL CHECK (typeof(name) = 'text'),\n"
     "  PRIMARY KEY (behavior, position)\n"
     ")"},
    {"models",
     "CREATE TABLE models (\n"
     "  name            TEXT NOT NULL PRIMARY KEY CHECK (typeof(name) = 'text' AND length(name) > 0),\n"
     "  type_signature  TEXT NOT NULL CHECK (typeof(type_signature) = 'text'),\n"
     "  bytes           BLOB NOT NULL CHECK (typeof(bytes) = 'blob' AND length(bytes) > 0)\n"
     ")"},
};

/// Closes a connection (sqlite3_close_v2 also finalises what is left).
struct SqliteCloser {
  void operator()(sqlite3* db) const noexcept { sqlite3_close_v2(db); }
};
/// Finalises a prepared statement.
struct SqliteFinalizer {
  void operator()(sqlite3_stmt* statement) const noexcept { sqlite3_finalize(statement); }
};
/// An owned connection.
using SqliteHandle = std::unique_ptr<sqlite3, SqliteCloser>;

/// Throws for a failed SQLite call: FormatError for a file that is not a database or is
/// corrupt, StoreError otherwise; the message names `where`, what was being done, the file,
/// SQLite's message and its (extended) result code.
[[noreturn]] inline void throw_sqlite(sqlite3* db, int code, const char* where,
                                      std::string_view doing, const std::string& file) {
  const char* text = db != nullptr ? sqlite3_errmsg(db) : sqlite3_errstr(code);
  const std::string what =
      message(where, ": ", doing, " in '", file, "' failed: ", text, " (SQLite code ", code, ")");
  const int primary = code & 0xff;
  if (primary == SQLITE_NOTADB || primary == SQLITE_CORRUPT) throw FormatError(what);
  throw StoreError(what);
}

/// Runs constant SQL (no parameters, no user text) and throws on failure.
inline void sqlite_exec(sqlite3* db, const char* sql, const char* where, std::string_view doing,
                        const std::string& file) {
  const int code = sqlite3_exec(db, sql, nullptr, nullptr, nullptr);
  if (code != SQLITE_OK) throw_sqlite(db, code, where, doing, file);
}

/// A prepared statement with bound parameters; every failure throws via throw_sqlite().
class SqliteStatement {
 public:
  /// Prepares `sql` (one statement) on `db`.
  SqliteStatement(sqlite3* db, std::string_view sql, const char* where, const std::string& file)
      : db_(db), where_(where), file_(&file) {
    sqlite3_stmt* raw = nullptr;
    const int code =
        sqlite3_prepare_v2(db, sql.data(), static_cast<int>(sql.size()), &raw, nullptr);
    statement_.reset(raw);
    if (code != SQLITE_OK) throw_sqlite(db, code, where, "preparing a statement", file);
  }

  /// Binds an integer to parameter `i` (1-based).
  void bind(int i, std::int64_t value) {
    check(sqlite3_bind_int64(get(), i, static_cast<sqlite3_int64>(value)), "binding");
  }
  /// Binds a real to parameter `i`.
  void bind(int i, double value) { check(sqlite3_bind_double(get(), i, value), "binding"); }
  /// Binds text (copied by SQLite) to parameter `i`.
  void bind(int i, std::string_view text) {
    check(sqlite3_bind_text64(get(), i, text.empty() ? "" : text.data(),
                              static_cast<sqlite3_uint64>(text.size()), SQLITE_TRANSIENT,
                              SQLITE_UTF8),
          "binding");
  }
  /// Binds a blob (copied by SQLite; an empty span binds a zero-length blob, not NULL).
  void bind_blob(int i, std::span<const std::uint8_t> bytes) {
    if (bytes.empty()) {
      check(sqlite3_bind_zeroblob(get(), i, 0), "binding");
      return;
    }
    check(sqlite3_bind_blob64(get(), i, bytes.data(), static_cast<sqlite3_uint64>(bytes.size()),
                              SQLITE_TRANSIENT),
          "binding");
  }
  /// Binds NULL to parameter `i`.
  void bind_null(int i) { check(sqlite3_bind_null(get(), i), "binding"); }
  /// Makes the statement ready to step again (bindings stay).
  void reset() noexcept { sqlite3_reset(get()); }

  /// Steps once and returns SQLite's code (SQLITE_ROW, SQLITE_DONE or an error) unchecked.
  int step_code() noexcept { return sqlite3_step(get()); }
  /// Steps once: true for a row, false when done; throws on an error.
  bool step(std::string_view doing) {
    const int code = step_code();
    if (code == SQLITE_ROW) return true;
    if (code == SQLITE_DONE) return false;
    throw_sqlite(db_, code, where_, doing, *file_);
  }

  /// The storage class (SQLITE_INTEGER, …) of column `c` of the current row.
  [[nodiscard]] int type(int c) noexcept { return sqlite3_column_type(get(), c); }
  /// Column `c` as an integer.
  [[nodiscard]] std::int64_t int64(int c) noexcept {
    return static_cast<std::int64_t>(sqlite3_column_int64(get(), c));
  }
  /// Column `c` as a real.
  [[nodiscard]] double real(int c) noexcept { return sqlite3_column_double(get(), c); }
  /// Column `c` as bytes of text (valid until the next step).
  [[nodiscard]] std::string text(int c) {
    const unsigned char* p = sqlite3_column_text(get(), c);
    const int n = sqlite3_column_bytes(get(), c);
    if (p == nullptr || n <= 0) return {};
    return std::string(reinterpret_cast<const char*>(p), static_cast<std::size_t>(n));
  }
  /// Column `c` as bytes of a blob (valid until the next step).
  [[nodiscard]] std::span<const std::uint8_t> blob(int c) noexcept {
    const void* p = sqlite3_column_blob(get(), c);
    const int n = sqlite3_column_bytes(get(), c);
    if (p == nullptr || n <= 0) return {};
    return {static_cast<const std::uint8_t*>(p), static_cast<std::size_t>(n)};
  }

 private:
  sqlite3_stmt* get() const noexcept { return statement_.get(); }
  void check(int code, std::string_view doing) {
    if (code != SQLITE_OK) throw_sqlite(db_, code, where_, doing, *file_);
  }

  sqlite3* db_;
  const char* where_;
  const std::string* file_;
  std::unique_ptr<sqlite3_stmt, SqliteFinalizer> statement_;
};

/// A transaction: BEGIN (DEFERRED or IMMEDIATE) on construction, ROLLBACK on destruction
/// unless commit() succeeded.
class SqliteTransaction {
 public:
  /// Begins; `immediate` takes the write lock now (BEGIN IMMEDIATE).
  SqliteTransaction(sqlite3* db, bool immediate, const char* where, const std::string& file)
      : db_(db), where_(where), file_(&file) {
    sqlite_exec(db, immediate ? "BEGIN IMMEDIATE" : "BEGIN DEFERRED", where,
                immediate ? "beginning a write transaction" : "beginning a read transaction",
                file);
  }
  SqliteTransaction(const SqliteTransaction&) = delete;
  SqliteTransaction& operator=(const SqliteTransaction&) = delete;
  ~SqliteTransaction() {
    if (open_) sqlite3_exec(db_, "ROLLBACK", nullptr, nullptr, nullptr);
  }
  /// Commits; on failure the destructor rolls back.
  void commit() {
    sqlite_exec(db_, "COMMIT", where_, "committing", *file_);
    open_ = false;
  }

 private:
  sqlite3* db_;
  const char* where_;
  const std::string* file_;
  bool open_ = true;
};

/// Reverses the byte order of a 64-bit word.
constexpr std::uint64_t byte_swap(std::uint64_t v) noexcept {
  std::uint64_t out = 0;
  for (int i = 0; i < 8; ++i) out = (out << 8) | ((v >> (8 * i)) & 0xffu);
  return out;
}

/// Writes a matrix's doubles, column-major, as little-endian IEEE 754 binary64.
inline std::vector<std::uint8_t> encode_doubles(const Matrix& m) {
  const std::size_t n = static_cast<std::size_t>(m.size());
  std::vector<std::uint8_t> bytes(8 * n);
  if constexpr (std::endian::native == std::endian::little) {
    if (n > 0) std::memcpy(bytes.data(), m.data(), 8 * n);
  } else {
    for (std::size_t i = 0; i < n; ++i) {
      const std::uint64_t word = byte_swap(std::bit_cast<std::uint64_t>(m.data()[i]));
      std::memcpy(bytes.data() + 8 * i, &word, 8);
    }
  }
  return bytes;
}

/// Reads rows×cols little-endian doubles (bytes.size() must be 8·rows·cols).
inline Matrix decode_doubles(std::span<const std::uint8_t> bytes, Index rows, Index cols) {
  Matrix m(rows, cols);
  const std::size_t n = static_cast<std::size_t>(m.size());
  if constexpr (std::endian::native == std::endian::little) {
    if (n > 0) std::memcpy(m.data(), bytes.data(), 8 * n);
  } else {
    for (std::size_t i = 0; i < n; ++i) {
      std::uint64_t word = 0;
      std::memcpy(&word, bytes.data() + 8 * i, 8);
      m.data()[i] = std::bit_cast<double>(byte_swap(word));
    }
  }
  return m;
}

/// Whether a blob holds exactly rows × cols doubles, computed without overflow.
inline bool blob_holds(std::size_t bytes, std::int64_t rows, std::int64_t cols) noexcept {
  if (rows <= 0 || cols <= 0 || bytes % 8 != 0) return false;
  const std::uint64_t values = bytes / 8;
  const auto r = static_cast<std::uint64_t>(rows);
  const auto c = static_cast<std::uint64_t>(cols);
  return values % r == 0 && values / r == c;
}

/// Throws InvalidArgument unless `name` is a storable name: non-empty, no NUL byte.
inline void require_store_name(std::string_view name, const char* where, const char* what) {
  require(!name.empty(), where, what, " is empty (expected at least one character)");
  const std::size_t nul = name.find('\0');
  require(nul == std::string_view::npos, where, what, " holds a NUL byte at position ", nul,
          " (expected none)");
}

}  // namespace detail

/// @brief The behavior database of thesis 6.4 in one SQLite file: list, get, push and drop
/// behaviors by unique name, and the same for learned models stored as opaque bytes.
///
/// Every statement is prepared with bound parameters, so a name is only ever a name (a name
/// such as `x'); DROP TABLE behaviors;--` is stored, listed and found as given). Each push is
/// one transaction (`BEGIN IMMEDIATE` … `COMMIT`, rolled back on any failure), so a failure,
/// or a process killed in the middle, leaves the whole behavior or nothing: SQLite's rollback
/// journal undoes an interrupted push the next time any connection reads the file. Frames and
/// pelvis data are stored as little-endian IEEE 754 doubles, column after column, bit for bit.
/// The schema, the file format and the choice of journal are on @ref page_store.
///
/// A store is a move-only handle on one connection; use one store object per thread (any
/// number of stores, in any number of processes, may open the same file). A moved-from store
/// may only be assigned to or destroyed.
///
/// @par Complexity
/// list(): O(B log B) for B behaviors. get() and push(): O(D·T + D) for D channels and T frames.
/// drop(), contains() and the model calls: O(log B) plus the size of the data moved.
/// @ingroup store
class SqliteStore {
 public:
  /// @brief A test hook called inside a push's transaction (see set_push_hook()).
  using PushHook = std::function<void(PushStage)>;

  /// @brief Opens a store, creating the file and its schema if the file is new or empty.
  ///
  /// An existing file must be a duet store of this schema version: SQLite's header, then
  /// `PRAGMA application_id` = 0x64756574 ("duet"), `PRAGMA user_version` = 1, and exactly
  /// the tables of @ref page_store (no other tables, views, triggers or indexes). The
  /// connection runs with `PRAGMA foreign_keys = ON`, SQLite's defensive mode and untrusted
  /// schemas, and the given busy timeout.
  /// @param path the file; created (with the schema) unless `options.read_only`
  /// @param options busy timeout and read-only access
  /// @return the open store
  /// @throws duet::InvalidArgument for a negative busy timeout
  /// @throws duet::FormatError naming the file if it is not an SQLite database, not a duet
  ///         store, of another schema version, or holds an unexpected schema
  /// @throws duet::StoreError naming the file if it cannot be opened or created
  static SqliteStore open(const std::filesystem::path& path,
                          const SqliteStoreOptions& options = {});

  SqliteStore(const SqliteStore&) = delete;
  SqliteStore& operator=(const SqliteStore&) = delete;
  /// @brief Moves the connection; the source may only be assigned to or destroyed.
  SqliteStore(SqliteStore&&) noexcept = default;
  /// @brief Moves the connection; the source may only be assigned to or destroyed.
  /// @return this store
  SqliteStore& operator=(SqliteStore&&) noexcept = default;
  ~SqliteStore() = default;

  /// @return the path the store was opened with.
  [[nodiscard]] const std::filesystem::path& path() const noexcept { return path_; }

  /// @brief Lists every behavior, without its frames.
  /// @return one entry per behavior, sorted by name (bytewise, as std::string compares)
  /// @throws duet::FormatError if a row is corrupt (written around this class)
  /// @throws duet::StoreError if SQLite fails (e.g. the file stays locked)
  [[nodiscard]] std::vector<BehaviorInfo> list() const;

  /// @brief Reads one behavior, checking it as push() does.
  /// @param name the behavior's name
  /// @return the behavior, bit for bit as pushed
  /// @throws duet::InvalidArgument naming `name` if no behavior has it
  /// @throws duet::FormatError naming the behavior and the file if its stored data is corrupt
  ///         (blob sizes that disagree with its shape, NaN or Inf, missing channel names)
  /// @throws duet::StoreError if SQLite fails
  [[nodiscard]] Behavior get(std::string_view name) const;

  /// @brief Stores a behavior in one transaction, after checking it.
  ///
  /// The behavior must have a non-empty name without NUL bytes, a well-formed, finite
  /// recording (duet::validate's rules: at least one channel and one frame, channel names for
  /// every row or none, a positive frame period), channel names without NUL bytes, and pelvis
  /// data, when present, of 3×T positions and 3×T or 4×T rotations, finite.
  /// @param behavior the behavior to store
  /// @param on_duplicate what to do if the name is taken
  /// @throws duet::InvalidArgument naming the field for a bad behavior, or naming the name if
  ///         it is taken and `on_duplicate` is OnDuplicate::Refuse (nothing is written)
  /// @throws duet::StoreError if SQLite fails (nothing is written)
  /// @throws anything the push hook throws (nothing is written)
  void push(const Behavior& behavior, OnDuplicate on_duplicate = OnDuplicate::Refuse);

  /// @brief Deletes a behavior and its channel names.
  /// @param name the behavior's name
  /// @return whether a behavior of that name existed
  /// @throws duet::StoreError if SQLite fails
  bool drop(std::string_view name);

  /// @param name a behavior's name
  /// @return whether a behavior of that name is stored
  /// @throws duet::StoreError if SQLite fails
  [[nodiscard]] bool contains(std::string_view name) const;

  /// @brief Stores a learned model's bytes (e.g. duet::to_bytes) in one transaction.
  /// @param name the model's unique name, non-empty, no NUL byte
  /// @param type_signature what the bytes are (e.g. the composed policies), no NUL byte
  /// @param bytes the serialised model, non-empty
  /// @param on_duplicate what to do if the name is taken
  /// @throws duet::InvalidArgument for a bad name, signature or empty bytes, or naming the
  ///         name if it is taken and `on_duplicate` is OnDuplicate::Refuse
  /// @throws duet::StoreError if SQLite fails (nothing is written)
  /// @throws anything the push hook throws (nothing is written)
  void push_model(std::string_view name, std::string_view type_signature,
                  std::span<const std::uint8_t> bytes,
                  OnDuplicate on_duplicate = OnDuplicate::Refuse);

  /// @brief Stores a learned model (duet::to_bytes) under its type signature, in one
  /// transaction.
  /// @tparam Model a duet::Serializable model or model part
  /// @param name the model's unique name, non-empty, no NUL byte
  /// @param model the model
  /// @param on_duplicate what to do if the name is taken
  /// @throws duet::InvalidArgument as push_model(std::string_view, std::string_view,
  ///         std::span<const std::uint8_t>, OnDuplicate), or from duet::to_bytes
  /// @throws duet::StoreError if SQLite fails (nothing is written)
  template <Serializable Model>
  void push_model(std::string_view name, const Model& model,
                  OnDuplicate on_duplicate = OnDuplicate::Refuse) {
    const std::vector<std::uint8_t> bytes = to_bytes(model);
    push_model(name, detail::signature<Model>(), bytes, on_duplicate);
  }

  /// @brief Reads a model pushed with push_model(std::string_view, const Model&, OnDuplicate).
  /// @tparam Model the model's type; its signature must be the stored one
  /// @param name the model's name
  /// @return the model, answering bit for bit as the one pushed
  /// @throws duet::InvalidArgument naming `name` if no model has it
  /// @throws duet::FormatError naming the store, the model and both signatures if the stored
  ///         model is of another type, or naming the byte offset if its bytes are damaged
  /// @throws duet::StoreError if SQLite fails
  template <Serializable Model>
  [[nodiscard]] Model get_model(std::string_view name) const {
    const std::string stored = model_signature(name);
    const std::string wanted = detail::signature<Model>();
    if (stored != wanted)
      throw FormatError(detail::message("SqliteStore::get_model: model '", name, "' in '", file_,
                                        "' is a ", stored, " (expected a ", wanted, ")"));
    const std::vector<std::uint8_t> bytes = model_bytes(name);
    return from_bytes<Model>(bytes, detail::message("'", file_, "' model '", name, "'"));
  }

  /// @brief Reads a model's bytes.
  /// @param name the model's name
  /// @return the bytes, exactly as pushed
  /// @throws duet::InvalidArgument naming `name` if no model has it
  /// @throws duet::StoreError if SQLite fails
  [[nodiscard]] std::vector<std::uint8_t> model_bytes(std::string_view name) const;

  /// @brief Reads a model's type signature.
  /// @param name the model's name
  /// @return the signature, exactly as pushed
  /// @throws duet::InvalidArgument naming `name` if no model has it
  /// @throws duet::StoreError if SQLite fails
  [[nodiscard]] std::string model_signature(std::string_view name) const;

  /// @return the names of the stored models, sorted (bytewise)
  /// @throws duet::StoreError if SQLite fails
  [[nodiscard]] std::vector<std::string> models() const;

  /// @param name a model's name
  /// @return whether a model of that name is stored
  /// @throws duet::StoreError if SQLite fails
  [[nodiscard]] bool contains_model(std::string_view name) const;

  /// @brief Deletes a model.
  /// @param name the model's name
  /// @return whether a model of that name existed
  /// @throws duet::StoreError if SQLite fails
  bool drop_model(std::string_view name);

  /// @brief For tests of failure and crash safety: calls `hook` inside every later push's
  /// transaction, at each duet::PushStage, before COMMIT.
  ///
  /// If the hook throws, the push rolls back and the exception propagates; a hook that stops
  /// the process there leaves a transaction for SQLite to roll back on the next open.
  /// @param hook the callback, or an empty function to remove it
  void set_push_hook(PushHook hook) { hook_ = std::move(hook); }

 private:
  SqliteStore(std::filesystem::path path, std::string file, detail::SqliteHandle db)
      : path_(std::move(path)), file_(std::move(file)), db_(std::move(db)) {}

  // Deletes the row `sql` names by its one parameter, the name; whether there was one.
  bool drop_named(const char* sql, std::string_view name, const char* where, const char* noun,
                  const char* doing);

  void call_hook(PushStage stage) const {
    if (hook_) hook_(stage);
  }
  [[noreturn]] void corrupt(const char* where, std::string_view name,
                            std::string_view problem) const {
    throw FormatError(detail::message(where, ": behavior '", name, "' in '", file_, "' ",
                                      problem));
  }

  std::filesystem::path path_;
  std::string file_;  // path_.string(), for messages
  detail::SqliteHandle db_;
  PushHook hook_;
};

inline SqliteStore SqliteStore::open(const std::filesystem::path& path,
                                     const SqliteStoreOptions& options) {
  constexpr const char* where = "SqliteStore::open";
  detail::require(options.busy_timeout.count() >= 0, where,
                  "SqliteStoreOptions::busy_timeout is ", options.busy_timeout.count(),
                  " ms (expected at least 0)");
  std::string file = path.string();
  const int flags = options.read_only ? SQLITE_OPEN_READONLY
                                      : (SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE);
  sqlite3* raw = nullptr;
  const int opened = sqlite3_open_v2(file.c_str(), &raw, flags, nullptr);
  detail::SqliteHandle db(raw);
  if (opened != SQLITE_OK) detail::throw_sqlite(db.get(), opened, where, "opening", file);
  sqlite3* c = db.get();
  sqlite3_extended_result_codes(c, 1);
  const auto timeout = std::min<std::chrono::milliseconds::rep>(
      options.busy_timeout.count(), std::numeric_limits<int>::max());
  sqlite3_busy_timeout(c, static_cast<int>(timeout));
  sqlite3_db_config(c, SQLITE_DBCONFIG_DEFENSIVE, 1, nullptr);
  sqlite3_db_config(c, SQLITE_DBCONFIG_TRUSTED_SCHEMA, 0, nullptr);
  detail::sqlite_exec(c, "PRAGMA foreign_keys = ON", where, "enabling foreign keys", file);

  struct Header {
    std::int64_t application_id = 0, user_version = 0, objects = 0;
  };
  const auto read_header = [&] {
    Header h;
    // The first read of the file: SQLite reports a foreign file here (SQLITE_NOTADB).
    detail::SqliteStatement a(c, "PRAGMA application_id", where, file);
    if (a.step("reading the header")) h.application_id = a.int64(0);
    detail::SqliteStatement v(c, "PRAGMA user_version", where, file);
    if (v.step("reading the header")) h.user_version = v.int64(0);
    detail::SqliteStatement n(c, "SELECT count(*) FROM sqlite_master", where, file);
    if (n.step("reading the schema")) h.objects = n.int64(0);
    return h;
  };
  const auto is_blank = [](const Header& h) {
    return h.application_id == 0 && h.user_version == 0 && h.objects == 0;
  };

  Header header = read_header();
  if (is_blank(header)) {
    detail::require<FormatError>(!options.read_only, where, "'", file,
                                 "' is an empty database (expected a duet behavior store; "
                                 "open it writable to create one)");
    // Another process may be creating the schema too: look again under the write lock.
    detail::SqliteTransaction create(c, true, where, file);
    if (is_blank(read_header())) {
      for (const auto& table : detail::store_tables)
        detail::sqlite_exec(c, table[1], where, "creating the schema", file);
      const std::string pragmas =
          detail::message("PRAGMA application_id = ", detail::store_application_id,
                          "; PRAGMA user_version = ", detail::store_schema_version);
      detail::sqlite_exec(c, pragmas.c_str(), where, "recording the schema version", file);
    }
    create.commit();
    header = read_header();
  }

  detail::require<FormatError>(
      header.application_id == detail::store_application_id, where, "'", file,
      "' is not a duet behavior store (application_id ", header.application_id,
      ", expected ", detail::store_application_id, ")");
  detail::require<FormatError>(
      header.user_version == detail::store_schema_version, where, "'", file,
      "' has schema version ", header.user_version,
      header.user_version > detail::store_schema_version ? ", newer than this duet reads" : "",
      " (expected ", detail::store_schema_version, ")");

  // Exactly our tables, as we wrote them; SQLite's own objects (autoindexes, statistics) aside.
  std::size_t found = 0;
  detail::SqliteStatement schema(c, "SELECT type, name, sql FROM sqlite_master", where, file);
  while (schema.step("reading the schema")) {
    const std::string type = schema.text(0), name = schema.text(1), sql = schema.text(2);
    if (name.rfind("sqlite_", 0) == 0) continue;
    bool ours = false;
    for (const auto& table : detail::store_tables)
      if (type == "table" && name == table[0] && sql == table[1]) ours = true;
    detail::require<FormatError>(ours, where, "'", file, "' holds an unexpected ", type, " '",
                                 name, "' (expected exactly the schema of version ",
                                 detail::store_schema_version, ")");
    ++found;
  }
  detail::require<FormatError>(found == std::size(detail::store_tables), where, "'", file,
                               "' has ", found, " of the ", std::size(detail::store_tables),
                               " tables of schema version ", detail::store_schema_version);
  return SqliteStore(path, std::move(file), std::move(db));
}

inline std::vector<BehaviorInfo> SqliteStore::list() const {
  constexpr const char* where = "SqliteStore::list";
  detail::SqliteStatement s(db_.get(),
                            "SELECT name, type, channels, frames, frame_period FROM behaviors "
                            "ORDER BY name",
                            where, file_);
  std::vector<BehaviorInfo> out;
  while (s.step("listing behaviors")) {
    BehaviorInfo info;
    info.name = s.text(0);
    const std::int64_t type = s.int64(1);
    if (type != 0 && type != 1) corrupt(where, info.name, detail::message("has type ", type, " (expected 0 or 1)"));
    info.type = static_cast<BehaviorType>(type);
    info.channels = static_cast<Index>(s.int64(2));
    info.frames = static_cast<Index>(s.int64(3));
    info.frame_period = s.real(4);
    out.push_back(std::move(info));
  }
  return out;
}

inline Behavior SqliteStore::get(std::string_view name) const {
  constexpr const char* where = "SqliteStore::get";
  detail::require_store_name(name, where, "behavior name");
  detail::SqliteTransaction read(db_.get(), false, where, file_);  // one consistent snapshot
  detail::SqliteStatement s(db_.get(),
                            "SELECT id, type, layout, channels, frames, frame_period, data, "
                            "pelvis_positions, pelvis_rotation_rows, pelvis_rotations "
                            "FROM behaviors WHERE name = ?1",
                            where, file_);
  s.bind(1, name);
  detail::require(s.step("reading a behavior"), where, "no behavior named '", name, "' in '",
                  file_, "' (expected a name that list() reports)");
  Behavior b;
  b.name = std::string(name);
  const std::int64_t id = s.int64(0), type = s.int64(1), layout = s.int64(2);
  const std::int64_t channels = s.int64(3), frames = s.int64(4);
  if (type != 0 && type != 1) corrupt(where, name, detail::message("has type ", type, " (expected 0 or 1)"));
  if (layout != 0 && layout != 1) corrupt(where, name, detail::message("has layout ", layout, " (expected 0 or 1)"));
  b.type = static_cast<BehaviorType>(type);
  b.motion.layout = static_cast<ChannelLayout>(layout);
  b.motion.frame_period = s.real(5);
  if (!(std::isfinite(b.motion.frame_period) && b.motion.frame_period > 0.0))
    corrupt(where, name, detail::message("has frame period ", b.motion.frame_period, " (expected a positive number)"));

  // Sizes are checked against the blob that SQLite already holds before anything is allocated.
  const auto matrix = [&](int column, std::int64_t rows, const char* what) {
    const bool is_blob = s.type(column) == SQLITE_BLOB;  // before any conversion
    const std::span<const std::uint8_t> bytes = s.blob(column);
    if (!is_blob || !detail::blob_holds(bytes.size(), rows, frames))
      corrupt(where, name, detail::message("has ", bytes.size(), " bytes of ", what,
                                           " (expected ", rows, " × ", frames, " × 8)"));
    Matrix m = detail::decode_doubles(bytes, static_cast<Index>(rows), static_cast<Index>(frames));
    const Index bad = detail::first_non_finite_column(m);
    if (bad >= 0) corrupt(where, name, detail::message("holds NaN or Inf in frame ", bad, " of ", what, " (expected finite values)"));
    return m;
  };
  b.motion.frames = matrix(6, channels, "frames");
  if (s.type(7) != SQLITE_NULL) b.pelvis_positions = matrix(7, 3, "pelvis positions");
  if (s.type(9) != SQLITE_NULL || s.type(8) != SQLITE_NULL) {
    const bool is_integer = s.type(8) == SQLITE_INTEGER;  // before any conversion
    const std::int64_t rows = s.int64(8);
    if (!is_integer || (rows != 3 && rows != 4))
      corrupt(where, name, detail::message("has ", rows, " pelvis rotation rows (expected 3 or 4)"));
    b.pelvis_rotations = matrix(9, rows, "pelvis rotations");
  }

  detail::SqliteStatement n(db_.get(),
                            "SELECT position, name FROM channels WHERE behavior = ?1 "
                            "ORDER BY position",
                            where, file_);
  n.bind(1, id);
  while (n.step("reading channel names")) {
    const std::int64_t position = n.int64(0);
    if (position != static_cast<std::int64_t>(b.motion.channels.size()) || position >= channels)
      corrupt(where, name, detail::message("has a channel name at position ", position,
                                           " (expected ", b.motion.channels.size(), ", below ",
                                           channels, ")"));
    b.motion.channels.push_back(n.text(1));
  }
  if (!b.motion.channels.empty() && static_cast<std::int64_t>(b.motion.channels.size()) != channels)
    corrupt(where, name, detail::message("names ", b.motion.channels.size(), " of its ", channels,
                                         " channels (expected all or none)"));
  read.commit();
  return b;
}

inline void SqliteStore::push(const Behavior& behavior, OnDuplicate on_duplicate) {
  constexpr const char* where = "SqliteStore::push";
  detail::require_store_name(behavior.name, where, "Behavior::name");
  detail::require(behavior.type == BehaviorType::HumanMotion ||
                      behavior.type == BehaviorType::RobotJoints,
                  where, "Behavior::type is ", static_cast<int>(behavior.type),
                  " (expected HumanMotion or RobotJoints)");
  const Recording& motion = behavior.motion;
  detail::require_recording(motion, where, "Behavior::motion");
  detail::require(motion.layout == ChannelLayout::Scalars ||
                      motion.layout == ChannelLayout::XyzTriples,
                  where, "Behavior::motion.layout is ", static_cast<int>(motion.layout),
                  " (expected Scalars or XyzTriples)");
  for (std::size_t i = 0; i < motion.channels.size(); ++i) {
    const std::string what = detail::message("Behavior::motion.channels[", i, "]");
    detail::require(motion.channels[i].find('\0') == std::string::npos, where, what,
                    " holds a NUL byte (expected none)");
  }
  const Index frames = motion.size();
  const auto check_pelvis = [&](const std::optional<Matrix>& m, const char* what, bool quaternions) {
    if (!m) return;
    detail::require(m->cols() == frames && (m->rows() == 3 || (quaternions && m->rows() == 4)),
                    where, what, " is ", m->rows(), "×", m->cols(), " (expected ",
                    quaternions ? "3 or 4" : "3", " rows and ", frames,
                    " columns, one per frame)");
    const Index bad = detail::first_non_finite_column(*m);
    detail::require(bad < 0, where, what, " holds NaN or Inf in frame ", bad,
                    " (expected finite values)");
  };
  check_pelvis(behavior.pelvis_positions, "Behavior::pelvis_positions", false);
  check_pelvis(behavior.pelvis_rotations, "Behavior::pelvis_rotations", true);
  const auto limit = static_cast<std::size_t>(sqlite3_limit(db_.get(), SQLITE_LIMIT_LENGTH, -1));
  const std::size_t size = 8 * static_cast<std::size_t>(motion.frames.size());
  detail::require(size <= limit, where, "Behavior::motion.frames take ", size,
                  " bytes (expected at most ", limit, ", SQLite's length limit)");

  const std::vector<std::uint8_t> data = detail::encode_doubles(motion.frames);
  detail::SqliteTransaction write(db_.get(), true, where, file_);
  if (on_duplicate == OnDuplicate::Replace) {
    detail::SqliteStatement d(db_.get(), "DELETE FROM behaviors WHERE name = ?1", where, file_);
    d.bind(1, std::string_view(behavior.name));
    d.step("replacing a behavior");
  }
  detail::SqliteStatement insert(
      db_.get(),
      "INSERT INTO behaviors (name, type, layout, channels, frames, frame_period, data, "
      "pelvis_positions, pelvis_rotation_rows, pelvis_rotations) "
      "VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10)",
      where, file_);
  insert.bind(1, std::string_view(behavior.name));
  insert.bind(2, static_cast<std::int64_t>(behavior.type));
  insert.bind(3, static_cast<std::int64_t>(motion.layout));
  insert.bind(4, static_cast<std::int64_t>(motion.dimension()));
  insert.bind(5, static_cast<std::int64_t>(frames));
  insert.bind(6, motion.frame_period);
  insert.bind_blob(7, data);
  if (behavior.pelvis_positions) {
    insert.bind_blob(8, detail::encode_doubles(*behavior.pelvis_positions));
  } else {
    insert.bind_null(8);
  }
  if (behavior.pelvis_rotations) {
    insert.bind(9, static_cast<std::int64_t>(behavior.pelvis_rotations->rows()));
    insert.bind_blob(10, detail::encode_doubles(*behavior.pelvis_rotations));
  } else {
    insert.bind_null(9);
    insert.bind_null(10);
  }
  const int code = insert.step_code();
  detail::require(code != SQLITE_CONSTRAINT_UNIQUE, where, "a behavior named '", behavior.name,
                  "' is already in '", file_,
                  "' (expected a new name; drop it first or pass OnDuplicate::Replace)");
  if (code != SQLITE_DONE) detail::throw_sqlite(db_.get(), code, where, "inserting a behavior", file_);
  const std::int64_t id = static_cast<std::int64_t>(sqlite3_last_insert_rowid(db_.get()));
  call_hook(PushStage::Behavior);

  if (!motion.channels.empty()) {
    detail::SqliteStatement names(
        db_.get(), "INSERT INTO channels (behavior, position, name) VALUES (?1, ?2, ?3)", where,
        file_);
    for (std::size_t i = 0; i < motion.channels.size(); ++i) {
      names.bind(1, id);
      names.bind(2, static_cast<std::int64_t>(i));
      names.bind(3, std::string_view(motion.channels[i]));
      names.step("inserting channel names");
      names.reset();
    }
  }
  call_hook(PushStage::Channels);
  write.commit();
}

inline bool SqliteStore::drop_named(const char* sql, std::string_view name, const char* where,
                                     const char* noun, const char* doing) {
  detail::require_store_name(name, where, noun);
  detail::SqliteStatement s(db_.get(), sql, where, file_);
  s.bind(1, name);
  s.step(doing);
  return sqlite3_changes(db_.get()) > 0;
}

inline bool SqliteStore::drop(std::string_view name) {
  return drop_named("DELETE FROM behaviors WHERE name = ?1", name, "SqliteStore::drop",
                    "behavior name", "dropping a behavior");
}

inline bool SqliteStore::contains(std::string_view name) const {
  constexpr const char* where = "SqliteStore::contains";
  detail::require_store_name(name, where, "behavior name");
  detail::SqliteStatement s(db_.get(), "SELECT 1 FROM behaviors WHERE name = ?1", where, file_);
  s.bind(1, name);
  return s.step("looking up a behavior");
}

inline void SqliteStore::push_model(std::string_view name, std::string_view type_signature,
                                    std::span<const std::uint8_t> bytes,
                                    OnDuplicate on_duplicate) {
  constexpr const char* where = "SqliteStore::push_model";
  detail::require_store_name(name, where, "model name");
  detail::require(type_signature.find('\0') == std::string_view::npos, where,
                  "type_signature holds a NUL byte (expected none)");
  detail::require(!bytes.empty(), where, "model '", name,
                  "' has no bytes (expected a serialised model)");
  detail::SqliteTransaction write(db_.get(), true, where, file_);
  if (on_duplicate == OnDuplicate::Replace) {
    detail::SqliteStatement d(db_.get(), "DELETE FROM models WHERE name = ?1", where, file_);
    d.bind(1, name);
    d.step("replacing a model");
  }
  detail::SqliteStatement s(db_.get(),
                            "INSERT INTO models (name, type_signature, bytes) VALUES (?1, ?2, ?3)",
                            where, file_);
  s.bind(1, name);
  s.bind(2, type_signature);
  s.bind_blob(3, bytes);
  const int code = s.step_code();
  detail::require(code != SQLITE_CONSTRAINT_PRIMARYKEY && code != SQLITE_CONSTRAINT_UNIQUE,
                  where, "a model named '", name, "' is already in '", file_,
                  "' (expected a new name; drop it first or pass OnDuplicate::Replace)");
  if (code != SQLITE_DONE) detail::throw_sqlite(db_.get(), code, where, "inserting a model", file_);
  call_hook(PushStage::Model);
  write.commit();
}

inline std::vector<std::uint8_t> SqliteStore::model_bytes(std::string_view name) const {
  constexpr const char* where = "SqliteStore::model_bytes";
  detail::require_store_name(name, where, "model name");
  detail::SqliteStatement s(db_.get(), "SELECT bytes FROM models WHERE name = ?1", where, file_);
  s.bind(1, name);
  detail::require(s.step("reading a model"), where, "no model named '", name, "' in '", file_,
                  "' (expected a name that models() reports)");
  const std::span<const std::uint8_t> bytes = s.blob(0);
  return {bytes.begin(), bytes.end()};
}

inline std::string SqliteStore::model_signature(std::string_view name) const {
  constexpr const char* where = "SqliteStore::model_signature";
  detail::require_store_name(name, where, "model name");
  detail::SqliteStatement s(db_.get(), "SELECT type_signature FROM models WHERE name = ?1",
                            where, file_);
  s.bind(1, name);
  detail::require(s.step("reading a model"), where, "no model named '", name, "' in '", file_,
                  "' (expected a name that models() reports)");
  return s.text(0);
}

inline std::vector<std::string> SqliteStore::models() const {
  detail::SqliteStatement s(db_.get(), "SELECT name FROM models ORDER BY name",
                            "SqliteStore::models", file_);
  std::vector<std::string> out;
  while (s.step("listing models")) out.push_back(s.text(0));
  return out;
}

inline bool SqliteStore::contains_model(std::string_view name) const {
  constexpr const char* where = "SqliteStore::contains_model";
  detail::require_store_name(name, where, "model name");
  detail::SqliteStatement s(db_.get(), "SELECT 1 FROM models WHERE name = ?1", where, file_);
  s.bind(1, name);
  return s.step("looking up a model");
}

inline bool SqliteStore::drop_model(std::string_view name) {
  return drop_named("DELETE FROM models WHERE name = ?1", name, "SqliteStore::drop_model",
                    "model name", "dropping a model");
}

}  // namespace duet
