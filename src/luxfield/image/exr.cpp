#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfInputFile.h>
#include <ImfOutputFile.h>

#include <algorithm>
#include <exception>
#include <fstream>
#include <map>

#include "luxfield/image/io.h"
#include "luxfield/util/error.h"
#include "luxfield/util/fileio.h"

namespace luxfield {

void writeExr(const fs::path& path, const Image& image) {
  if (image.empty()) fail("{}: refusing to write an empty image", path.string());
  AtomicOutput out(path);
  try {
    Imf::Header header(image.width(), image.height());
    header.compression() = Imf::ZIP_COMPRESSION;
    const auto& names = image.channelNames();
    for (const auto& n : names) header.channels().insert(n, Imf::Channel(Imf::FLOAT));
    Imf::OutputFile file(out.tempPath().c_str(), header);
    Imf::FrameBuffer fb;
    const size_t xStride = sizeof(float) * static_cast<size_t>(image.channels());
    const size_t yStride = xStride * static_cast<size_t>(image.width());
    auto* base = const_cast<char*>(reinterpret_cast<const char*>(image.data().data()));
    for (int c = 0; c < image.channels(); ++c)
      fb.insert(
          names[static_cast<size_t>(c)],
          Imf::Slice(Imf::FLOAT, base + sizeof(float) * static_cast<size_t>(c), xStride, yStride));
    file.setFrameBuffer(fb);
    file.writePixels(image.height());
  } catch (const Error&) {
    throw;
  } catch (const std::exception& e) {
    fail("{}: cannot write EXR: {}", path.string(), e.what());
  }
  out.commit();
}

namespace {

// OpenEXR reads fixed-size attribute types by their type, whatever size the header declares: a
// lineOrder declared 9 bytes long made its reading part from ours (found by fuzzing).
int32_t fixedAttributeSize(const std::string& type) {
  static const std::map<std::string, int32_t> fixedSize = {{"box2i", 16},
                                                           {"box2f", 16},
                                                           {"compression", 1},
                                                           {"lineOrder", 1},
                                                           {"envmap", 1},
                                                           {"int", 4},
                                                           {"float", 4},
                                                           {"double", 8},
                                                           {"v2i", 8},
                                                           {"v2f", 8},
                                                           {"v2d", 16},
                                                           {"v3i", 12},
                                                           {"v3f", 12},
                                                           {"v3d", 24},
                                                           {"m33f", 36},
                                                           {"m33d", 72},
                                                           {"m44f", 64},
                                                           {"m44d", 128},
                                                           {"rational", 8},
                                                           {"timecode", 8},
                                                           {"keycode", 28},
                                                           {"tiledesc", 9},
                                                           {"chromaticities", 32},
                                                           {"deepImageState", 1}};
  const auto it = fixedSize.find(type);
  return it == fixedSize.end() ? -1 : it->second;
}

// OpenEXR reads a channel list up to its terminating empty name whatever its declared size: it
// must end exactly there, or the two readings of the header part ways.
void checkChannelList(std::istream& in, int32_t bytes, const fs::path& path) {
  std::string list(static_cast<size_t>(bytes), '\0');
  in.read(list.data(), bytes);
  size_t p = 0;
  bool ok = false;
  while (p < list.size()) {
    const size_t end = list.find('\0', p);
    if (end == std::string::npos || end - p > 255) break;
    if (end == p) {
      ok = end + 1 == list.size();
      break;
    }
    p = end + 1 + 16;  // pixel type, pLinear + 3 reserved, x and y sampling
  }
  if (!ok)
    fail("{}: damaged EXR header: the channel list does not end where its size says",
         path.string());
}

// A NUL-terminated name of at most 255 bytes; `at` counts the bytes read.
bool readExrName(std::istream& in, long long& at, std::string& out) {
  out.clear();
  for (char c; in.get(c);) {
    ++at;
    if (c == 0) return true;
    if (out.size() >= 255) return false;
    out += c;
  }
  return false;
}

}  // namespace

ImageHeader checkExrHeader(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) fail("{}: cannot open", path.string());
  std::error_code ec;
  const auto size = static_cast<long long>(fs::file_size(path, ec));
  if (ec) fail("{}: cannot read its size", path.string());
  unsigned char head[8];
  if (!in.read(reinterpret_cast<char*>(head), 8) || head[0] != 0x76 || head[1] != 0x2f ||
      head[2] != 0x31 || head[3] != 0x01)
    fail("{}: not an OpenEXR file", path.string());
  long long at = 8;
  ImageHeader header;

