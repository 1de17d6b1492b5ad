#include "mot3d/io/atomic_file.hpp"

#include <string>
#include <vector>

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

TEST(AtomicFile, FailureNamesTheRequestedFileAndTheReasonNotTheTemporary) {
  try {
    write_file_atomic("/proc/mot3d-out.json", "{}");  // nothing can be created in /proc, not even by root
    FAIL();
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    EXPECT_EQ(what.rfind("/proc/mot3d-out.json: cannot write: ", 0), 0u) << what;
    EXPECT_EQ(what.find(".tmp"), std::string::npos) << what;
    EXPECT_GT(what.size(), std::string("/proc/mot3d-out.json: cannot write: ").size()) << "a reason follows";
  }
}

TEST(AtomicFile, AWriterInPiecesReplacesTheFileOnlyOnCommit) {
  testing::TempDir dir;
  const auto p = dir / "out.bin";
  testing::write_text(p, "old");
  const auto files = [&] {
    int n = 0;
    for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator(dir.path())) ++n;
    return n;
  };
  {
    AtomicFileWriter w(p);
    w.write("ab");
    w.write("cd");
    EXPECT_EQ(testing::read_text(p), "old");  // nothing replaced before the commit
    EXPECT_EQ(files(), 2);                    // the old file and the temporary
    w.commit();
    EXPECT_THROW(w.write("e"), std::logic_error);
  }
  EXPECT_EQ(testing::read_text(p), "abcd");
  EXPECT_EQ(files(), 1);
  {
    AtomicFileWriter w(p);
    w.write("lost");  // an error on the way: destroyed without a commit
  }
  EXPECT_EQ(testing::read_text(p), "abcd");
  EXPECT_EQ(files(), 1);  // the temporary is gone
}

TEST(AtomicFile, AClosedWriterHoldsItsFileAsideUntilCommitAndRemovesItWithout) {
  testing::TempDir dir;
  const auto p = dir / "out.txt";
  testing::write_text(p, "old");
  const auto temporaries = [&] {
    std::vector<std::string> names;
    for (const auto& e : std::filesystem::directory_iterator(dir.path())) {
      if (e.path() != p) names.push_back(e.path().string());
    }
    return names;
  };
  {
    AtomicFileWriter w(p);
    w.write("new");
    w.close();
    EXPECT_THROW(w.write("more"), std::logic_error);
    EXPECT_THROW(w.close(), std::logic_error);
    const std::vector<std::string> held = temporaries();
    ASSERT_EQ(held.size(), 1u);
    EXPECT_EQ(testing::read_text(held[0]), "new");  // complete, and closed
    EXPECT_EQ(testing::read_text(p), "old");
    w.commit();
    EXPECT_THROW(w.commit(), std::logic_error);
  }
  EXPECT_EQ(testing::read_text(p), "new");
  EXPECT_TRUE(temporaries().empty());
  {
    AtomicFileWriter w(p);
    w.write("lost");
    w.close();  // closed, then a later error: destroyed without a commit
  }
  EXPECT_EQ(testing::read_text(p), "new");
  EXPECT_TRUE(temporaries().empty());
}

}  // namespace
}  // namespace mot3d::io
