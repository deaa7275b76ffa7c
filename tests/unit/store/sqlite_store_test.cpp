#include <duet/store/sqlite_store.hpp>

#include <duet/data/arm_mirroring.hpp>
#include <duet/expand/knn_expander.hpp>
#include <duet/map/linear.hpp>
#include <duet/model/interaction_model.hpp>
#include <duet/reduce/pca.hpp>

#include <support/support.hpp>

#include <sqlite3.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <string>
#include <type_traits>
#include <vector>

namespace sqlite_store_test {
namespace {

namespace fs = std::filesystem;

static_assert(!std::is_copy_constructible_v<duet::SqliteStore>);
static_assert(std::is_nothrow_move_constructible_v<duet::SqliteStore>);
static_assert(std::is_nothrow_move_assignable_v<duet::SqliteStore>);

/// Same shape and the same bits in every entry (so -0.0 ≠ 0.0 and denormals must survive).
bool same_bits(const duet::Matrix& a, const duet::Matrix& b) {
  return a.rows() == b.rows() && a.cols() == b.cols() &&
         std::memcmp(a.data(), b.data(), sizeof(double) * static_cast<std::size_t>(a.size())) == 0;
}

void expect_same(const duet::Behavior& got, const duet::Behavior& want) {
  EXPECT_EQ(got.name, want.name);
  EXPECT_EQ(got.type, want.type);
  EXPECT_TRUE(same_bits(got.motion.frames, want.motion.frames)) << want.name;
  EXPECT_EQ(std::memcmp(&got.motion.frame_period, &want.motion.frame_period, sizeof(double)), 0);
  EXPECT_EQ(got.motion.channels, want.motion.channels);
  EXPECT_EQ(got.motion.layout, want.motion.layout);
  ASSERT_EQ(got.pelvis_positions.has_value(), want.pelvis_positions.has_value());
  if (want.pelvis_positions) {
    EXPECT_TRUE(same_bits(*got.pelvis_positions, *want.pelvis_positions));
  }
  ASSERT_EQ(got.pelvis_rotations.has_value(), want.pelvis_rotations.has_value());
  if (want.pelvis_rotations) {
    EXPECT_TRUE(same_bits(*got.pelvis_rotations, *want.pelvis_rotations));
  }
}

/// A behavior of D channels and T frames of seeded normal draws, unnamed channels.
duet::Behavior behavior(std::string name, duet::Index d, duet::Index t, std::uint64_t seed) {
  duet::Behavior b;
  b.name = std::move(name);
  b.motion.frames = support::normal(d, t, seed);
  b.motion.frame_period = 1.0 / 30.0;
  return b;
}

/// Runs SQL on the file through a plain connection (to set up corrupt or foreign files).
void raw_exec(const fs::path& path, const std::string& sql) {
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(path.string().c_str(), &db), SQLITE_OK);
  char* error = nullptr;
  const int code = sqlite3_exec(db, sql.c_str(), nullptr, nullptr, &error);
  const std::string text = error != nullptr ? error : "";
  sqlite3_free(error);
  sqlite3_close(db);
  ASSERT_EQ(code, SQLITE_OK) << text;
}

/// `PRAGMA integrity_check` through a plain connection: "ok" for a consistent file.
std::string integrity(const fs::path& path) {
  sqlite3* db = nullptr;
  if (sqlite3_open_v2(path.string().c_str(), &db, SQLITE_OPEN_READWRITE, nullptr) != SQLITE_OK) {
    sqlite3_close(db);
    return "cannot open";
  }
  sqlite3_stmt* s = nullptr;
  std::string out;
  sqlite3_prepare_v2(db, "PRAGMA integrity_check", -1, &s, nullptr);
  while (sqlite3_step(s) == SQLITE_ROW)
    out += reinterpret_cast<const char*>(sqlite3_column_text(s, 0));
  sqlite3_finalize(s);
  sqlite3_close(db);
  return out;
}

/// The page cache of a connection with default settings, in bytes (`PRAGMA cache_size` is
/// in KiB when negative, in pages when positive).
duet::Index cache_bytes(const fs::path& path) {
  sqlite3* db = nullptr;
  sqlite3_open(path.string().c_str(), &db);
  sqlite3_stmt* s = nullptr;
  sqlite3_prepare_v2(db, "PRAGMA cache_size", -1, &s, nullptr);
  duet::Index size = sqlite3_step(s) == SQLITE_ROW ? sqlite3_column_int64(s, 0) : 0;
  sqlite3_finalize(s);
  sqlite3_prepare_v2(db, "PRAGMA page_size", -1, &s, nullptr);
  const duet::Index page = sqlite3_step(s) == SQLITE_ROW ? sqlite3_column_int64(s, 0) : 4096;
  sqlite3_finalize(s);
  sqlite3_close(db);
  return size < 0 ? -1024 * size : size * page;
}

std::vector<std::string> names(const std::vector<duet::BehaviorInfo>& infos) {
  std::vector<std::string> out;
  for (const duet::BehaviorInfo& i : infos) out.push_back(i.name);
  return out;
}

class SqliteStoreTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("duet_store_test_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path file(const std::string& name = "store.sqlite") const { return dir_ / name; }

  fs::path dir_;
};

TEST_F(SqliteStoreTest, BehaviorsRoundTripBitForBit) {
  duet::Behavior full = behavior("wave", 6, 40, 1);
  full.type = duet::BehaviorType::RobotJoints;
  full.motion.layout = duet::ChannelLayout::XyzTriples;
  full.motion.channels = {"a.x", "a.y", "a.z", "b.x", "b.y", "Tänzer 舞"};
  full.motion.frame_period = 0.1;  // not exact in binary: the stored bits must be the same
  // Values a text format or a float conversion would damage.
  full.motion.frames(0, 0) = -0.0;
  full.motion.frames(1, 0) = std::numeric_limits<double>::denorm_min();
  full.motion.frames(2, 0) = std::numeric_limits<double>::max();
  full.motion.frames(3, 0) = std::numeric_limits<double>::lowest();
  full.motion.frames(4, 0) = 1.0 + std::numeric_limits<double>::epsilon();
  full.pelvis_positions = support::normal(3, 40, 2);
  full.pelvis_rotations = support::normal(4, 40, 3);  // quaternion rows are allowed
  duet::Behavior plain = behavior("plain", 1, 1, 4);    // the smallest behavior: 1×1
  duet::Behavior euler = behavior("euler", 2, 5, 5);
  euler.pelvis_rotations = support::normal(3, 5, 6);  // rotations without positions

  {
    duet::SqliteStore store = duet::SqliteStore::open(file());
    for (const duet::Behavior* b : {&full, &plain, &euler}) store.push(*b);
    expect_same(store.get("wave"), full);
  }
  // A fresh connection reads the file, not a cache.
  const duet::SqliteStore store = duet::SqliteStore::open(file(), {.read_only = true});
  expect_same(store.get("wave"), full);
  expect_same(store.get("plain"), plain);
  expect_same(store.get("euler"), euler);
  EXPECT_EQ(integrity(file()), "ok");
}

TEST_F(SqliteStoreTest, ListsSortedContainsAndDrops) {
  duet::SqliteStore store = duet::SqliteStore::open(file());
  EXPECT_TRUE(store.list().empty());
  store.push(behavior("b", 2, 7, 1));
  duet::Behavior a = behavior("a", 3, 4, 2);
  a.type = duet::BehaviorType::RobotJoints;
  store.push(a);
  store.push(behavior("C", 1, 2, 3));
  const std::vector<duet::BehaviorInfo> infos = store.list();
  // Bytewise order, as std::string compares: 'C' (0x43) sorts before 'a' (0x61).
  EXPECT_EQ(names(infos), (std::vector<std::string>{"C", "a", "b"}));
  ASSERT_EQ(infos.size(), 3u);
  EXPECT_EQ(infos[1].type, duet::BehaviorType::RobotJoints);
  EXPECT_EQ(infos[1].channels, 3);
  EXPECT_EQ(infos[1].frames, 4);
  EXPECT_EQ(infos[1].frame_period, 1.0 / 30.0);
  EXPECT_EQ(infos[2].type, duet::BehaviorType::HumanMotion);
  EXPECT_TRUE(store.contains("a"));
  EXPECT_FALSE(store.contains("A"));
  EXPECT_TRUE(store.drop("a"));
  EXPECT_FALSE(store.drop("a"));
  EXPECT_FALSE(store.contains("a"));
  EXPECT_EQ(names(store.list()), (std::vector<std::string>{"C", "b"}));
  EXPECT_TRUE(support::throws_with([&] { (void)store.get("a"); },
                                   {"SqliteStore::get", "no behavior named 'a'",
                                    file().string()}));
}

TEST_F(SqliteStoreTest, ModelsRoundTripAsOpaqueBytes) {
  std::vector<std::uint8_t> bytes(1000);
  for (std::size_t i = 0; i < bytes.size(); ++i) bytes[i] = static_cast<std::uint8_t>(i * 7);
  const std::vector<std::uint8_t> other = {0, 0, 0};  // NUL bytes are data, not terminators
  {
    duet::SqliteStore store = duet::SqliteStore::open(file());
    store.push_model("mirror", "InteractionModel<Pca,Windowed<Linear>,KnnExpander>", bytes);
    store.push_model("defense", "sig", other);
    EXPECT_TRUE(support::throws_with([&] { store.push_model("mirror", "sig", other); },
                                     {"model named 'mirror' is already in"}));
  }
  duet::SqliteStore store = duet::SqliteStore::open(file());
  EXPECT_EQ(store.models(), (std::vector<std::string>{"defense", "mirror"}));
  EXPECT_EQ(store.model_bytes("mirror"), bytes);  // the refused push changed nothing
  EXPECT_EQ(store.model_signature("mirror"), "InteractionModel<Pca,Windowed<Linear>,KnnExpander>");
  EXPECT_EQ(store.model_bytes("defense"), other);
  store.push_model("mirror", "v2", other, duet::OnDuplicate::Replace);
  EXPECT_EQ(store.model_bytes("mirror"), other);
  EXPECT_EQ(store.model_signature("mirror"), "v2");
  EXPECT_TRUE(store.contains_model("mirror"));
  EXPECT_TRUE(store.drop_model("mirror"));
  EXPECT_FALSE(store.drop_model("mirror"));
  EXPECT_FALSE(store.contains_model("mirror"));
  EXPECT_TRUE(support::throws_with([&] { (void)store.model_bytes("mirror"); },
                                   {"SqliteStore::model_bytes", "no model named 'mirror'"}));
  EXPECT_TRUE(support::throws_with([&] { store.push_model("empty", "sig", {}); },
                                   {"model 'empty' has no bytes"}));
  // Behaviors and models are separate name spaces.
  EXPECT_FALSE(store.contains("defense"));
}

TEST_F(SqliteStoreTest, NamesAreOnlyNames) {
  const std::vector<std::string> evil = {
      "x'); DROP TABLE behaviors;--", "Robert'); DROP TABLE models;--", "\"quoted\" name",
      "%", "_", "' OR '1'='1", "a;b", "name\nwith\nnewlines"};
  duet::SqliteStore store = duet::SqliteStore::open(file());
  store.push(behavior("keep", 2, 3, 1));
  store.push_model("keep", "sig", std::vector<std::uint8_t>{1, 2, 3});
  std::uint64_t seed = 10;
  for (const std::string& name : evil) {
    duet::Behavior b = behavior(name, 2, 3, seed++);
    b.motion.channels = {name, name + "'"};
    store.push(b);
    expect_same(store.get(name), b);
    EXPECT_TRUE(store.contains(name));
    store.push_model(name, name, std::vector<std::uint8_t>{4});
    EXPECT_TRUE(store.contains_model(name));
  }
  // Spliced into SQL text, this name would match every row.
  EXPECT_FALSE(store.contains("nobody' OR '1'='1"));
  EXPECT_FALSE(store.contains_model("nobody' OR '1'='1"));
  EXPECT_FALSE(store.drop("nobody' OR '1'='1"));
  std::vector<std::string> want = evil;
  want.push_back("keep");
  std::sort(want.begin(), want.end());
  EXPECT_EQ(names(store.list()), want);
  EXPECT_EQ(store.models(), want);
  // LIKE wildcards match only themselves; "x" is not any of the names.
  EXPECT_TRUE(store.drop("%"));
  EXPECT_TRUE(store.drop_model("_"));
  EXPECT_FALSE(store.contains("x"));
  EXPECT_TRUE(store.contains("keep"));
  EXPECT_EQ(store.list().size(), want.size() - 1);
  EXPECT_EQ(store.models().size(), want.size() - 1);
  EXPECT_EQ(store.model_signature("x'); DROP TABLE behaviors;--"), "x'); DROP TABLE behaviors;--");
  EXPECT_EQ(integrity(file()), "ok");
}

TEST_F(SqliteStoreTest, RejectsBadBehaviorsBeforeWriting) {
  duet::SqliteStore store = duet::SqliteStore::open(file());
  const auto rejects = [&](const duet::Behavior& b, std::initializer_list<std::string> parts) {
    EXPECT_TRUE(support::throws_with([&] { store.push(b); }, parts));
  };
  duet::Behavior b = behavior("", 2, 5, 1);
  rejects(b, {"SqliteStore::push", "Behavior::name is empty"});
  b.name = std::string("a\0b", 3);
  rejects(b, {"Behavior::name holds a NUL byte at position 1"});
  b = behavior("nan", 2, 5, 1);
  b.motion.frames(1, 3) = std::numeric_limits<double>::quiet_NaN();
  rejects(b, {"Behavior::motion holds NaN or Inf in frame 3"});
  b = behavior("names", 2, 5, 1);
  b.motion.channels = {"only one"};
  rejects(b, {"Behavior::motion names 1 channels (expected 2"});
  b.motion.channels = {"a", std::string("b\0", 2)};
  rejects(b, {"Behavior::motion.channels[1] holds a NUL byte"});
  b = behavior("period", 2, 5, 1);
  b.motion.frame_period = 0.0;
  rejects(b, {"frame period 0 s"});
  b = behavior("pelvis", 2, 5, 1);
  b.pelvis_positions = duet::Matrix::Zero(4, 5);
  rejects(b, {"Behavior::pelvis_positions is 4×5 (expected 3 rows and 5 columns"});
  b.pelvis_positions.reset();
  b.pelvis_rotations = duet::Matrix::Zero(4, 4);
  rejects(b, {"Behavior::pelvis_rotations is 4×4 (expected 3 or 4 rows and 5 columns"});
  b.pelvis_rotations = duet::Matrix::Zero(3, 5);
  (*b.pelvis_rotations)(2, 4) = std::numeric_limits<double>::infinity();
  rejects(b, {"Behavior::pelvis_rotations holds NaN or Inf in frame 4"});
  b = behavior("empty", 2, 0, 1);
  rejects(b, {"Behavior::motion is empty"});
  EXPECT_TRUE(store.list().empty());
  EXPECT_TRUE(support::throws_with([&] { (void)store.get(""); }, {"behavior name is empty"}));
  EXPECT_TRUE(support::throws_with(
      [&] { (void)duet::SqliteStore::open(file(), {.busy_timeout = std::chrono::milliseconds(-1)}); },
      {"SqliteStoreOptions::busy_timeout is -1 ms"}));
}

TEST_F(SqliteStoreTest, AFailedPushLeavesNothing) {
  duet::SqliteStore store = duet::SqliteStore::open(file());
  duet::Behavior original = behavior("take", 3, 20, 1);
  original.motion.channels = {"x", "y", "z"};
  store.push(original);
  duet::Behavior next = behavior("next", 3, 20, 2);
  next.motion.channels = {"u", "v", "w"};
  next.pelvis_positions = support::normal(3, 20, 3);

  for (duet::PushStage fail_at : {duet::PushStage::Behavior, duet::PushStage::Channels}) {
    int calls = 0;
    store.set_push_hook([&](duet::PushStage stage) {
      ++calls;
      if (stage == fail_at) throw std::runtime_error("injected failure");
    });
    EXPECT_THROW(store.push(next), std::runtime_error);
    // Behavior fails at the first call, Channels at the second (after 3 channel inserts).
    EXPECT_EQ(calls, fail_at == duet::PushStage::Behavior ? 1 : 2);
    EXPECT_FALSE(store.contains("next"));
    // Replacing is one transaction too: the failed replace keeps the original.
    duet::Behavior replacement = next;
    replacement.name = "take";
    EXPECT_THROW(store.push(replacement, duet::OnDuplicate::Replace), std::runtime_error);
    expect_same(store.get("take"), original);
  }
  store.set_push_hook({});
  // No channel row of the failed pushes was left behind (they would be orphans or duplicates).
  EXPECT_NO_THROW(store.push(next));
  expect_same(store.get("next"), next);
  // A duplicate name is refused by the UNIQUE constraint inside the transaction.
  EXPECT_TRUE(support::throws_with([&] { store.push(behavior("take", 1, 1, 9)); },
                                   {"a behavior named 'take' is already in", file().string(),
                                    "OnDuplicate::Replace"}));
  expect_same(store.get("take"), original);
  store.push(next, duet::OnDuplicate::Replace);  // replacing a name with itself
  expect_same(store.get("next"), next);
  EXPECT_EQ(names(store.list()), (std::vector<std::string>{"next", "take"}));
  EXPECT_EQ(integrity(file()), "ok");
}

TEST_F(SqliteStoreTest, ALockedFileIsAStoreErrorAndReadersSeeNoHalfPush) {
  duet::SqliteStore writer = duet::SqliteStore::open(file());
  duet::SqliteStore other = duet::SqliteStore::open(file(), {.busy_timeout = std::chrono::milliseconds(20)});
  bool checked = false;
  writer.set_push_hook([&](duet::PushStage stage) {
    if (stage != duet::PushStage::Channels) return;
    checked = true;
    // Inside the writer's transaction: the other connection sees nothing of it yet...
    EXPECT_FALSE(other.contains("big"));
    // ...and cannot write while the writer holds the lock.
    EXPECT_TRUE(support::throws_with<duet::StoreError>(
        [&] { other.push(behavior("other", 1, 1, 2)); },
        {"SqliteStore::push", file().string(), "database is locked"}));
  });
  duet::Behavior big = behavior("big", 4, 100, 1);
  big.motion.channels = {"a", "b", "c", "d"};
  writer.push(big);
  EXPECT_TRUE(checked);
  expect_same(other.get("big"), big);
  EXPECT_FALSE(other.contains("other"));
}

TEST_F(SqliteStoreTest, AKilledWriterLeavesWholeBehaviorsOrNothing) {
  const duet::Behavior before = behavior("before", 5, 50, 1);
  {
    duet::SqliteStore store = duet::SqliteStore::open(file());
    store.push(before);
  }
  std::ifstream snapshot_in(file(), std::ios::binary);
  const std::string snapshot((std::istreambuf_iterator<char>(snapshot_in)), {});
  snapshot_in.close();
  // Frames of twice the page cache's size (Debian's default: 2000 KiB, so 3.2 MB, 10 000
  // frames): the child must spill pages into the main file before COMMIT, so the kill leaves
  // a torn file and a hot journal that the next reader has to roll back.
  const duet::Index frames = std::max<duet::Index>(10000, 2 * cache_bytes(file()) / (40 * 8));
  duet::Behavior big = behavior("big", 40, frames, 2);
  big.motion.channels.assign(40, "channel");

  int pipe_fds[2];
  ASSERT_EQ(::pipe(pipe_fds), 0);
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    // The child never returns into GoogleTest.
    ::close(pipe_fds[0]);
    int code = 0;
    try {
      duet::SqliteStore store = duet::SqliteStore::open(file());
      store.push(behavior("small", 2, 3, 3));  // committed before the kill
      store.set_push_hook([&](duet::PushStage stage) {
        if (stage != duet::PushStage::Channels) return;
        const char ready = 'k';
        if (::write(pipe_fds[1], &ready, 1) != 1) ::_exit(4);
        for (;;) ::pause();  // inside the transaction, until SIGKILL
      });
      store.push(big);
      code = 5;  // the hook never returns
    } catch (...) {
      code = 3;
    }
    ::_exit(code);
  }
  ::close(pipe_fds[1]);
  char ready = 0;
  const ssize_t got = ::read(pipe_fds[0], &ready, 1);
  ::close(pipe_fds[0]);
  const bool inside = got == 1 && ready == 'k';
  const bool journal_was_hot = fs::exists(fs::path(file().string() + "-journal"));
  std::ifstream torn_in(file(), std::ios::binary);
  const std::string torn((std::istreambuf_iterator<char>(torn_in)), {});
  torn_in.close();
  ::kill(child, SIGKILL);
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  ASSERT_TRUE(inside) << "the child did not reach the hook (exit status " << status << ")";
  ASSERT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL);
  EXPECT_TRUE(journal_was_hot);
  EXPECT_NE(torn, snapshot);  // the spilled pages reached the main file

  duet::SqliteStore store = duet::SqliteStore::open(file());
  EXPECT_EQ(names(store.list()), (std::vector<std::string>{"before", "small"}));
  EXPECT_FALSE(fs::exists(fs::path(file().string() + "-journal")));  // rolled back
  EXPECT_EQ(integrity(file()), "ok");
  expect_same(store.get("before"), before);
  expect_same(store.get("small"), behavior("small", 2, 3, 3));
  store.push(big);  // the name is free: nothing of the killed push is left
  expect_same(store.get("big"), big);
}

