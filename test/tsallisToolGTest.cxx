/*=========================================================================
 *  Tests of the tsallis tool's shared code: argument parsing, image and
 *  transform I/O, atomic output, JSON, RIRE corner files and the phantom.
 *=========================================================================*/
#include "tsallisCommon.h"
#include "tsallisPhantom.h"
#include "tsallisRire.h"
#include "tsallisText.h"

#include "itkEuler3DTransform.h"
#include "itkIdentityTransform.h"
#include "itkTranslationTransform.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <set>
#include <iostream>
#include <random>
#include <sstream>

namespace fs = std::filesystem;

namespace
{
/** A fresh empty directory for one test. */
fs::path
TestDirectory(const std::string & name)
{
  const fs::path dir = fs::temp_directory_path() / ("tsallisToolGTest-" + std::to_string(::getpid())) / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

bool
DataRequired()
{
  const char * v = std::getenv("TSALLIS_REQUIRE_DATA");
  return v != nullptr && std::string(v) == "1";
}

#define TSALLIS_NEED_FILE(path)                                                                                        \
  if (!fs::exists(path))                                                                                               \
  {                                                                                                                    \
    if (DataRequired())                                                                                                \
    {                                                                                                                  \
      FAIL() << "missing test data " << (path) << " (TSALLIS_REQUIRE_DATA=1)";                                         \
    }                                                                                                                  \
    GTEST_SKIP() << "missing test data " << (path);                                                                    \
  }

tsallis::PhantomImageType::Pointer
MakeImage(unsigned int nx, unsigned int ny, unsigned int nz, double spacing[3], double origin[3])
{
  auto                                   image = tsallis::PhantomImageType::New();
  tsallis::PhantomImageType::SizeType    size = { { nx, ny, nz } };
  tsallis::PhantomImageType::SpacingType sp;
  tsallis::PhantomImageType::PointType   o;
  for (unsigned int d = 0; d < 3; ++d)
  {
    sp[d] = spacing[d];
    o[d] = origin[d];
  }
  image->SetRegions(size);
  image->SetSpacing(sp);
  image->SetOrigin(o);
  image->Allocate();
  std::mt19937 g(5);
  float *      p = image->GetBufferPointer();
  for (std::size_t i = 0; i < image->GetPixelContainer()->Size(); ++i)
  {
    p[i] = static_cast<float>(g() % 100000) * 0.01f;
  }
  return image;
}

std::string
UsageMessage(const std::vector<std::string> & args, const std::function<void(tsallis::ArgumentParser &)> & get)
{
  tsallis::ArgumentParser parser("tsallis register", "Register.");
  parser.AddOption("q", "Q", "entropic index", "1");
  parser.AddOption("levels", "N", "pyramid levels", "3");
  parser.AddOption("steps", "LIST", "steps", "6,3,1.5");
  parser.AddOption("metric", "NAME", "measure", "tsallis");
  parser.AddFlag("verbose", "talk");
  try
  {
    parser.Parse(args);
    get(parser);
  }
  catch (const tsallis::UsageError & e)
  {
    return e.what();
  }
  return "";
}
} // namespace

// ------------------------------------------------------------------------------------------------ arguments

TEST(TsallisToolArguments, ValuesDefaultsAndFlags)
{
  tsallis::ArgumentParser parser("tsallis register", "Register.");
  parser.AddOption("q", "Q", "entropic index", "1");
  parser.AddOption("out", "FILE", "output", "", true);
  parser.AddOption("levels", "N", "pyramid levels", "3");
  parser.AddOption("steps", "LIST", "steps", "6,3,1.5");
  parser.AddOption("metric", "NAME", "measure", "tsallis");
  parser.AddOption("mask", "FILE", "optional mask");
  parser.AddFlag("verbose", "talk");
  ASSERT_TRUE(parser.Parse({ "--q", "1.5", "--out=a.tfm", "--verbose", "--steps", "4,-2,0.5" }));
  EXPECT_DOUBLE_EQ(parser.GetPositiveDouble("q"), 1.5);
  EXPECT_EQ(parser.GetString("out"), "a.tfm");
  EXPECT_EQ(parser.GetInt("levels", 2), 3); // default
  EXPECT_TRUE(parser.GetFlag("verbose"));
  EXPECT_TRUE(parser.IsSet("q"));
  EXPECT_FALSE(parser.IsSet("levels"));
  EXPECT_FALSE(parser.HasValue("mask"));
  EXPECT_EQ(parser.GetDoubleList("steps"), (std::vector<double>{ 4.0, -2.0, 0.5 }));
  EXPECT_EQ(parser.GetChoice("metric", { "tsallis", "shannon" }), "tsallis");

  const std::string help = parser.HelpText();
  EXPECT_NE(help.find("--q Q"), std::string::npos) << help;
  EXPECT_NE(help.find("(default: 6,3,1.5)"), std::string::npos) << help;
  EXPECT_NE(help.find("(required)"), std::string::npos) << help;

  tsallis::ArgumentParser helpParser("tsallis register", "Register.");
  helpParser.AddOption("q", "Q", "entropic index", "1");
  std::ostringstream helpOut;
  EXPECT_FALSE(helpParser.Parse({ "--q", "2", "--help" }, &helpOut));
  EXPECT_NE(helpOut.str().find("Usage: tsallis register"), std::string::npos);
}

TEST(TsallisToolArguments, OneClearErrorLine)
{
  EXPECT_EQ(UsageMessage({ "--q", "abc" }, [](tsallis::ArgumentParser & p) { p.GetPositiveDouble("q"); }),
            "tsallis register: --q must be a number greater than 0, got 'abc'");
  EXPECT_EQ(UsageMessage({ "--q", "0" }, [](tsallis::ArgumentParser & p) { p.GetPositiveDouble("q"); }),
            "tsallis register: --q must be a number greater than 0, got '0'");
  EXPECT_EQ(UsageMessage({ "--q", "1.5x" }, [](tsallis::ArgumentParser & p) { p.GetPositiveDouble("q"); }),
            "tsallis register: --q must be a number greater than 0, got '1.5x'");
  EXPECT_EQ(UsageMessage({ "--levels", "1" }, [](tsallis::ArgumentParser & p) { p.GetInt("levels", 2); }),
            "tsallis register: --levels must be an integer of at least 2, got '1'");
  EXPECT_EQ(UsageMessage({ "--levels", "2.5" }, [](tsallis::ArgumentParser & p) { p.GetInt("levels", 2); }),
            "tsallis register: --levels must be an integer of at least 2, got '2.5'");
  EXPECT_EQ(
    UsageMessage({ "--steps", "1,,2" }, [](tsallis::ArgumentParser & p) { p.GetDoubleList("steps", 0, 0, true); }),
    "tsallis register: --steps must be a comma-separated list of numbers greater than 0, got '1,,2'");
  EXPECT_EQ(UsageMessage({ "--steps", "1,2" }, [](tsallis::ArgumentParser & p) { p.GetDoubleList("steps", 3); }),
            "tsallis register: --steps must be a comma-separated list of 3 numbers, got '1,2'");
  EXPECT_EQ(UsageMessage({ "--metric", "nmi" },
                         [](tsallis::ArgumentParser & p) {
                           p.GetChoice("metric", { "tsallis", "shannon" });
                         }),
            "tsallis register: --metric must be one of tsallis, shannon, got 'nmi'");
  EXPECT_EQ(UsageMessage({ "--qq", "1" }, [](tsallis::ArgumentParser &) {}),
            "tsallis register: unknown option '--qq' (run 'tsallis register --help' for the options)");
  EXPECT_EQ(UsageMessage({ "--q" }, [](tsallis::ArgumentParser &) {}), "tsallis register: --q needs a value (Q)");
  EXPECT_EQ(UsageMessage({ "--q", "1", "--q", "2" }, [](tsallis::ArgumentParser &) {}),
            "tsallis register: --q is given more than once");
  EXPECT_EQ(UsageMessage({ "fixed.nii" }, [](tsallis::ArgumentParser &) {}),
            "tsallis register: unexpected argument 'fixed.nii' (options are written --name value; see --help)");
  EXPECT_EQ(UsageMessage({ "--verbose=1" }, [](tsallis::ArgumentParser &) {}),
            "tsallis register: --verbose is a flag and takes no value, got '1'");
}

TEST(TsallisToolArguments, RunCommandExitCodesAndOneLine)
{
  std::ostringstream captured;
  auto *             old = std::cerr.rdbuf(captured.rdbuf());
  const int usage = tsallis::RunCommand("tsallis x", []() -> int { throw tsallis::UsageError("tsallis x: bad"); });
  const int input = tsallis::RunCommand("tsallis x", []() -> int { throw tsallis::InputError("missing\nfile"); });
  const int runtime = tsallis::RunCommand("tsallis x", []() -> int { throw std::runtime_error("boom"); });
  const int ok = tsallis::RunCommand("tsallis x", [] { return 0; });
  std::cerr.rdbuf(old);
  EXPECT_EQ(usage, 2);
  EXPECT_EQ(input, 2);
  EXPECT_EQ(runtime, 1);
  EXPECT_EQ(ok, 0);
  EXPECT_EQ(captured.str(), "tsallis x: bad\ntsallis x: missing file\ntsallis x: boom\n");
}

TEST(TsallisToolArguments, ItkExceptionsLoseTheirPrefix)
{
  // What itkExceptionMacro and itkGenericExceptionMacro put before the message means nothing to a user.
  const auto text = [](const char * description) {
    return tsallis::ExceptionText(itk::ExceptionObject(__FILE__, __LINE__, description, "test"));
  };
  EXPECT_EQ(text("ITK ERROR: NormalizedTsallisMutualInformationImageToImageMetricv4(0x55bf22efb4e0): The fixed\n"
                 "  image is constant."),
            "The fixed image is constant.");
  EXPECT_EQ(text("ITK ERROR: plain message"), "plain message");
  EXPECT_EQ(text("no prefix (0x12): kept"), "no prefix (0x12): kept");
  EXPECT_EQ(text("Later ITK ERROR: Foo(0x1): kept"), "Later ITK ERROR: Foo(0x1): kept");

  // Through RunCommand: exit code 1 and the message alone.
  std::ostringstream captured;
  auto *             old = std::cerr.rdbuf(captured.rdbuf());
  const int          code = tsallis::RunCommand("tsallis x", []() -> int {
    throw itk::ExceptionObject(__FILE__, __LINE__, "ITK ERROR: Filter(0xdeadbeef): it broke", "test");
  });
  std::cerr.rdbuf(old);
  EXPECT_EQ(code, 1);
  EXPECT_EQ(captured.str(), "tsallis x: it broke\n");
}

// ------------------------------------------------------------------------------------------------ images

TEST(TsallisToolImages, WriteReadDimensionAndErrors)
{
  const fs::path dir = TestDirectory("images");
  double         spacing[3] = { 1.5, 2.0, 3.0 };
  double         origin[3] = { -10, 5, 7 };
  const auto     image = MakeImage(24, 20, 16, spacing, origin);
  const auto     nii = (dir / "a.nii.gz").string();
  const auto     mha = (dir / "a.mha").string();
  const auto     mhd = (dir / "b.mhd").string();   // data in b.zraw
  const auto     nhdr = (dir / "c.nhdr").string(); // data in c.raw.gz
  tsallis::WriteImage<3>(image, nii);
  tsallis::WriteImage<3>(image, mha);
  tsallis::WriteImage<3>(image, mhd);
  tsallis::WriteImage<3>(image, nhdr);
  for (const auto & path : { nii, mha, mhd, nhdr })
  {
    const auto info = tsallis::ReadImageInformation(path);
    EXPECT_EQ(info.dimension, 3u);
    EXPECT_EQ(info.size, (std::vector<std::size_t>{ 24, 20, 16 }));
    const auto back = tsallis::ReadImage<3>(path);
    EXPECT_EQ(back->GetLargestPossibleRegion(), image->GetLargestPossibleRegion());
    EXPECT_NEAR(back->GetSpacing()[2], 3.0, 1e-6);
    EXPECT_NEAR(back->GetOrigin()[0], -10.0, 1e-5);
    double maxDifference = 0.0;
    for (std::size_t i = 0; i < image->GetPixelContainer()->Size(); ++i)
    {
      maxDifference =
        std::max(maxDifference, std::abs(double(back->GetBufferPointer()[i] - image->GetBufferPointer()[i])));
    }
    EXPECT_EQ(maxDifference, 0.0) << path;
  }
  // No temporary files left behind by the atomic writes, and a detached header names its data file by its own name
  // (it named the temporary one before).
  std::set<std::string> names;
  for (const auto & entry : fs::directory_iterator(dir))
  {
    names.insert(entry.path().filename().string());
  }
  EXPECT_EQ(names, (std::set<std::string>{ "a.nii.gz", "a.mha", "b.mhd", "b.zraw", "c.nhdr", "c.raw.gz" }));
  std::ifstream     header(mhd);
  const std::string headerText((std::istreambuf_iterator<char>(header)), std::istreambuf_iterator<char>());
  EXPECT_NE(headerText.find("ElementDataFile = b.zraw"), std::string::npos) << headerText;

  // A 2D image, and a 3D file with a single slice, are 2D; mixing 2D and 3D is refused with both names.
  auto                                slice = tsallis::PhantomImageType::New();
  tsallis::PhantomImageType::SizeType size = { { 8, 9, 1 } };
  slice->SetRegions(size);
  slice->Allocate();
  slice->FillBuffer(1.0f);
  const auto slicePath = (dir / "slice.nii.gz").string();
  tsallis::WriteImage<3>(slice, slicePath);
  EXPECT_EQ(tsallis::GetImageDimension(slicePath), 2u);
  EXPECT_EQ(tsallis::ReadImage<2>(slicePath)->GetLargestPossibleRegion().GetSize()[1], 9u);
  try
  {
    tsallis::GetCommonImageDimension(slicePath, nii);
    FAIL() << "a 2D/3D mix was accepted";
  }
  catch (const tsallis::InputError & e)
  {
    const std::string m = e.what();
    EXPECT_NE(m.find("is 2D but the moving image"), std::string::npos) << m;
    EXPECT_NE(m.find("a.nii.gz' is 3D"), std::string::npos) << m;
  }
  EXPECT_EQ(tsallis::GetCommonImageDimension(nii, mha), 3u);
  EXPECT_THROW(tsallis::ReadImage<2>(nii), tsallis::InputError);

  // Missing file.
  try
  {
    tsallis::ReadImage<3>((dir / "missing.nii.gz").string());
    FAIL() << "a missing file was read";
  }
  catch (const tsallis::InputError & e)
  {
    EXPECT_NE(std::string(e.what()).find("no such file or directory"), std::string::npos) << e.what();
  }
  // Truncated .nii.gz: the header reads, the pixels do not.
  const auto truncated = (dir / "truncated.nii.gz").string();
  fs::copy_file(nii, truncated);
  fs::resize_file(truncated, fs::file_size(truncated) / 2);
  try
  {
    tsallis::ReadImage<3>(truncated);
    FAIL() << "a truncated file was read";
  }
  catch (const tsallis::InputError & e)
  {
    const std::string m = e.what();
    EXPECT_NE(m.find("truncated.nii.gz"), std::string::npos) << m;
    EXPECT_EQ(m.find('\n'), std::string::npos) << m;
  }
  // Truncated uncompressed NIfTI.
  const auto rawNii = (dir / "raw.nii").string();
  tsallis::WriteImage<3>(image, rawNii, false);
  fs::resize_file(rawNii, fs::file_size(rawNii) / 2);
  EXPECT_THROW(tsallis::ReadImage<3>(rawNii), tsallis::InputError);
  // Not an image at all.
  const auto text = (dir / "notes.txt").string();
  std::ofstream(text) << "hello\n";
  EXPECT_THROW(tsallis::ReadImageInformation(text), tsallis::InputError);
}

TEST(TsallisToolImages, ItkExample2DPair)
{
  const std::string png = std::string(TSALLIS_ITK_EXAMPLES_DATA) + "/BrainT1SliceBorder20.png";
  TSALLIS_NEED_FILE(png);
  EXPECT_EQ(tsallis::GetImageDimension(png), 2u);
  const auto image = tsallis::ReadImage<2>(png);
  EXPECT_EQ(image->GetLargestPossibleRegion().GetSize()[0], 221u);
  const std::string mhd =
    std::string(TSALLIS_ITK_EXAMPLES_DATA) + "/BrainProtonDensitySliceBorder20DirectionPlus30.mhd";
  if (fs::exists(mhd))
  {
    EXPECT_EQ(tsallis::GetCommonImageDimension(png, mhd), 2u);
  }
}

// ------------------------------------------------------------------------------------------------ safe output

TEST(TsallisToolOutput, AtomicWriteAndInputProtection)
{
  const fs::path dir = TestDirectory("output");
  const auto     target = (dir / "result.txt").string();
  tsallis::WriteTextFile(target, "first\n");
  // A writer that fails half-way leaves the old content and no temporary file.
  EXPECT_THROW(tsallis::WriteAtomically(target,
                                        [](const std::string & temporary) {
                                          std::ofstream(temporary) << "partial";
                                          throw std::runtime_error("disk full");
                                        }),
               std::runtime_error);
  EXPECT_EQ(tsallis::ReadTextFile(target), "first\n");
  EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator()), 1);
  tsallis::WriteTextFile(target, "second\n");
  EXPECT_EQ(tsallis::ReadTextFile(target), "second\n");
  EXPECT_THROW(tsallis::WriteTextFile((dir / "no-such-dir" / "x.txt").string(), "x"), std::runtime_error);

  // The same file under another spelling is an input.
  const auto sameFile = (dir / "." / "result.txt").string();
  try
  {
    tsallis::CheckNotAnInput("tsallis register", sameFile, { "other.nii", target });
    FAIL() << "writing over an input was accepted";
  }
  catch (const tsallis::UsageError & e)
  {
    EXPECT_EQ(std::string(e.what()),
              "tsallis register: refusing to write '" + sameFile + "' over the input '" + target + "'");
  }
  const auto link = (dir / "link.txt").string();
  fs::create_symlink(target, link);
  EXPECT_THROW(tsallis::CheckNotAnInput("tsallis register", link, { target }), tsallis::UsageError);
  EXPECT_NO_THROW(tsallis::CheckNotAnInput("tsallis register", (dir / "new.txt").string(), { target }));
}

