// log.ttlog: records survive truncation and corruption; the reader says what it lost.
#include "engine/recorder.h"

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

namespace ttsim {
namespace {

proto::LogRecord trial(std::uint32_t i) {
  proto::LogRecord r;
  r.mutable_trial()->set_index(i);
  r.mutable_trial()->set_phase("main");
  r.mutable_trial()->set_landing_error_m(0.1 * i);
  r.mutable_trial()->set_digest(std::string(32, static_cast<char>('a' + i)));
  return r;
}

std::string writeLog(const std::string& path, int n, std::vector<std::uint64_t>* ends) {
  auto w = LogWriter::create(path);
  proto::LogRecord m;
  m.mutable_manifest()->set_seed(3);
  w.append(m);
  ends->push_back(w.size());
  for (int i = 0; i < n; ++i) {
    w.append(trial(i));
    ends->push_back(w.size());
  }
  std::ifstream in(path, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

TEST(Log, IntactLogReadsBackEveryRecord) {
  std::vector<std::uint64_t> ends;
  const std::string bytes = writeLog(testing::TempDir() + "/intact.ttlog", 10, &ends);
  const auto r = readLogBytes(bytes);
  ASSERT_EQ(r.records.size(), 11u);
  EXPECT_TRUE(r.records[0].has_manifest());
  for (int i = 0; i < 10; ++i) EXPECT_EQ(r.records[i + 1].trial().index(), static_cast<unsigned>(i));
  EXPECT_EQ(r.bytes_lost, 0u);
  EXPECT_FALSE(r.truncated_tail);
  EXPECT_EQ(r.valid_prefix_bytes, bytes.size());
}

TEST(Log, TruncationAtEveryByteLosesOnlyTheLastIncompleteRecord) {
  std::vector<std::uint64_t> ends;
  const std::string bytes = writeLog(testing::TempDir() + "/trunc.ttlog", 4, &ends);
  for (std::size_t cut = ends.front(); cut <= bytes.size(); ++cut) {
    const auto r = readLogBytes(bytes.substr(0, cut));
    // Complete records are those whose end is within the cut.
    std::size_t complete = 0;
    for (auto e : ends) complete += e <= cut;
    ASSERT_EQ(r.records.size(), complete) << "cut at " << cut;
    const bool at_boundary = std::find(ends.begin(), ends.end(), cut) != ends.end();
    EXPECT_EQ(r.truncated_tail, !at_boundary) << cut;
    EXPECT_EQ(r.corrupt_records, 0u) << cut;
    EXPECT_EQ(r.valid_prefix_bytes, ends[complete - 1]) << cut;
  }
}

TEST(Log, ACorruptRecordIsSkippedAndReportedTheRestRecovered) {
  std::vector<std::uint64_t> ends;
  std::string bytes = writeLog(testing::TempDir() + "/corrupt.ttlog", 6, &ends);
  // Flip a payload byte inside trial 2 (record 3): its CRC fails.
  bytes[ends[2] + 8] ^= 0x40;
  const auto r = readLogBytes(bytes);
  EXPECT_EQ(r.corrupt_records, 1u);
  ASSERT_EQ(r.records.size(), 6u);  // manifest + trials 0,1,3,4,5
  EXPECT_EQ(r.records[3].trial().index(), 3u);
  EXPECT_EQ(r.valid_prefix_bytes, ends[2]);
  EXPECT_EQ(r.bytes_lost, ends[3] - ends[2]);
  EXPECT_NE(r.report().find("1 corrupt records skipped"), std::string::npos);
}

TEST(Log, GarbageBetweenRecordsAndABadHeaderAreSurvived) {
  std::vector<std::uint64_t> ends;
  std::string bytes = writeLog(testing::TempDir() + "/garbage.ttlog", 3, &ends);
  bytes.insert(ends[1], "\x01\x02garbage\xff");
  bytes[0] = 'X';
  const auto r = readLogBytes(bytes);
  EXPECT_TRUE(r.bad_magic);
  EXPECT_EQ(r.records.size(), 4u);
  EXPECT_EQ(r.valid_prefix_bytes, 0u);
}

TEST(Log, ResumeTruncatesToTheCheckpointAndAppends) {
  const std::string path = testing::TempDir() + "/resume.ttlog";
  std::vector<std::uint64_t> ends;
  writeLog(path, 5, &ends);
  {
    auto w = LogWriter::resume(path, ends[3]);  // keep manifest + trials 0..2
    w.append(trial(3));
  }
  std::ifstream in(path, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  const auto r = readLogBytes(ss.str());
  ASSERT_EQ(r.records.size(), 5u);
  EXPECT_EQ(r.records.back().trial().index(), 3u);
  EXPECT_EQ(r.bytes_lost, 0u);
}

}  // namespace
}  // namespace ttsim
