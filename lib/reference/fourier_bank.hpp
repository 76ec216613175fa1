#pragma once
// The Fourier channels of a reference in the layout its evaluation wants: channels with the
// same period and number of harmonics form a group whose coefficients are stored harmonic by
// harmonic, one lane per channel, so a single pass over the harmonics sums every channel of the
// group (the lanes vectorise), with the harmonics' rates k·w and (k·w)² computed once at build.
// Each lane does FourierSeries::evaluate's products and sums in its order: the same bits, as
// long as the compiler contracts no a·b + c into a fused multiply-add (the project builds
// with -ffp-contract=off).
#include <vector>

#include "model/types.hpp"
#include "reference/fourier_series.hpp"

namespace rpbc::reference {

class FourierBank {
 public:
  // Lanes come in blocks of this many (a partial block is padded with zero coefficients, its
  // results unused), so the inner loop has a fixed trip count.
  static constexpr int kLaneBlock = 4;
  // A group holds at most kMaxDof channels, in this many lanes.
  static constexpr int kMaxLanes = (kMaxDof + kLaneBlock - 1) / kLaneBlock * kLaneBlock;

  struct Group {
    double period_s = 1.0;
    int harmonics = 0;
    int lanes = 0;                  // a multiple of kLaneBlock
    std::vector<int> joint;         // lane → joint (the real lanes only)
    std::vector<double> cos_coeff;  // harmonic i, lane l at [i·lanes + l]
    std::vector<double> sin_coeff;
    std::vector<double> mean, scale, offset;  // per lane: q = scale·(x − mean) + offset
    std::vector<double> rate, rate_sq;        // per harmonic k = i + 1: k·w and (k·w)²
  };

  // Adds a Fourier channel of `joint` (q = scale·(x(t) − series.mean) + offset) to the group
  // of its period and harmonics, opening one if there is none. std::logic_error when the group
  // would hold more than kMaxDof channels.
  void add(int joint, const FourierSeries& series, double scale, double offset);
  // Moves a joint's offset (a joint not in the bank: no effect).
  void set_offset(int joint, double offset);

  // Writes q, q̇, q̈ of every joint in the bank (arrays indexed by joint).
  void evaluate(double t, double* q, double* qd, double* qdd) const;

  // Groups sharing a period come one after another, so they share the fundamental's sin/cos.
  const std::vector<Group>& groups() const { return groups_; }

 private:
  std::vector<Group> groups_;
};

}  // namespace rpbc::reference
