#include "mrtmp/common/domain_lock.h"

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <optional>
#include <string>

namespace mrtmp {
namespace {

constexpr int kDomain = 7;

// Each test takes its lock files from a directory of its own.
class ParticipantIdLockTest : public ::testing::Test {
 protected:
  void SetUp() override {
    if (const char* env = std::getenv("MRTMP_LOCK_DIR")) saved_dir_ = env;
    std::string pattern = (std::filesystem::temp_directory_path() / "mrtmp-ids-XXXXXX").string();
    ASSERT_NE(::mkdtemp(pattern.data()), nullptr);
    dir_ = pattern;
    ::setenv("MRTMP_LOCK_DIR", dir_.c_str(), 1);
  }
  void TearDown() override {
    if (saved_dir_) {
      ::setenv("MRTMP_LOCK_DIR", saved_dir_->c_str(), 1);
    } else {
      ::unsetenv("MRTMP_LOCK_DIR");
    }
    std::filesystem::remove_all(dir_);
  }

  // What a participant that crashes leaves: a child process takes an id and dies without
  // releasing it.
  static void CrashHolding(int expected_id) {
    const pid_t child = ::fork();
    ASSERT_GE(child, 0);
    if (child == 0) {
      auto lock = ParticipantIdLock::Acquire(kDomain, 8);
      ::_exit(lock && lock->id() == expected_id ? 0 : 1);
    }
    int status = 0;
    ASSERT_EQ(::waitpid(child, &status, 0), child);
    ASSERT_TRUE(WIFEXITED(status));
    ASSERT_EQ(WEXITSTATUS(status), 0) << "the child did not get id " << expected_id;
  }

  std::string dir_;
  std::optional<std::string> saved_dir_;
};

TEST_F(ParticipantIdLockTest, HoldersGetTheLowestDistinctIdsAndAReleasedIdComesBackAtOnce) {
  auto a = ParticipantIdLock::Acquire(kDomain, 8);
  auto b = ParticipantIdLock::Acquire(kDomain, 8);
  ASSERT_TRUE(a && b);
  EXPECT_EQ(a->id(), 0);
  EXPECT_EQ(b->id(), 1);
  a.reset();
  auto c = ParticipantIdLock::Acquire(kDomain, 8);
  ASSERT_TRUE(c);
  EXPECT_EQ(c->id(), 0);
  // Another domain has ids of its own.
  auto other = ParticipantIdLock::Acquire(kDomain + 1, 8);
  ASSERT_TRUE(other);
  EXPECT_EQ(other->id(), 0);
}

TEST_F(ParticipantIdLockTest, AnIdLeftByACrashIsNotGivenAgainWhileTheDomainHasHolders) {
  auto survivor = ParticipantIdLock::Acquire(kDomain, 8);
  ASSERT_TRUE(survivor);
  ASSERT_EQ(survivor->id(), 0);
  CrashHolding(1);
  // The restarted process: the survivor may still write into id 1's old port.
  auto restarted = ParticipantIdLock::Acquire(kDomain, 8);
  ASSERT_TRUE(restarted);
  EXPECT_EQ(restarted->id(), 2);
  CrashHolding(3);
  auto another = ParticipantIdLock::Acquire(kDomain, 8);
  ASSERT_TRUE(another);
  EXPECT_EQ(another->id(), 4);
}

TEST_F(ParticipantIdLockTest, IdsLeftByCrashesComeBackOnceNobodyOfTheDomainIsAlive) {
  CrashHolding(0);
  {
    auto holder = ParticipantIdLock::Acquire(kDomain, 8);
    ASSERT_TRUE(holder);
    // Nobody was alive: the crashed id is the lowest free one again.
    EXPECT_EQ(holder->id(), 0);
    CrashHolding(1);
  }
  auto first = ParticipantIdLock::Acquire(kDomain, 8);
  auto second = ParticipantIdLock::Acquire(kDomain, 8);
  ASSERT_TRUE(first && second);
  EXPECT_EQ(first->id(), 0);
  EXPECT_EQ(second->id(), 1);
}

TEST_F(ParticipantIdLockTest, AMovedLockIsReleasedOnceByItsLastOwner) {
  auto a = ParticipantIdLock::Acquire(kDomain, 8);
  ASSERT_TRUE(a);
  ParticipantIdLock moved = std::move(*a);
  a.reset();  // the moved-from lock releases nothing
  auto b = ParticipantIdLock::Acquire(kDomain, 8);
  ASSERT_TRUE(b);
  EXPECT_EQ(moved.id(), 0);
  EXPECT_EQ(b->id(), 1);
  moved = std::move(*b);  // releases id 0, holds id 1
  b.reset();
  auto c = ParticipantIdLock::Acquire(kDomain, 8);
  ASSERT_TRUE(c);
  EXPECT_EQ(c->id(), 0);
  EXPECT_EQ(moved.id(), 1);
  auto d = ParticipantIdLock::Acquire(kDomain, 8);
  ASSERT_TRUE(d);
  EXPECT_EQ(d->id(), 2);
}

TEST_F(ParticipantIdLockTest, NothingWhenEveryIdIsTakenOrTheDirectoryIsMissing) {
  auto a = ParticipantIdLock::Acquire(kDomain, 2);
  auto b = ParticipantIdLock::Acquire(kDomain, 2);
  ASSERT_TRUE(a && b);
  EXPECT_FALSE(ParticipantIdLock::Acquire(kDomain, 2));
  ::setenv("MRTMP_LOCK_DIR", (dir_ + "/missing").c_str(), 1);
  EXPECT_FALSE(ParticipantIdLock::Acquire(kDomain, 2));
}

TEST(DomainLockTest, ParallelHoldersGetDistinctIdsAndFreedIdsComeBack) {
  int first_id = -1;
  {
    DomainLock a = DomainLock::Acquire(200, 232);
    DomainLock b = DomainLock::Acquire(200, 232);
    EXPECT_NE(a.id(), b.id());
    first_id = a.id();
  }
  EXPECT_EQ(DomainLock::Acquire(first_id, first_id).id(), first_id);
}

}  // namespace
}  // namespace mrtmp
