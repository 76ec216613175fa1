#pragma once
// The desired joint trajectory q_d(t) with q̇_d, q̈_d: one channel per joint, each a closed-form
// function of time so the derivatives are exact and evaluation never allocates.
#include <numbers>
#include <string>
#include <vector>

#include "model/types.hpp"
#include "reference/fourier_bank.hpp"
#include "reference/fourier_series.hpp"
#include "reference/gait_table.hpp"

namespace rpbc::reference {

inline constexpr double kDegToRad = std::numbers::pi / 180.0;

enum class ChannelKind { kConstant, kSinusoid, kFourier };

// A plain tagged struct (no virtual dispatch): the hot loop switches on `kind`.
//   constant: q = offset
//   sinusoid: q = offset + amplitude * sin(2 pi frequency_hz t + phase_rad)
//   Fourier:  q = scale * (x(t) - series.mean) + offset
// In every kind `offset` is the mean of q, so setting it moves the channel without changing its
// shape; e.g. a hip-height channel q1_d = h - mean(h) + o is scale 1, offset o.
struct Channel {
  ChannelKind kind = ChannelKind::kConstant;
  double offset = 0.0;
  double amplitude = 0.0;
  double frequency_hz = 0.0;
  double phase_rad = 0.0;
  double scale = 1.0;
  FourierSeries series;

  static Channel constant(double value);
  static Channel sinusoid(double offset, double amplitude, double frequency_hz, double phase_rad);
  static Channel fourier(FourierSeries series, double scale, double offset);
  // q = scale * x(t): the series' own mean is kept (offset = scale * mean), e.g. degrees
  // to radians with scale = kDegToRad.
  static Channel fourier_absolute(FourierSeries series, double scale);

  void evaluate(double t, double& q, double& qd, double& qdd) const;
  // q - offset and its derivatives: the zero-mean shape, for solving the offset elsewhere.
  void mean_removed(double t, double& q, double& qd, double& qdd) const;
};

// Unit conversion implied by a column name: kDegToRad for names ending in "_deg", else 1
// (metres and radians are already SI).
double column_unit_scale(const std::string& column);

// Fits one column of a gait table (phase stretched to period_s) and converts it to SI units:
// q = column_unit_scale(column) * x(t). UserErrors name the table's file.
Channel fit_gait_channel(const GaitTable& table, const std::string& column, int harmonics,
                         double period_s);

// One channel per joint, in joint order. The channels are read through channels() and changed
// only through the members below, which keep the evaluation's Fourier bank in step with them.
class Reference {
 public:
  Reference() = default;
  explicit Reference(std::vector<Channel> channels);

  int dof() const { return static_cast<int>(channels_.size()); }
  const std::vector<Channel>& channels() const { return channels_; }
  const Channel& channel(int joint) const { return channels_.at(static_cast<std::size_t>(joint)); }
  void add_channel(Channel channel);
  // Replaces a joint's channel (std::out_of_range for a bad index).
  void set_channel(int joint, Channel channel);

  // Writes all joints; vectors of another size are resized to dof(), which for the bounded
  // VectorN never allocates. Throws std::logic_error if dof() > kMaxDof.
  void evaluate(double t, VectorN& q_d, VectorN& qd_d, VectorN& qdd_d) const;

  // Offsets and shapes by joint index (std::out_of_range for a bad index).
  void set_offset(int joint, double offset);
  double offset(int joint) const;
  void mean_removed(int joint, double t, double& q, double& qd, double& qdd) const;

  // The evaluation's grouping of the Fourier channels (for inspection and tests).
  const FourierBank& bank() const { return bank_; }

 private:
  void rebuild_bank();

  std::vector<Channel> channels_;
  // The Fourier channels, grouped by period and harmonics (one sin/cos pair and one pass over
  // the harmonics per group); every other channel is evaluated on its own.
  FourierBank bank_;
  std::vector<int> other_channels_;
};

// One Fourier channel per named column, in the order given.
Reference gait_reference(const GaitTable& table, const std::vector<std::string>& columns,
                         int harmonics, double period_s);

}  // namespace rpbc::reference
