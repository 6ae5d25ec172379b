/*=========================================================================
 *  tsallis: the runner of the long studies, see tsallisStudyRunner.h.
 *=========================================================================*/
#include "tsallisStudyRunner.h"

#include "tsallisErrors.h"
#include "tsallisFiles.h"
#include "tsallisText.h"

#include "itkMultiThreaderBase.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <sstream>
#include <stdexcept>
#include <thread>

namespace fs = std::filesystem;

namespace tsallis
{

// ---------------------------------------------------------------------------------------------------------
// Threads

StudyThreads::StudyThreads(unsigned int jobs, unsigned int threads, bool singleThreadedJobs)
  : m_Saved(itk::MultiThreaderBase::GetGlobalDefaultNumberOfThreads())
  , m_ThreadsPerJob(ThreadsPerJob(jobs, threads > 0 ? threads : static_cast<unsigned int>(m_Saved), singleThreadedJobs))
{
  itk::MultiThreaderBase::SetGlobalDefaultNumberOfThreads(m_ThreadsPerJob);
}

StudyThreads::~StudyThreads()
{
  itk::MultiThreaderBase::SetGlobalDefaultNumberOfThreads(m_Saved);
}

unsigned int
StudyThreads::ThreadsPerJob(unsigned int jobs, unsigned int threads, bool singleThreadedJobs)
{
  if (jobs <= 1)
  {
    return std::max(1u, threads);
  }
  return singleThreadedJobs ? 1u : std::max(1u, threads / jobs);
}

// ---------------------------------------------------------------------------------------------------------
// Plan

std::size_t
StudyPlan::Rows() const
{
  std::size_t rows = 0;
  for (const auto & keys : jobs)
  {
    rows += keys.size();
  }
  return rows;
}

std::size_t
StudyPlan::RowsDone() const
{
  std::size_t rows = 0;
  for (const auto & keys : jobs)
  {
    rows += static_cast<std::size_t>(
      std::count_if(keys.begin(), keys.end(), [this](const std::string & key) { return done.count(key) > 0; }));
  }
  return rows;
}

// ---------------------------------------------------------------------------------------------------------
// Runner

StudyRunner::StudyRunner(StudyRunnerSettings settings)
  : m_Settings(std::move(settings))
{}

std::vector<std::string>
StudyRunner::LoadCsv(const RowsOf & rowsOf)
{
  if (!fs::is_regular_file(m_Settings.csvPath))
  {
    return {};
  }
  const std::string text = ReadTextFile(m_Settings.csvPath);
  const auto        end = text.rfind('\n');
  const std::string complete = end == std::string::npos ? std::string() : text.substr(0, end + 1);
  // The data lines: the non-empty lines but a first line that is the header.
  const auto  lines = Split(complete, '\n');
  std::size_t dataLines = 0;
  for (std::size_t i = 0; i + 1 < lines.size(); ++i) // the last piece, after the last newline, is empty
  {
    dataLines += (lines[i].empty() || (i == 0 && lines[i] == m_Settings.csvHeader)) ? 0 : 1;
  }
  std::vector<std::string> rows;
  if (rowsOf)
  {
    rows = rowsOf(complete);
  }
  else
  {
    for (std::size_t i = 0; i + 1 < lines.size(); ++i)
    {
      if (!lines[i].empty() && !(i == 0 && lines[i] == m_Settings.csvHeader))
      {
        rows.push_back(lines[i]);
      }
    }
  }
  if (complete.size() != text.size() || rows.size() < dataLines)
  {
    std::string repaired = m_Settings.csvHeader + "\n";
    for (const auto & row : rows)
    {
      repaired += row + "\n";
    }
    WriteTextFile(m_Settings.csvPath, repaired);
  }
  return rows;
}

void
StudyRunner::OpenCsv()
{
  const bool newFile = !fs::exists(m_Settings.csvPath) || fs::file_size(m_Settings.csvPath) == 0;
  m_Csv.open(m_Settings.csvPath, std::ios::app);
  if (!m_Csv)
  {
    throw std::runtime_error("cannot write '" + m_Settings.csvPath + "'");
  }
  if (newFile)
  {
    m_Csv << m_Settings.csvHeader << '\n' << std::flush;
  }
}

namespace
{
/** The jobs of the plan to start, in order, each with its rows not yet done. */
std::vector<StudyJob>
JobsToStart(const StudyPlan & plan)
{
  std::vector<StudyJob> jobs;
  for (std::size_t j = 0; j < plan.jobs.size(); ++j)
  {
    StudyJob job;
    job.index = j;
    for (std::size_t r = 0; r < plan.jobs[j].size(); ++r)
    {
      if (!plan.done.count(plan.jobs[j][r]))
      {
        job.rows.push_back(r);
      }
    }
    if (!job.rows.empty() || plan.runFinishedJobs)
    {
      jobs.push_back(job);
    }
  }
  return jobs;
}
} // namespace

StudyRunSummary
StudyRunner::Run(const StudyPlan & plan, const Job & job)
{
  const std::vector<StudyJob> jobs = JobsToStart(plan);
  StudyRunSummary             summary;
  summary.rows = m_Rows = plan.Rows();
  summary.alreadyDone = m_AlreadyDone = plan.RowsDone();
  m_Recorded = 0;
  summary.jobsAtOnce = std::max(1u, static_cast<unsigned int>(std::min<std::size_t>(m_Settings.jobs, jobs.size())));
  if (!jobs.empty())
  {
    OpenCsv();
  }

  const StudyThreads       threads(summary.jobsAtOnce, m_Settings.threads, m_Settings.singleThreadedJobs);
  std::atomic<std::size_t> next{ 0 };
  std::atomic<std::size_t> started{ 0 };
  std::atomic<bool>        stop{ false };
  std::exception_ptr       firstError;
  m_Begin = std::chrono::steady_clock::now();
  const auto worker = [&](unsigned int w) {
    while (!stop)
    {
      const std::size_t k = next++;
      if (k >= jobs.size())
      {
        return;
      }
      ++started;
      try
      {
        StudyJob j = jobs[k];
        j.worker = w;
        job(j);
      }
      catch (...)
      {
        const std::lock_guard<std::mutex> lock(m_Mutex);
        if (!firstError)
        {
          firstError = std::current_exception();
        }
        stop = true;
        return;
      }
    }
  };
  if (summary.jobsAtOnce <= 1)
  {
    worker(0);
  }
  else
  {
    std::vector<std::thread> workers;
    for (unsigned int w = 0; w < summary.jobsAtOnce; ++w)
    {
      workers.emplace_back(worker, w);
    }
    for (auto & w : workers)
    {
      w.join();
    }
  }
  if (m_Csv.is_open())
  {
    m_Csv.close();
  }
  summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - m_Begin).count();
  summary.jobsRun = started;
  summary.recorded = m_Recorded;
  summary.threadsPerJob = threads.GetThreadsPerJob();
  if (firstError)
  {
    std::rethrow_exception(firstError);
  }
  return summary;
}

