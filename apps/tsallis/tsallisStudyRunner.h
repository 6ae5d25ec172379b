/*=========================================================================
 *  tsallis: the runner of the long studies (capture-range, clinical). It owns
 *  what every study of many registrations needs, so that each study only says
 *  what one job does:
 *  - the resumable CSV: rows already in it are read back and their jobs
 *    skipped; a last line without a newline (one being written when the study
 *    stopped) is dropped and redone; new rows are appended and flushed one by
 *    one, a whole line at a time;
 *  - the job pool: --jobs jobs at once, the first error stops the others from
 *    starting new jobs and is rethrown when the running ones have finished;
 *  - the progress lines: "[k/n] <what the study says>  elapsed H:MM:SS ETA
 *    H:MM:SS", k counting the rows of earlier runs too;
 *  - the thread policy: ITK's global default number of threads is set for
 *    the study from --threads and --jobs, and restored afterwards.
 *
 *    StudyRunner runner(settings);
 *    StudyPlan   plan;
 *    for (const auto & line : runner.LoadCsv()) plan.done.insert(KeyOf(line));
 *    plan.jobs = ...;                        // the row keys of every job
 *    runner.Run(plan, [&](const StudyJob & job) {
 *      for (auto r : job.rows) runner.Record(RunRow(job.index, r), "what was done");
 *    });
 *=========================================================================*/
#ifndef tsallisStudyRunner_h
#define tsallisStudyRunner_h

#include "itkIntTypes.h"

#include <chrono>
#include <cstddef>
#include <fstream>
#include <functional>
#include <mutex>
#include <set>
#include <string>
#include <vector>

namespace tsallis
{

/** \class StudyThreads
 * \brief The thread policy of a study: for the life of the object ITK's global default number of threads is the share
 * of each of the jobs that run at once, and the previous value comes back afterwards (also when a job throws).
 * threads is the number of threads in all (--threads); 0 takes ITK's global default as it is (what
 * ITK_GLOBAL_DEFAULT_NUMBER_OF_THREADS or the number of cores gave). One job gets all the threads; several jobs get
 * max(1, threads / jobs) each, or 1 each with singleThreadedJobs (a registration's result then does not depend on
 * the load). */
class StudyThreads
{
public:
  StudyThreads(unsigned int jobs, unsigned int threads, bool singleThreadedJobs);
  ~StudyThreads();
  StudyThreads(const StudyThreads &) = delete;
  StudyThreads &
  operator=(const StudyThreads &) = delete;

  /** The threads of each job under this policy (threads > 0). */
  static unsigned int
  ThreadsPerJob(unsigned int jobs, unsigned int threads, bool singleThreadedJobs);

  unsigned int
  GetThreadsPerJob() const
  {
    return m_ThreadsPerJob;
  }

private:
  itk::ThreadIdType m_Saved;
  unsigned int      m_ThreadsPerJob;
};

struct StudyRunnerSettings
{
  std::string  csvPath;                     ///< the study's CSV file (its directory must exist)
  std::string  csvHeader;                   ///< its first line, without the newline
  unsigned int jobs{ 1 };                   ///< jobs at once (--jobs); at most the number of jobs to run
  unsigned int threads{ 0 };                ///< ITK threads in all (--threads); 0: ITK's global default as it is
  bool         singleThreadedJobs{ false }; ///< several jobs at once get one thread each (see StudyThreads)
  /** Receives each progress line (without a newline), one at a time; may be empty (no progress). */
  std::function<void(const std::string &)> log;
};

/** The rows a study is to have, grouped into jobs, and those it has already. */
struct StudyPlan
{
  std::vector<std::vector<std::string>> jobs; ///< the keys of the rows of each job, jobs in the order to start them
  std::set<std::string>                 done; ///< keys of the rows already done (read back from the CSV files)
  bool runFinishedJobs{ false };              ///< also start the jobs whose rows are all done (to redraw figures, ...)

