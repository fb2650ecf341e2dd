#include "luxfield/util/fileio.h"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cmath>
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
  if (!fs::is_directory(dir, ec))
    fail("{}: folder '{}' does not exist", path.string(), dir.string());
  if (access(dir.c_str(), W_OK) != 0)
    fail("{}: folder '{}' is not writable ({})", path.string(), dir.string(), std::strerror(errno));
}

void checkOutsideFolder(const fs::path& output, const fs::path& folder, const std::string& option,
                        const std::string& what) {
  std::error_code ec;
  const fs::path inside = fs::weakly_canonical(fs::absolute(folder, ec), ec);
  if (ec || inside.empty()) return;  // a folder that cannot be resolved is refused by its reader
  const fs::path out = fs::weakly_canonical(fs::absolute(output, ec), ec);
  if (ec) return;
  auto o = out.begin();
  for (auto f = inside.begin(); f != inside.end(); ++f, ++o) {
    if (f->empty()) continue;  // a trailing separator
    if (o == out.end() || *o != *f) return;
  }
  fail("{}: {} is inside {} {}: luxfield never writes into it (write beside it)", option,
       output.string(), what, folder.string());
}

void checkNotAnInput(const fs::path& output, const std::vector<fs::path>& inputs,
                     const std::string& option) {
  std::error_code ec;
  const fs::path out = fs::weakly_canonical(output, ec);
  for (const fs::path& in : inputs) {
    if (in.empty()) continue;
    std::error_code e1, e2;
    const bool same =
        (fs::exists(output, e1) && fs::exists(in, e2) && fs::equivalent(output, in, ec)) ||
        (!out.empty() && fs::weakly_canonical(in, e1) == out);
    if (same)
      failParameter(option, "{} is an input of this command ({}); write to another file",
                    output.string(), in.string());
  }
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

bool isRayFileExtension(const fs::path& path) {
  const std::string e = lowerExtension(path);
  return e == ".tm25" || e == ".tm25ray" || e == ".ray";
}

namespace {

// EULUMDAT has no magic number: its lines 2 to 7 are the type (0-3), the symmetry (0-4), the
// number of C planes (>= 1), their distance (>= 0), the intensities per plane (>= 1) and their
// distance (>= 0), each alone on its line, with a comma or a point for decimals.
bool looksLikeEulumdat(const std::string& head) {
  std::istringstream in(head);
  std::string line;
  std::vector<double> v;
  for (int i = 0; i < 7 && std::getline(in, line); ++i) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (i == 0) continue;
    std::replace(line.begin(), line.end(), ',', '.');
    const size_t a = line.find_first_not_of(" \t"), b = line.find_last_not_of(" \t");
    if (a == std::string::npos) return false;
    const std::string t = line.substr(a, b - a + 1);
    double x = 0;
    const auto [ptr, ec] = std::from_chars(t.data(), t.data() + t.size(), x);
    if (ec != std::errc() || ptr != t.data() + t.size() || !std::isfinite(x)) return false;
    v.push_back(x);
  }
  const auto whole = [](double x, double lo, double hi) {
    return x == std::floor(x) && x >= lo && x <= hi;
  };
  return v.size() == 6 && whole(v[0], 0, 3) && whole(v[1], 0, 4) && whole(v[2], 1, 1e9) &&
         v[3] >= 0 && whole(v[4], 1, 1e9) && v[5] >= 0;
}

}  // namespace

InputKind inputKind(const fs::path& path) {
  std::error_code ec;
  if (fs::is_directory(path, ec))
    fail("{}: is a directory, not a light field, ray file or IES file", path.string());
  std::ifstream in(path, std::ios::binary);
  if (!in) fail("{}: cannot open it for reading", path.string());
  std::string head(65536, '\0');
  in.read(head.data(), static_cast<std::streamsize>(head.size()));
  head.resize(static_cast<size_t>(in.gcount()));
  if (head.size() >= 4 && static_cast<unsigned char>(head[0]) == 0x76 &&
      static_cast<unsigned char>(head[1]) == 0x2f && static_cast<unsigned char>(head[2]) == 0x31 &&
      static_cast<unsigned char>(head[3]) == 0x01)
    return InputKind::LightField;
  if (head.size() >= 4 && head.compare(0, 4, "TM25") == 0) return InputKind::RayFile;
  std::string start = head.substr(0, std::min<size_t>(head.size(), 5));
  if (head.size() >= 3 && static_cast<unsigned char>(head[0]) == 0xef)
    start = head.substr(3, 5);  // UTF-8 BOM
  if (start == "IESNA") return InputKind::Ies;
  for (size_t at = 0; (at = head.find("TILT", at)) != std::string::npos; ++at)
    if ((at == 0 || head[at - 1] == '\n' || head[at - 1] == '\r') && head.find('=', at) == at + 4)
      return InputKind::Ies;
  if (looksLikeEulumdat(head)) return InputKind::Eulumdat;
  const std::string ext = lowerExtension(path);
  fail(
      "{}: not a file luxfield reads: looked for an OpenEXR light field (magic 76 2f 31 01), an "
      "IES TM-25 ray file ('TM25' at the start), an IES LM-63 file (an IESNA first line or a "
      "TILT= line) and an EULUMDAT file (lines 2 to 7: Ityp 0-3, Isym 0-4, Mc, Dc, Ng, Dg){}",
      path.string(),
      head.empty() ? " (the file is empty)"
      : ext == ".exr" || isRayFileExtension(path) || ext == ".ies" || ext == ".ldt"
          ? fmt::format(" (its extension {} says otherwise: damaged or not what it is named)", ext)
          : "");
}

}  // namespace luxfield
