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
// Throughput of the Tsallis metrics against ITK's own MI metrics, in the same run, on the same 3D pair:
// Colin27 T1 (181x217x181, 1 mm) against itself under a rigid transform (rotation about the centre and a shift),
// every voxel of the fixed image, 64 bins, the same number of work units for every metric.
//
//   TsallisMetricBenchmark [image.nii.gz] [--threads N] [--repeats R]
//
// Prints, for every metric and call, the median time over R rounds (each round calls every metric once), the voxels
// per second, and the ratios of this module's metrics to ITK's Mattes and JointHistogram metrics, taken within each
// round. Ratios are what to compare across machines.
#include "itkFastCorrelationImageToImageMetricv4.h"
#include "itkNormalizedTsallisMutualInformationImageToImageMetricv4.h"
#include "itkTsallisMutualInformationImageToImageMetricv4.h"

#include "itkCorrelationImageToImageMetricv4.h"
#include "itkEuler3DTransform.h"
#include "itkImageFileReader.h"
#include "itkJointHistogramMutualInformationImageToImageMetricv4.h"
#include "itkMattesMutualInformationImageToImageMetricv4.h"
#include "itkMultiThreaderBase.h"

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <functional>
#include <iomanip>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

namespace
{
using ImageType = itk::Image<float, 3>;
using TransformType = itk::Euler3DTransform<double>;

template <typename TMetric>
typename TMetric::Pointer
Setup(typename TMetric::Pointer metric, const ImageType * image, TransformType * transform, unsigned int threads)
{
  metric->SetFixedImage(image);
  metric->SetMovingImage(image);
  metric->SetMovingTransform(transform);
  metric->SetMaximumNumberOfWorkUnits(threads);
  metric->Initialize();
  return metric;
}
} // namespace