TEST_F(SqliteStoreTest, RefusesOtherVersionsAndForeignFiles) {
  { duet::SqliteStore store = duet::SqliteStore::open(file()); }
  raw_exec(file(), "PRAGMA user_version = 2");
  EXPECT_TRUE(support::throws_with<duet::FormatError>(
      [&] { (void)duet::SqliteStore::open(file()); },
      {"SqliteStore::open", file().string(), "schema version 2, newer than this duet reads (expected 1)"}));
  raw_exec(file(), "PRAGMA user_version = 0");
  EXPECT_TRUE(support::throws_with<duet::FormatError>(
      [&] { (void)duet::SqliteStore::open(file()); }, {"schema version 0 (expected 1)"}));
  raw_exec(file(), "PRAGMA user_version = 1; CREATE TRIGGER t AFTER INSERT ON models BEGIN "
                   "DELETE FROM behaviors; END");
  EXPECT_TRUE(support::throws_with<duet::FormatError>(
      [&] { (void)duet::SqliteStore::open(file()); }, {"holds an unexpected trigger 't'"}));

  const fs::path foreign = file("foreign.sqlite");
  raw_exec(foreign, "CREATE TABLE behaviors (name TEXT)");
  EXPECT_TRUE(support::throws_with<duet::FormatError>(
      [&] { (void)duet::SqliteStore::open(foreign); },
      {foreign.string(), "is not a duet behavior store (application_id 0, expected 1685415284)"}));

  const fs::path text = file("notes.txt");
  std::ofstream(text) << "These are my notes, not a database. They are long enough to have a "
                         "header of one hundred bytes, so SQLite reads the magic string.\n";
  EXPECT_TRUE(support::throws_with<duet::FormatError>(
      [&] { (void)duet::SqliteStore::open(text); },
      {"SqliteStore::open", text.string(), "file is not a database"}));
  EXPECT_TRUE(support::throws_with<duet::StoreError>(
      [&] { (void)duet::SqliteStore::open(dir_ / "missing" / "store.sqlite"); },
      {"opening in '", "unable to open database file"}));
  EXPECT_TRUE(support::throws_with<duet::StoreError>(
      [&] { (void)duet::SqliteStore::open(file("absent.sqlite"), {.read_only = true}); },
      {"absent.sqlite"}));
}

