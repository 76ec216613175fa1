#include "campaign/campaign_runner.hpp"

#include <condition_variable>
#include <map>
#include <mutex>
#include <thread>
#include <vector>

#include "campaign/sample_runner.hpp"

namespace rpbc::campaign {

RunOutcome run_samples(const CampaignPlan& plan, long first, long end, const RunOptions& options,
                       const std::function<void(const SampleRecord&)>& deliver) {
  const int threads = std::max(1, options.threads);
  // A worker may run ahead of the oldest unfinished sample by at most this many samples, so
  // the reorder buffer stays bounded even behind one very slow sample.
  const long window = 64L * threads;
  std::atomic<long> next_claim{first};
  std::mutex mutex;
  std::condition_variable advanced;
  std::map<long, SampleRecord> ready;
  long next_deliver = first;
  bool cancelled = false;
  std::exception_ptr sink_error;

  auto stop_requested = [&] {
    return options.stop && options.stop->load(std::memory_order_relaxed);
  };
  auto worker = [&] {
    for (;;) {
      if (stop_requested()) return;
      const long i = next_claim.fetch_add(1);
      if (i >= end) return;
      {
        std::unique_lock lock(mutex);
        advanced.wait(lock, [&] {
          return i < next_deliver + window || cancelled || sink_error || stop_requested();
        });
        if (cancelled || sink_error) return;
      }
      SampleRecord record;
      try {
        record = options.evaluate ? options.evaluate(i, options.stop)
                                  : run_sample(plan, i, options.stop);
      } catch (const std::exception& e) {
        record =
            failed_record(plan, i, "internal_error", std::string("internal error: ") + e.what());
      } catch (...) {
        record = failed_record(plan, i, "internal_error", "internal error: unknown exception");
      }
      std::lock_guard lock(mutex);
      if (record.cancelled || stop_requested()) {
        cancelled = true;
        advanced.notify_all();
        return;
      }
      ready.emplace(i, std::move(record));
      try {
        while (!ready.empty() && ready.begin()->first == next_deliver && !sink_error) {
          deliver(ready.begin()->second);
          ready.erase(ready.begin());
          ++next_deliver;
        }
      } catch (...) {
        sink_error = std::current_exception();  // e.g. the disk is full: stop everyone
      }
      advanced.notify_all();
    }
  };
  if (threads == 1) {
    worker();
  } else {
    std::vector<std::jthread> pool;
    for (int t = 0; t < threads; ++t) pool.emplace_back(worker);
  }
  if (sink_error) std::rethrow_exception(sink_error);
  return {next_deliver, next_deliver < end};
}

}  // namespace rpbc::campaign
