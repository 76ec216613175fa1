// The contact-consistent hip reference (model card "Reference gait", the option): stance depth,
// C² joins, the swing segment, the default left alone, spec mistakes, and the heel load.
#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>

#include "cli_support.hpp"
#include "model/kinematics.hpp"
#include "spec/contact_consistent_hip.hpp"
#include "spec/experiment_loader.hpp"
#include "spec/hip_offset.hpp"
#include "test_support.hpp"

using namespace rpbc;
using namespace rpbc::test;

namespace {

constexpr double kPreload = 0.032;
const char* const kDefaultSpec = "experiments/paper_low_impedance.json";
const char* const kConsistentSpec = "experiments/paper_low_impedance_contact_consistent.json";

spec::LoadedSpec load(const char* spec, const std::vector<std::string>& sets = {}) {
  return spec::load_experiment(source_path(spec), sets);
}

// The builder's inputs as the loader has them: the default spec's reference (its hip channel is
// the mean-removed hip-height shape plus an offset, which the builder does not read).
spec::ContactConsistentHip build(int samples, double blend = 0.1) {
  const auto s = load(kDefaultSpec);
  const auto& e = s.experiment;
  spec::ContactConsistentOptions o;
  o.preload_m = kPreload;
  o.stance_end = 0.61;
  o.blend = blend;
  o.samples = samples;
  return spec::contact_consistent_hip(e.model, e.environment, e.reference, 0, o, "f", "/p");
}

// The lowest contact point's gap at time t with reference `ref`.
double lowest_gap(const sim::Experiment& e, const reference::Reference& ref, double t) {
  model::Workspace ws(e.model);
  VectorN q(e.dof()), qd(e.dof()), qdd(e.dof());
  std::vector<double> gaps(e.environment.points.size());
  ref.evaluate(t, q, qd, qdd);
  model::update_kinematics(e.model, ws, q);
  contact::contact_gaps(e.model, ws, e.environment, gaps.data());
  return *std::min_element(gaps.begin(), gaps.end());
}

// One-sided estimates at sample i (periodic indices) of the value and the first two
// derivatives with respect to the phase, from the left (i, i−1, …) and from the right.
struct Sides {
  double value_l, value_r, d1_l, d1_r, d2_l, d2_r;
};
Sides one_sided(const std::vector<double>& x, std::size_t i) {
  const auto n = static_cast<long>(x.size());
  const auto at = [&](long k) { return x[static_cast<std::size_t>(((k % n) + n) % n)]; };
  const double h = 1.0 / static_cast<double>(n);
  const long c = static_cast<long>(i);
  Sides s;
  // Left: the samples up to i, extrapolated; right: from i on (second order for both).
  s.value_l = 3 * at(c - 1) - 3 * at(c - 2) + at(c - 3);
  s.value_r = at(c);
  s.d1_l = (3 * at(c) - 4 * at(c - 1) + at(c - 2)) / (2 * h);
  s.d1_r = (-3 * at(c) + 4 * at(c + 1) - at(c + 2)) / (2 * h);
  s.d2_l = (2 * at(c) - 5 * at(c - 1) + 4 * at(c - 2) - at(c - 3)) / (h * h);
  s.d2_r = (2 * at(c) - 5 * at(c + 1) + 4 * at(c + 2) - at(c + 3)) / (h * h);
  return s;
}

// The largest jumps of value, first and second phase derivative at the joins (phase 0, blend,
// stance_end − blend, stance_end) of a signal sampled at n points.
struct Jumps {
  double value = 0, d1 = 0, d2 = 0;
};
Jumps join_jumps(const std::vector<double>& x, double blend, double stance_end) {
  const auto n = static_cast<double>(x.size());
  Jumps j;
  for (const double phase : {0.0, blend, stance_end - blend, stance_end}) {
    const auto i = static_cast<std::size_t>(std::lround(phase * n)) % x.size();
    const Sides s = one_sided(x, i);
    j.value = std::max(j.value, std::abs(s.value_l - s.value_r));
    j.d1 = std::max(j.d1, std::abs(s.d1_l - s.d1_r));
    j.d2 = std::max(j.d2, std::abs(s.d2_l - s.d2_r));
  }
  return j;
}

std::string paper(const char* spec) {
  return shell_quote(source_path(spec).string());
}

}  // namespace

