/*=========================================================================
 *  Deterministic random numbers for the phantom generators: std::mt19937
 *  is specified exactly by the standard, its distributions are not, so the
 *  conversions are written here and every platform draws the same phantom.
 *=========================================================================*/
#ifndef tsallisPhantomRandom_h
#define tsallisPhantomRandom_h

#include <algorithm>
#include <cmath>
#include <random>

namespace tsallis
{
/** Uniform, normal (Box-Muller) and Poisson draws from one std::mt19937. */
class PhantomRandom
{
public:
  explicit PhantomRandom(unsigned int seed)
    : m_Generator(seed)
  {}

  /** In (0, 1). */
  double
  Uniform()
  {
    return (static_cast<double>(m_Generator()) + 0.5) / 4294967296.0;
  }

  /** In (a, b). */
  double
  Uniform(double a, double b)
  {
    return a + (b - a) * Uniform();
  }

  /** Standard normal. */
  double
  Normal()
  {
    if (m_HasSpare)
    {
      m_HasSpare = false;
      return m_Spare;
    }
    constexpr double pi = 3.14159265358979323846;
    const double     r = std::sqrt(-2.0 * std::log(Uniform()));
    const double     theta = 2.0 * pi * Uniform();
    m_Spare = r * std::sin(theta);
    m_HasSpare = true;
    return r * std::cos(theta);
  }

  /** A Poisson count of mean lambda >= 0: Knuth's product of uniforms below 30, the rounded normal approximation
   * N(lambda, lambda) (clamped at 0) from 30 on. */
  double
  Poisson(double lambda)
  {
    if (!(lambda > 0.0))
    {
      return 0.0;
    }
    if (lambda < 30.0)
    {
      const double limit = std::exp(-lambda);
      double       product = Uniform();
      double       k = 0.0;
      while (product > limit)
      {
        product *= Uniform();
        k += 1.0;
      }
      return k;
    }
    return std::max(0.0, std::round(lambda + std::sqrt(lambda) * Normal()));
  }

private:
  std::mt19937 m_Generator;
  bool         m_HasSpare{ false };
  double       m_Spare{ 0.0 };
};
} // namespace tsallis

#endif
