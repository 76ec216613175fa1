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

void Reference::evaluate(double t, VectorN& q_d, VectorN& qd_d, VectorN& qdd_d) const {
  const int n = dof();
  if (n > kMaxDof) throw std::logic_error("Reference: more channels than kMaxDof");
  if (q_d.size() != n) q_d.resize(n);
  if (qd_d.size() != n) qd_d.resize(n);
  if (qdd_d.size() != n) qdd_d.resize(n);
  // Fourier channels of one gait share their period: one sin/cos pair and one table of the
  // harmonics' cos(kθ), sin(kθ) serve them all.
  constexpr int kTable = 100;  // the schema's largest harmonics
  double cos_k[kTable], sin_k[kTable], rate_k[kTable], rate_sq_k[kTable];
  int filled = 0;
  double period = NAN, c1 = 0, s1 = 0;
  for (int j = 0; j < n; ++j) {
    const Channel& ch = channels[static_cast<std::size_t>(j)];
    if (ch.kind != ChannelKind::kFourier) {
      ch.evaluate(t, q_d(j), qd_d(j), qdd_d(j));
      continue;
    }
    if (ch.series.period_s != period) {
      period = ch.series.period_s;
      ch.series.fundamental(t, c1, s1);
      cos_k[0] = c1, sin_k[0] = s1;
      FourierSeries::fill_rates(period, 0, 1, rate_k, rate_sq_k);
      filled = 1;
    }
    double x, xd, xdd;
    const int h = ch.series.harmonics();
    if (h <= kTable) {
      if (h > filled) {
        FourierSeries::extend_table(c1, s1, filled, h, cos_k, sin_k);
        FourierSeries::fill_rates(period, filled, h, rate_k, rate_sq_k);
        filled = h;
      }
      ch.series.evaluate_table(cos_k, sin_k, rate_k, rate_sq_k, x, xd, xdd);
    } else {
      ch.series.evaluate(c1, s1, x, xd, xdd);
    }
    q_d(j) = ch.scale * (x - ch.series.mean) + ch.offset;  // as Channel::evaluate
    qd_d(j) = ch.scale * xd;
    qdd_d(j) = ch.scale * xdd;
  }
}

void Reference::set_offset(int joint, double offset) {
  channels.at(static_cast<std::size_t>(joint)).offset = offset;
}

double Reference::offset(int joint) const {
  return channels.at(static_cast<std::size_t>(joint)).offset;
}

void Reference::mean_removed(int joint, double t, double& q, double& qd, double& qdd) const {
  channels.at(static_cast<std::size_t>(joint)).mean_removed(t, q, qd, qdd);
}

Reference gait_reference(const GaitTable& table, const std::vector<std::string>& columns,
                         int harmonics, double period_s) {
  Reference r;
  r.channels.reserve(columns.size());
  for (const auto& c : columns)
    r.channels.push_back(fit_gait_channel(table, c, harmonics, period_s));
  return r;
}

}  // namespace rpbc::reference
