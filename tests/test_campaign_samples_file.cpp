// samples.csv rows read back bit for bit.
#include <unistd.h>

#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>

#include "campaign/aggregate.hpp"
#include "campaign/samples_file.hpp"

using namespace rpbc::campaign;

TEST_CASE("a sample row parses back to the same record, bit for bit", "[campaign]") {
  SamplesLayout layout{{"theta/a", "environment/stiffness"}, {"/joints/knee/rms_error", "/x"}};
  SampleRecord r;
  r.index = 12345;
  r.seed = 0xFFFFFFFFFFFFFFFFULL;  // not representable as a double
  r.status = "failed";
  r.failure = "diverged";
  r.reason = "diverged: |q_knee| = 1e3, at \"t\" = 0.1 s";
  r.redraws = 3;
  r.plant_relative_norm = 0.1 + 1e-17;
  r.within_rho = true;
  r.factors = {std::nextafter(0.1, 1.0), -std::numeric_limits<double>::denorm_min()};
  r.metrics = {NAN, std::numeric_limits<double>::max()};
  const std::string line = format_sample_row(r);
  REQUIRE(line.back() == '\n');
  SampleRecord back;
  REQUIRE(parse_sample_row(line.substr(0, line.size() - 1), layout, back) == "");
  CHECK(back.index == r.index);
  CHECK(back.seed == r.seed);
  CHECK(back.status == r.status);
  CHECK(back.failure == r.failure);
  CHECK(back.reason == r.reason);
  CHECK(back.redraws == 3);
  CHECK(back.plant_relative_norm == r.plant_relative_norm);
  CHECK(back.within_rho);
  CHECK(back.factors == r.factors);
  CHECK(std::isnan(back.metrics[0]));
  CHECK(back.metrics[1] == r.metrics[1]);

  const auto header = layout.header_line();
  const SamplesLayout parsed = parse_samples_header(header.substr(0, header.size() - 1));
  CHECK(parsed.factors == layout.factors);
  CHECK(parsed.metrics == layout.metrics);
}

TEST_CASE("malformed sample rows are reported, not misread", "[campaign]") {
  SamplesLayout layout{{"f"}, {"/m"}};
  SampleRecord r;
  CHECK(parse_sample_row("1,2,ok,,,0,0.1,1,0.5", layout, r) != "");       // a field short
  CHECK(parse_sample_row("x,2,ok,,,0,0.1,1,0.5,1", layout, r) != "");     // index
  CHECK(parse_sample_row("1,2,maybe,,,0,0.1,1,0.5,1", layout, r) != "");  // status
  CHECK(parse_sample_row("1,2,ok,,,0,0.1,1,0.5,1e", layout, r) != "");    // number
  CHECK(parse_sample_row("1,2,ok,,,0,0.1,1,0.5,1", layout, r) == "");
  CHECK_THROWS(parse_samples_header("a,b,c"));
  // within_rho is empty exactly when plant_relative_norm is (a plant never drawn).
  CHECK(parse_sample_row("1,2,failed,non_physical_plant,m < 0,0,,,,", layout, r) == "");
  CHECK_FALSE(r.within_rho);
  CHECK(parse_sample_row("1,2,failed,non_physical_plant,m < 0,0,,1,,", layout, r) != "");
  // An earlier version's 0 there reads the same, so its shards still merge.
  CHECK(parse_sample_row("1,2,failed,non_physical_plant,m < 0,0,,0,,", layout, r) == "");
  CHECK_FALSE(r.within_rho);
  CHECK(parse_sample_row("1,2,ok,,,0,0.1,,0.5,1", layout, r) != "");
}

TEST_CASE("a plant never drawn has an empty within_rho cell", "[campaign]") {
  SamplesLayout layout{{"f"}, {"/m"}};
  SampleRecord r;
  r.index = 3;
  r.seed = 9;
  r.status = "failed";
  r.failure = "non_physical_plant";
  r.reason = "negative mass";
  r.plant_relative_norm = NAN;
  r.factors = {0.5};
  r.metrics = {NAN};
  const std::string line = format_sample_row(r);
  CHECK(line == "3,9,failed,non_physical_plant,negative mass,0,,,0.5,\n");
  SampleRecord back;
  CHECK(parse_sample_row(line.substr(0, line.size() - 1), layout, back) == "");
  CHECK(std::isnan(back.plant_relative_norm));
}

TEST_CASE("a bound in every sample fails when a succeeded sample has no value", "[campaign]") {
  // Sample 1 succeeded but its metric has no value (say an unidentifiable impedance fit): the
  // metric's max skips it, so "k <= 2000 in every sample" cannot be said to hold.
  const SamplesLayout layout{{}, {"/impedance/knee/attained/k"}};
  const auto path = std::filesystem::temp_directory_path() /
                    ("rpbc_test_every_sample_" + std::to_string(::getpid()) + ".csv");
  auto write = [&](const std::vector<double>& values) {
    std::ofstream out(path, std::ios::binary);
    out << layout.header_line();
    for (std::size_t i = 0; i < values.size(); ++i) {
      SampleRecord r;
      r.index = static_cast<long>(i);
      r.status = "ok";
      r.plant_relative_norm = 0.1;
      r.within_rho = true;
      r.metrics = {values[i]};
      out << format_sample_row(r);
    }
  };
  rpbc::spec::Check check;
  check.name = "knee k";
  check.metric = "/impedance/knee/attained/k";
  check.has_max = true;
  check.max = 2000;
  AggregateInput in;
  in.samples_csv = path;
  in.total_samples = 3;
  in.range = {0, 3};
  in.run_checks = {check};
  write({1000, NAN, 1500});
  const Aggregate missing = aggregate_samples(in);
  CHECK(missing.summary["metrics"]["impedance"]["knee"]["attained"]["k"]["count"] == 2);
  REQUIRE(missing.outcomes.size() == 2);  // the check, then "all samples succeeded"
  CHECK_FALSE(missing.outcomes[0].passed);
  CHECK_THAT(missing.outcomes[0].message, Catch::Contains("no value in 1 of the 3"));
  CHECK(missing.summary["checks"][0]["passed"] == false);
  CHECK(missing.outcomes[1].passed);
  write({1000, 1200, 1500});
  const Aggregate all = aggregate_samples(in);
  CHECK(all.outcomes[0].passed);
  CHECK(all.summary["checks"][0]["passed"] == true);
  std::filesystem::remove(path);
}