  for (int count = 0;; ++count) {
    std::string attribute, type;
    if (!readExrName(in, at, attribute))
      fail("{}: damaged EXR header (an attribute name runs past 255 bytes or the file)",
           path.string());
    if (attribute.empty()) {  // the end of the (first part's) header
      if (header.width == 0) fail("{}: damaged EXR header: no dataWindow", path.string());
      return header;
    }
    // Names go into messages: anything but printable ASCII shown as '?' (damaged names are bytes).
    for (char& c : attribute)
      if (c < 0x20 || c > 0x7e) c = '?';
    int32_t bytes = 0;
    if (count > 10000 || !readExrName(in, at, type) || !in.read(reinterpret_cast<char*>(&bytes), 4))
      fail("{}: damaged EXR header at attribute '{}'", path.string(), attribute);
    at += 4;
    if (bytes < 0 || bytes > size - at)
      fail("{}: damaged EXR header: attribute '{}' declares {} bytes, the file has {} left",
           path.string(), attribute, bytes, size - at);
    // OpenEXR reads fixed-size attribute types by their type, whatever size the header declares:
    // a lineOrder declared 9 bytes long made its reading part from ours (found by fuzzing).
    if (const int32_t fixedBytes = fixedAttributeSize(type); fixedBytes >= 0 && bytes != fixedBytes)
      fail("{}: damaged EXR header: attribute '{}' of type {} declares {} bytes, the type has {}",
           path.string(), attribute, type, bytes, fixedBytes);
    if (type == "chlist") {
      checkChannelList(in, bytes, path);
    } else if (attribute == "dataWindow" && type == "box2i" && bytes == 16) {
      int32_t box[4];
      in.read(reinterpret_cast<char*>(box), 16);
      const long long w = static_cast<long long>(box[2]) - box[0] + 1,
                      h = static_cast<long long>(box[3]) - box[1] + 1;
      checkImageSize(path, w, h);
      checkDeclaredPixels(path, w, h);
      header = {static_cast<int>(w), static_cast<int>(h)};
    } else {
      in.seekg(bytes, std::ios::cur);
    }
    at += bytes;
    if (!in) fail("{}: damaged EXR header at attribute '{}'", path.string(), attribute);
  }
}

namespace detail {
ImageHeader readExrHeader(const fs::path& path) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec))
    fail("{}: {}", path.string(),
         fs::exists(path, ec) ? "not a regular file (a folder or a device)" : "no such file");
  return checkExrHeader(path);  // the data window, checked, without opening the file twice
}
}  // namespace detail

Image readExr(const fs::path& path) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec))
    fail("{}: {}", path.string(),
         fs::exists(path, ec) ? "not a regular file (a folder or a device)" : "no such file");
  checkExrHeader(path);  // the data window's size is checked there
  try {
    Imf::InputFile file(path.c_str());
    const Imath::Box2i dw = file.header().dataWindow();
    const long w = static_cast<long>(dw.max.x) - dw.min.x + 1;
    const long h = static_cast<long>(dw.max.y) - dw.min.y + 1;
    // Order: R,G,B,A or Y(,A) when present, else the file's channel order.
    std::vector<std::string> names;
    for (auto it = file.header().channels().begin(); it != file.header().channels().end(); ++it)
      names.emplace_back(it.name());
    if (names.empty()) fail("{}: EXR has no channels", path.string());
    static const std::map<std::string, int> order = {
        {"R", 0}, {"G", 1}, {"B", 2}, {"Y", 0}, {"A", 3}};
    std::stable_sort(names.begin(), names.end(), [](const std::string& a, const std::string& b) {
      const auto ia = order.find(a), ib = order.find(b);
      const int ra = ia == order.end() ? 4 : ia->second, rb = ib == order.end() ? 4 : ib->second;
      return ra < rb;
    });
    Image image(static_cast<int>(w), static_cast<int>(h), static_cast<int>(names.size()));
    image.setChannelNames(names);
    Imf::FrameBuffer fb;
    const size_t xStride = sizeof(float) * names.size();
    const size_t yStride = xStride * static_cast<size_t>(w);
    char* base = reinterpret_cast<char*>(image.data().data()) -
                 (static_cast<long>(dw.min.x) * static_cast<long>(xStride)) -
                 (static_cast<long>(dw.min.y) * static_cast<long>(yStride));
    for (size_t c = 0; c < names.size(); ++c)
      fb.insert(names[c], Imf::Slice(Imf::FLOAT, base + sizeof(float) * c, xStride, yStride));
    file.setFrameBuffer(fb);
    file.readPixels(dw.min.y, dw.max.y);
    return image;
  } catch (const Error&) {
    throw;
  } catch (const std::exception& e) {
    fail("{}: cannot read EXR: {}", path.string(), e.what());
  }
}

}  // namespace luxfield