TEST_F(SqliteStoreTest, CorruptRowsAreFormatErrors) {
  {
    duet::SqliteStore store = duet::SqliteStore::open(file());
    store.push(behavior("short", 2, 3, 1));
    store.push(behavior("nan", 1, 2, 2));
    duet::Behavior named = behavior("named", 2, 2, 3);
    named.motion.channels = {"a", "b"};
    store.push(named);
  }
  // Bypass the schema's CHECKs as a foreign writer could, then read through the store.
  raw_exec(file(),
           "PRAGMA ignore_check_constraints = ON;"
           "UPDATE behaviors SET data = x'00000000000000000000' WHERE name = 'short';"
           "UPDATE behaviors SET data = x'000000000000F87F000000000000F03F' WHERE name = 'nan';"
           "DELETE FROM channels WHERE position = 1;");
  const duet::SqliteStore store = duet::SqliteStore::open(file());
  EXPECT_TRUE(support::throws_with<duet::FormatError>(
      [&] { (void)store.get("short"); },
      {"SqliteStore::get: behavior 'short' in '", file().string(),
       "has 10 bytes of frames (expected 2 × 3 × 8)"}));
  // x'000000000000F87F' is the little-endian quiet NaN, in frame 0.
  EXPECT_TRUE(support::throws_with<duet::FormatError>(
      [&] { (void)store.get("nan"); }, {"behavior 'nan'", "holds NaN or Inf in frame 0 of frames"}));
  EXPECT_TRUE(support::throws_with<duet::FormatError>(
      [&] { (void)store.get("named"); }, {"names 1 of its 2 channels (expected all or none)"}));
}