// ------------------------------------------------------------------------------------------------ JSON

TEST(TsallisToolJson, NumbersStringsAndStructure)
{
  tsallis::Json j = tsallis::Json::Object();
  j.Set("third", 1.0 / 3.0)
    .Set("tenth", 0.1)
    .Set("n", 42)
    .Set("bad", std::nan(""))
    .Set("text", "a \"q\" \\ \n\t\x01")
    .Set("list", tsallis::Json::Array().Push(true).Push(nullptr).Push(-2.5e-300))
    .Set("empty", tsallis::Json::Object());
  const std::string compact = j.Dump(0);
  EXPECT_EQ(compact,
            "{\"third\":0.3333333333333333,\"tenth\":0.1,\"n\":42,\"bad\":null,"
            "\"text\":\"a \\\"q\\\" \\\\ \\n\\t\\u0001\",\"list\":[true,null,-2.5e-300],\"empty\":{}}");
  EXPECT_EQ(std::strtod(tsallis::Json::FormatNumber(1.0 / 3.0).c_str(), nullptr), 1.0 / 3.0);
  EXPECT_EQ(std::strtod(tsallis::Json::FormatNumber(std::acos(-1.0)).c_str(), nullptr), std::acos(-1.0));
  j.Set("n", 43); // replaces, keeps the order
  EXPECT_NE(j.Dump(2).find("  \"n\": 43,\n"), std::string::npos) << j.Dump(2);
  // Lists of numbers as the tool prints and records levels.
  EXPECT_EQ(tsallis::Json::FormatNumbers({ 6.0, 3.0, 1.5 }), "6,3,1.5");
  EXPECT_EQ(tsallis::Json::FormatNumbers({ 4.0, 2.0 }, "/"), "4/2");
  EXPECT_EQ(tsallis::Json::FormatNumbers({}), "");
}

