// PC2 and MDD. Bytes are put together by hand rather than by writing structs,
// so the layout does not depend on the host's endianness or padding.
#include "facetransfer/point_cache.h"

#include "facetransfer/error.h"
#include "facetransfer/io.h"

#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>

namespace ft {
namespace {

constexpr char kPc2Signature[12] = {'P', 'O', 'I', 'N', 'T', 'C', 'A', 'C', 'H', 'E', '2', '\0'};
constexpr size_t kPc2Header = 32;  // signature, version, points, start, rate, samples

std::string str(size_t n) { return std::to_string(n); }

uint32_t bitsOf(float f) {
  uint32_t u;
  std::memcpy(&u, &f, 4);
  return u;
}

float floatOf(uint32_t u) {
  float f;
  std::memcpy(&f, &u, 4);
  return f;
}

void putLE(char* p, uint32_t u) {
  for (int k = 0; k < 4; ++k) p[k] = static_cast<char>((u >> (8 * k)) & 0xff);
}

void putBE(char* p, uint32_t u) {
  for (int k = 0; k < 4; ++k) p[k] = static_cast<char>((u >> (8 * (3 - k))) & 0xff);
}

uint32_t getLE(const char* p) {
  uint32_t u = 0;
  for (int k = 0; k < 4; ++k) u |= uint32_t(static_cast<unsigned char>(p[k])) << (8 * k);
  return u;
}

uint32_t getBE(const char* p) {
  uint32_t u = 0;
  for (int k = 0; k < 4; ++k) u = (u << 8) | static_cast<unsigned char>(p[k]);
  return u;
}

uint32_t checkedCount(size_t n, const std::string& path, const char* what) {
  if (n == 0 && std::strcmp(what, "points") == 0) throw InputError(path, "no points to write");
  if (n > static_cast<size_t>(std::numeric_limits<int32_t>::max()))
    throw InputError(path, std::string("too many ") + what + " for a 32-bit header: " + str(n));
  return static_cast<uint32_t>(n);
}

float toFloat(double x, const std::string& path, const std::string& what) {
  const float f = static_cast<float>(x);
  if (!std::isfinite(f)) throw InputError(path, what + " is not a finite number in single precision");
  return f;
}

// Streams `frames` frames of `points` positions, 12 bytes each, in the byte
// order `put` gives. One frame's bytes are held at a time.
template <typename Put>
void writeFrames(std::ostream& out, const std::string& path, size_t points, size_t frames, const FrameFn& frame,
                 const ProgressFn& progress, const char* stage, Put put) {
  Points p;
  std::vector<char> buf(points * 12);
  for (size_t f = 0; f < frames; ++f) {
    report(progress, stage, f / double(frames));
    frame(f, p);
    if (p.size() != points)
      throw InputError(path, "frame " + str(f) + " has " + str(p.size()) + " positions for " + str(points) +
                                 " points");
    for (size_t v = 0; v < points; ++v)
      for (int k = 0; k < 3; ++k)
        put(buf.data() + 12 * v + 4 * k,
            bitsOf(toFloat(p[v][k], path, "frame " + str(f) + " vertex " + str(v) + " coordinate")));
    out.write(buf.data(), static_cast<std::streamsize>(buf.size()));
  }
  report(progress, stage, 1.0);
}

// The file's bytes from `offset`, `length` of them; the caller has checked
// the size, so a short read means the file changed under us.
struct File {
  std::string path;
  std::ifstream in;
  uint64_t size = 0;

