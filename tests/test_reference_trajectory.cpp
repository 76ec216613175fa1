// Reference trajectories: constant, sinusoid and Fourier channels, offsets, and the unit
// conversion of gait columns.
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <numbers>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "reference/trajectory.hpp"
#include "spec/error.hpp"

using namespace rpbc::reference;
namespace fs = std::filesystem;

namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;

std::string winter_csv() {
  return std::string(RPBC_SOURCE_DIR) + "/experiments/data/winter_stride.csv";
}

// A CSV with one exact first harmonic per column, written to a unique temporary file.
fs::path write_harmonic_csv() {
  std::random_device rd;
  const fs::path p = fs::temp_directory_path() /
                     ("rpbc_trajectory_" + std::to_string(rd()) + std::to_string(rd()) + ".csv");
  std::ofstream out(p);
  out.precision(17);  // exact samples: the fit must reproduce them
  out << "phase,angle_deg,height_m\n";
  for (int i = 0; i < 16; ++i) {
    const double th = kTwoPi * i / 16.0;
    out << i / 16.0 << "," << 30.0 + 10.0 * std::cos(th) << "," << 0.8 + 0.02 * std::sin(th)
        << "\n";
  }
  return p;
}

}  // namespace

TEST_CASE("reference: constant and sinusoid channels", "[reference]") {
  double q, qd, qdd;
  Channel::constant(0.7).evaluate(3.0, q, qd, qdd);
  CHECK(q == 0.7);
  CHECK(qd == 0.0);
  CHECK(qdd == 0.0);

  const Channel s = Channel::sinusoid(0.1, 0.5, 2.0, 0.3);
  for (double t = 0.0; t < 2.0; t += 0.113) {
    const double w = kTwoPi * 2.0;
    s.evaluate(t, q, qd, qdd);
    CHECK(q == Approx(0.1 + 0.5 * std::sin(w * t + 0.3)).margin(1e-14));
    CHECK(qd == Approx(0.5 * w * std::cos(w * t + 0.3)).margin(1e-12));
    CHECK(qdd == Approx(-0.5 * w * w * std::sin(w * t + 0.3)).margin(1e-10));
    s.mean_removed(t, q, qd, qdd);
    CHECK(q == Approx(0.5 * std::sin(w * t + 0.3)).margin(1e-14));
  }
}

TEST_CASE("reference: Fourier channel scale and offset", "[reference]") {
  FourierSeries f;
  f.period_s = 2.0;
  f.mean = 5.0;
  f.cos_coeff = {1.0};
  f.sin_coeff = {0.0};
  double q, qd, qdd;
  // q = scale * (x - mean) + offset
  Channel::fourier(f, 3.0, -1.0).evaluate(0.5, q, qd, qdd);  // x = 5 + cos(pi/2)
  CHECK(q == Approx(-1.0).margin(1e-14));
  CHECK(qd == Approx(3.0 * -std::numbers::pi).margin(1e-12));
  CHECK(qdd == Approx(0.0).margin(1e-12));
  Channel::fourier_absolute(f, 3.0).evaluate(0.0, q, qd, qdd);  // x = 6
  CHECK(q == Approx(18.0));
}

TEST_CASE("reference: Reference::evaluate writes every joint", "[reference]") {
  const auto table = load_gait_csv(winter_csv());
  FourierSeries knee = fit_fourier_series(table.phase(), table.column("knee_deg"), 8, 1.1);
  Reference r({Channel::constant(0.2), Channel::sinusoid(0.0, 1.0, 1.0, 0.0),
               Channel::fourier_absolute(knee, kDegToRad)});
  REQUIRE(r.dof() == 3);
  rpbc::VectorN q, qd, qdd;  // size 0: resized inside, without allocating (bounded type)
  r.evaluate(0.25, q, qd, qdd);
  REQUIRE(q.size() == 3);
  REQUIRE(qd.size() == 3);
  REQUIRE(qdd.size() == 3);
  double x, xd, xdd;
  knee.evaluate(0.25, x, xd, xdd);
  CHECK(q(0) == 0.2);
  CHECK(qd(0) == 0.0);
  CHECK(q(1) == Approx(1.0));
  CHECK(qd(1) == Approx(0.0).margin(1e-12));
  CHECK(qdd(1) == Approx(-kTwoPi * kTwoPi));
  CHECK(q(2) == Approx(x * kDegToRad).epsilon(1e-14));
  CHECK(qd(2) == Approx(xd * kDegToRad).epsilon(1e-14));
  CHECK(qdd(2) == Approx(xdd * kDegToRad).epsilon(1e-14));

  r.set_offset(2, 0.5);
  CHECK(r.offset(2) == 0.5);
  r.evaluate(0.25, q, qd, qdd);
  CHECK(q(2) == Approx((x - knee.mean) * kDegToRad + 0.5).epsilon(1e-14));
  r.mean_removed(2, 0.25, x, xd, xdd);
  CHECK(x == Approx(q(2) - 0.5).epsilon(1e-14));
  CHECK(xd == qd(2));
  CHECK_THROWS_AS(r.set_offset(3, 0.0), std::out_of_range);
  CHECK_THROWS_AS(r.offset(-1), std::out_of_range);
}

