// The README's C++ examples are examples/01_quickstart.cpp and examples/02_virtual_impedance.cpp,
// character for character (and those examples are built and run by the tests; 01 also against the build
// tree and against the installed package).
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

namespace {

std::string slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

TEST(Readme, ExampleIsTheQuickstartExample) {
  const std::string readme = slurp(RISKSPACE_SOURCE_DIR "/README.md");
  const std::string example = slurp(RISKSPACE_SOURCE_DIR "/examples/01_quickstart.cpp");
  ASSERT_FALSE(example.empty());
  const std::string open = "```cpp\n";
  const size_t begin = readme.find(open);
  ASSERT_NE(begin, std::string::npos) << "README has no ```cpp block";
  const size_t end = readme.find("```", begin + open.size());
  ASSERT_NE(end, std::string::npos);
  EXPECT_EQ(readme.substr(begin + open.size(), end - begin - open.size()), example);
  // The second block: the driver's control loop.
  const std::string loop = slurp(RISKSPACE_SOURCE_DIR "/examples/02_virtual_impedance.cpp");
  ASSERT_FALSE(loop.empty());
  const size_t begin2 = readme.find(open, end + 3);
  ASSERT_NE(begin2, std::string::npos) << "README has no second ```cpp block (the control loop)";
  const size_t end2 = readme.find("```", begin2 + open.size());
  ASSERT_NE(end2, std::string::npos);
  EXPECT_EQ(readme.substr(begin2 + open.size(), end2 - begin2 - open.size()), loop);
}

TEST(Readme, StartsWithTheTwoSetUpCommands) {
  const std::string readme = slurp(RISKSPACE_SOURCE_DIR "/README.md");
  const size_t demo = readme.find("scripts/demo"), test = readme.find("scripts/test");
  ASSERT_NE(demo, std::string::npos);
  ASSERT_NE(test, std::string::npos);
  // Both commands come before any other section.
  EXPECT_LT(std::max(demo, test), readme.find("\n## "));
}

}  // namespace
