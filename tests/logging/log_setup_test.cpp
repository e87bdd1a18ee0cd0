// The log file rotates by size and keeps max-files files; "{program}" names each daemon's file.
#include <gtest/gtest.h>

#include <spdlog/spdlog.h>

#include <string>

#include "core/config/config.h"
#include "core/error/error.h"
#include "core/logging/log_setup.h"
#include "tests/testing/testing.h"

namespace divitor::logging {
namespace {

namespace fs = std::filesystem;

TEST(LogSetup, TheFileRotatesBySizeAndKeepsMaxFiles) {
  testing::TempDir dir("divitor-log");
  config::LogConfig log;
  log.file = dir / "{program}.log";
  log.maxFileSize = 64 << 10;
  log.maxFiles = 3;
  setupLogging(log, "divitor-test");
  const std::string line(200, 'x');
  for (int i = 0; i < 2000; ++i) spdlog::info("line={} {}", i, line);  // ~430 KiB
  spdlog::default_logger()->flush();
  const fs::path file = dir / "divitor-test.log";
  ASSERT_TRUE(fs::exists(file));
  EXPECT_TRUE(fs::exists(dir / "divitor-test.1.log"));
  EXPECT_TRUE(fs::exists(dir / "divitor-test.2.log"));
  EXPECT_FALSE(fs::exists(dir / "divitor-test.3.log")) << "more than max-files kept";
  for (const fs::path& f : {file, dir / "divitor-test.1.log", dir / "divitor-test.2.log"})
    EXPECT_LE(fs::file_size(f), 64u << 10) << f;
  EXPECT_NE(testing::readFile(file).find("line=1999 "), std::string::npos);

  // reopenLogFile after the file was moved away: a new file at the configured path.
  fs::rename(file, dir / "moved.log");
  reopenLogFile();
  spdlog::info("after reopen");
  spdlog::default_logger()->flush();
  EXPECT_NE(testing::readFile(file).find("after reopen"), std::string::npos);
  EXPECT_EQ(testing::readFile(dir / "moved.log").find("after reopen"), std::string::npos);
  setupLogging(config::LogConfig{}, "divitor-test");  // console only again
}

TEST(LogSetup, OneFileForEachMaxFilesOneNeverRotatesAway) {
  testing::TempDir dir("divitor-log");
  config::LogConfig log;
  log.file = dir / "d.log";
  log.maxFileSize = 64 << 10;
  log.maxFiles = 1;
  setupLogging(log, "divitor-test");
  for (int i = 0; i < 1000; ++i) spdlog::info("line={} {}", i, std::string(200, 'y'));
  spdlog::default_logger()->flush();
  EXPECT_LE(fs::file_size(dir / "d.log"), 64u << 10);
  EXPECT_FALSE(fs::exists(dir / "d.1.log"));
  setupLogging(config::LogConfig{}, "divitor-test");
}

TEST(LogSetup, ProgramPlaceholderAndUnopenableFile) {
  config::LogConfig log;
  log.file = "/var/log/divitor/{program}.log";
  EXPECT_EQ(logFileFor(log, "divitor-scp"), "/var/log/divitor/divitor-scp.log");
  log.file = "/tmp/plain.log";
  EXPECT_EQ(logFileFor(log, "divitor-scp"), "/tmp/plain.log");
  log.file = "/proc/no/such/dir/x.log";
  EXPECT_THROW(setupLogging(log, "divitor-test"), Error);
}

TEST(LogSetup, JournalOnlyWhenJournalStreamNamesStderr) {
  ::unsetenv("JOURNAL_STREAM");
  EXPECT_FALSE(stderrIsJournal());
  ::setenv("JOURNAL_STREAM", "1:2", 1);
  EXPECT_FALSE(stderrIsJournal()) << "another stream than ours";
  ::setenv("JOURNAL_STREAM", "garbage", 1);
  EXPECT_FALSE(stderrIsJournal());
  ::unsetenv("JOURNAL_STREAM");
}

}  // namespace
}  // namespace divitor::logging
