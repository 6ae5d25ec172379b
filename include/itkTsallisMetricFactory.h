/*=========================================================================
 *
 *  Copyright NumFOCUS
 *
 *  Licensed under the Apache License, Version 2.0 (the "License");
 *  you may not use this file except in compliance with the License.
 *  You may obtain a copy of the License at
 *
 *         http://www.apache.org/licenses/LICENSE-2.0.txt
 *
 *  Unless required by applicable law or agreed to in writing, software
 *  distributed under the License is distributed on an "AS IS" BASIS,
 *  WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express or implied.
 *  See the License for the specific language governing permissions and
 *  limitations under the License.
 *
 *=========================================================================*/
#ifndef itkTsallisMetricFactory_h
#define itkTsallisMetricFactory_h

#include "itkFastCorrelationImageToImageMetricv4.h"
#include "itkMattesMutualInformationImageToImageMetricv4.h"
#include "itkNormalizedTsallisMutualInformationImageToImageMetricv4.h"
#include "itkTsallisMutualInformationImageToImageMetricv4.h"

#include <cmath>
#include <cstdlib>
#include <string>
#include <vector>

namespace itk
{
/** \class TsallisMetricFactory
 * \brief Creates the v4 image metrics of the paper's comparison by name ("mi", "nmit:0.9", ...).
 *
 * This is a plain helper (not an ObjectFactoryBase): the experiments and the tsallis tool name measures as text.
 * Names, and the similarity S they maximise (each metric's GetValue() returns -S):
 * | name     | metric                                                    | S                                   |
 * |----------|-----------------------------------------------------------|-------------------------------------|
 * | `mi`     | TsallisMutualInformationImageToImageMetricv4, q = 1       | \f$H_A + H_B - H_{AB}\f$ (Shannon)   |
 * | `nmi`    | NormalizedTsallisMutualInformationImageToImageMetricv4, q = 1 | \f$(H_A + H_B)/H_{AB}\f$ (Studholme) |
 * | `ecc`    | normalised metric, EntropyCorrelationCoefficient, q = 1   | \f$2\,MI/(H_A + H_B)\f$ (Maes)       |
 * | `mit`    | TsallisMutualInformationImageToImageMetricv4, index q     | \f$S_A + S_B + (1-q) S_A S_B - S_{AB}\f$ |
 * | `nmit`   | NormalizedTsallisMutualInformationImageToImageMetricv4, q | \f$(S_A + S_B)/S_{AB}\f$             |
 * | `ncc`    | FastCorrelationImageToImageMetricv4 (the paper's "Correlation") | \f$\rho^2\f$, as
 * CorrelationImageToImageMetricv4 | | `mattes` | MattesMutualInformationImageToImageMetricv4 (for comparison) |
 * Parzen-window Shannon MI          |
 *
 * The histogram metrics use the paper's estimate (NearestBin, each image's [min, max] in NumberOfBins bins,
 * default 64); Mattes uses the same number of bins. A specification "name:q" (e.g. "mit:0.9", "nmit:1.5") sets
 * q; q is only meaningful for `mit` and `nmit` and must be finite and positive; `mi`, `nmi` and `ecc` are q = 1
 * by definition, so giving them another q is an error. Parse(text, q) combines the text with a q given separately
 * (a command line's --q): agreeing values are accepted, conflicting ones refused naming both. ECC is a monotone
 * function of NMI (ECC = 2 - 2/NMI), so an optimiser that only compares values finds the same optimum for both.
 *
 * Bad names and values throw itk::ExceptionObject with a one-line message.
 *
 * \par References
 * H. T. Amaral-Silva et al., "Validation of Tsallis Entropy In Inter-Modality Neuroimage Registration".
 * C. Studholme, D. L. G. Hill, D. J. Hawkes, "An overlap invariant entropy measure of 3D medical image alignment",
 * Pattern Recognition 32 (1999) 71-86. F. Maes et al., IEEE TMI 16 (1997) 187-198.
 *
 * \ingroup TsallisRegistration
 */
template <typename TFixedImage, typename TMovingImage = TFixedImage, typename TVirtualImage = TFixedImage>
class TsallisMetricFactory
{
public:
  using MetricType = ImageToImageMetricv4<TFixedImage, TMovingImage, TVirtualImage, double>;
  using MetricPointer = typename MetricType::Pointer;
  using MutualInformationType = TsallisMutualInformationImageToImageMetricv4<TFixedImage, TMovingImage, TVirtualImage>;
  using NormalizedMutualInformationType =
    NormalizedTsallisMutualInformationImageToImageMetricv4<TFixedImage, TMovingImage, TVirtualImage>;

  /** A parsed measure name. */
  struct Specification
  {
    std::string name;            ///< one of GetNames()
    double      q{ 1.0 };        ///< entropic index
    bool        qGiven{ false }; ///< whether the text gave q
  };

  /** The names Create() accepts. */
  static std::vector<std::string>
  GetNames()
  {
    return { "mi", "nmi", "ecc", "mit", "nmit", "ncc", "mattes" };
  }

