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
// Rigid registration of ITK's classic T1 / proton-density pair with the module's two metrics, the Tsallis mutual
// information and its normalised form, each driven by the hill-climbing optimiser on ITK's standard
// ImageRegistrationMethodv4 with a three-level pyramid.
//
//   RegisterWithTsallisMetric fixed.png moving.png [q (default 1)]
//
// With BrainT1SliceBorder20.png and BrainProtonDensitySliceR10X13Y17.png (ITK's example data) both metrics recover
// a rotation of about 10 degrees and, about the fixed image centre, a shift of about (13.1, 15.9) mm (the "13, 17"
// of the file name refer to another centre of rotation). One line per metric:
//
//   MIT rotation 9.96076 deg, translation [13.1641, 15.8672] mm, similarity 1.06994, 115 evaluations at the last level
//   NMIT rotation 9.96208 deg, translation [13.1016, 15.8711] mm, similarity 1.24849, 115 evaluations at the last level
#include "itkCenteredTransformInitializer.h"
#include "itkEuler2DTransform.h"
#include "itkHillClimbingOptimizerv4.h"
#include "itkImageFileReader.h"
#include "itkImageRegistrationMethodv4.h"
#include "itkNormalizedTsallisMutualInformationImageToImageMetricv4.h"
#include "itkRegistrationParameterScalesFromPhysicalShift.h"
#include "itkTsallisMutualInformationImageToImageMetricv4.h"

#include <cstdlib>
#include <iostream>

using ImageType = itk::Image<float, 2>;
using TransformType = itk::Euler2DTransform<double>;

// Registers moving to fixed with the given metric and prints the result on one line named by label.
template <typename TMetric>
void
Register(const char * label, TMetric * metric, const ImageType * fixed, const ImageType * moving)
{
  using RegistrationType = itk::ImageRegistrationMethodv4<ImageType, ImageType, TransformType>;
  metric->SetNumberOfHistogramBins(64);

  auto scales = itk::RegistrationParameterScalesFromPhysicalShift<TMetric>::New();
  scales->SetMetric(metric);
  auto optimizer = itk::HillClimbingOptimizerv4::New(); // steps in mm thanks to the physical-shift scales
  optimizer->SetScalesEstimator(scales);
  optimizer->SetInitialStepLength(4.0);
  optimizer->SetMinimumStepLength(1.0 / 256.0);

  // The paper's starting estimate: image centres aligned, no rotation, rotation about the fixed image centre.
  auto initial = TransformType::New();
  auto initializer = itk::CenteredTransformInitializer<TransformType, ImageType, ImageType>::New();
  initializer->SetTransform(initial);
  initializer->SetFixedImage(fixed);
  initializer->SetMovingImage(moving);
  initializer->GeometryOn();
  initializer->InitializeTransform();

  auto registration = RegistrationType::New();
  registration->SetInitialTransform(initial);
  registration->InPlaceOn();
  registration->SetFixedImage(fixed);
  registration->SetMovingImage(moving);
  registration->SetMetric(metric);
  registration->SetOptimizer(optimizer);
  // Three levels, as the paper's 6, 3 and 1.5 mm schedule: shrink 4, 2, 1 with Gaussian smoothing of 2, 1, 0 mm.
  typename RegistrationType::ShrinkFactorsArrayType shrink(3);
  shrink[0] = 4;
  shrink[1] = 2;
  shrink[2] = 1;
  typename RegistrationType::SmoothingSigmasArrayType sigmas(3);
  sigmas[0] = 2.0;
  sigmas[1] = 1.0;
  sigmas[2] = 0.0;
  registration->SetNumberOfLevels(3);
  registration->SetShrinkFactorsPerLevel(shrink);
  registration->SetSmoothingSigmasPerLevel(sigmas);
  registration->Update();

  const auto * result = registration->GetTransform();
  std::cout << label << " rotation " << result->GetAngle() * 180.0 / 3.14159265358979323846 << " deg, translation "
            << result->GetTranslation() << " mm, similarity " << -optimizer->GetValue() << ", "
            << optimizer->GetNumberOfMetricEvaluations() << " evaluations at the last level\n";
}

int
main(int argc, char * argv[])
{
  if (argc < 3)
  {
    std::cerr << "Usage: " << argv[0] << " fixed moving [q (default 1)]\n";
    return EXIT_FAILURE;
  }
  try
  {
    const auto   fixed = itk::ReadImage<ImageType>(argv[1]);
    const auto   moving = itk::ReadImage<ImageType>(argv[2]);
    const double q = argc > 3 ? std::atof(argv[3]) : 1.0;

    // value = -(S_A + S_B + (1 - q) S_A S_B - S_AB), Shannon MI at q = 1
    auto mit = itk::TsallisMutualInformationImageToImageMetricv4<ImageType>::New();
    mit->SetEntropicIndex(q);
    Register("MIT", mit.GetPointer(), fixed, moving);

    // value = -(S_A + S_B) / S_AB, Studholme's NMI at q = 1
    auto nmit = itk::NormalizedTsallisMutualInformationImageToImageMetricv4<ImageType>::New();
    nmit->SetEntropicIndex(q);
    Register("NMIT", nmit.GetPointer(), fixed, moving);
  }
  catch (const itk::ExceptionObject & e)
  {
    std::cerr << "RegisterWithTsallisMetric: " << e.GetDescription() << '\n';
    return EXIT_FAILURE;
  }
  return EXIT_SUCCESS;
}