// ------------------------------------------------------------------------------------------------ text and CSV

TEST(TsallisToolText, TrimAndSplitKeepEmptyParts)
{
  EXPECT_EQ(tsallis::Trim(" \t a b \r\n"), "a b");
  EXPECT_EQ(tsallis::Trim(" \t\r\n"), "");
  EXPECT_EQ(tsallis::Split("a,,b", ','), (std::vector<std::string>{ "a", "", "b" }));
  EXPECT_EQ(tsallis::Split("", ','), (std::vector<std::string>{ "" }));
  EXPECT_EQ(tsallis::Split(",", ','), (std::vector<std::string>{ "", "" }));
  EXPECT_EQ(tsallis::Split("3/4", '/'), (std::vector<std::string>{ "3", "4" }));
}

TEST(TsallisToolText, CsvQuotingRoundTrip)
{
  using V = std::vector<std::string>;
  EXPECT_EQ(tsallis::SplitCsvLine("a,\"b,c\",\"say \"\"hi\"\"\",,x\r"), (V{ "a", "b,c", "say \"hi\"", "", "x" }));
  EXPECT_EQ(tsallis::SplitCsvLine(""), (V{ "" }));
  EXPECT_EQ(tsallis::CsvField("plain"), "plain");
  EXPECT_EQ(tsallis::CsvField("a,b"), "\"a,b\"");
  EXPECT_EQ(tsallis::CsvField("5\" disk"), "\"5\"\" disk\"");
  EXPECT_EQ(tsallis::CsvField("two\nlines"), "\"two lines\"");
  // Every field without a newline comes back unchanged from a row of CsvField()s.
  const V     fields{ "", "x", ",", "\"", "\"\"", "a,\"b\",c", "tab\there", "cr\r", " padded " };
  std::string row = "first";
  for (const auto & f : fields)
  {
    row += "," + tsallis::CsvField(f);
  }
  V expected{ "first" };
  expected.insert(expected.end(), fields.begin(), fields.end());
  EXPECT_EQ(tsallis::SplitCsvLine(row), expected) << row;
}

