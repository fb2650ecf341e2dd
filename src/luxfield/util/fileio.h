// Output files are written atomically: into a temporary file beside the target, renamed onto
// it only when complete. A failed or interrupted run leaves no half-written file.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace luxfield {

namespace fs = std::filesystem;

class AtomicOutput {
 public:
  // Fails with a clear error when the target's folder does not exist or is not writable,
  // or when the target is a folder.
  explicit AtomicOutput(fs::path target);
  ~AtomicOutput();  // removes the temporary file unless committed
  AtomicOutput(const AtomicOutput&) = delete;
  AtomicOutput& operator=(const AtomicOutput&) = delete;
  AtomicOutput(AtomicOutput&&) noexcept;

  const fs::path& tempPath() const { return temp_; }
  const fs::path& target() const { return target_; }
  void commit();  // rename onto the target

 private:
  fs::path target_, temp_;
  bool committed_ = false;
};

// Several outputs that appear together or not at all: write each to stage(target), then
// commitAll() renames them onto their targets. Uncommitted staged files are removed.
class OutputBatch {
 public:
  OutputBatch() = default;
  OutputBatch(const OutputBatch&) = delete;
  OutputBatch& operator=(const OutputBatch&) = delete;
  // A temporary path beside target (same extension) to write the file to.
  fs::path stage(const fs::path& target);
  void commitAll();

 private:
  std::vector<AtomicOutput> outputs_;
};

void writeTextFileAtomic(const fs::path& path, std::string_view text);
std::string readTextFile(const fs::path& path);
// The extension, lower case, with its dot: "A.EXR" -> ".exr".
std::string lowerExtension(const fs::path& path);

// What an input file is, by its content (the extension only breaks a tie): an OpenEXR light
// field (magic 76 2f 31 01), an IES TM-25 ray file ("TM25" magic), an IES LM-63 photometric file
// (an "IESNA" first line or a "TILT=" line in its first 64 kB).
enum class InputKind { LightField, RayFile, Ies, Eulumdat };
// Fails naming the file and what was looked for when it is none of them, or cannot be read.
InputKind inputKind(const fs::path& path);
// Ray file extensions, case-insensitive: .tm25, .tm25ray, .ray.
bool isRayFileExtension(const fs::path& path);

// Creates the folder (and parents) when missing; fails clearly when that is impossible or the
// folder is not writable.
void ensureOutputDirectory(const fs::path& dir);
// Fails clearly unless `path` could be written as a file: its folder exists and is writable.
void checkOutputFile(const fs::path& path);
// Fails (naming the option) when `output` is one of `inputs`: the same file by identity (hard
// links, symbolic links, "./a" and "a") or by resolved path. No command writes over its input.
// Fails when `output` (a file or a folder to be made) lies inside `folder`, compared as resolved
// paths (symbolic links and .. resolved): `what` names the folder ("the capture folder").
void checkOutsideFolder(const fs::path& output, const fs::path& folder, const std::string& option,
                        const std::string& what);
void checkNotAnInput(const fs::path& output, const std::vector<fs::path>& inputs,
                     const std::string& option = "out");

}  // namespace luxfield
