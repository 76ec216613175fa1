#include "campaign/samples_log.hpp"

#include "campaign/random.hpp"
#include "campaign/samples_file.hpp"

namespace rpbc::campaign {

SamplesLog open_samples_log(const CampaignPlan& plan, const SampleRange& range,
                            const std::filesystem::path& path, bool reopen) {
  const std::string header = plan.layout.header_line();
  // An empty file is one killed between its creation and its header: it holds no rows.
  std::error_code ec;
  if (!reopen || std::filesystem::file_size(path, ec) == 0)
    return {io::AppendLog::create(path, header), 0};
  long failed_on_disk = 0;
  SampleRecord r;
  io::AppendLog log = io::AppendLog::reopen(path, header, [&](std::string_view line, long kept) {
    // A row is kept only if it is the next sample of this campaign, seed included.
    const bool keep =
        parse_sample_row(line, plan.layout, r).empty() && r.index == range.first + kept &&
        r.index < range.end &&
        r.seed == RandomStream::sample_seed(plan.seed, static_cast<std::uint64_t>(r.index));
    if (keep && r.status != "ok") ++failed_on_disk;
    return keep;
  });
  return {std::move(log), failed_on_disk};
}

}  // namespace rpbc::campaign