TEST_CASE("contact-consistent hip: the lowest contact point stays at the preload in mid-stance",
          "[reference][contact_consistent]") {
  const auto s = load(kConsistentSpec);
  const auto& e = s.experiment;
  const auto hip = build(2000);
  // The loader's hip channel is this fit, with the spec's 8 harmonics.
  const auto& ch = e.reference.channel(0);
  REQUIRE(ch.kind == reference::ChannelKind::kFourier);
  CHECK(ch.series.harmonics() == 8);
  CHECK(ch.series.cos_coeff == hip.series.cos_coeff);
  CHECK(ch.series.sin_coeff == hip.series.sin_coeff);
  CHECK(hip.gap_slope == Approx(1.0));  // the vertical slide

  // Pre-fit: exactly δ up to the foot-flat rounding, never deeper.
  const double rounding = spec::kFootFlatRounding_m * std::log(2.0);
  auto ref = e.reference;
  for (std::size_t i = 0; i < hip.phase.size(); ++i) {
    if (hip.weight[i] != 1.0) continue;
    ref.set_channel(0, reference::Channel::constant(hip.samples[i]));
    const double depth = -lowest_gap(e, ref, hip.phase[i] * 1.1);
    CHECK(depth <= kPreload + 1e-12);
    CHECK(depth >= kPreload - rounding - 1e-12);
  }

  // Fitted: within the fit error of δ over [blend, stance_end − blend] (30.5–34.8 mm measured;
  // the 8-harmonic series departs from the samples by up to 5.0 mm, most in the joins).
  CHECK(hip.fit_max_error < 0.006);
  const double tol = hip.fit_max_error * std::abs(hip.gap_slope) + rounding + 1e-9;
  double shallowest = INFINITY, deepest = -INFINITY;
  for (int k = 0; k <= 4000; ++k) {
    const double phase = 0.1 + (0.51 - 0.1) * k / 4000.0;
    const double depth = -lowest_gap(e, e.reference, phase * 1.1);
    shallowest = std::min(shallowest, depth);
    deepest = std::max(deepest, depth);
  }
  INFO("mid-stance depth " << shallowest * 1000 << "–" << deepest * 1000 << " mm, tolerance "
                           << tol * 1000 << " mm");
  CHECK(std::abs(deepest - kPreload) <= tol);
  CHECK(std::abs(shallowest - kPreload) <= tol);
  CHECK(std::abs(deepest - kPreload) < 0.003);
  CHECK(std::abs(shallowest - kPreload) < 0.003);
  CHECK(hip.fitted_depth_min == Approx(shallowest).margin(2e-4));
  CHECK(hip.fitted_depth_max == Approx(deepest).margin(2e-4));
}

TEST_CASE("contact-consistent hip: the pre-fit signal is periodic and C² across the joins",
          "[reference][contact_consistent]") {
  const auto hip = build(8000);
  const Jumps smooth = join_jumps(hip.samples, 0.1, 0.61);
  // Scales of the signal: its largest first and second phase derivatives.
  double d1_max = 0, d2_max = 0;
  for (std::size_t i = 0; i < hip.samples.size(); ++i) {
    const Sides s = one_sided(hip.samples, i);
    d1_max = std::max(d1_max, std::abs(s.d1_r));
    d2_max = std::max(d2_max, std::abs(s.d2_r));
  }
  INFO("jumps: value " << smooth.value << ", d1 " << smooth.d1 << " (max " << d1_max << "), d2 "
                       << smooth.d2 << " (max " << d2_max << ")");
  CHECK(smooth.value < 1e-6);
  CHECK(smooth.d1 < 2e-4 * d1_max);
  CHECK(smooth.d2 < 2e-3 * d2_max);

  // The same check tells a C¹ join (cubic smoothstep) and a C⁰ join (linear ramp) apart.
  const auto with_weight = [&](auto step) {
    std::vector<double> x(hip.samples.size());
    for (std::size_t i = 0; i < x.size(); ++i) {
      const double p = hip.phase[i];
      const double w = p >= 0.61  ? 0.0
                       : p < 0.1  ? step(p / 0.1)
                       : p > 0.51 ? step((0.61 - p) / 0.1)
                                  : 1.0;
      x[i] = hip.swing[i] + w * (hip.stance[i] - hip.swing[i]);
    }
    return x;
  };
  const Jumps c1 = join_jumps(with_weight([](double u) { return u * u * (3 - 2 * u); }), 0.1, 0.61);
  const Jumps c0 = join_jumps(with_weight([](double u) { return u; }), 0.1, 0.61);
  CHECK(c1.d1 < 1e-3 * d1_max);
  CHECK(c1.d2 > 0.1 * d2_max);
  CHECK(c0.d1 > 0.1 * d1_max);

  // The weight itself: 0 in swing, 1 in mid-stance, periodic in the phase.
  CHECK(spec::stance_weight(0.0, 0.61, 0.1) == 0.0);
  CHECK(spec::stance_weight(0.3, 0.61, 0.1) == 1.0);
  CHECK(spec::stance_weight(0.8, 0.61, 0.1) == 0.0);
  CHECK(spec::stance_weight(1.05, 0.61, 0.1) == Approx(spec::stance_weight(0.05, 0.61, 0.1)));
  CHECK(spec::stance_weight(0.05, 0.61, 0.1) == Approx(0.5));
}