using StoredModel = duet::InteractionModel<duet::Pca, duet::Linear, duet::KnnExpander>;

StoredModel learned_model() {
  StoredModel model{duet::Pca{{.dimension = 3}}, duet::Linear{}, duet::KnnExpander{}};
  model.learn(duet::arm_mirroring());
  return model;
}

TEST_F(SqliteStoreTest, LearnedModelsComeBackByTypeAndAnswerTheSame) {
  const StoredModel model = learned_model();
  {
    duet::SqliteStore store = duet::SqliteStore::open(file());
    store.push_model("mirror", model);
  }
  duet::SqliteStore store = duet::SqliteStore::open(file());
  EXPECT_EQ(store.model_signature("mirror"), duet::detail::signature<StoredModel>());
  const StoredModel loaded = store.get_model<StoredModel>("mirror");
  const duet::Recording user = duet::arm_mirroring({.seed = 7}).user;
  const duet::Matrix expected = model.respond(user).frames;
  const duet::Matrix actual = loaded.respond(user).frames;
  ASSERT_EQ(actual.size(), expected.size());
  EXPECT_EQ(std::memcmp(actual.data(), expected.data(),
                        static_cast<std::size_t>(expected.size()) * sizeof(double)), 0);
  // Asked for another type, the store names both signatures and loads nothing.
  EXPECT_TRUE(support::throws_with<duet::FormatError>(
      [&] { (void)store.get_model<duet::Pca>("mirror"); },
      {"SqliteStore::get_model", "model 'mirror'", "InteractionModel<", "(expected a Pca"}));
  // Damaged bytes under the right signature: the model loader's checksum names the model.
  std::vector<std::uint8_t> bytes = store.model_bytes("mirror");
  bytes[bytes.size() / 2] ^= 0x40;
  store.push_model("damaged", duet::detail::signature<StoredModel>(), bytes);
  EXPECT_TRUE(support::throws_with<duet::FormatError>(
      [&] { (void)store.get_model<StoredModel>("damaged"); }, {"model 'damaged'"}));
}

}  // namespace
}  // namespace sqlite_store_test