// ------------------------------------------------------------------------------------------------ transforms

TEST(TsallisToolTransforms, RoundTripAllFormats)
{
  const fs::path dir = TestDirectory("transforms");
  auto           t = itk::Euler3DTransform<double>::New();
  t->SetRotation(0.1, -0.2, 0.3);
  itk::Euler3DTransform<double>::OutputVectorType translation;
  translation[0] = 1.0 / 3.0;
  translation[1] = -7.25;
  translation[2] = 100.125;
  t->SetTranslation(translation);
  itk::Point<double, 3> centre;
  centre[0] = 10;
  centre[1] = 20;
  centre[2] = -30;
  t->SetCenter(centre);
  for (const char * name : { "t.tfm", "t.txt", "t.h5", "t.mat" })
  {
    const auto path = (dir / name).string();
    tsallis::WriteTransform(t, path);
    const auto back = tsallis::ReadTransform(path);
    ASSERT_NE(back.GetPointer(), nullptr);
    EXPECT_STREQ(back->GetNameOfClass(), "Euler3DTransform") << name;
    const auto parameters = back->GetParameters();
    ASSERT_EQ(parameters.size(), 6u);
    for (unsigned int i = 0; i < 6; ++i)
    {
      EXPECT_NEAR(parameters[i], t->GetParameters()[i], 1e-12) << name << " parameter " << i;
    }
    EXPECT_NEAR(back->GetFixedParameters()[2], -30.0, 1e-12) << name;
  }
  EXPECT_THROW(tsallis::ReadTransform((dir / "missing.tfm").string()), tsallis::InputError);
  std::ofstream((dir / "junk.tfm").string()) << "#Insight Transform File V1.0\nnot a transform\n";
  EXPECT_THROW(tsallis::ReadTransform((dir / "junk.tfm").string()), tsallis::InputError);
}

