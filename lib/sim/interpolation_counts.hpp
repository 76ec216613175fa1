#pragma once
// How OdeIntegrator::interpolate's reads of CVODE's polynomial were served (PolynomialReader);
// apart from polynomial_reader.hpp so that the integrator's header needs no SUNDIALS header.

namespace rpbc::sim {

struct InterpolationCounts {
  long own = 0;         // summed by rpbc
  long cvode = 0;       // through CVodeGetDky
  long compared = 0;    // of those, also summed by rpbc and compared
  long mismatches = 0;  // comparisons whose bits differed (should stay 0)
};

}  // namespace rpbc::sim
