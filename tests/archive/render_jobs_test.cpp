#include <gtest/gtest.h>

#include <atomic>
#include <set>
#include <thread>

#include "core/error/error.h"
#include "tests/archive/archive_fixture.h"

namespace divitor::archive {
namespace {

using std::chrono::milliseconds;

class JobsTest : public IndexTest {
 protected:
  void SetUp() override {
    for (const char* code : {"E1", "E2", "E3"})
      index->upsertExamForStudy({code, code, "P1", "", "20260101", std::string("1.") + (code + 1)}, 0);
  }
};

TEST_P(JobsTest, APartialExamFinishesWithAttentionOnJobAndExamUntilItIsRenderedAgain) {
  const RowId id = index->addRenderJob("E1", "spool/taken/E1.render.xml", 100);
  ASSERT_TRUE(index->claimRenderJob("host:1", 200, milliseconds(5000)));
  const std::string why = "missing occluded-model (maxillary/marks failed: found 0 marks)";
  ASSERT_TRUE(index->finishRenderJob(id, "host:1", 300, why));
  EXPECT_EQ(index->findRenderJob(id)->attention, why);
  EXPECT_EQ(index->findExam("E1")->state, ExamState::Finished);
  EXPECT_EQ(index->findExam("E1")->attention, why);
  ExamQuery finished;
  finished.state = ExamState::Finished;
  ASSERT_EQ(index->queryExams(finished).exams.size(), 1u);
  EXPECT_EQ(index->queryExams(finished).exams[0].attention, why);
  // Queued again (a corrected batch): the old attention no longer holds.
  const RowId again = index->addRenderJob("E1", "spool/taken/E1.2.render.xml", 400, "marks placed by hand");
  EXPECT_EQ(index->findRenderJob(again)->reason, "marks placed by hand");
  EXPECT_EQ(index->findExam("E1")->attention, "");
  ASSERT_TRUE(index->claimRenderJob("host:1", 500, milliseconds(5000)));
  ASSERT_TRUE(index->finishRenderJob(again, "host:1", 600));
  EXPECT_EQ(index->findExam("E1")->attention, "");
  EXPECT_EQ(index->findRenderJob(id)->attention, why) << "the first job keeps what its exam lacked";
  // Each finish published a version: when, by which job, why, and what it lacked.
  const auto versions = index->listExamVersions("E1");
  ASSERT_EQ(versions.size(), 2u);
  EXPECT_EQ(versions[0], (ExamVersion{1, id, "", why, 300}));
  EXPECT_EQ(versions[1], (ExamVersion{2, again, "marks placed by hand", "", 600}));
  EXPECT_TRUE(index->listExamVersions("E2").empty());
}

// The series tracker's render key: the same exam state queued twice (two SCP nodes
// completing an exam's two series at once) is one job, whether it is still pending,
// already running on a host or finished; another state, or no key, is a new job.
TEST_P(JobsTest, TheSameRenderKeyQueuesAnExamOnce) {
  const RowId first = index->addRenderJob("E1", "spool/pending/E1.render.xml", 100, "", "tracker:k1");
  EXPECT_EQ(openAnother()->addRenderJob("E1", "spool/pending/E1.render.xml", 101, "", "tracker:k1"), first);
  ASSERT_TRUE(index->claimRenderJob("host:1", 200, milliseconds(5000)));
  EXPECT_EQ(index->addRenderJob("E1", "spool/pending/E1.render.xml", 201, "", "tracker:k1"), first) << "running";
  EXPECT_EQ(index->findExam("E1")->state, ExamState::Rendering) << "the exam is not put back to queued";
  ASSERT_TRUE(index->finishRenderJob(first, "host:1", 300));
  EXPECT_EQ(index->addRenderJob("E1", "spool/pending/E1.render.xml", 301, "", "tracker:k1"), first) << "finished";
  EXPECT_EQ(index->findExam("E1")->state, ExamState::Finished);
  EXPECT_EQ(index->listRenderJobs(std::nullopt).size(), 1u);

  const RowId rescan = index->addRenderJob("E1", "spool/pending/E1.render.xml", 400, "", "tracker:k2");
  EXPECT_NE(rescan, first) << "a re-scan (other arrivals) renders again";
  EXPECT_EQ(index->addRenderJob("E1", "spool/taken/E1.1.render.xml", 401), rescan) << "no key: the pending job, updated";
  EXPECT_EQ(index->findRenderJob(rescan)->batchPath, "spool/taken/E1.1.render.xml");
  // A failed job does not stand for its key: the same state may be queued again.
  ASSERT_TRUE(index->claimRenderJob("host:1", 500, milliseconds(5000)));
  ASSERT_EQ(index->failRenderJob(rescan, "host:1", "bad", 501, {0, milliseconds(0)}), JobState::Failed);
  EXPECT_NE(index->addRenderJob("E1", "spool/pending/E1.render.xml", 600, "", "tracker:k2"), rescan);
}

TEST_P(JobsTest, AddClaimFinish) {
  const RowId id = index->addRenderJob("E1", "spool/pending/E1.render.xml", 100);
  EXPECT_EQ(index->findExam("E1")->state, ExamState::Queued);
  auto job = index->findRenderJob(id);
  ASSERT_TRUE(job);
  EXPECT_EQ(job->state, JobState::Pending);
  EXPECT_EQ(job->examCode, "E1");
  EXPECT_EQ(job->batchPath, "spool/pending/E1.render.xml");
  EXPECT_EQ(job->attempts, 0);
  EXPECT_EQ(job->createdAt, 100);

  const auto claimed = index->claimRenderJob("host:1", 200, milliseconds(5000));
  ASSERT_TRUE(claimed);
  EXPECT_EQ(claimed->id, id);
  EXPECT_EQ(claimed->state, JobState::Running);
  EXPECT_EQ(claimed->leaseOwner, "host:1");
  EXPECT_EQ(claimed->leaseExpiry, 5200);
  EXPECT_EQ(claimed->attempts, 1);
  EXPECT_EQ(claimed->startedAt, 200);
  EXPECT_EQ(index->findExam("E1")->state, ExamState::Rendering);
  EXPECT_FALSE(index->claimRenderJob("host:2", 200, milliseconds(5000)));  // nothing else pending

  EXPECT_FALSE(index->finishRenderJob(id, "host:2", 300));  // not the owner
  EXPECT_TRUE(index->finishRenderJob(id, "host:1", 300));
  job = index->findRenderJob(id);
  EXPECT_EQ(job->state, JobState::Finished);
  EXPECT_EQ(job->finishedAt, 300);
  EXPECT_EQ(job->leaseOwner, "");
  EXPECT_EQ(index->findExam("E1")->state, ExamState::Finished);
  EXPECT_FALSE(index->finishRenderJob(id, "host:1", 400));  // only once
  EXPECT_THROW(index->addRenderJob("NOPE", "x", 1), Error);
  EXPECT_THROW(index->claimRenderJob("", 1, milliseconds(1)), Error);
}

TEST_P(JobsTest, ClaimsInOrderAndOneJobPerPendingExam) {
  const RowId a = index->addRenderJob("E1", "a1", 1);
  const RowId again = index->addRenderJob("E1", "a2", 2);  // a new batch for the same exam replaces the pending one
  EXPECT_EQ(again, a);
  EXPECT_EQ(index->findRenderJob(a)->batchPath, "a2");
  const RowId b = index->addRenderJob("E2", "b", 3);
  EXPECT_EQ(index->claimRenderJob("w", 10, milliseconds(100))->id, a);
  EXPECT_EQ(index->claimRenderJob("w", 10, milliseconds(100))->id, b);
  EXPECT_EQ(index->listRenderJobs(std::nullopt).size(), 2u);
  EXPECT_EQ(index->listRenderJobs(JobState::Running).size(), 2u);
  EXPECT_TRUE(index->listRenderJobs(JobState::Pending).empty());
}

TEST_P(JobsTest, AnExamIsNeverRenderedTwiceAtOnce) {
  const RowId first = index->addRenderJob("E1", "a1", 1);
  ASSERT_EQ(index->claimRenderJob("w1", 10, milliseconds(1000))->id, first);
  const RowId second = index->addRenderJob("E1", "a2", 20);  // new data while rendering
  EXPECT_NE(second, first);
  EXPECT_FALSE(index->claimRenderJob("w2", 30, milliseconds(1000)));  // waits for the running one
  EXPECT_TRUE(index->finishRenderJob(first, "w1", 40));
  EXPECT_EQ(index->claimRenderJob("w2", 50, milliseconds(1000))->id, second);
}

TEST_P(JobsTest, FailRetriesWithBackoffThenFailsForGood) {
  const RowId id = index->addRenderJob("E1", "a", 0);
  const RetryPolicy policy{2, milliseconds(1000)};
  ASSERT_TRUE(index->claimRenderJob("w", 0, milliseconds(100)));
  EXPECT_EQ(index->failRenderJob(id, "w", "worker crashed (signal 11)", 10, policy), JobState::Pending);
  auto job = index->findRenderJob(id);
  EXPECT_EQ(job->notBefore, 10 + 1000);
  EXPECT_EQ(job->lastError, "worker crashed (signal 11)");
  EXPECT_EQ(index->findExam("E1")->state, ExamState::Queued);
  EXPECT_FALSE(index->claimRenderJob("w", 1009, milliseconds(100)));  // backoff
  ASSERT_TRUE(index->claimRenderJob("w", 1010, milliseconds(100)));
  EXPECT_EQ(index->failRenderJob(id, "w", "timeout", 2000, policy), JobState::Pending);
  EXPECT_EQ(index->findRenderJob(id)->notBefore, 2000 + 2000);  // doubled
  ASSERT_TRUE(index->claimRenderJob("w", 4000, milliseconds(100)));
  EXPECT_EQ(index->findRenderJob(id)->attempts, 3);
  EXPECT_EQ(index->failRenderJob(id, "w", "bad batch", 4100, policy), JobState::Failed);
  job = index->findRenderJob(id);
  EXPECT_EQ(job->state, JobState::Failed);
  EXPECT_EQ(job->lastError, "bad batch");
  EXPECT_EQ(job->finishedAt, 4100);
  EXPECT_EQ(index->findExam("E1")->state, ExamState::Failed);
  EXPECT_FALSE(index->claimRenderJob("w", 1'000'000, milliseconds(100)));
  EXPECT_FALSE(index->failRenderJob(id, "w", "again", 5000, policy));  // not running
}

TEST_P(JobsTest, NoRetriesFailsAtOnce) {
  const RowId id = index->addRenderJob("E1", "a", 0);
  ASSERT_TRUE(index->claimRenderJob("w", 0, milliseconds(100)));
  EXPECT_EQ(index->failRenderJob(id, "w", "x", 1, {0, milliseconds(1000)}), JobState::Failed);
}

TEST_P(JobsTest, HugeBackoffSaturates) {
  const RowId id = index->addRenderJob("E1", "a", 0);
  ASSERT_TRUE(index->claimRenderJob("w", 0, milliseconds(100)));
  EXPECT_EQ(index->failRenderJob(id, "w", "x", 1, {100, milliseconds::max()}),
            JobState::Pending);
  EXPECT_EQ(index->findRenderJob(id)->notBefore, std::numeric_limits<Timestamp>::max());
}

TEST_P(JobsTest, LeaseRenewalAndExpiry) {
  const RowId id = index->addRenderJob("E1", "a", 0);
  ASSERT_TRUE(index->claimRenderJob("w1", 0, milliseconds(1000)));
  EXPECT_TRUE(index->renewLease(id, "w1", 900, milliseconds(1000)));
  EXPECT_EQ(index->findRenderJob(id)->leaseExpiry, 1900);
  EXPECT_FALSE(index->renewLease(id, "w2", 900, milliseconds(1000)));
  EXPECT_EQ(index->requeueExpiredJobs(1900), 0);  // expiry is exclusive: still ours at 1900
  EXPECT_EQ(index->requeueExpiredJobs(1901), 1);
  auto job = index->findRenderJob(id);
  EXPECT_EQ(job->state, JobState::Pending);
  EXPECT_EQ(job->attempts, 0);  // the interrupted attempt does not count
  EXPECT_EQ(job->leaseOwner, "");
  EXPECT_EQ(index->findExam("E1")->state, ExamState::Queued);
  // The old owner has lost it: its late finish or renewal is refused.
  EXPECT_FALSE(index->renewLease(id, "w1", 2000, milliseconds(1000)));
  EXPECT_FALSE(index->finishRenderJob(id, "w1", 2000));
  ASSERT_TRUE(index->claimRenderJob("w2", 2000, milliseconds(1000)));
  EXPECT_TRUE(index->finishRenderJob(id, "w2", 2100));
}

TEST_P(JobsTest, RequeueJobsOfARestartedDaemon) {
  index->addRenderJob("E1", "a", 0);
  index->addRenderJob("E2", "b", 0);
  index->addRenderJob("E3", "c", 0);
  ASSERT_TRUE(index->claimRenderJob("hostA", 0, milliseconds(60000)));
  ASSERT_TRUE(index->claimRenderJob("hostA", 0, milliseconds(60000)));
  ASSERT_TRUE(index->claimRenderJob("hostB", 0, milliseconds(60000)));
  reopen();  // the daemon was killed; the jobs are still running in the index
  EXPECT_EQ(index->listRenderJobs(JobState::Running).size(), 3u);
  EXPECT_EQ(index->requeueJobsOf("hostA", 10), 2);
  EXPECT_EQ(index->listRenderJobs(JobState::Pending).size(), 2u);
  EXPECT_EQ(index->listRenderJobs(JobState::Running)[0].leaseOwner, "hostB");
}

TEST_P(JobsTest, RetryExam) {
  const RowId id = index->addRenderJob("E1", "a", 0);
  EXPECT_FALSE(index->retryExam("E1", 1));  // pending: nothing to retry
  ASSERT_TRUE(index->claimRenderJob("w", 0, milliseconds(100)));
  EXPECT_FALSE(index->retryExam("E1", 1));  // running
  index->failRenderJob(id, "w", "x", 1, {0, milliseconds(0)});
  EXPECT_TRUE(index->retryExam("E1", 2));
  auto job = index->findRenderJob(id);
  EXPECT_EQ(job->state, JobState::Pending);
  EXPECT_EQ(job->attempts, 0);
  EXPECT_EQ(job->notBefore, 0);
  EXPECT_EQ(index->findExam("E1")->state, ExamState::Queued);
  EXPECT_FALSE(index->retryExam("E2", 2));    // no job
  EXPECT_FALSE(index->retryExam("NOPE", 2));  // no exam
}

// Two connections (as two daemons on one index) race for the jobs: each is claimed once.
TEST_P(JobsTest, ConcurrentClaimsTakeEachJobOnce) {
  constexpr int kJobs = 60;
  for (int i = 0; i < kJobs; ++i) {
    const std::string code = "C" + std::to_string(i);
    index->upsertExamForStudy({code, code, "P", "", "20260101", "1." + std::to_string(100 + i)}, 0);
    index->addRenderJob(code, code + ".render.xml", 0);
  }
  std::vector<std::vector<RowId>> claimed(4);
  std::vector<std::thread> threads;
  std::atomic<bool> failed{false};
  for (int t = 0; t < 4; ++t) {
    threads.emplace_back([&, t] {
      try {
        auto own = openAnother();  // its own connection
        const std::string owner = "daemon" + std::to_string(t);
        while (auto job = own->claimRenderJob(owner, 1, milliseconds(60000))) {
          claimed[t].push_back(job->id);
          if (!own->finishRenderJob(job->id, owner, 2)) failed = true;
        }
      } catch (const std::exception& e) {
        ADD_FAILURE() << e.what();
        failed = true;
      }
    });
  }
  for (auto& th : threads) th.join();
  EXPECT_FALSE(failed);
  std::multiset<RowId> all;
  for (const auto& c : claimed) all.insert(c.begin(), c.end());
  EXPECT_EQ(all.size(), static_cast<std::size_t>(kJobs));
  EXPECT_EQ(std::set<RowId>(all.begin(), all.end()).size(), static_cast<std::size_t>(kJobs));
  EXPECT_EQ(index->listRenderJobs(JobState::Finished).size(), static_cast<std::size_t>(kJobs));
}

// One index connection shared by threads (its mutex) while another connection writes.
TEST_P(JobsTest, SharedConnectionUnderConcurrentArrivals) {
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t) {
    threads.emplace_back([&, t] {
      for (int i = 0; i < 50; ++i) {
        const std::string series = "1.9." + std::to_string(t);
        index->recordArrival(makeArrival("1.9", series, series + "." + std::to_string(i), i), DuplicateAction::Keep);
      }
    });
  }
  std::thread other([&] {
    auto own = openAnother();
    for (int i = 0; i < 50; ++i)
      own->recordArrival(makeArrival("1.8", "1.8.1", "1.8.1." + std::to_string(i), i), DuplicateAction::Keep);
  });
  for (auto& th : threads) th.join();
  other.join();
  for (int t = 0; t < 4; ++t) EXPECT_EQ(index->findSeries("1.9." + std::to_string(t))->instanceCount, 50);
  EXPECT_EQ(index->findSeries("1.8.1")->instanceCount, 50);
  EXPECT_EQ(index->listInstances(0, 1000).size(), 250u);
}

DIVITOR_ON_BOTH_BACKENDS(JobsTest);

}  // namespace
}  // namespace divitor::archive