// ------------------------------------------------------------------------------------------------ RIRE

namespace
{
itk::ImageBase<3>::Pointer
Geometry(unsigned int nx, unsigned int ny, unsigned int nz, double sx, double sy, double sz)
{
  auto                              image = itk::Image<float, 3>::New();
  itk::Image<float, 3>::SizeType    size = { { nx, ny, nz } };
  itk::Image<float, 3>::SpacingType spacing;
  spacing[0] = sx;
  spacing[1] = sy;
  spacing[2] = sz;
  image->SetRegions(size);
  image->SetSpacing(spacing);
  return itk::ImageBase<3>::Pointer(image.GetPointer());
}
} // namespace

TEST(TsallisToolRire, CornersInRireOrderAndRoundTrip)
{
  const auto geometry = Geometry(512, 512, 29, 0.653595, 0.653595, 4.0);
  const auto corners = tsallis::RireCornerPoints(geometry);
  EXPECT_NEAR(corners[0][0], 0.0, 1e-12);
  EXPECT_NEAR(corners[1][0], 511 * 0.653595, 1e-9); // 333.987
  EXPECT_NEAR(corners[1][1], 0.0, 1e-12);
  EXPECT_NEAR(corners[2][1], 511 * 0.653595, 1e-9);
  EXPECT_NEAR(corners[3][0], corners[3][1], 1e-12);
  EXPECT_NEAR(corners[4][2], 112.0, 1e-12);
  EXPECT_NEAR(corners[7][0] + corners[7][1] + corners[7][2], 2 * 511 * 0.653595 + 112.0, 1e-9);

  auto t = itk::Euler3DTransform<double>::New();
  t->SetRotation(0.05, -0.03, 0.2);
  itk::Euler3DTransform<double>::OutputVectorType translation;
  translation[0] = 3.5;
  translation[1] = -12.0;
  translation[2] = 7.25;
  t->SetTranslation(translation);
  auto rire = tsallis::MakeRireTransformation(t, geometry, "CT", "MR_T1", "001", "test method");
  rire.date = "2024-01-02";
  const std::string text = tsallis::FormatRireTransformation(rire);
  EXPECT_EQ(text.find("-------------------------------------------------------------------------\n"
                      "Transformation Parameters\n\nInvestigator(s): "),
            0u)
    << text;
  EXPECT_NE(text.find("\nPoint      x          y          z        new_x       new_y       new_z\n\n  1     0.0000 "),
            std::string::npos)
    << text;
  EXPECT_NE(text.find("\n  2   333.9870     0.0000     0.0000 "), std::string::npos) << text;
  EXPECT_NE(text.find("\n(All distances are in millimeters.)\n"), std::string::npos) << text;

  const fs::path dir = TestDirectory("rire");
  const auto     path = (dir / "ct_rire.txt").string();
  tsallis::WriteRireTransformation(rire, path);
  const auto back = tsallis::ReadRireTransformation(path);
  EXPECT_EQ(back.from, "CT");
  EXPECT_EQ(back.to, "MR_T1");
  EXPECT_EQ(back.patient, "001");
  EXPECT_EQ(back.method, "test method");
  EXPECT_EQ(back.date, "2024-01-02");
  for (unsigned int c = 0; c < 8; ++c)
  {
    EXPECT_LT(back.points[c].EuclideanDistanceTo(rire.points[c]), 1e-4);
    EXPECT_LT(back.newPoints[c].EuclideanDistanceTo(rire.newPoints[c]), 1e-4);
  }
  const auto self = tsallis::CompareRireTransformations(back, rire);
  EXPECT_LT(self.max, 1e-4);

  // A table with a missing row is refused.
  std::string broken = text;
  broken.erase(broken.find("\n  5 "), broken.find("\n  6 ") - broken.find("\n  5 "));
  EXPECT_THROW(tsallis::ParseRireTransformation(broken), tsallis::InputError);
}

