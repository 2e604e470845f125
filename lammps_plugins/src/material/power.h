// x^n for the exponents of the artificial stress weight (no LAMMPS types).
#ifndef EROSIM_MATERIAL_POWER_H
#define EROSIM_MATERIAL_POWER_H

#include <cmath>

namespace erosim {

// n as a positive integer, or 0 where it is not one
inline int integer_exponent(double n)
{
  return (n >= 1.0 && n <= 64.0 && n == std::floor(n)) ? static_cast<int>(n) : 0;
}

// x^n, by repeated multiplication where n_int = integer_exponent(n) > 0: the force pass takes
// one power per pair, and with pow() the 2D block with the artificial stress ran about a third
// slower (docs/pair_sph_solid.md, Cost)
inline double power(double x, double n, int n_int)
{
  if (n_int <= 0) return std::pow(x, n);
  double p = x;
  for (int k = 1; k < n_int; k++) p *= x;
  return p;
}

}    // namespace erosim

#endif
