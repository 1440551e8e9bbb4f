#include "mrtmp/common/journal.h"

#include <unistd.h>

#include <fstream>

#include <gtest/gtest.h>

#include "mrtmp/common/error.h"

namespace mrtmp {
namespace {

std::string TempPath(const std::string& name) {
  return ::testing::TempDir() + "/journal_" + std::to_string(::getpid()) + "_" + name;
}

TEST(JournalTest, RecordsComeBackInOrderAcrossReopens) {
  const std::string path = TempPath("order");
  std::filesystem::remove(path);
  EXPECT_TRUE(Journal::Read(path).records.empty()) << "no file: no records";
  {
    Journal j(path);
    j.Append({{"n", 1}});
    j.Append({{"n", 2}});
  }
  {
    Journal j(path);  // a restarted process appends after what is there
    j.Append({{"n", 3}});
  }
  const auto records = Journal::Read(path).records;
  ASSERT_EQ(records.size(), 3u);
  for (int i = 0; i < 3; ++i) EXPECT_EQ(records[i]["n"], i + 1);
}

// A write cut off by a kill leaves a partial last line: reading stops before it, and says so.
TEST(JournalTest, ACutOffLastLineIsDroppedWithAWarning) {
  const std::string path = TempPath("cut");
  std::filesystem::remove(path);
  {
    Journal j(path);
    j.Append({{"n", 1}});
  }
  std::ofstream(path, std::ios::app) << "{\"n\": 2, \"half";
  const auto [records, warning] = Journal::Read(path);
  ASSERT_EQ(records.size(), 1u);
  EXPECT_NE(warning.find("line 2 is cut off"), std::string::npos) << warning;
  // The next process goes on after the last complete record, not after the fragment.
  {
    Journal j(path);
    j.Append({{"n", 3}});
  }
  const auto again = Journal::Read(path);
  ASSERT_EQ(again.records.size(), 2u);
  EXPECT_EQ(again.records[1]["n"], 3);
  EXPECT_EQ(again.warning, "") << "every line complete now";
}

TEST(JournalTest, AnUnwritablePlaceIsAConfigErrorNamingIt) {
  try {
    Journal j("/nonexistent/dir/x.journal");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.source(), "/nonexistent/dir/x.journal");
    EXPECT_NE(std::string(e.what()).find("cannot open the journal"), std::string::npos);
  }
}

}  // namespace
}  // namespace mrtmp