TEST(TsallisToolRire, InverseHandling)
{
  const auto geometry = Geometry(128, 128, 15, 2.59, 2.59, 8.0);
  // Fixed -> moving translation by (3,4,0): the moving corner c is the fixed point c - (3,4,0).
  auto                                                   shift = itk::TranslationTransform<double, 3>::New();
  itk::TranslationTransform<double, 3>::OutputVectorType offset;
  offset[0] = 3.0;
  offset[1] = 4.0;
  offset[2] = 0.0;
  shift->SetOffset(offset);
  const auto rire = tsallis::MakeRireTransformation(shift, geometry);
  const auto forward = tsallis::MakeRireTransformationFromMovingToFixed(shift, geometry);
  for (unsigned int c = 0; c < 8; ++c)
  {
    EXPECT_NEAR(rire.newPoints[c][0], rire.points[c][0] - 3.0, 1e-12);
    EXPECT_NEAR(rire.newPoints[c][1], rire.points[c][1] - 4.0, 1e-12);
    EXPECT_NEAR(forward.newPoints[c][0], rire.points[c][0] + 3.0, 1e-12);
  }
  // A rotation + translation: mapping the new positions forward gives back the corners.
  auto t = itk::Euler3DTransform<double>::New();
  t->SetRotation(0.3, 0.1, -0.4);
  t->SetOffset(offset);
  const auto rotated = tsallis::MakeRireTransformation(t, geometry);
  for (unsigned int c = 0; c < 8; ++c)
  {
    EXPECT_LT(t->TransformPoint(rotated.newPoints[c]).EuclideanDistanceTo(rotated.points[c]), 1e-9);
    EXPECT_GT(rotated.newPoints[c].EuclideanDistanceTo(t->TransformPoint(rotated.points[c])), 1.0);
  }
}

TEST(TsallisToolRire, ErrorsWithKnownAnswers)
{
  const auto                                             geometry = Geometry(256, 256, 26, 1.25, 1.25, 4.0);
  auto                                                   identity = itk::IdentityTransform<double, 3>::New();
  auto                                                   shift = itk::TranslationTransform<double, 3>::New();
  itk::TranslationTransform<double, 3>::OutputVectorType offset;
  offset[0] = 3.0;
  offset[1] = 4.0;
  offset[2] = 0.0;
  shift->SetOffset(offset);
  const auto e = tsallis::CornerErrorsBetweenTransforms(identity, shift, geometry);
  for (const double v : e.perCorner)
  {
    EXPECT_NEAR(v, 5.0, 1e-12);
  }
  EXPECT_NEAR(e.mean, 5.0, 1e-12);
  EXPECT_NEAR(e.median, 5.0, 1e-12);
  EXPECT_NEAR(e.max, 5.0, 1e-12);

  // Rotation by theta about the z axis through the volume centre: every corner is at the in-plane radius
  // R = |(half extent x, half extent y)| and moves by the chord 2 R sin(theta / 2).
  const double          theta = 0.1;
  const double          hx = 0.5 * 255 * 1.25;
  const double          hy = 0.5 * 255 * 1.25;
  auto                  rotation = itk::Euler3DTransform<double>::New();
  itk::Point<double, 3> centre;
  centre[0] = hx;
  centre[1] = hy;
  centre[2] = 0.5 * 25 * 4.0;
  rotation->SetCenter(centre);
  rotation->SetRotation(0.0, 0.0, theta);
  const auto   r = tsallis::CornerErrorsBetweenTransforms(identity, rotation, geometry);
  const double expected = 2.0 * std::hypot(hx, hy) * std::sin(theta / 2.0);
  for (const double v : r.perCorner)
  {
    EXPECT_NEAR(v, expected, 1e-9);
  }
  // About the x axis through corner 1 (the origin): corner c moves by 2 |(y_c, z_c)| sin(theta / 2).
  auto aboutX = itk::Euler3DTransform<double>::New();
  aboutX->SetRotation(theta, 0.0, 0.0);
  const auto            x = tsallis::CornerErrorsBetweenTransforms(identity, aboutX, geometry);
  const auto            corners = tsallis::RireCornerPoints(geometry);
  std::array<double, 8> closedForm{};
  for (unsigned int c = 0; c < 8; ++c)
  {
    closedForm[c] = 2.0 * std::hypot(corners[c][1], corners[c][2]) * std::sin(theta / 2.0);
    EXPECT_NEAR(x.perCorner[c], closedForm[c], 1e-9) << "corner " << c + 1;
  }
  // Corners 1,2 (0); 5,6 (z = 100); 3,4 (y = 318.75); 7,8 (both): median = mean of the 4th and 5th smallest.
  const double zOnly = 2.0 * 100.0 * std::sin(theta / 2.0);
  const double yOnly = 2.0 * 318.75 * std::sin(theta / 2.0);
  EXPECT_NEAR(x.median, 0.5 * (zOnly + yOnly), 1e-9);
  EXPECT_NEAR(x.max, 2.0 * std::hypot(318.75, 100.0) * std::sin(theta / 2.0), 1e-9);
  EXPECT_NEAR(x.mean, (2 * zOnly + 2 * yOnly + 2 * closedForm[7]) / 8.0, 1e-9);

  // The file comparison agrees with the direct one (within the 4-decimal rounding), and refuses other volumes.
  const auto gold = tsallis::ParseRireTransformation(
    tsallis::FormatRireTransformation(tsallis::MakeRireTransformation(identity, geometry)));
  const auto result = tsallis::ParseRireTransformation(
    tsallis::FormatRireTransformation(tsallis::MakeRireTransformation(aboutX, geometry)));
  const auto fromFiles = tsallis::CompareRireTransformations(result, gold);
  for (unsigned int c = 0; c < 8; ++c)
  {
    EXPECT_NEAR(fromFiles.perCorner[c], x.perCorner[c], 2e-4);
  }
  const auto other = tsallis::MakeRireTransformation(identity, Geometry(10, 10, 10, 1, 1, 1));
  EXPECT_THROW(tsallis::CompareRireTransformations(other, gold), tsallis::InputError);
  const auto json = tsallis::ToJson(e).Dump(0);
  EXPECT_NE(json.find("\"mean\":5"), std::string::npos) << json;
}

// ------------------------------------------------------------------------------------------------ phantom