  /** The rows of all jobs. */
  std::size_t
  Rows() const;
  /** Of those, the rows in done. */
  std::size_t
  RowsDone() const;
};

struct StudyRunSummary
{
  std::size_t  rows{ 0 };          ///< rows of the plan
  std::size_t  alreadyDone{ 0 };   ///< of those, rows done before this run
  std::size_t  jobsRun{ 0 };       ///< jobs started
  std::size_t  recorded{ 0 };      ///< rows recorded by this run
  unsigned int jobsAtOnce{ 0 };    ///< jobs that ran at once
  unsigned int threadsPerJob{ 0 }; ///< ITK's global default number of threads during the jobs
  double       seconds{ 0.0 };     ///< wall time of the jobs
};

/** What a job of the pool is given. */
struct StudyJob
{
  std::size_t              index{ 0 };  ///< the job's index in StudyPlan::jobs
  std::vector<std::size_t> rows;        ///< indices in StudyPlan::jobs[index] of its rows not yet done, in order
  unsigned int             worker{ 0 }; ///< the worker running it, 0 to jobsAtOnce - 1 (for per-worker state)
};

/** \class StudyRunner
 * \brief Runs the jobs of a study into its resumable CSV (see the file comment). */
class StudyRunner
{
public:
  /** Do one job: call Record once per row done. job.rows is empty only for a finished job run because of
   * StudyPlan::runFinishedJobs. Called from several threads at once when several jobs run at once. */
  using Job = std::function<void(const StudyJob & job)>;
  /** Of the complete lines of the CSV (the text up to its last newline), the rows to keep, without the header. */
  using RowsOf = std::function<std::vector<std::string>(const std::string & completeText)>;

  explicit StudyRunner(StudyRunnerSettings settings);
  StudyRunner(const StudyRunner &) = delete;
  StudyRunner &
  operator=(const StudyRunner &) = delete;

  /** Read back the rows of the CSV (none when there is no file). A last line without a newline is left out. rowsOf
   * (by default every non-empty line but a first line equal to the header) returns the rows of the rest, leaving
   * out those it does not accept, or throws to refuse the file, which is then left as it was. When a line was left
   * out, the file is rewritten (atomically) as the header and the rows kept, so that appended rows start a line of
   * their own. */
  std::vector<std::string>
  LoadCsv(const RowsOf & rowsOf = RowsOf());

  /** Run the jobs that have rows to do (all of them with plan.runFinishedJobs), in the plan's order, settings.jobs at
   * once, under the thread policy of StudyThreads. Before the first job the CSV is opened for appending (created
   * with its header when missing or empty). The first exception of a job (or of Record) stops the jobs not yet
   * started and is rethrown when the others have finished; ITK's thread count is restored in every case. */
  StudyRunSummary
  Run(const StudyPlan & plan, const Job & job);

  /** From a job: append csvLine (and a newline) to the CSV and flush it, call alsoLocked (may be empty) and log
   * "[k/n] <progress>  elapsed H:MM:SS ETA H:MM:SS", all under the runner's lock. k counts the rows of earlier runs
   * too, n is plan.Rows(). Throws std::runtime_error when the row cannot be written. */
  void
  Record(const std::string & csvLine, const std::string & progress, const std::function<void()> & alsoLocked = {});

  /** From a job: call f under the lock Record takes (for shared results, figures drawn one at a time, ...). */
  void
  Locked(const std::function<void()> & f);

  /** "H:MM:SS", or "?" for a negative or not finite time. */
  static std::string
  FormatDuration(double seconds);

private:
  void
  OpenCsv();

  StudyRunnerSettings                   m_Settings;
  std::mutex                            m_Mutex;
  std::ofstream                         m_Csv;
  std::size_t                           m_Rows{ 0 };
  std::size_t                           m_AlreadyDone{ 0 };
  std::size_t                           m_Recorded{ 0 };
  std::chrono::steady_clock::time_point m_Begin;
};

/** A study directory's settings record: rows may only be resumed with the settings that made them. When the file
 * at path does not exist it is written; when it holds record, nothing happens; otherwise
 * UsageError "<command>: '<directory>' holds a study with other options (recorded X but now Y); use another --out
 * or the same options", X and Y being the first line that differs. The file is never changed then. */
void
CheckStudyRecord(const std::string & command, const std::string & directory, const std::string & path,
                 const std::string & record);

} // namespace tsallis

#endif