TEST_CASE("contact-consistent hip: the swing follows the hip-height shape and clears the belt",
          "[reference][contact_consistent]") {
  const auto s = load(kDefaultSpec);
  const auto& e = s.experiment;
  const auto hip = build(2000);
  CHECK(hip.swing_offset == std::max(hip.matching_offset, hip.clearing_offset));
  auto ref = e.reference;
  double lowest = INFINITY;
  for (std::size_t i = 0; i < hip.phase.size(); ++i) {
    if (hip.phase[i] < 0.61) continue;
    CHECK(hip.samples[i] == hip.swing[i]);
    double h, hd, hdd;
    e.reference.mean_removed(0, hip.phase[i] * 1.1, h, hd, hdd);
    CHECK(hip.swing[i] - h == Approx(hip.swing_offset).margin(1e-12));
    ref.set_channel(0, reference::Channel::constant(hip.samples[i]));
    lowest = std::min(lowest, lowest_gap(e, ref, hip.phase[i] * 1.1));
  }
  CHECK(lowest == Approx(0.005).margin(1e-9));  // the clearance binds for this card's leg
}

TEST_CASE("contact-consistent hip: stance_end defaults to /reference/stance_fraction",
          "[reference][contact_consistent]") {
  const std::string block = "/reference/joints/hip/offset/contact_consistent";
  const auto implicit = load(kConsistentSpec, {block + "={}", "/reference/stance_fraction=0.6"});
  const auto explicit_ = load(kConsistentSpec, {block + "={\"stance_end\": 0.6}"});
  const auto other = load(kConsistentSpec, {block + "={\"stance_end\": 0.62}"});
  const auto& a = implicit.experiment.reference.channel(0).series;
  CHECK(a.cos_coeff == explicit_.experiment.reference.channel(0).series.cos_coeff);
  CHECK(a.cos_coeff != other.experiment.reference.channel(0).series.cos_coeff);
  CHECK(implicit.resolved["reference"]["joints"]["hip"]["offset"]["contact_consistent"]["blend"] ==
        0.1);
}

TEST_CASE("contact-consistent hip: off by default, the preload offset is solved as before",
          "[reference][contact_consistent]") {
  const auto s = load(kDefaultSpec);
  const auto& e = s.experiment;
  const auto& ch = e.reference.channel(0);
  REQUIRE(ch.kind == reference::ChannelKind::kFourier);
  const auto table = reference::load_gait_csv(source_path("experiments/data/winter_stride.csv"));
  const auto fitted = reference::fit_gait_channel(table, "hip_height_m", 8, 1.1);
  CHECK(ch.series.cos_coeff == fitted.series.cos_coeff);
  CHECK(ch.series.sin_coeff == fitted.series.sin_coeff);
  auto zero = e.reference;
  zero.set_offset(0, 0.0);
  CHECK(ch.offset ==
        spec::solve_preload_offset(e.model, e.environment, zero, 0, kPreload, 1.1, "f", "/p"));
  CHECK(!s.resolved["reference"]["joints"]["hip"]["offset"].contains("contact_consistent"));
}

TEST_CASE("a gait on the belt without a solved hip offset warns that the feet never touch",
          "[reference]") {
  auto has = [](const std::vector<std::string>& warnings, const std::string& text) {
    return std::any_of(warnings.begin(), warnings.end(),
                       [&](const std::string& w) { return w.find(text) != std::string::npos; });
  };
  // The hip-height column as is (about 0.8 m): the feet stay far above the belt.
  const auto bare =
      load(kDefaultSpec, {R"(/reference/joints/hip={"kind": "gait", "column": "hip_height_m"})"});
  CHECK(has(bare.warnings, "contact point toe never touches the belt in stance"));
  CHECK(has(bare.warnings, "no joint's offset is solved from a preload"));
  // With the preload solved the same reference loads both points: nothing to say.
  CHECK_FALSE(has(load(kDefaultSpec).warnings, "never touches"));
  // A preload too small is blamed on the preload.
  const auto shallow = load(kDefaultSpec, {"/reference/joints/hip/offset/preload_m=-0.05"});
  CHECK(has(shallow.warnings, "never touches the belt in stance"));
  CHECK(has(shallow.warnings, "the preload is too small"));
}

