#pragma once
// Runs the samples [first, end) of a campaign on worker threads and hands the records to a
// sink strictly in index order, so what is written does not depend on the thread count or on
// which sample finished first. Workers share only the immutable plan; each simulation owns
// its workspace. A stop request (SIGINT) cancels the samples in flight; every record before
// the first unfinished index has been delivered when run_samples returns.
#include <atomic>
#include <functional>

#include "campaign/campaign_plan.hpp"
#include "campaign/sample_record.hpp"

namespace rpbc::campaign {

struct RunOptions {
  int threads = 1;
  const std::atomic<bool>* stop = nullptr;
  // How a sample is computed; run_sample by default (tests inject failures here).
  std::function<SampleRecord(long index, const std::atomic<bool>* cancel)> evaluate;
};

struct RunOutcome {
  long next_index = 0;  // records [first, next_index) were delivered
  bool interrupted = false;
};

// `deliver` is called once per record, in index order, from one thread at a time.
RunOutcome run_samples(const CampaignPlan& plan, long first, long end, const RunOptions& options,
                       const std::function<void(const SampleRecord&)>& deliver);

}  // namespace rpbc::campaign