  /** Whether the measure takes an entropic index (mit, nmit). */
  static bool
  TakesEntropicIndex(const std::string & name)
  {
    return name == "mit" || name == "nmit";
  }

  /** Parses "name" or "name:q"; throws on an unknown name, a q that is not a positive number, or a q given to a
   * measure that has none. */
  static Specification
  Parse(const std::string & text)
  {
    Specification     spec;
    const std::size_t colon = text.find(':');
    spec.name = text.substr(0, colon);
    bool known = false;
    for (const auto & n : GetNames())
    {
      known = known || n == spec.name;
    }
    if (!known)
    {
      std::string list;
      for (const auto & n : GetNames())
      {
        list += (list.empty() ? "" : ", ") + n;
      }
      itkGenericExceptionMacro("unknown measure '" << spec.name << "' (known: " << list << ")");
    }
    if (colon != std::string::npos)
    {
      spec.q = ParseEntropicIndex(text.substr(colon + 1));
      spec.qGiven = true;
    }
    VerifyEntropicIndexUse(spec);
    return spec;
  }

  /** Parses "name" or "name:q" together with a q given separately (a command line's --q): the one measure
   * specification every caller uses. A separate q that agrees with the text is accepted ("mit:0.9" with 0.9,
   * "mi" with 1); one that conflicts with it is refused naming both ("mit:0.9" with 0.5, "mi" with 0.5). */
  static Specification
  Parse(const std::string & text, double separateQ)
  {
    return WithEntropicIndex(Parse(text), separateQ);
  }

  /** The specification with a separately given q: see Parse(text, separateQ). */
  static Specification
  WithEntropicIndex(const Specification & spec, double q)
  {
    Specification combined = spec;
    combined.q = q;
    combined.qGiven = true;
    VerifyEntropicIndexUse(combined); // q finite and > 0, and 1 for the measures defined at q = 1
    if (spec.qGiven && q != spec.q)
    {
      itkGenericExceptionMacro("the measure '" << spec.name << ':' << spec.q << "' and q = " << q
                                               << " give two different entropic indices; give q once");
    }
    return combined;
  }

  /** Parses a q value: a finite number > 0. */
  static double
  ParseEntropicIndex(const std::string & text)
  {
    char *       end = nullptr;
    const double q = std::strtod(text.c_str(), &end);
    if (text.empty() || end == nullptr || *end != '\0' || !std::isfinite(q) || !(q > 0.0))
    {
      itkGenericExceptionMacro("the entropic index q must be a number > 0, not '" << text << "'");
    }
    return q;
  }

  /** Creates the metric of a parsed specification with the given number of histogram bins (>= 2). */
  static MetricPointer
  Create(const Specification & spec, unsigned int numberOfBins = 64)
  {
    VerifyEntropicIndexUse(spec);
    if (numberOfBins < 2)
    {
      itkGenericExceptionMacro("the number of histogram bins must be at least 2, not " << numberOfBins);
    }
    if (spec.name == "mi" || spec.name == "mit")
    {
      auto metric = MutualInformationType::New();
      metric->SetEntropicIndex(spec.name == "mi" ? 1.0 : spec.q);
      metric->SetNumberOfHistogramBins(numberOfBins);
      return metric.GetPointer();
    }
    if (spec.name == "nmi" || spec.name == "nmit" || spec.name == "ecc")
    {
      auto metric = NormalizedMutualInformationType::New();
      metric->SetEntropicIndex(spec.name == "nmit" ? spec.q : 1.0);
      metric->SetNumberOfHistogramBins(numberOfBins);
      if (spec.name == "ecc")
      {
        metric->SetNormalization(TsallisMetricv4Enums::Normalization::EntropyCorrelationCoefficient);
      }
      return metric.GetPointer();
    }
    if (spec.name == "ncc")
    {
      // Value only; a gradient optimiser needs CorrelationImageToImageMetricv4, which has the same value.
      return FastCorrelationImageToImageMetricv4<TFixedImage, TMovingImage, TVirtualImage>::New().GetPointer();
    }
    if (spec.name == "mattes")
    {
      auto metric = MattesMutualInformationImageToImageMetricv4<TFixedImage, TMovingImage, TVirtualImage>::New();
      metric->SetNumberOfHistogramBins(numberOfBins);
      return metric.GetPointer();
    }
    itkGenericExceptionMacro("unknown measure '" << spec.name << "'");
  }

  /** Parses and creates in one call: Create("nmit:0.9", 64). */
  static MetricPointer
  Create(const std::string & text, unsigned int numberOfBins = 64)
  {
    return Create(Parse(text), numberOfBins);
  }

private:
  static void
  VerifyEntropicIndexUse(const Specification & spec)
  {
    if (!std::isfinite(spec.q) || !(spec.q > 0.0))
    {
      itkGenericExceptionMacro("the entropic index q must be a number > 0, not " << spec.q);
    }
    if (spec.qGiven && !TakesEntropicIndex(spec.name) && spec.q != 1.0)
    {
      itkGenericExceptionMacro("q = " << spec.q << " conflicts with the measure '" << spec.name
                                      << "', which is defined at q = 1 (q belongs to mit and nmit)");
    }
  }
};
} // namespace itk

#endif
