// Outputs appear whole or not at all: a write that fails leaves the previous file as it was and
// no temporary file behind.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "core/atomic_file.hpp"
#include "core/error.hpp"

namespace thermomap {
namespace {

namespace fs = std::filesystem;

std::string contents(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(AtomicFile, AFailedWriteKeepsThePreviousFileAndLeavesNoTemporary) {
  const fs::path dir = fs::path(::testing::TempDir()) / "thermomap_atomic_file";
  fs::create_directories(dir);
  const std::string path = (dir / "out.txt").string();
  writeFileAtomically(path, [](std::ostream& o) { o << "first"; });
  EXPECT_EQ(contents(path), "first");
  EXPECT_THROW(writeFileAtomically(path,
                                   [](std::ostream& o) {
                                     o << "half";
                                     throw std::runtime_error("the writer failed");
                                   }),
               std::runtime_error);
  EXPECT_EQ(contents(path), "first");
  EXPECT_FALSE(fs::exists(path + ".tmp"));
  // A folder that does not exist: an error naming the path.
  const std::string missing = (dir / "no_such_folder" / "x.txt").string();
  try {
    writeFileAtomically(missing, [](std::ostream& o) { o << "x"; });
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(missing), std::string::npos);
  }
}

}  // namespace
}  // namespace thermomap
