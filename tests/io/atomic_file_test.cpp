#include "mot3d/io/atomic_file.hpp"

#include <gtest/gtest.h>

#include "test_support.hpp"

namespace mot3d::io {
namespace {

TEST(AtomicFile, WritesCreatesFoldersAndLeavesNoTemporaries) {
  testing::TempDir dir;
  const auto p = dir / "a/b/out.txt";
  write_file_atomic(p, "first");
  write_file_atomic(p, "second");
  EXPECT_EQ(testing::read_text(p), "second");
  int files = 0;
  for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator(p.parent_path())) ++files;
  EXPECT_EQ(files, 1);
}

TEST(AtomicFile, FailureNamesThePath) {
  testing::TempDir dir;
  testing::write_text(dir / "file", "x");
  try {
    write_file_atomic(dir / "file" / "under-a-file.txt", "y");  // parent is a regular file
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("file"), std::string::npos);
  }
  EXPECT_EQ(testing::read_text(dir / "file"), "x");
}

}  // namespace
}  // namespace mot3d::io