TEST_CASE("reference: gait columns in degrees become radians", "[reference]") {
  const fs::path p = write_harmonic_csv();
  const auto table = load_gait_csv(p);
  fs::remove(p);
  CHECK(column_unit_scale("knee_deg") == kDegToRad);
  CHECK(column_unit_scale("hip_height_m") == 1.0);
  CHECK(column_unit_scale("deg") == 1.0);

  // Period 2 s: angle = 30 + 10 cos(pi t) deg, height = 0.8 + 0.02 sin(pi t) m.
  const Reference r = gait_reference(table, {"height_m", "angle_deg"}, 3, 2.0);
  rpbc::VectorN q(2), qd(2), qdd(2);
  r.evaluate(0.0, q, qd, qdd);
  CHECK(q(0) == Approx(0.8).margin(1e-12));
  CHECK(qd(0) == Approx(0.02 * std::numbers::pi).margin(1e-12));
  CHECK(q(1) == Approx(40.0 * kDegToRad).margin(1e-12));
  CHECK(qdd(1) == Approx(-10.0 * std::numbers::pi * std::numbers::pi * kDegToRad).margin(1e-11));
  r.evaluate(0.5, q, qd, qdd);
  CHECK(qd(1) == Approx(-10.0 * std::numbers::pi * kDegToRad).margin(1e-12));

  // A hip-height channel with its offset solved elsewhere: q1_d = h - mean(h) + o.
  Reference hip = gait_reference(table, {"height_m"}, 3, 2.0);
  hip.set_offset(0, 0.05);
  hip.evaluate(0.5, q, qd, qdd);
  CHECK(q(0) == Approx(0.02 + 0.05).margin(1e-12));

  CHECK_THROWS_WITH(gait_reference(table, {"angle_deg"}, 9, 2.0),
                    Catch::Contains(p.filename().string()) && Catch::Contains("harmonics") &&
                        Catch::Contains("angle_deg"));
  CHECK_THROWS_AS(gait_reference(table, {"angle"}, 3, 2.0), rpbc::UserError);
}

TEST_CASE("reference: channels of one period with different harmonics give each series' own sum",
          "[reference]") {
  const auto table = load_gait_csv(winter_csv());
  // Channels of one period with different harmonic counts: one bank group each, bit for bit.
  Reference r;
  std::vector<FourierSeries> series;
  for (const auto& [column, harmonics] : std::vector<std::pair<std::string, int>>{
           {"knee_deg", 8}, {"ankle_deg", 3}, {"thigh_deg", 12}, {"hip_height_m", 0}}) {
    series.push_back(fit_fourier_series(table.phase(), table.column(column), harmonics, 1.1));
    r.add_channel(Channel::fourier_absolute(series.back(), 1.0));
  }
  rpbc::VectorN q, qd, qdd;
  for (int i = 0; i < 200; ++i) {
    const double t = 0.0137 * i;
    r.evaluate(t, q, qd, qdd);
    for (std::size_t j = 0; j < series.size(); ++j) {
      double x, xd, xdd;
      series[j].evaluate(t, x, xd, xdd);
      INFO("t = " << t << ", channel " << j);
      // An absolute channel of scale 1: q = 1·(x − mean) + 1·mean, as Reference::evaluate forms it.
      CHECK(q(static_cast<int>(j)) == 1.0 * (x - series[j].mean) + 1.0 * series[j].mean);
      CHECK(qd(static_cast<int>(j)) == xd);
      CHECK(qdd(static_cast<int>(j)) == xdd);
    }
  }
}

