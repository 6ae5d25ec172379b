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
// The one measure specification of the module: names, "name:q", and a q given separately (a command line's --q).
#include "itkTsallisMetricFactory.h"

#include "itkImage.h"

#include "itkTsallisThrownMessage.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

namespace
{
using ImageType = itk::Image<float, 2>;
using Factory = itk::TsallisMetricFactory<ImageType>;

using itk::TsallisTest::ThrownMessage;
} // namespace

TEST(TsallisMetricFactory, ParsesNamesAndEntropicIndices)
{
  const auto mit = Factory::Parse("mit:0.9");
  EXPECT_EQ(mit.name, "mit");
  EXPECT_EQ(mit.q, 0.9);
  EXPECT_TRUE(mit.qGiven);
  const auto mi = Factory::Parse("mi");
  EXPECT_EQ(mi.name, "mi");
  EXPECT_EQ(mi.q, 1.0);
  EXPECT_FALSE(mi.qGiven);
  EXPECT_EQ(Factory::Parse("mi:1").q, 1.0); // Shannon measures accept their own q = 1
  for (const char * bad : { "bogus", "mit:0", "mit:-1", "mit:abc", "mit:", "mit:nan", "ecc:0.5", "ncc:2" })
  {
    EXPECT_FALSE(ThrownMessage([bad] { Factory::Parse(bad); }).empty()) << bad;
  }
  EXPECT_NE(ThrownMessage([] { Factory::Parse("bogus"); }).find("unknown measure 'bogus'"), std::string::npos);
}

TEST(TsallisMetricFactory, AcceptsASeparateQThatAgrees)
{
  EXPECT_EQ(Factory::Parse("mit:0.9", 0.9).q, 0.9);
  EXPECT_EQ(Factory::Parse("nmit", 1.5).q, 1.5);
  EXPECT_TRUE(Factory::Parse("nmit", 1.5).qGiven);
  for (const char * shannon : { "mi", "nmi", "ecc", "ncc", "mattes", "mi:1" })
  {
    EXPECT_EQ(Factory::Parse(shannon, 1.0).q, 1.0) << shannon;
  }
}

TEST(TsallisMetricFactory, RefusesASeparateQThatConflictsNamingBoth)
{
  const std::string twoIndices = ThrownMessage([] { Factory::Parse("mit:0.9", 0.5); });
  EXPECT_NE(twoIndices.find("'mit:0.9'"), std::string::npos) << twoIndices;
  EXPECT_NE(twoIndices.find("q = 0.5"), std::string::npos) << twoIndices;
  for (const char * shannon : { "mi", "nmi", "ecc", "ncc", "mattes" })
  {
    const std::string message = ThrownMessage([shannon] { Factory::Parse(shannon, 0.5); });
    EXPECT_NE(message.find("q = 0.5 conflicts with the measure '" + std::string(shannon) + "'"), std::string::npos)
      << message;
  }
  // The same words whether q comes after the colon or separately.
  EXPECT_EQ(ThrownMessage([] { Factory::Parse("nmi:0.5"); }), ThrownMessage([] { Factory::Parse("nmi", 0.5); }));
  EXPECT_FALSE(ThrownMessage([] { Factory::Parse("mit", 0.0); }).empty());
  EXPECT_FALSE(ThrownMessage([] { Factory::Parse("mit", std::numeric_limits<double>::quiet_NaN()); }).empty());
}

TEST(TsallisMetricFactory, CreatesTheMeasureOfTheSpecification)
{
  using MI = Factory::MutualInformationType;
  using NMI = Factory::NormalizedMutualInformationType;
  const auto   nmit = Factory::Create(Factory::Parse("nmit", 1.5), 32);
  const auto * n = dynamic_cast<const NMI *>(nmit.GetPointer());
  ASSERT_NE(n, nullptr);
  EXPECT_EQ(n->GetEntropicIndex(), 1.5);
  EXPECT_EQ(n->GetNumberOfHistogramBins(), 32u);
  EXPECT_EQ(n->GetNormalization(), itk::TsallisMetricv4Enums::Normalization::EntropyRatio);
  const auto ecc = Factory::Create("ecc");
  ASSERT_NE(dynamic_cast<const NMI *>(ecc.GetPointer()), nullptr);
  EXPECT_EQ(dynamic_cast<const NMI *>(ecc.GetPointer())->GetNormalization(),
            itk::TsallisMetricv4Enums::Normalization::EntropyCorrelationCoefficient);
  const auto mi = Factory::Create(Factory::Parse("mi", 1.0));
  ASSERT_NE(dynamic_cast<const MI *>(mi.GetPointer()), nullptr);
  EXPECT_EQ(dynamic_cast<const MI *>(mi.GetPointer())->GetEntropicIndex(), 1.0);
  EXPECT_FALSE(ThrownMessage([] { Factory::Create("nmi", 1); }).empty());
}