class TsallisToolPhantom : public ::testing::Test
{
protected:
  static void
  SetUpTestSuite()
  {
    if (fs::exists(TSALLIS_COLIN27))
    {
      s_Model = new tsallis::TissueModel(tsallis::BuildTissueModel(std::string(TSALLIS_COLIN27)));
      tsallis::PhantomOptions options;
      options.seed = 1;
      s_Phantom = new tsallis::Phantom(tsallis::SynthesisePhantom(*s_Model, options));
    }
  }
  static void
  TearDownTestSuite()
  {
    delete s_Phantom;
    delete s_Model;
    s_Phantom = nullptr;
    s_Model = nullptr;
  }
  static tsallis::TissueModel * s_Model;
  static tsallis::Phantom *     s_Phantom;
};
tsallis::TissueModel * TsallisToolPhantom::s_Model = nullptr;
tsallis::Phantom *     TsallisToolPhantom::s_Phantom = nullptr;

namespace
{
/** Centre of mass (physical) of the voxels of `labels` with a brain label whose physical point, mapped by
 * toOther, lies inside `other`'s field of view. */
itk::Point<double, 3>
BrainCentreInCommonRegion(const tsallis::PhantomLabelImageType * labels, const itk::Transform<double, 3, 3> * toOther,
                          const itk::ImageBase<3> * other, std::size_t & count)
{
  itk::Vector<double, 3> sum;
  sum.Fill(0.0);
  count = 0;
  const auto                                size = labels->GetLargestPossibleRegion().GetSize();
  const auto                                otherRegion = other->GetLargestPossibleRegion();
  tsallis::PhantomLabelImageType::IndexType index;
  for (index[2] = 0; index[2] < static_cast<long>(size[2]); ++index[2])
  {
    for (index[1] = 0; index[1] < static_cast<long>(size[1]); ++index[1])
    {
      for (index[0] = 0; index[0] < static_cast<long>(size[0]); ++index[0])
      {
        const auto label = labels->GetPixel(index);
        if (label != static_cast<unsigned char>(tsallis::Tissue::GreyMatter) &&
            label != static_cast<unsigned char>(tsallis::Tissue::WhiteMatter))
        {
          continue;
        }
        itk::Point<double, 3> p;
        labels->TransformIndexToPhysicalPoint(index, p);
        const auto ci = other->TransformPhysicalPointToContinuousIndex<double>(toOther->TransformPoint(p));
        bool       inside = true;
        for (unsigned int d = 0; d < 3; ++d)
        {
          inside = inside && ci[d] >= -0.5 && ci[d] <= static_cast<double>(otherRegion.GetSize(d)) - 0.5;
        }
        if (inside)
        {
          for (unsigned int d = 0; d < 3; ++d)
          {
            sum[d] += p[d];
          }
          ++count;
        }
      }
    }
  }
  itk::Point<double, 3> centre;
  for (unsigned int d = 0; d < 3; ++d)
  {
    centre[d] = sum[d] / std::max<std::size_t>(count, 1);
  }
  return centre;
}

double
MeanOverLabel(const tsallis::PhantomImageType * image, const tsallis::PhantomLabelImageType * labels, tsallis::Tissue t)
{
  double      sum = 0.0;
  std::size_t n = 0;
  for (std::size_t i = 0; i < image->GetPixelContainer()->Size(); ++i)
  {
    if (labels->GetBufferPointer()[i] == static_cast<unsigned char>(t))
    {
      sum += image->GetBufferPointer()[i];
      ++n;
    }
  }
  return n ? sum / n : std::nan("");
}
} // namespace

TEST_F(TsallisToolPhantom, RireGeometry)
{
  TSALLIS_NEED_FILE(TSALLIS_COLIN27);
  const struct
  {
    const tsallis::PhantomModality & m;
    unsigned int                     size[3];
    double                           spacing[3];
  } expected[] = { { s_Phantom->mr, { 256, 256, 26 }, { 1.25, 1.25, 4.0 } },
                   { s_Phantom->ct, { 512, 512, 29 }, { 0.65, 0.65, 4.0 } },
                   { s_Phantom->pet, { 128, 128, 15 }, { 2.59, 2.59, 8.0 } } };
  for (const auto & e : expected)
  {
    for (unsigned int d = 0; d < 3; ++d)
    {
      EXPECT_EQ(e.m.image->GetLargestPossibleRegion().GetSize()[d], e.size[d]) << e.m.name;
      EXPECT_EQ(e.m.image->GetSpacing()[d], e.spacing[d]) << e.m.name;
      EXPECT_EQ(e.m.labels->GetLargestPossibleRegion().GetSize()[d], e.size[d]) << e.m.name;
    }
  }
  EXPECT_EQ(s_Phantom->mr.image->GetOrigin()[0], 0.0);
  EXPECT_NEAR(s_Phantom->ct.image->GetOrigin()[0], -0.5 * 511 * 0.65, 1e-9);
}

