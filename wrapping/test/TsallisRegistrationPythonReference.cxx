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
// The C++ side of the Python value test: prints the values of the Tsallis metrics for a 2D pair at one Euler2D
// transform about the fixed image's geometric centre, one "name q value" line each, with 17 significant digits.
//
//   TsallisRegistrationPythonReference fixed.png moving.png angle_rad tx ty q...
//
// Only the PNG reader is registered (below): ITK's test directories define ITK_IO_FACTORY_REGISTER_MANAGER, which
// would register, and need linking, every I/O module of the ITK build.
#undef ITK_IO_FACTORY_REGISTER_MANAGER
#include "itkEuler2DTransform.h"
#include "itkImageFileReader.h"
#include "itkNormalizedTsallisMutualInformationImageToImageMetricv4.h"
#include "itkPNGImageIOFactory.h"
#include "itkTsallisMutualInformationImageToImageMetricv4.h"

#include <cstdio>
#include <cstdlib>
#include <iostream>

int
main(int argc, char * argv[])
{
  if (argc < 7)
  {
    std::cerr << "Usage: " << argv[0] << " fixed.png moving.png angle_rad tx ty q...\n";
    return EXIT_FAILURE;
  }
  using ImageType = itk::Image<float, 2>;
  itk::PNGImageIOFactory::RegisterOneFactory();
  try
  {
    const auto fixed = itk::ReadImage<ImageType>(argv[1]);
    const auto moving = itk::ReadImage<ImageType>(argv[2]);

    auto                            transform = itk::Euler2DTransform<double>::New();
    itk::ContinuousIndex<double, 2> centreIndex;
    for (unsigned int d = 0; d < 2; ++d)
    {
      centreIndex[d] = 0.5 * (fixed->GetLargestPossibleRegion().GetSize()[d] - 1.0);
    }
    ImageType::PointType centre;
    fixed->TransformContinuousIndexToPhysicalPoint(centreIndex, centre);
    transform->SetCenter(centre);
    transform->SetAngle(std::atof(argv[3]));
    itk::Euler2DTransform<double>::OutputVectorType translation;
    translation[0] = std::atof(argv[4]);
    translation[1] = std::atof(argv[5]);
    transform->SetTranslation(translation);

    for (int i = 6; i < argc; ++i)
    {
      const double q = std::atof(argv[i]);
      auto         mit = itk::TsallisMutualInformationImageToImageMetricv4<ImageType>::New();
      auto         nmit = itk::NormalizedTsallisMutualInformationImageToImageMetricv4<ImageType>::New();
      for (itk::ImageToImageMetricv4<ImageType, ImageType> * metric :
           { static_cast<itk::ImageToImageMetricv4<ImageType, ImageType> *>(mit.GetPointer()),
             static_cast<itk::ImageToImageMetricv4<ImageType, ImageType> *>(nmit.GetPointer()) })
      {
        metric->SetFixedImage(fixed);
        metric->SetMovingImage(moving);
        metric->SetMovingTransform(transform);
      }
      mit->SetEntropicIndex(q);
      nmit->SetEntropicIndex(q);
      mit->Initialize();
      nmit->Initialize();
      std::printf("mit %.17g %.17g\n", q, mit->GetValue());
      std::printf("nmit %.17g %.17g\n", q, nmit->GetValue());
    }
  }
  catch (const itk::ExceptionObject & e)
  {
    std::cerr << "TsallisRegistrationPythonReference: " << e.GetDescription() << '\n';
    return EXIT_FAILURE;
  }
  return EXIT_SUCCESS;
}
