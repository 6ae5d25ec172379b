/*=========================================================================
 *  tsallis: the thread policy of the studies that run several registrations at once.
 *=========================================================================*/
#ifndef tsallisThreads_h
#define tsallisThreads_h

#include "itkMultiThreaderBase.h"

#include <algorithm>

namespace tsallis
{
/** Shares ITK's global default number of threads (what --threads set, or all cores) out among jobs that run at
 * once, for the life of the object, and restores the previous value afterwards, also when a job throws.
 *
 *   ScopedThreadShare share(jobs);             // each job gets max(1, threads / jobs)
 *   ScopedThreadShare single(jobs, jobs > 1);  // each job gets 1 when several run (results independent of load)
 */
class ScopedThreadShare
{
public:
  explicit ScopedThreadShare(unsigned int jobs, bool oneEach = false)
    : m_Saved(itk::MultiThreaderBase::GetGlobalDefaultNumberOfThreads())
  {
    const unsigned int share = oneEach ? 1u : std::max(1u, static_cast<unsigned int>(m_Saved) / std::max(1u, jobs));
    itk::MultiThreaderBase::SetGlobalDefaultNumberOfThreads(jobs > 1 ? share : m_Saved);
  }
  ~ScopedThreadShare() { itk::MultiThreaderBase::SetGlobalDefaultNumberOfThreads(m_Saved); }
  ScopedThreadShare(const ScopedThreadShare &) = delete;
  ScopedThreadShare &
  operator=(const ScopedThreadShare &) = delete;

private:
  itk::ThreadIdType m_Saved;
};
} // namespace tsallis

#endif