TEST_F(TsallisToolPhantom, TissueModelAndIntensities)
{
  TSALLIS_NEED_FILE(TSALLIS_COLIN27);
  EXPECT_LT(s_Model->csfMean, s_Model->greyMean);
  EXPECT_LT(s_Model->greyMean, s_Model->whiteMean);
  std::size_t counts[6] = {};
  for (std::size_t i = 0; i < s_Model->labels->GetPixelContainer()->Size(); ++i)
  {
    ++counts[s_Model->labels->GetBufferPointer()[i]];
  }
  // Colin27: a brain of about 1.1 to 1.5 litres of grey + white matter; a skull of a few hundred ml.
  const double brainMl = (counts[4] + counts[5]) / 1000.0;
  const double boneMl = counts[2] / 1000.0;
  EXPECT_GT(brainMl, 1000.0);
  EXPECT_LT(brainMl, 1800.0);
  EXPECT_GT(boneMl, 150.0);
  EXPECT_LT(boneMl, 1200.0);
  EXPECT_GT(counts[1], 200000u); // scalp and soft tissue

  const auto & ct = s_Phantom->ct;
  const auto & pet = s_Phantom->pet;
  EXPECT_NEAR(MeanOverLabel(ct.image, ct.labels, tsallis::Tissue::WhiteMatter), 25.0, 8.0);
  EXPECT_NEAR(MeanOverLabel(ct.image, ct.labels, tsallis::Tissue::Air), -1000.0, 60.0);
  EXPECT_GT(MeanOverLabel(ct.image, ct.labels, tsallis::Tissue::Bone), 500.0);
  // PET: grey/white ratio reduced from 10:3 by the 9 mm blur but clearly above 1.
  const double ratio = MeanOverLabel(pet.image, pet.labels, tsallis::Tissue::GreyMatter) /
                       MeanOverLabel(pet.image, pet.labels, tsallis::Tissue::WhiteMatter);
  EXPECT_GT(ratio, 1.15);
  EXPECT_LT(ratio, 10.0 / 3.0);
  // Before the blur the model has exactly the FDG-like 10:3:1.
  EXPECT_FLOAT_EQ(MeanOverLabel(s_Model->pet, s_Model->labels, tsallis::Tissue::GreyMatter), 10.0f);
  EXPECT_FLOAT_EQ(MeanOverLabel(s_Model->pet, s_Model->labels, tsallis::Tissue::WhiteMatter), 3.0f);
  EXPECT_FLOAT_EQ(MeanOverLabel(s_Model->pet, s_Model->labels, tsallis::Tissue::CSF), 1.0f);
}

TEST_F(TsallisToolPhantom, TruthMapsTheBrainOntoItself)
{
  TSALLIS_NEED_FILE(TSALLIS_COLIN27);
  const auto & mr = s_Phantom->mr;
  for (const auto * moving : { &s_Phantom->ct, &s_Phantom->pet })
  {
    const auto & truth = moving == &s_Phantom->ct ? s_Phantom->ctTruth : s_Phantom->petTruth;
    const auto   inverse = truth->GetInverseTransform();
    std::size_t  nMr = 0;
    std::size_t  nMoving = 0;
    // The brain seen by both images: MR voxels that map into the moving field of view, and vice versa.
    const auto centreMr = BrainCentreInCommonRegion(mr.labels, truth, moving->image, nMr);
    const auto centreMoving = BrainCentreInCommonRegion(moving->labels, inverse, mr.image, nMoving);
    ASSERT_GT(nMr, 10000u);
    ASSERT_GT(nMoving, 1000u);
    const double error = truth->TransformPoint(centreMr).EuclideanDistanceTo(centreMoving);
    EXPECT_LT(error, moving->image->GetSpacing()[0]) << moving->name;

    // A truth that is 3 mm off fails the same check.
    auto                                            wrong = tsallis::PhantomTransformType::New();
    tsallis::PhantomTransformType::OutputVectorType extra;
    extra[0] = 3.0;
    extra[1] = 0.0;
    extra[2] = 0.0;
    wrong->SetFixedParameters(truth->GetFixedParameters());
    wrong->SetParameters(truth->GetParameters());
    wrong->SetTranslation(truth->GetTranslation() + extra);
    const double wrongError = wrong->TransformPoint(centreMr).EuclideanDistanceTo(centreMoving);
    EXPECT_GT(wrongError, 2.0) << moving->name;
  }
  // The poses are the drawn ones and the truth is W_moving^{-1} o W_mr.
  itk::Point<double, 3> p;
  p[0] = 100;
  p[1] = 150;
  p[2] = 40;
  const auto viaTruth = s_Phantom->ct.imageToModel->TransformPoint(s_Phantom->ctTruth->TransformPoint(p));
  EXPECT_LT(viaTruth.EuclideanDistanceTo(s_Phantom->mr.imageToModel->TransformPoint(p)), 1e-9);
}

TEST_F(TsallisToolPhantom, DeterministicPerSeed)
{
  TSALLIS_NEED_FILE(TSALLIS_COLIN27);
  tsallis::PhantomOptions options;
  options.seed = 1;
  options.makeLabels = false;
  const auto again = tsallis::SynthesisePhantom(*s_Model, options);
  EXPECT_EQ(again.ctTruth->GetParameters(), s_Phantom->ctTruth->GetParameters());
  EXPECT_EQ(again.petTruth->GetParameters(), s_Phantom->petTruth->GetParameters());
  const auto * a = again.pet.image->GetBufferPointer();
  const auto * b = s_Phantom->pet.image->GetBufferPointer();
  EXPECT_TRUE(std::equal(a, a + again.pet.image->GetPixelContainer()->Size(), b));
  const auto * c = again.ct.image->GetBufferPointer();
  const auto * d = s_Phantom->ct.image->GetBufferPointer();
  EXPECT_TRUE(std::equal(c, c + again.ct.image->GetPixelContainer()->Size(), d));

  options.seed = 2;
  const auto other = tsallis::SynthesisePhantom(*s_Model, options);
  double     difference = 0.0;
  for (unsigned int i = 0; i < 6; ++i)
  {
    difference += std::abs(other.ctTruth->GetParameters()[i] - s_Phantom->ctTruth->GetParameters()[i]);
  }
  EXPECT_GT(difference, 1e-2);
  // The poses respect the requested ranges.
  for (const auto * m : { &other.mr, &other.ct, &other.pet })
  {
    for (unsigned int k = 0; k < 3; ++k)
    {
      EXPECT_LE(std::abs(m->rotationDegrees[k]), options.maxRotationDegrees);
      EXPECT_LE(std::abs(m->translationMm[k]), options.maxTranslationMm);
    }
  }
}
