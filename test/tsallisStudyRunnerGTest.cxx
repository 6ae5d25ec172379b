/*=========================================================================
 *  Tests of the study runner of the tool (tsallisStudyRunner.h), with jobs
 *  that write known rows instead of registering: resume (done rows skipped,
 *  the rest run once, an incomplete last line redone), the thread policy
 *  (set for the study, restored afterwards, also when a job throws), the
 *  number of jobs at once, and the progress lines.
 *=========================================================================*/
#include "tsallisFiles.h"
#include "tsallisStudyRunner.h"
#include "tsallisText.h"

#include "itkMultiThreaderBase.h"

#include "gtest/gtest.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <filesystem>
#include <map>
#include <mutex>
#include <regex>
#include <set>
#include <stdexcept>
#include <thread>
#include <tuple>
#include <sys/stat.h>
#include <unistd.h>

namespace fs = std::filesystem;
using tsallis::StudyJob;
using tsallis::StudyPlan;
using tsallis::StudyRunner;
using tsallis::StudyRunnerSettings;

namespace
{
const char * const header = "key,value";

fs::path
ScratchDirectory(const std::string & name)
{
  const fs::path dir = fs::temp_directory_path() / ("tsallisStudyRunnerGTest-" + std::to_string(::getpid())) / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

StudyRunnerSettings
Settings(const fs::path & csv, unsigned int jobs = 1)
{
  StudyRunnerSettings settings;
  settings.csvPath = csv.string();
  settings.csvHeader = header;
  settings.jobs = jobs;
  return settings;
}

/** One job per key, one row each. */
StudyPlan
OneRowJobs(const std::vector<std::string> & keys)
{
  StudyPlan plan;
  for (const auto & k : keys)
  {
    plan.jobs.push_back({ k });
  }
  return plan;
}

/** The row of a key: its key, then a long value that a row written by two jobs at once would break. */
std::string
RowOf(const std::string & key)
{
  std::string value;
  for (int i = 0; i < 200; ++i)
  {
    value += key + std::to_string(i);
  }
  return key + "," + value;
}

std::string
KeyOf(const std::string & row)
{
  return row.substr(0, row.find(','));
}

/** The lines of a file (without the newlines; a last line without one is a line too). */
std::vector<std::string>
Lines(const fs::path & path)
{
  auto lines = tsallis::Split(tsallis::ReadTextFile(path.string()), '\n');
  if (!lines.empty() && lines.back().empty())
  {
    lines.pop_back();
  }
  return lines;
}

ino_t
Inode(const fs::path & path)
{
  struct stat status
  {};
  EXPECT_EQ(::stat(path.c_str(), &status), 0);
  return status.st_ino;
}

/** Run a plan of one-row jobs whose rows are RowOf(key); counts the calls of every key. */
tsallis::StudyRunSummary
RunRows(StudyRunner & runner, const StudyPlan & plan, std::map<std::string, int> & calls)
{
  std::mutex mutex;
  return runner.Run(plan, [&](const StudyJob & job) {
    for (const auto r : job.rows)
    {
      const std::string & key = plan.jobs[job.index][r];
      {
        const std::lock_guard<std::mutex> lock(mutex);
        ++calls[key];
      }
      runner.Record(RowOf(key), key);
    }
  });
}

/** Restores ITK's global number of threads when a test ends. */
class GlobalThreadsGuard
{
public:
  explicit GlobalThreadsGuard(unsigned int threads)
    : m_Saved(itk::MultiThreaderBase::GetGlobalDefaultNumberOfThreads())
  {
    itk::MultiThreaderBase::SetGlobalDefaultNumberOfThreads(threads);
  }
  ~GlobalThreadsGuard() { itk::MultiThreaderBase::SetGlobalDefaultNumberOfThreads(m_Saved); }

private:
  itk::ThreadIdType m_Saved;
};
} // namespace

TEST(TsallisStudyRunner, ResumeSkipsDoneRowsAndRunsTheRestOnce)
{
  const fs::path dir = ScratchDirectory("resume");
  const fs::path csv = dir / "study.csv";
  tsallis::WriteTextFile(csv.string(), std::string(header) + "\n" + RowOf("b") + "\n" + RowOf("d") + "\n");
  const std::vector<std::string> keys{ "a", "b", "c", "d", "e", "f" };

  StudyRunner runner(Settings(csv, 2));
  StudyPlan   plan = OneRowJobs(keys);
  const auto  rows = runner.LoadCsv();
  ASSERT_EQ(rows, (std::vector<std::string>{ RowOf("b"), RowOf("d") }));
  for (const auto & row : rows)
  {
    plan.done.insert(KeyOf(row));
  }
  std::map<std::string, int> calls;
  const auto                 summary = RunRows(runner, plan, calls);
  EXPECT_EQ(calls, (std::map<std::string, int>{ { "a", 1 }, { "c", 1 }, { "e", 1 }, { "f", 1 } }));
  EXPECT_EQ(summary.rows, 6u);
  EXPECT_EQ(summary.alreadyDone, 2u);
  EXPECT_EQ(summary.jobsRun, 4u);
  EXPECT_EQ(summary.recorded, 4u);

  // The old rows stay first and unchanged; every key has exactly one row.
  const auto lines = Lines(csv);
  ASSERT_EQ(lines.size(), 7u);
  EXPECT_EQ(lines[0], header);
  EXPECT_EQ(lines[1], RowOf("b"));
  EXPECT_EQ(lines[2], RowOf("d"));
  std::vector<std::string> sorted(lines.begin() + 1, lines.end());
  std::sort(sorted.begin(), sorted.end());
  std::vector<std::string> expected;
  for (const auto & k : keys)
  {
    expected.push_back(RowOf(k));
  }
  EXPECT_EQ(sorted, expected);

  // A finished study runs nothing and leaves its CSV as it was.
  const std::string finished = tsallis::ReadTextFile(csv.string());
  StudyRunner       again(Settings(csv, 2));
  StudyPlan         all = OneRowJobs(keys);
  for (const auto & row : again.LoadCsv())
  {
    all.done.insert(KeyOf(row));
  }
  calls.clear();
  const auto second = RunRows(again, all, calls);
  EXPECT_TRUE(calls.empty());
  EXPECT_EQ(second.jobsRun, 0u);
  EXPECT_EQ(second.alreadyDone, 6u);
  EXPECT_EQ(tsallis::ReadTextFile(csv.string()), finished);
  fs::remove_all(dir);
}

TEST(TsallisStudyRunner, AnIncompleteLastLineIsDroppedAndRedone)
{
  const fs::path    dir = ScratchDirectory("incomplete");
  const fs::path    csv = dir / "study.csv";
  const std::string b = RowOf("b");
  tsallis::WriteTextFile(csv.string(), std::string(header) + "\n" + RowOf("a") + "\n" + b.substr(0, b.size() / 2));

  StudyRunner runner(Settings(csv));
  StudyPlan   plan = OneRowJobs({ "a", "b", "c" });
  const auto  rows = runner.LoadCsv();
  ASSERT_EQ(rows, std::vector<std::string>{ RowOf("a") });
  // Repaired before anything is appended: the half row would otherwise run into the next one.
  EXPECT_EQ(tsallis::ReadTextFile(csv.string()), std::string(header) + "\n" + RowOf("a") + "\n");
  plan.done.insert("a");
  std::map<std::string, int> calls;
  RunRows(runner, plan, calls);
  EXPECT_EQ(calls, (std::map<std::string, int>{ { "b", 1 }, { "c", 1 } }));
  EXPECT_EQ(tsallis::ReadTextFile(csv.string()),
            std::string(header) + "\n" + RowOf("a") + "\n" + RowOf("b") + "\n" + RowOf("c") + "\n");
  fs::remove_all(dir);
}

TEST(TsallisStudyRunner, RowsTheStudyRejectsAreDroppedAndARefusedFileIsLeftAlone)
{
  const fs::path    dir = ScratchDirectory("rejected");
  const fs::path    csv = dir / "study.csv";
  const std::string text = std::string(header) + "\n" + RowOf("a") + "\nnot a row\n" + RowOf("c") + "\n";
  tsallis::WriteTextFile(csv.string(), text);
  const auto rowsWithAComma = [](const std::string & complete) {
    std::vector<std::string> rows;
    for (const auto & line : tsallis::Split(complete, '\n'))
    {
      if (line.find(',') != std::string::npos && line != header)
      {
        rows.push_back(line);
      }
    }
    return rows;
  };
  {
    StudyRunner refusing(Settings(csv));
    EXPECT_THROW(refusing.LoadCsv([](const std::string &) -> std::vector<std::string> {
      throw std::runtime_error("not this study's file");
    }),
                 std::runtime_error);
    EXPECT_EQ(tsallis::ReadTextFile(csv.string()), text);
  }
  StudyRunner runner(Settings(csv));
  EXPECT_EQ(runner.LoadCsv(rowsWithAComma), (std::vector<std::string>{ RowOf("a"), RowOf("c") }));
  EXPECT_EQ(tsallis::ReadTextFile(csv.string()), std::string(header) + "\n" + RowOf("a") + "\n" + RowOf("c") + "\n");
  // A file the study accepts whole is not rewritten (a rewrite renames a new file over it).
  const auto  before = Inode(csv);
  StudyRunner kept(Settings(csv));
  EXPECT_EQ(kept.LoadCsv(rowsWithAComma).size(), 2u);
  EXPECT_EQ(Inode(csv), before);
  fs::remove_all(dir);
}

TEST(TsallisStudyRunner, MultiRowJobsGetOnlyTheirMissingRows)
{
  const fs::path dir = ScratchDirectory("multirow");
  StudyPlan      plan;
  plan.jobs = { { "p1 nmi", "p1 mi", "p1 ecc" }, { "p2 nmi", "p2 mi" }, { "p3 nmi" } };
  plan.done = { "p1 mi", "p2 nmi", "p2 mi" };
  for (const bool runFinished : { false, true })
  {
    plan.runFinishedJobs = runFinished;
    StudyRunner                                     runner(Settings(dir / ("study" + std::to_string(runFinished))));
    std::map<std::size_t, std::vector<std::size_t>> given;
    const auto                                      summary = runner.Run(plan, [&](const StudyJob & job) {
      runner.Locked([&]() { given[job.index] = job.rows; });
      for (const auto r : job.rows)
      {
        runner.Record(RowOf(plan.jobs[job.index][r]), "");
      }
    });
    std::map<std::size_t, std::vector<std::size_t>> expected{ { 0, { 0, 2 } }, { 2, { 0 } } };
    if (runFinished)
    {
      expected[1] = {}; // a finished job (to redraw its figures), with no row to do
    }
    EXPECT_EQ(given, expected) << "runFinishedJobs " << runFinished;
    EXPECT_EQ(summary.rows, 6u);
    EXPECT_EQ(summary.alreadyDone, 3u);
    EXPECT_EQ(summary.recorded, 3u);
  }
  fs::remove_all(dir);
}

TEST(TsallisStudyRunner, ThreadsPerJobFollowTheJobsAndTheThreadsOption)
{
  using tsallis::StudyThreads;
  EXPECT_EQ(StudyThreads::ThreadsPerJob(1, 4, false), 4u);
  EXPECT_EQ(StudyThreads::ThreadsPerJob(1, 4, true), 4u); // one job has all the threads
  EXPECT_EQ(StudyThreads::ThreadsPerJob(2, 4, false), 2u);
  EXPECT_EQ(StudyThreads::ThreadsPerJob(3, 4, false), 1u);
  EXPECT_EQ(StudyThreads::ThreadsPerJob(8, 4, false), 1u);
  EXPECT_EQ(StudyThreads::ThreadsPerJob(2, 4, true), 1u);

  const GlobalThreadsGuard guard(6);
  {
    const StudyThreads share(2, 0, false); // 0: the global count (6) shared by 2
    EXPECT_EQ(itk::MultiThreaderBase::GetGlobalDefaultNumberOfThreads(), 3u);
    const StudyThreads given(2, 4, false); // --threads 4 over the global count
    EXPECT_EQ(itk::MultiThreaderBase::GetGlobalDefaultNumberOfThreads(), 2u);
  }
  EXPECT_EQ(itk::MultiThreaderBase::GetGlobalDefaultNumberOfThreads(), 6u);
}

TEST(TsallisStudyRunner, TheGlobalThreadsAreRestoredAfterTheStudyAndAfterAThrowingJob)
{
  const fs::path           dir = ScratchDirectory("threads");
  const GlobalThreadsGuard guard(3);
  for (const bool single : { false, true })
  {
    auto settings = Settings(dir / ("study" + std::to_string(single) + ".csv"), 2);
    settings.threads = 4;
    settings.singleThreadedJobs = single;
    StudyRunner                    runner(settings);
    std::vector<itk::ThreadIdType> seen;
    const auto                     summary = runner.Run(OneRowJobs({ "a", "b", "c", "d" }), [&](const StudyJob & job) {
      runner.Record(RowOf(std::to_string(job.index)), "", [&]() {
        seen.push_back(itk::MultiThreaderBase::GetGlobalDefaultNumberOfThreads());
      });
    });
    const itk::ThreadIdType        expected = single ? 1 : 2; // --threads 4 over 2 jobs, or one each
    EXPECT_EQ(summary.threadsPerJob, expected);
    EXPECT_EQ(seen, std::vector<itk::ThreadIdType>(4, expected));
    EXPECT_EQ(itk::MultiThreaderBase::GetGlobalDefaultNumberOfThreads(), 3u);
  }

  // A job throws: the jobs not yet started do not start, the error comes out, the threads come back.
  for (const unsigned int jobs : { 1u, 2u })
  {
    auto settings = Settings(dir / ("throw" + std::to_string(jobs) + ".csv"), jobs);
    settings.threads = 2;
    StudyRunner              runner(settings);
    std::atomic<std::size_t> calls{ 0 };
    std::atomic<bool>        failing{ false };
    std::vector<std::string> keys;
    for (int i = 0; i < 20; ++i)
    {
      keys.push_back("k" + std::to_string(i));
    }
    EXPECT_THROW(runner.Run(OneRowJobs(keys),
                            [&](const StudyJob & job) {
                              ++calls;
                              EXPECT_EQ(itk::MultiThreaderBase::GetGlobalDefaultNumberOfThreads(), 2u / jobs);
                              if (job.index == 1)
                              {
                                failing = true;
                                throw std::runtime_error("registration failed");
                              }
                              // The other jobs end after job 1 has thrown (a registration takes a while).
                              const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(1);
                              while (jobs > 1 && !failing && std::chrono::steady_clock::now() < until)
                              {
                                std::this_thread::sleep_for(std::chrono::milliseconds(1));
                              }
                              std::this_thread::sleep_for(std::chrono::milliseconds(50));
                              runner.Record(RowOf(keys[job.index]), "");
                            }),
                 std::runtime_error);
    EXPECT_EQ(itk::MultiThreaderBase::GetGlobalDefaultNumberOfThreads(), 3u) << jobs << " jobs";
    EXPECT_LE(calls.load(), jobs > 1 ? 4u : 2u) << "jobs kept starting after the error";
    const auto lines = Lines(dir / ("throw" + std::to_string(jobs) + ".csv"));
    ASSERT_GE(lines.size(), 2u);
    EXPECT_EQ(lines[1], RowOf("k0")); // rows recorded before the error are kept
  }
  fs::remove_all(dir);
}

TEST(TsallisStudyRunner, JobsAtOnceAreTheJobsSettingAtMostTheJobsToRun)
{
  const fs::path dir = ScratchDirectory("concurrency");
  for (const auto & [jobs, count, expected] : { std::make_tuple(2u, 6u, 2u), std::make_tuple(8u, 3u, 3u) })
  {
    StudyRunner              runner(Settings(dir / ("study" + std::to_string(jobs) + ".csv"), jobs));
    std::vector<std::string> keys;
    for (unsigned int i = 0; i < count; ++i)
    {
      keys.push_back("k" + std::to_string(i));
    }
    std::atomic<unsigned int> inFlight{ 0 };
    std::atomic<unsigned int> most{ 0 };
    std::mutex                mutex;
    std::set<unsigned int>    workers;
    const auto                summary = runner.Run(OneRowJobs(keys), [&](const StudyJob & job) {
      const unsigned int now = ++inFlight;
      unsigned int       seen = most;
      while (now > seen && !most.compare_exchange_weak(seen, now))
      {}
      // Wait (at most 5 s) until as many jobs as expected run at once, so that fewer workers would be noticed.
      const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(5);
      while (most < expected && std::chrono::steady_clock::now() < until)
      {
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
      }
      {
        const std::lock_guard<std::mutex> lock(mutex);
        workers.insert(job.worker);
      }
      runner.Record(RowOf(keys[job.index]), "");
      --inFlight;
    });
    EXPECT_EQ(summary.jobsAtOnce, expected);
    EXPECT_EQ(most.load(), expected) << "--jobs " << jobs << " with " << count << " jobs";
    EXPECT_LE(*workers.rbegin(), expected - 1);
    EXPECT_EQ(Lines(dir / ("study" + std::to_string(jobs) + ".csv")).size(), count + 1);
  }
  fs::remove_all(dir);
}

TEST(TsallisStudyRunner, OneAndTwoJobsGiveTheSameRows)
{
  const fs::path dir = ScratchDirectory("same");
  StudyPlan      plan;
  for (int p = 0; p < 12; ++p)
  {
    plan.jobs.push_back(
      { "p" + std::to_string(p) + "a", "p" + std::to_string(p) + "b", "p" + std::to_string(p) + "c" });
  }
  plan.done = { "p3b", "p7a" };
  std::map<unsigned int, std::vector<std::string>> files;
  for (const unsigned int jobs : { 1u, 2u })
  {
    const fs::path csv = dir / ("study" + std::to_string(jobs) + ".csv");
    StudyRunner    runner(Settings(csv, jobs));
    runner.Run(plan, [&](const StudyJob & job) {
      for (const auto r : job.rows)
      {
        std::this_thread::sleep_for(std::chrono::milliseconds(1 + (job.index * 7 + r) % 3));
        runner.Record(RowOf(plan.jobs[job.index][r]), "");
      }
    });
    files[jobs] = Lines(csv);
  }
  // One job at a time: the plan's order. Two: the same rows, each whole, a job's rows still in their order.
  std::vector<std::string> inOrder{ header };
  for (const auto & keys : plan.jobs)
  {
    for (const auto & k : keys)
    {
      if (!plan.done.count(k))
      {
        inOrder.push_back(RowOf(k));
      }
    }
  }
  EXPECT_EQ(files[1], inOrder);
  auto one = files[1];
  auto two = files[2];
  ASSERT_EQ(two.size(), one.size());
  EXPECT_EQ(two[0], header);
  std::sort(one.begin(), one.end());
  std::sort(two.begin(), two.end());
  EXPECT_EQ(two, one);
  for (std::size_t i = 2; i < files[2].size(); ++i)
  {
    const std::string previous = KeyOf(files[2][i - 1]);
    const std::string key = KeyOf(files[2][i]);
    if (previous.substr(0, previous.size() - 1) == key.substr(0, key.size() - 1))
    {
      EXPECT_LT(previous, key) << "the rows of a job out of order";
    }
  }
  fs::remove_all(dir);
}

TEST(TsallisStudyRunner, ProgressCountsTheRowsOfEarlierRunsAndGivesTheTimes)
{
  const fs::path           dir = ScratchDirectory("progress");
  auto                     settings = Settings(dir / "study.csv");
  std::vector<std::string> log;
  settings.log = [&log](const std::string & line) { log.push_back(line); };
  StudyRunner runner(settings);
  StudyPlan   plan = OneRowJobs({ "a", "b", "c", "d" });
  plan.done = { "a", "b" };
  runner.Run(plan, [&](const StudyJob & job) {
    runner.Record(RowOf(plan.jobs[job.index][0]), "did " + plan.jobs[job.index][0]);
  });
  ASSERT_EQ(log.size(), 2u);
  EXPECT_TRUE(std::regex_match(log[0], std::regex(R"(\[3/4\] did c  elapsed \d+:\d\d:\d\d ETA \d+:\d\d:\d\d)")))
    << log[0];
  EXPECT_TRUE(std::regex_match(log[1], std::regex(R"(\[4/4\] did d  elapsed \d+:\d\d:\d\d ETA 0:00:00)"))) << log[1];
  EXPECT_EQ(StudyRunner::FormatDuration(3725.4), "1:02:05");
  EXPECT_EQ(StudyRunner::FormatDuration(-1.0), "?");
  fs::remove_all(dir);
}

TEST(TsallisStudyRunner, ACsvThatCannotBeWrittenStopsTheStudyBeforeTheFirstJob)
{
  const fs::path dir = ScratchDirectory("unwritable");
  fs::create_directories(dir / "study.csv"); // a directory where the CSV should be
  const GlobalThreadsGuard guard(3);
  auto                     settings = Settings(dir / "study.csv", 2);
  settings.threads = 2;
  StudyRunner runner(settings);
  EXPECT_TRUE(runner.LoadCsv().empty());
  int calls = 0;
  EXPECT_THROW(runner.Run(OneRowJobs({ "a", "b" }), [&](const StudyJob &) { ++calls; }), std::runtime_error);
  EXPECT_EQ(calls, 0);
  EXPECT_EQ(itk::MultiThreaderBase::GetGlobalDefaultNumberOfThreads(), 3u);
  fs::remove_all(dir);
}
