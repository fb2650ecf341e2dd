#include "luxfield/util/fileio.h"

#include <gtest/gtest.h>

#include <fstream>

#include "luxfield/util/error.h"

namespace luxfield {

class FileIo : public ::testing::Test {
 protected:
  void SetUp() override {
    dir = fs::temp_directory_path() / ("luxfield_fileio_" + std::to_string(::getpid()));
    fs::remove_all(dir);
    fs::create_directories(dir);
  }
  void TearDown() override { fs::remove_all(dir); }
  size_t entries() const {
    return static_cast<size_t>(
        std::distance(fs::directory_iterator(dir), fs::directory_iterator()));
  }
  fs::path dir;
};

TEST_F(FileIo, AtomicWriteReplacesOnlyWhenCommitted) {
  const fs::path target = dir / "a.txt";
  writeTextFileAtomic(target, "first");
  {
    AtomicOutput out(target);
    std::ofstream(out.tempPath()) << "half";
    // not committed: the target keeps its old content and the temporary file disappears
  }
  EXPECT_EQ(readTextFile(target), "first");
  EXPECT_EQ(entries(), 1u);
}

TEST_F(FileIo, BatchIsAllOrNothing) {
  {
    OutputBatch batch;
    writeTextFileAtomic(batch.stage(dir / "x.json"), "x");
    writeTextFileAtomic(batch.stage(dir / "y.json"), "y");
    EXPECT_FALSE(fs::exists(dir / "x.json"));
    // destroyed without commitAll
  }
  EXPECT_EQ(entries(), 0u);
  OutputBatch batch;
  writeTextFileAtomic(batch.stage(dir / "x.json"), "x");
  batch.commitAll();
  EXPECT_EQ(readTextFile(dir / "x.json"), "x");
  EXPECT_EQ(entries(), 1u);
}

TEST_F(FileIo, ClearErrorsForImpossibleOutputs) {
  EXPECT_THROW(AtomicOutput{dir / "missing" / "a.txt"}, Error);
  EXPECT_THROW(AtomicOutput{dir}, Error);  // a folder, not a file
  writeTextFileAtomic(dir / "file", "x");
  EXPECT_THROW(ensureOutputDirectory(dir / "file"), Error);          // exists, not a folder
  EXPECT_THROW(ensureOutputDirectory(dir / "file" / "sub"), Error);  // cannot be created
  ensureOutputDirectory(dir / "new" / "deep");
  EXPECT_TRUE(fs::is_directory(dir / "new" / "deep"));
  EXPECT_THROW(readTextFile(dir / "nope"), Error);
}

// Nothing is written into a capture folder: the light field, its work folder
// and a calibrated capture are refused there, also through a symbolic link or "..", and allowed
// beside it (a sibling whose name starts alike included).
TEST_F(FileIo, OutputsInsideAFolderAreRefusedAsResolvedPaths) {
  const fs::path capture = dir / "capture";
  fs::create_directories(capture / "views");
  fs::remove(dir / "link");
  fs::create_directory_symlink(capture, dir / "link");
  for (const fs::path& out : {capture / "lamp.lf.exr", capture / "views" / ".." / "lamp.lf.exr",
                              dir / "link" / "lamp.lf.exr", capture / "sub" / "deeper"}) {
    try {
      checkOutsideFolder(out, capture, "--out", "the capture folder");
      ADD_FAILURE() << out << " accepted";
    } catch (const Error& e) {
      EXPECT_NE(
          std::string(e.what()).find("--out: " + out.string() + " is inside the capture folder"),
          std::string::npos)
          << e.what();
    }
  }
  EXPECT_NO_THROW(checkOutsideFolder(dir / "lamp.lf.exr", capture, "--out", "the capture folder"));
  EXPECT_NO_THROW(
      checkOutsideFolder(dir / "capture2" / "lamp.lf.exr", capture, "--out", "the capture folder"));
  EXPECT_NO_THROW(
      checkOutsideFolder(dir / "capture.lf.exr", capture / "", "--out", "the capture folder"));
}

}  // namespace luxfield