int
main(int argc, char * argv[])
{
  std::string  path = TSALLIS_COLIN27;
  unsigned int threads = 2;
  unsigned int repeats = 5;
  for (int i = 1; i < argc; ++i)
  {
    const std::string a = argv[i];
    if (a == "--threads" && i + 1 < argc)
    {
      threads = static_cast<unsigned int>(std::max(1, std::atoi(argv[++i])));
    }
    else if (a == "--repeats" && i + 1 < argc)
    {
      repeats = static_cast<unsigned int>(std::max(1, std::atoi(argv[++i])));
    }
    else if (a == "--help" || a == "-h")
    {
      std::cout << "Usage: TsallisMetricBenchmark [image] [--threads N (2)] [--repeats R (5)]\n";
      return 0;
    }
    else if (!a.empty() && a[0] == '-')
    {
      std::cerr << "TsallisMetricBenchmark: unknown option '" << a << "'\n";
      return 2;
    }
    else
    {
      path = a;
    }
  }
  itk::MultiThreaderBase::SetGlobalDefaultNumberOfThreads(threads);

  ImageType::Pointer image;
  try
  {
    image = itk::ReadImage<ImageType>(path);
  }
  catch (const itk::ExceptionObject & e)
  {
    std::cerr << "TsallisMetricBenchmark: cannot read '" << path << "': " << e.GetDescription() << '\n';
    return 1;
  }
  const auto   size = image->GetLargestPossibleRegion().GetSize();
  const double voxels = static_cast<double>(image->GetLargestPossibleRegion().GetNumberOfPixels());

  // Rotation of about 5, -3 and 8 degrees about the image centre and a shift of (4, -3, 5) mm.
  auto                            transform = TransformType::New();
  itk::ContinuousIndex<double, 3> centreIndex;
  for (unsigned int d = 0; d < 3; ++d)
  {
    centreIndex[d] = (size[d] - 1) / 2.0;
  }
  ImageType::PointType centre;
  image->TransformContinuousIndexToPhysicalPoint(centreIndex, centre);
  transform->SetCenter(centre);
  transform->SetRotation(0.087, -0.052, 0.14);
  TransformType::OutputVectorType shift;
  shift[0] = 4.0;
  shift[1] = -3.0;
  shift[2] = 5.0;
  transform->SetTranslation(shift);

  std::cout << "Image " << path << " " << size << ", " << voxels << " voxels; " << threads << " work units; median of "
            << repeats << " rounds\n\n";

  using Enums = itk::TsallisMetricv4Enums;
  using MI = itk::TsallisMutualInformationImageToImageMetricv4<ImageType>;
  using NMI = itk::NormalizedTsallisMutualInformationImageToImageMetricv4<ImageType>;
  using Mattes = itk::MattesMutualInformationImageToImageMetricv4<ImageType, ImageType>;
  using JH = itk::JointHistogramMutualInformationImageToImageMetricv4<ImageType, ImageType>;
  using Correlation = itk::CorrelationImageToImageMetricv4<ImageType, ImageType>;
  using FastCorrelation = itk::FastCorrelationImageToImageMetricv4<ImageType>;

  auto mattes = Mattes::New();
  mattes->SetNumberOfHistogramBins(64);
  Setup<Mattes>(mattes, image, transform, threads);
  auto jh = JH::New();
  jh->SetNumberOfHistogramBins(64);
  Setup<JH>(jh, image, transform, threads);

  auto correlation = Correlation::New();
  Setup<Correlation>(correlation, image, transform, threads);
  auto fastCorrelation = FastCorrelation::New();
  Setup<FastCorrelation>(fastCorrelation, image, transform, threads);

  auto nmiNearest = NMI::New();
  Setup<NMI>(nmiNearest, image, transform, threads);
  auto mitNearest = MI::New();
  mitNearest->SetEntropicIndex(1.1);
  Setup<MI>(mitNearest, image, transform, threads);
  auto nmiParzen = NMI::New();
  nmiParzen->SetHistogramEstimation(Enums::HistogramEstimation::ParzenWindow);
  Setup<NMI>(nmiParzen, image, transform, threads);
  auto miParzen = MI::New();
  miParzen->SetHistogramEstimation(Enums::HistogramEstimation::ParzenWindow);
  Setup<MI>(miParzen, image, transform, threads);

  itk::Array<double> derivative;
  double             value = 0.0;
  auto               valueOf = [&](auto & metric) { return [&] { value = metric->GetValue(); }; };
  auto               bothOf = [&](auto & metric) {
    return [&] {
      typename std::remove_reference_t<decltype(*metric)>::MeasureType v;
      metric->GetValueAndDerivative(v, derivative);
      value = v;
    };
  };

  // Rounds: every evaluation once per round, in the same order. A ratio is taken within each round (calls a
  // fraction of a second apart) and the median over the rounds is reported, so that load from other programs on a
  // shared machine, which changes over seconds, cancels out of the ratios.
  struct Row
  {
    std::string           name;
    std::function<void()> call;
    std::vector<double>   seconds;
    double                value{ 0.0 };
  };
  std::vector<Row> rows = {
    { "ITK Mattes MI              GetValue", valueOf(mattes), {} },
    { "ITK Mattes MI              GetValueAndDerivative", bothOf(mattes), {} },
    { "ITK JointHistogram MI      GetValue", valueOf(jh), {} },
    { "Tsallis NMI (q=1) nearest  GetValue", valueOf(nmiNearest), {} },
    { "Tsallis MI (q=1.1) nearest GetValue", valueOf(mitNearest), {} },
    { "Tsallis NMI (q=1) Parzen   GetValue", valueOf(nmiParzen), {} },
    { "Tsallis NMI (q=1) Parzen   GetValueAndDerivative", bothOf(nmiParzen), {} },
    { "Tsallis MI (q=1) Parzen    GetValueAndDerivative", bothOf(miParzen), {} },
    { "ITK Correlation            GetValue", valueOf(correlation), {} },
    { "Fast correlation (ncc)     GetValue", valueOf(fastCorrelation), {} },
  };
  enum RowIndex
  {
    MattesValue,
    MattesBoth,
    JHValue,
    NMINearest,
    MITNearest,
    NMIParzenValue,
    NMIParzenBoth,
    MIParzenBoth,
    CorrelationValue,
    FastCorrelationValue
  };
  for (auto & row : rows)
  {
    row.call(); // warm-up (caches, thread pool)
  }
  for (unsigned int r = 0; r < repeats; ++r)
  {
    for (auto & row : rows)
    {
      const auto start = std::chrono::steady_clock::now();
      row.call();
      row.seconds.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
      row.value = value;
    }
  }
  auto median = [](std::vector<double> v) {
    std::sort(v.begin(), v.end());
    const std::size_t n = v.size();
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
  };
  for (const auto & row : rows)
  {
    const double s = median(row.seconds);
    std::cout << std::left << std::setw(52) << row.name << std::right << std::setw(10) << std::fixed
              << std::setprecision(4) << s << " s  " << std::setw(8) << std::setprecision(1) << voxels / s / 1e6
              << " Mvoxel/s   value " << std::setprecision(6) << row.value << '\n';
  }
  std::cout << "\nNearest-bin fast path: " << (nmiNearest->GetUsedFastPath() ? "yes" : "no") << '\n';

  // Median over the rounds of the ratio within each round (and its range).
  auto ratio = [&](RowIndex theirs, RowIndex ours) {
    std::vector<double> q;
    for (unsigned int r = 0; r < repeats; ++r)
    {
      q.push_back(rows[theirs].seconds[r] / rows[ours].seconds[r]);
    }
    const auto         range = std::minmax_element(q.begin(), q.end());
    std::ostringstream os;
    os << std::fixed << std::setprecision(2) << median(q) << "x  (rounds " << *range.first << " to " << *range.second
       << ")";
    return os.str();
  };
  std::cout << "\nThroughput ratios, median over " << repeats << " rounds (higher is better for this module):\n"
            << "  NMI nearest GetValue    / Mattes GetValue               = " << ratio(MattesValue, NMINearest) << '\n'
            << "  NMI nearest GetValue    / JointHistogram GetValue       = " << ratio(JHValue, NMINearest) << '\n'
            << "  MIT nearest GetValue    / Mattes GetValue               = " << ratio(MattesValue, MITNearest) << '\n'
            << "  MIT nearest GetValue    / JointHistogram GetValue       = " << ratio(JHValue, MITNearest) << '\n'
            << "  NMI Parzen GetValue     / Mattes GetValue               = " << ratio(MattesValue, NMIParzenValue)
            << '\n'
            << "  NMI Parzen GetValueAndDerivative / Mattes GetValueAndDerivative = "
            << ratio(MattesBoth, NMIParzenBoth) << '\n'
            << "  MI Parzen GetValueAndDerivative  / Mattes GetValueAndDerivative = " << ratio(MattesBoth, MIParzenBoth)
            << '\n'
            << "  Fast correlation GetValue / ITK Correlation GetValue   = "
            << ratio(CorrelationValue, FastCorrelationValue) << '\n';
  return 0;
}