TEST_CASE("reference: the Fourier bank gives every channel its own bits, through every change",
          "[reference]") {
  // Groups (period, harmonics) of 10, 6, 3 and 8 channels: 3 lane blocks (the general loop), 2
  // and 1 with padding, 2 without (the register-held sums), with constants (x) and sinusoids
  // (y) between them; then offsets moved, a Fourier channel replaced by a constant and back,
  // and one channel added.
  struct GroupOf {
    double period;
    int harmonics;
  };
  const std::map<char, GroupOf> groups{
      {'A', {1.1, 8}}, {'B', {1.1, 5}}, {'C', {0.9, 8}}, {'D', {0.9, 3}}};
  const std::string layout = "ACBAxDCACByADCACBxADCACBAyCABAB";
  const auto table = load_gait_csv(winter_csv());
  const std::vector<std::string> columns = {"knee_deg", "ankle_deg", "thigh_deg", "hip_height_m"};
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> uniform(-2.0, 2.0);
  std::vector<Channel> channels;
  for (std::size_t j = 0; j < layout.size(); ++j) {
    const char c = layout[j];
    if (c == 'x') {
      channels.push_back(Channel::constant(uniform(rng)));
    } else if (c == 'y') {
      channels.push_back(Channel::sinusoid(uniform(rng), 0.5, 1.3, 0.2));
    } else {
      const GroupOf g = groups.at(c);
      channels.push_back(Channel::fourier(
          fit_fourier_series(table.phase(), table.column(columns[j % 4]), g.harmonics, g.period),
          uniform(rng), uniform(rng)));
    }
  }
  Reference r(channels);
  // The bank's groups: one per (period, harmonics), a period's groups adjacent, every Fourier
  // joint in exactly one lane, lanes padded to whole blocks.
  auto check_groups = [&](const char* stage) {
    INFO(stage);
    std::map<int, int> lane_of_joint;
    std::vector<double> periods;
    for (const auto& g : r.bank().groups()) {
      CHECK(g.lanes % FourierBank::kLaneBlock == 0);
      CHECK(static_cast<int>(g.joint.size()) <= g.lanes);
      CHECK(static_cast<int>(g.joint.size()) > g.lanes - FourierBank::kLaneBlock);
      if (periods.empty() || periods.back() != g.period_s) {
        CHECK(std::find(periods.begin(), periods.end(), g.period_s) == periods.end());
        periods.push_back(g.period_s);
      }
      for (const int j : g.joint) {
        CHECK(++lane_of_joint[j] == 1);
        const Channel& ch = r.channel(j);
        REQUIRE(ch.kind == ChannelKind::kFourier);
        CHECK(ch.series.period_s == g.period_s);
        CHECK(ch.series.harmonics() == g.harmonics);
      }
    }
    int fourier = 0;
    for (const Channel& ch : r.channels()) fourier += ch.kind == ChannelKind::kFourier;
    CHECK(static_cast<int>(lane_of_joint.size()) == fourier);
  };
  auto check_bits = [&](const char* stage) {
    check_groups(stage);
    rpbc::VectorN q, qd, qdd;
    for (int i = 0; i < 50; ++i) {
      const double t = 0.0371 * i - 0.2;
      r.evaluate(t, q, qd, qdd);
      for (int j = 0; j < r.dof(); ++j) {
        double x, xd, xdd;
        r.channel(j).evaluate(t, x, xd, xdd);
        INFO(stage << ": t = " << t << ", channel " << j);
        REQUIRE(q(j) == x);
        REQUIRE(qd(j) == xd);
        REQUIRE(qdd(j) == xdd);
      }
    }
  };
  check_bits("built");
  std::map<std::pair<double, int>, int> sizes;
  for (const auto& g : r.bank().groups()) sizes[{g.period_s, g.harmonics}] = g.joint.size();
  CHECK(sizes == std::map<std::pair<double, int>, int>{
                     {{1.1, 8}, 10}, {{1.1, 5}, 6}, {{0.9, 8}, 8}, {{0.9, 3}, 3}});
  r.set_offset(3, 0.75);   // a Fourier channel
  r.set_offset(4, -0.5);   // a constant
  r.set_offset(10, 0.25);  // a sinusoid
  CHECK(r.offset(3) == 0.75);
  CHECK(r.offset(4) == -0.5);
  check_bits("offsets moved");
  const Channel fourier = r.channel(6);
  r.set_channel(6, Channel::constant(0.1));
  check_bits("a Fourier channel replaced by a constant");
  r.set_channel(6, fourier);
  r.add_channel(Channel::fourier_absolute(
      fit_fourier_series(table.phase(), table.column("knee_deg"), 8, 1.1), kDegToRad));
  check_bits("restored, and one channel added");
  CHECK(r.dof() == 32);
  CHECK_THROWS_AS(r.set_channel(r.dof(), Channel::constant(0.0)), std::out_of_range);
}

TEST_CASE("reference: a bank group refuses more than kMaxDof channels and the reference is kept",
          "[reference]") {
  const auto table = load_gait_csv(winter_csv());
  const FourierSeries knee = fit_fourier_series(table.phase(), table.column("knee_deg"), 8, 1.1);
  Reference r(std::vector<Channel>(rpbc::kMaxDof, Channel::fourier_absolute(knee, kDegToRad)));
  REQUIRE(r.bank().groups().size() == 1);
  CHECK_THROWS_AS(r.add_channel(Channel::fourier_absolute(knee, kDegToRad)), std::logic_error);
  CHECK(r.dof() == rpbc::kMaxDof);  // unchanged, and still evaluates
  rpbc::VectorN q, qd, qdd;
  r.evaluate(0.3, q, qd, qdd);
  double x, xd, xdd;
  r.channel(0).evaluate(0.3, x, xd, xdd);
  CHECK(q(rpbc::kMaxDof - 1) == x);
}
