#include "reference/trajectory.hpp"

#include <cmath>
#include <stdexcept>
#include <utility>

#include "spec/error.hpp"

namespace rpbc::reference {

Channel Channel::constant(double value) {
  Channel c;
  c.kind = ChannelKind::kConstant;
  c.offset = value;
  return c;
}

Channel Channel::sinusoid(double offset, double amplitude, double frequency_hz, double phase_rad) {
  Channel c;
  c.kind = ChannelKind::kSinusoid;
  c.offset = offset;
  c.amplitude = amplitude;
  c.frequency_hz = frequency_hz;
  c.phase_rad = phase_rad;
  return c;
}

Channel Channel::fourier(FourierSeries series, double scale, double offset) {
  Channel c;
  c.kind = ChannelKind::kFourier;
  c.series = std::move(series);
  c.scale = scale;
  c.offset = offset;
  return c;
}

Channel Channel::fourier_absolute(FourierSeries series, double scale) {
  const double mean = series.mean;
  return fourier(std::move(series), scale, scale * mean);
}

void Channel::mean_removed(double t, double& q, double& qd, double& qdd) const {
  switch (kind) {
    case ChannelKind::kConstant:
      q = qd = qdd = 0.0;
      return;
    case ChannelKind::kSinusoid: {
      const double w = 2.0 * std::numbers::pi * frequency_hz;
      const double s = std::sin(w * t + phase_rad);
      const double c = std::cos(w * t + phase_rad);
      q = amplitude * s;
      qd = amplitude * w * c;
      qdd = -amplitude * w * w * s;
      return;
    }
    case ChannelKind::kFourier: {
      double x, xd, xdd;
      series.evaluate(t, x, xd, xdd);
      q = scale * (x - series.mean);
      qd = scale * xd;
      qdd = scale * xdd;
      return;
    }
  }
  throw std::logic_error("Channel: unknown kind");
}

void Channel::evaluate(double t, double& q, double& qd, double& qdd) const {
  mean_removed(t, q, qd, qdd);
  q += offset;
}

double column_unit_scale(const std::string& column) {
  const std::string suffix = "_deg";
  const bool deg = column.size() >= suffix.size() &&
                   column.compare(column.size() - suffix.size(), suffix.size(), suffix) == 0;
  return deg ? kDegToRad : 1.0;
}

Channel fit_gait_channel(const GaitTable& table, const std::string& column, int harmonics,
                         double period_s) {
  const auto& values = table.column(column);
  try {
    return Channel::fourier_absolute(fit_fourier_series(table.phase(), values, harmonics, period_s),
                                     column_unit_scale(column));
  } catch (const UserError& e) {
    // The fit does not know the file; name it and the column.
    throw UserError(table.file(), e.pointer(), "column " + column + ": " + e.message(), e.hint());
  }
}

Reference::Reference(std::vector<Channel> channels) : channels_(std::move(channels)) {
  rebuild_bank();
}

void Reference::add_channel(Channel channel) {
  channels_.push_back(std::move(channel));
  try {
    rebuild_bank();
  } catch (...) {  // channels and bank stay as they were
    channels_.pop_back();
    throw;
  }
}

void Reference::set_channel(int joint, Channel channel) {
  Channel& slot = channels_.at(static_cast<std::size_t>(joint));
  Channel previous = std::exchange(slot, std::move(channel));
  try {
    rebuild_bank();
  } catch (...) {
    slot = std::move(previous);
    throw;
  }
}

void Reference::rebuild_bank() {
  // Built aside and swapped in: a throw leaves the old bank whole.
  FourierBank bank;
  std::vector<int> others;
  for (int j = 0; j < dof(); ++j) {
    const Channel& ch = channels_[static_cast<std::size_t>(j)];
    if (ch.kind == ChannelKind::kFourier)
      bank.add(j, ch.series, ch.scale, ch.offset);
    else
      others.push_back(j);
  }
  bank_ = std::move(bank);
  other_channels_ = std::move(others);
}

void Reference::evaluate(double t, VectorN& q_d, VectorN& qd_d, VectorN& qdd_d) const {
  const int n = dof();
  if (n > kMaxDof) throw std::logic_error("Reference: more channels than kMaxDof");
  if (q_d.size() != n) q_d.resize(n);
  if (qd_d.size() != n) qd_d.resize(n);
  if (qdd_d.size() != n) qdd_d.resize(n);
  bank_.evaluate(t, q_d.data(), qd_d.data(), qdd_d.data());
  for (const int j : other_channels_)
    channels_[static_cast<std::size_t>(j)].evaluate(t, q_d(j), qd_d(j), qdd_d(j));
}

void Reference::set_offset(int joint, double offset) {
  channels_.at(static_cast<std::size_t>(joint)).offset = offset;
  bank_.set_offset(joint, offset);
}

double Reference::offset(int joint) const {
  return channels_.at(static_cast<std::size_t>(joint)).offset;
}

void Reference::mean_removed(int joint, double t, double& q, double& qd, double& qdd) const {
  channels_.at(static_cast<std::size_t>(joint)).mean_removed(t, q, qd, qdd);
}

Reference gait_reference(const GaitTable& table, const std::vector<std::string>& columns,
                         int harmonics, double period_s) {
  std::vector<Channel> channels;
  channels.reserve(columns.size());
  for (const auto& c : columns) channels.push_back(fit_gait_channel(table, c, harmonics, period_s));
  return Reference(std::move(channels));
}

}  // namespace rpbc::reference
