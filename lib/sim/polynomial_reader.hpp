#pragma once
// Reads the last solver step's interpolating polynomial, x(t) and ẋ(t), for
// OdeIntegrator::interpolate. CVodeGetDky is compiled without optimisation in Debian's SUNDIALS
// and costs several times its arithmetic, twice per output: so the polynomial is summed here,
// with CVodeGetDky's coefficients in its order and the same vector kernels, over the Nordsieck
// vectors that a CVodeGetDky call has shown (kernels::LinearCombinationProbe). The first read
// at each order goes through CVodeGetDky and is compared bit for bit with the own sum (a
// mismatch switches the own sum off for the reader's life); after a failed solver call every
// read goes through CVodeGetDky.
#include <nvector/nvector_serial.h>

#include <vector>

#include "sim/interpolation_counts.hpp"
#include "sim/sundials_kernels.hpp"

namespace rpbc::sim {

class PolynomialReader {
 public:
  // `like`: CVODE's output vector for interpolations, whose ops (kernels::install_vector_ops)
  // the own sums use.
  explicit PolynomialReader(N_Vector like);
  ~PolynomialReader();
  PolynomialReader(const PolynomialReader&) = delete;
  PolynomialReader& operator=(const PolynomialReader&) = delete;

  // After every CVode call: true when it succeeded (its last step's q, h and t_n are then those
  // of the polynomial; a failed call may leave the history rescaled to a step it did not take),
  // false after a failure or a (re)initialisation.
  void polynomial_changed(bool current) { polynomial_current_ = current; }
  // x(t) and, unless xdot is null, ẋ(t) of CVODE `mem`'s last step, using dky as CVodeGetDky's
  // output; false (and NaN) when CVODE refuses t.
  bool read(void* mem, N_Vector dky, double t, double* x, double* xdot);
  const InterpolationCounts& counts() const { return counts_; }
  // Tests: compare every read with CVodeGetDky, not only each order's first.
  void compare_every(bool on) { compare_every_ = on; }

 private:
  // CVODE's Nordsieck vectors zn[j] as far as a CVodeGetDky call has shown them (allocated once,
  // in CVodeInit), and the own sums' output vector.
  N_Vector zn_[kernels::LinearCombinationProbe::kMaxVectors] = {};
  int known_ = 0;  // zn[0 .. known) are known
  N_Vector out_ = nullptr;
  std::vector<double> compare_x_, compare_xdot_;
  bool own_sum_ = true;  // cleared for good by a mismatch
  bool polynomial_current_ = false;
  unsigned orders_compared_ = 0;  // bit q: an own sum at order q, ẋ included, was compared
  bool compare_every_ = false;
  InterpolationCounts counts_;
};

}  // namespace rpbc::sim