void
StudyRunner::Record(const std::string & csvLine, const std::string & progress, const std::function<void()> & alsoLocked)
{
  const std::lock_guard<std::mutex> lock(m_Mutex);
  m_Csv << csvLine << '\n' << std::flush;
  if (!m_Csv)
  {
    throw std::runtime_error("cannot append to '" + m_Settings.csvPath + "'");
  }
  if (alsoLocked)
  {
    alsoLocked();
  }
  const std::size_t finished = ++m_Recorded;
  if (m_Settings.log)
  {
    const std::size_t todo = m_Rows - m_AlreadyDone;
    const double      elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - m_Begin).count();
    const double      eta = elapsed / static_cast<double>(finished) *
                       (static_cast<double>(todo) - static_cast<double>(std::min(finished, todo)));
    std::ostringstream line;
    line << "[" << (m_AlreadyDone + finished) << "/" << m_Rows << "] " << progress << "  elapsed "
         << FormatDuration(elapsed) << " ETA " << FormatDuration(eta);
    m_Settings.log(line.str());
  }
}

void
StudyRunner::Locked(const std::function<void()> & f)
{
  const std::lock_guard<std::mutex> lock(m_Mutex);
  f();
}

std::string
StudyRunner::FormatDuration(double seconds)
{
  if (!std::isfinite(seconds) || seconds < 0.0)
  {
    return "?";
  }
  const long long s = static_cast<long long>(std::llround(seconds));
  char            buffer[64];
  std::snprintf(buffer, sizeof(buffer), "%lld:%02lld:%02lld", s / 3600, (s / 60) % 60, s % 60);
  return buffer;
}

void
CheckStudyRecord(const std::string & command, const std::string & directory, const std::string & path,
                 const std::string & record)
{
  if (!std::filesystem::exists(path))
  {
    WriteTextFile(path, record);
    return;
  }
  const std::string previous = ReadTextFile(path);
  if (previous == record)
  {
    return;
  }
  const auto  a = Split(previous, '\n');
  const auto  b = Split(record, '\n');
  std::string difference;
  for (std::size_t i = 0; i < std::max(a.size(), b.size()); ++i)
  {
    const std::string x = i < a.size() ? Trim(a[i]) : "";
    const std::string y = i < b.size() ? Trim(b[i]) : "";
    if (x != y)
    {
      difference = "recorded " + x + " but now " + y;
      break;
    }
  }
  throw UsageError(command + ": '" + directory + "' holds a study with other options (" + difference +
                   "); use another --out or the same options");
}

} // namespace tsallis