  explicit File(const std::string& p) : path(p) {
    namespace fs = std::filesystem;
    std::error_code ec;
    if (!fs::is_regular_file(p, ec))
      throw InputError(p, fs::exists(p, ec) ? "not a regular file" : "file not found");
    size = fs::file_size(p, ec);
    if (ec) throw InputError(p, "cannot get the file size: " + ec.message());
    in.open(p, std::ios::binary);
    if (!in) throw InputError(p, "cannot open the file");
  }
  void read(char* dst, size_t n) {
    in.read(dst, static_cast<std::streamsize>(n));
    if (!in) throw InputError(path, "read failed (the file is shorter than its size)");
  }
};

// Bytes that `points` x `frames` positions need, or false if that exceeds
// `room` (computed by division, so hostile counts cannot overflow).
bool framesFit(uint64_t points, uint64_t frames, uint64_t room, uint64_t& need) {
  if (points == 0 || frames == 0) {
    need = 0;
    return true;
  }
  if (frames > room / 12 / points) return false;
  need = 12 * points * frames;
  return true;
}

[[noreturn]] void sizeMismatch(const File& f, uint64_t header, uint64_t points, uint64_t frames) {
  uint64_t need = 0;
  const bool fits = framesFit(points, frames, std::numeric_limits<uint64_t>::max() - header, need);
  const std::string want = fits ? std::to_string(header + need) + " bytes" : "more bytes than any file holds";
  throw InputError(f.path, (f.size < header + need || !fits ? "truncated: " : "wrong size: ") + std::string("the header says ") +
                               std::to_string(points) + " points x " + std::to_string(frames) + " frames (" + want +
                               "), the file has " + std::to_string(f.size) + " bytes");
}

PointCacheInfo readPc2Header(File& f) {
  if (f.size < kPc2Header)
    throw InputError(f.path, "truncated: " + std::to_string(f.size) + " bytes, a PC2 header needs 32");
  char h[kPc2Header];
  f.read(h, sizeof h);
  if (std::memcmp(h, kPc2Signature, 12) != 0) throw InputError(f.path, "not a PC2 file (no POINTCACHE2 signature)");
  const int32_t version = static_cast<int32_t>(getLE(h + 12));
  if (version != 1) throw InputError(f.path, "PC2 version " + std::to_string(version) + " is not supported (only 1)");
  const int32_t points = static_cast<int32_t>(getLE(h + 16));
  const int32_t samples = static_cast<int32_t>(getLE(h + 28));
  if (points < 0) throw InputError(f.path, "negative point count " + std::to_string(points));
  if (samples < 0) throw InputError(f.path, "negative sample count " + std::to_string(samples));
  PointCacheInfo info;
  info.format = PointCacheInfo::Format::Pc2;
  info.points = static_cast<size_t>(points);
  info.frames = static_cast<size_t>(samples);
  // Zero points would let any sample count pass the size check below.
  if (points == 0) throw InputError(f.path, "the header says 0 points");
  info.startFrame = floatOf(getLE(h + 20));
  info.sampleRate = floatOf(getLE(h + 24));
  if (!std::isfinite(info.startFrame) || !std::isfinite(info.sampleRate))
    throw InputError(f.path, "start frame or sample rate is not a finite number");
  uint64_t need = 0;
  if (!framesFit(info.points, info.frames, f.size - kPc2Header, need) || kPc2Header + need != f.size)
    sizeMismatch(f, kPc2Header, info.points, info.frames);
  return info;
}

PointCacheInfo readMddHeader(File& f) {
  if (f.size < 8) throw InputError(f.path, "truncated: " + std::to_string(f.size) + " bytes, an MDD header needs 8");
  char h[8];
  f.read(h, sizeof h);
  const int32_t frames = static_cast<int32_t>(getBE(h));
  const int32_t points = static_cast<int32_t>(getBE(h + 4));
  if (frames < 0) throw InputError(f.path, "negative frame count " + std::to_string(frames));
  if (points < 0) throw InputError(f.path, "negative point count " + std::to_string(points));
  if (points == 0) throw InputError(f.path, "the header says 0 points");
  PointCacheInfo info;
  info.format = PointCacheInfo::Format::Mdd;
  info.points = static_cast<size_t>(points);
  info.frames = static_cast<size_t>(frames);
  const uint64_t header = 8 + 4 * uint64_t(info.frames);
  uint64_t need = 0;
  if (header > f.size || !framesFit(info.points, info.frames, f.size - header, need) || header + need != f.size)
    sizeMismatch(f, header, info.points, info.frames);
  std::vector<char> t(4 * info.frames);
  f.read(t.data(), t.size());
  info.times.resize(info.frames);
  for (size_t k = 0; k < info.frames; ++k) {
    info.times[k] = floatOf(getBE(t.data() + 4 * k));
    if (!std::isfinite(info.times[k])) throw InputError(f.path, "time of frame " + str(k) + " is not a finite number");
  }
  return info;
}

template <typename Get>
std::vector<Points> readFrames(File& f, const PointCacheInfo& info, Get get) {
  std::vector<Points> frames(info.frames, Points(info.points));
  std::vector<char> buf(12 * info.points);
  for (size_t k = 0; k < info.frames; ++k) {
    f.read(buf.data(), buf.size());
    for (size_t v = 0; v < info.points; ++v) {
      const char* p = buf.data() + 12 * v;
      frames[k][v] = Vec3(floatOf(get(p)), floatOf(get(p + 4)), floatOf(get(p + 8)));
    }
  }
  return frames;
}

}  // namespace

double PointCacheInfo::fps() const {
  if (format != Format::Mdd || times.size() < 2) return 0;
  const double span = times.back() - times.front();
  return span > 0 ? double(times.size() - 1) / span : 0;
}

void writePc2(const std::string& path, size_t points, size_t frames, const FrameFn& frame, double startFrame,
              double sampleRate, const ProgressFn& progress) {
  const uint32_t np = checkedCount(points, path, "points");
  const uint32_t ns = checkedCount(frames, path, "frames");
  char h[kPc2Header];
  std::memcpy(h, kPc2Signature, 12);
  putLE(h + 12, 1);
  putLE(h + 16, np);
  putLE(h + 20, bitsOf(toFloat(startFrame, path, "the start frame")));
  putLE(h + 24, bitsOf(toFloat(sampleRate, path, "the sample rate")));
  putLE(h + 28, ns);
  writeFileAtomic(path, [&](std::ostream& out) {
    out.write(h, sizeof h);
    writeFrames(out, path, points, frames, frame, progress, "write PC2", putLE);
  });
}

void writeMdd(const std::string& path, size_t points, const std::vector<double>& times, const FrameFn& frame,
              const ProgressFn& progress) {
  const uint32_t np = checkedCount(points, path, "points");
  const uint32_t nf = checkedCount(times.size(), path, "frames");
  std::vector<char> h(8 + 4 * times.size());
  putBE(h.data(), nf);
  putBE(h.data() + 4, np);
  for (size_t k = 0; k < times.size(); ++k) {
    if (k > 0 && !(times[k] > times[k - 1])) throw InputError(path, "frame " + str(k) + ": times must increase");
    putBE(h.data() + 8 + 4 * k, bitsOf(toFloat(times[k], path, "time of frame " + str(k))));
  }
  writeFileAtomic(path, [&](std::ostream& out) {
    out.write(h.data(), static_cast<std::streamsize>(h.size()));
    writeFrames(out, path, points, times.size(), frame, progress, "write MDD", putBE);
  });
}

PointCacheInfo readPointCacheInfo(const std::string& path) {
  const std::string ext = extensionOf(path);
  File f(path);
  if (ext == "pc2") return readPc2Header(f);
  if (ext == "mdd") return readMddHeader(f);
  throw InputError(path, "not a point cache: the extension is '." + ext + "', not .pc2 or .mdd");
}

PointCache readPc2(const std::string& path) {
  File f(path);
  PointCache c;
  c.info = readPc2Header(f);
  c.frames = readFrames(f, c.info, getLE);
  return c;
}

PointCache readMdd(const std::string& path) {
  File f(path);
  PointCache c;
  c.info = readMddHeader(f);
  c.frames = readFrames(f, c.info, getBE);
  return c;
}

}  // namespace ft