TEST_CASE("contact-consistent hip: spec mistakes exit 2 with file and JSON pointer",
          "[reference][contact_consistent][cli]") {
  const auto out = cli_temp_dir() / "cc_bad";
  std::filesystem::remove_all(out);
  const std::string block = "/reference/joints/hip/offset/contact_consistent";
  struct Case {
    std::vector<std::string> sets;
    std::string pointer, message;
  } cases[] = {
      {{"/reference/joints/hip/offset={\"offset\": 0.0, \"contact_consistent\": {}}"},
       block,
       "needs \"preload_m\""},
      {{"/reference/joints/hip/offset={\"contact_consistent\": {}}"}, block, "needs \"preload_m\""},
      {{block + "/blend=0.4"}, block + "/blend", "do not fit in the stance"},
      {{block + "/stance_end=1.5"}, block + "/stance_end", ""},
      {{block + "/blnd=0.1"}, block + "/blnd", "unknown key"},
      {{"/reference/joints/hip/offset={\"offset\": 0.0}",
        "/reference/joints/thigh/offset={\"preload_m\": 0.032, \"contact_consistent\": {}}"},
       "/reference/joints/thigh/offset/contact_consistent",
       "needs a prismatic joint"},
  };
  for (const auto& c : cases) {
    std::string args = "simulate " + paper(kConsistentSpec) + " --out " + shell_quote(out.string());
    for (const auto& set : c.sets) args += " --set " + shell_quote(set);
    const Run r = run_rpbc(args);
    INFO(args << " -> " << r.err);
    CHECK(r.exit_code == 2);
    CHECK_THAT(r.err, Catch::Contains("paper_low_impedance_contact_consistent.json: " + c.pointer));
    CHECK_THAT(r.err, Catch::Contains(c.message));
    CHECK_FALSE(std::filesystem::exists(out / "summary.json"));
  }
}

TEST_CASE("contact-consistent hip: needs the model's first joint, a slide across the belt",
          "[reference][contact_consistent]") {
  const auto s = load(kDefaultSpec);
  const auto& e = s.experiment;
  spec::ContactConsistentOptions o;
  // A model whose slide is not the first joint (the knee made prismatic for the check).
  model::Model m = e.model;
  m.joints[2].type = model::JointType::Prismatic;
  try {
    spec::contact_consistent_hip(m, e.environment, e.reference, 2, o, "spec.json", "/block");
    FAIL("no error");
  } catch (const UserError& err) {
    CHECK(err.pointer() == "/block");
    CHECK_THAT(err.what(), Catch::Contains("the model's first joint"));
  }
  contact::Environment none = e.environment;
  none.points.clear();
  CHECK_THROWS_AS(spec::contact_consistent_hip(e.model, none, e.reference, 0, o, "f", "/p"),
                  UserError);
}

TEST_CASE("contact-consistent hip: loads the heel more than the default reference",
          "[reference][contact_consistent][cli]") {
  const auto dir = cli_temp_dir();
  double heel[2], toe[2];
  int k = 0;
  for (const char* spec : {kDefaultSpec, kConsistentSpec}) {
    const auto out = dir / ("cc_heel_" + std::to_string(k));
    std::filesystem::remove_all(out);
    const Run r = run_rpbc("simulate " + paper(spec) + " --out " + shell_quote(out.string()) +
                           " --set /duration_s=2.2 --quiet");
    INFO(r.err);
    REQUIRE(r.exit_code == 0);
    const auto summary = nlohmann::json::parse(read_all(out / "summary.json"));
    CHECK(summary["warnings"].empty());
    heel[k] = summary["contacts"]["heel"]["peak_normal_force_N"].get<double>();
    toe[k] = summary["contacts"]["toe"]["peak_normal_force_N"].get<double>();
    ++k;
  }
  INFO("heel " << heel[0] << " -> " << heel[1] << " N, toe " << toe[0] << " -> " << toe[1] << " N");
  CHECK(heel[0] < 250);  // the card's 100–250 N for the human hip-height signal
  CHECK(heel[1] > 4 * heel[0]);
  CHECK(toe[1] > 0.5 * toe[0]);  // the toe keeps its load
}
