#include "sweep/sweep_runner.hpp"

#include <algorithm>
#include <exception>
#include <mutex>
#include <thread>

#include "io/atomic_file.hpp"
#include "io/json_output.hpp"
#include "spec/error.hpp"
#include "sweep/campaign_point.hpp"
#include "sweep/single_run.hpp"

namespace rpbc::sweep {

std::filesystem::path point_dir(const std::filesystem::path& out_dir, long index) {
  return out_dir / "points" / std::to_string(index);
}

namespace {

bool stopped(const std::atomic<bool>* stop) {
  return stop && stop->load(std::memory_order_relaxed);
}

const std::optional<PointResult>* finished_result(const SweepRunOptions& options, std::size_t i) {
  if (!options.finished || i >= options.finished->size() || !(*options.finished)[i]) return nullptr;
  return &(*options.finished)[i];
}

SweepOutcome run_single_points(const std::vector<SweepPoint>& points,
                               const std::filesystem::path& out_dir,
                               const SweepRunOptions& options) {
  SweepOutcome out;
  out.results.resize(points.size());
  std::atomic<std::size_t> next{0};
  std::mutex mutex;
  std::exception_ptr write_error;
  std::atomic<bool> halt{false};
  auto worker = [&] {
    for (;;) {
      if (stopped(options.stop) || halt) return;
      const std::size_t i = next.fetch_add(1);
      if (i >= points.size()) return;
      if (const auto* done = finished_result(options, i)) {
        out.results[i] = **done;
        io::remove_temporaries(point_dir(out_dir, points[i].index), {"summary.json"});
        continue;
      }
      // What a killed run of this point left (a temporary summary) goes: it runs afresh.
      // (Not a throw on this thread: if the directory cannot be cleared, making it fails below.)
      if (options.finished) {
        std::error_code ignored;
        std::filesystem::remove_all(point_dir(out_dir, points[i].index), ignored);
      }
      SinglePointRun run;
      try {
        run = run_single_point(points[i], options.stop);
      } catch (const std::exception& e) {
        // As in a campaign: one run's internal error is that point's failure, not the sweep's.
        run = {failed_point_result(std::string("internal error: ") + e.what()), nullptr};
      }
      PointResult& r = run.result;
      // On disk as it finishes, for a resume and the reports; only the result is kept.
      if (!r.cancelled && r.has_summary) {
        try {
          const std::filesystem::path dir = point_dir(out_dir, points[i].index);
          std::error_code ec;
          std::filesystem::create_directories(dir, ec);
          if (ec)
            throw OutputError(dir.string(), "",
                              "cannot create the point's directory: " + ec.message());
          io::write_file_atomically(dir / "summary.json", io::dump_json(run.summary));
        } catch (...) {
          // The sweep's output, not the point, failed: stop, and report it on the caller's
          // thread (an exception must not leave a worker).
          std::lock_guard lock(mutex);
          if (!write_error) write_error = std::current_exception();
          halt = true;
          return;
        }
      }
      std::lock_guard lock(mutex);
      if (options.done && !r.cancelled) options.done(r.status != "ok");
      out.results[i] = std::move(r);
    }
  };
  const int threads = std::max(1, std::min(options.threads, static_cast<int>(points.size())));
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(worker);
  worker();
  for (auto& t : pool) t.join();
  if (write_error) std::rethrow_exception(write_error);
  out.interrupted = stopped(options.stop);
  for (const auto& r : out.results) out.interrupted = out.interrupted || r.cancelled;
  return out;
}

}  // namespace

std::vector<std::optional<PointResult>> finished_points(const std::vector<SweepPoint>& points,
                                                        bool campaign,
                                                        const std::filesystem::path& out_dir) {
  std::vector<std::optional<PointResult>> out;
  out.reserve(points.size());
  for (const auto& p : points) {
    const std::filesystem::path dir = point_dir(out_dir, p.index);
    out.push_back(campaign ? finished_campaign_point(p, dir) : finished_single_point(p, dir));
  }
  return out;
}

SweepOutcome run_sweep(const std::vector<SweepPoint>& points, bool campaign,
                       const std::filesystem::path& out_dir, const SweepRunOptions& options) {
  if (options.finished)
    io::remove_temporaries(out_dir, {"sweep.csv", "manifest.json", "sweep.partial.json"});
  if (!campaign) return run_single_points(points, out_dir, options);
  SweepOutcome out;
  CampaignPointOptions co;
  co.threads = options.threads;
  co.stop = options.stop;
  co.sample_done = options.done;
  co.resume = options.finished != nullptr;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const SweepPoint& p = points[i];
    if (const auto* done = finished_result(options, i)) {
      out.results.push_back(**done);
      continue;
    }
    if (stopped(options.stop)) {
      out.interrupted = true;
      break;
    }
    // A resume continues the point's finished samples (run_campaign_point).
    if (options.samples_on_disk)
      co.samples_on_disk = [&](long kept, long failed) {
        options.samples_on_disk(p.index, kept, failed);
      };
    if (options.note) co.note = [&](const std::string& text) { options.note(p.index, text); };
    PointResult r = run_campaign_point(p, point_dir(out_dir, p.index), co);
    if (r.cancelled) {
      out.interrupted = true;
      break;
    }
    out.results.push_back(std::move(r));
  }
  return out;
}

}  // namespace rpbc::sweep
