#include "luxfield/util/fileio.h"

#include <unistd.h>

#include <atomic>
#include <cctype>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>

#include "luxfield/util/error.h"

namespace luxfield {
namespace {
std::atomic<int> gTempCounter{0};

fs::path parentOf(const fs::path& p) {
  const fs::path parent = p.parent_path();
  return parent.empty() ? fs::path(".") : parent;
}
}  // namespace

void checkOutputFile(const fs::path& path) {
  if (path.empty()) fail("output path is empty");
  std::error_code ec;
  if (fs::is_directory(path, ec)) fail("{}: is a folder, expected a file name", path.string());
  const fs::path dir = parentOf(path);
  if (!fs::is_directory(dir, ec)) fail("{}: folder '{}' does not exist", path.string(), dir.string());
  if (access(dir.c_str(), W_OK) != 0)
    fail("{}: folder '{}' is not writable ({})", path.string(), dir.string(), std::strerror(errno));
}

void ensureOutputDirectory(const fs::path& dir) {
  if (dir.empty()) fail("output folder is empty");
  std::error_code ec;
  if (fs::exists(dir, ec) && !fs::is_directory(dir, ec))
    fail("{}: exists and is not a folder", dir.string());
  if (!fs::exists(dir, ec)) {
    fs::create_directories(dir, ec);
    if (ec) fail("{}: cannot create folder ({})", dir.string(), ec.message());
  }
  if (access(dir.c_str(), W_OK) != 0)
    fail("{}: folder is not writable ({})", dir.string(), std::strerror(errno));
}

AtomicOutput::AtomicOutput(fs::path target) : target_(std::move(target)) {
  checkOutputFile(target_);
  temp_ = parentOf(target_) / fmt::format(".{}.tmp{}-{}{}", target_.stem().string(), getpid(),
                                          gTempCounter++, target_.extension().string());
}

AtomicOutput::AtomicOutput(AtomicOutput&& o) noexcept
    : target_(std::move(o.target_)), temp_(std::move(o.temp_)), committed_(o.committed_) {
  o.committed_ = true;
}

AtomicOutput::~AtomicOutput() {
  if (!committed_) {
    std::error_code ec;
    fs::remove(temp_, ec);
  }
}

void AtomicOutput::commit() {
  std::error_code ec;
  fs::rename(temp_, target_, ec);
  if (ec) fail("{}: cannot write ({})", target_.string(), ec.message());
  committed_ = true;
}

fs::path OutputBatch::stage(const fs::path& target) {
  outputs_.emplace_back(target);
  return outputs_.back().tempPath();
}

void OutputBatch::commitAll() {
  for (AtomicOutput& o : outputs_) o.commit();
  outputs_.clear();
}

void writeTextFileAtomic(const fs::path& path, std::string_view text) {
  AtomicOutput out(path);
  {
    std::ofstream f(out.tempPath(), std::ios::binary);
    if (!f) fail("{}: cannot open for writing", path.string());
    f.write(text.data(), static_cast<std::streamsize>(text.size()));
    f.flush();
    if (!f) fail("{}: write failed", path.string());
  }
  out.commit();
}

std::string lowerExtension(const fs::path& path) {
  std::string e = path.extension().string();
  for (char& c : e) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return e;
}

std::string readTextFile(const fs::path& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) fail("{}: cannot open ({})", path.string(), std::strerror(errno));
  std::ostringstream s;
  s << f.rdbuf();
  return s.str();
}

}  // namespace luxfield
