// SPDX-License-Identifier: BSD-3-Clause
/**
 * @file GeneratorRandom.h
 * @brief The generators' random numbers (TreeGenerator, QSMGenerator; no VTK).
 *
 * mt19937 with uniform helpers of our own: std distributions differ between standard
 * libraries, and generated trees must be identical everywhere.
 */
#ifndef treeremodel_GeneratorRandom_h
#define treeremodel_GeneratorRandom_h

#include <cstdint>
#include <random>

namespace treeremodel
{

constexpr double GeneratorPi = 3.14159265358979323846;

class GeneratorRandom
{
public:
  explicit GeneratorRandom(std::uint32_t seed)
    : Engine(seed)
  {
  }

  /// [0, 1)
  double Uniform() { return static_cast<double>(this->Engine()) * (1.0 / 4294967296.0); }
  double Uniform(double lo, double hi) { return lo + (hi - lo) * this->Uniform(); }
  /// [lo, hi], multiply-shift instead of modulo to avoid bias
  int Integer(int lo, int hi)
  {
    const std::uint64_t span = static_cast<std::uint64_t>(hi - lo) + 1;
    return lo + static_cast<int>((static_cast<std::uint64_t>(this->Engine()) * span) >> 32);
  }
  bool Chance(double p) { return this->Uniform() < p; }

private:
  std::mt19937 Engine;
};

} // namespace treeremodel
#endif
