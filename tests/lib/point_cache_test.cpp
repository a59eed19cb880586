// PC2 and MDD: the bytes our writers put down, checked against headers worked
// out by hand, round trips, and files broken in the ways a reader must refuse.
#include "facetransfer/error.h"
#include "facetransfer/point_cache.h"
#include "test_support.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>

namespace ft {
namespace {

std::string hex(const std::string& bytes) {
  static const char* d = "0123456789abcdef";
  std::string s;
  for (unsigned char c : bytes) {
    if (!s.empty()) s += ' ';
    s += d[c >> 4];
    s += d[c & 15];
  }
  return s;
}

std::string le32(uint32_t v) {
  std::string s(4, '\0');
  for (int k = 0; k < 4; ++k) s[k] = static_cast<char>((v >> (8 * k)) & 0xff);
  return s;
}

std::string be32(uint32_t v) {
  std::string s(4, '\0');
  for (int k = 0; k < 4; ++k) s[k] = static_cast<char>((v >> (8 * (3 - k))) & 0xff);
  return s;
}

// Three points, two frames: frame f moves point v to (v + f, -v, 0.25 f).
std::vector<Points> sampleFrames() {
  std::vector<Points> f(2, Points(3));
  for (int k = 0; k < 2; ++k)
    for (int v = 0; v < 3; ++v) f[k][v] = Vec3(v + k, -v, 0.25 * k);
  return f;
}

FrameFn from(const std::vector<Points>& frames) {
  return [&frames](size_t i, Points& out) { out = frames[i]; };
}

TEST(PointCache, Pc2HeaderAndFirstPointAreTheHandComputedBytes) {
  const auto frames = sampleFrames();
  const std::string path = test::tempDir("pc2_bytes") + "/a.pc2";
  writePc2(path, 3, 2, from(frames), 5.0, 0.5);
  const std::string b = test::slurp(path);
  ASSERT_EQ(b.size(), 32u + 2 * 3 * 12);
  // "POINTCACHE2\0", version 1, 3 points, start 5.0f (0x40a00000), rate 0.5f
  // (0x3f000000), 2 samples; all little endian.
  EXPECT_EQ(hex(b.substr(0, 32)),
            "50 4f 49 4e 54 43 41 43 48 45 32 00 01 00 00 00 03 00 00 00 00 00 a0 40 00 00 00 3f 02 00 00 00");
  // Frame 0, point 1 = (1, -1, 0): 1.0f = 0x3f800000, -1.0f = 0xbf800000.
  EXPECT_EQ(hex(b.substr(32 + 12, 12)), "00 00 80 3f 00 00 80 bf 00 00 00 00");
  // Frame 1, point 2 = (3, -2, 0.25): 3.0f = 0x40400000, 0.25f = 0x3e800000.
  EXPECT_EQ(hex(b.substr(32 + 36 + 24, 12)), "00 00 40 40 00 00 00 c0 00 00 80 3e");
}

TEST(PointCache, MddHeaderTimesAndFirstPointAreBigEndian) {
  const auto frames = sampleFrames();
  const std::string path = test::tempDir("mdd_bytes") + "/a.mdd";
  writeMdd(path, 3, {0.0, 0.5}, from(frames));
  const std::string b = test::slurp(path);
  ASSERT_EQ(b.size(), 8u + 2 * 4 + 2 * 3 * 12);
  // 2 frames, 3 points, times 0 and 0.5 s.
  EXPECT_EQ(hex(b.substr(0, 16)), "00 00 00 02 00 00 00 03 00 00 00 00 3f 00 00 00");
  EXPECT_EQ(hex(b.substr(16 + 12, 12)), "3f 80 00 00 bf 80 00 00 00 00 00 00");
}

TEST(PointCache, RoundTripsKeepEveryPositionAndTheHeader) {
  const auto frames = sampleFrames();
  const std::string dir = test::tempDir("pc_roundtrip");
  writePc2(dir + "/a.pc2", 3, 2, from(frames), 1, 1);
  writeMdd(dir + "/a.mdd", 3, {0.0, 1.0 / 60}, from(frames));
  const PointCache p = readPc2(dir + "/a.pc2");
  const PointCache m = readMdd(dir + "/a.mdd");
  for (const PointCache* c : {&p, &m}) {
    ASSERT_EQ(c->info.points, 3u);
    ASSERT_EQ(c->frames.size(), 2u);
    for (size_t k = 0; k < 2; ++k)
      for (size_t v = 0; v < 3; ++v) EXPECT_EQ(c->frames[k][v], frames[k][v]) << k << " " << v;  // exact in float
  }
  EXPECT_EQ(p.info.format, PointCacheInfo::Format::Pc2);
  EXPECT_EQ(p.info.startFrame, 1.0);
  EXPECT_EQ(p.info.sampleRate, 1.0);
  EXPECT_EQ(p.info.fps(), 0.0);
  EXPECT_EQ(m.info.format, PointCacheInfo::Format::Mdd);
  EXPECT_NEAR(m.info.fps(), 60.0, 1e-4);
  const PointCacheInfo i = readPointCacheInfo(dir + "/a.mdd");
  EXPECT_EQ(i.frames, 2u);
  EXPECT_EQ(i.points, 3u);
  EXPECT_EQ(readPointCacheInfo(dir + "/a.pc2").frames, 2u);
}

TEST(PointCache, WritersRefuseBadFramesAndLeaveNoFile) {
  namespace fs = std::filesystem;
  const std::string dir = test::tempDir("pc_write_bad");
  const std::string path = dir + "/a.pc2";
  test::expectInputError([&] { writePc2(path, 4, 2, from(sampleFrames())); }, path, "frame 0 has 3 positions for 4 points");
  std::vector<Points> nan = sampleFrames();
  nan[1][2].y() = std::nan("");
  test::expectInputError([&] { writeMdd(dir + "/b.mdd", 3, {0, 1}, from(nan)); }, dir + "/b.mdd",
                   "frame 1 vertex 2 coordinate is not a finite number");
  test::expectInputError([&] { writeMdd(dir + "/c.mdd", 3, {0, 0}, from(sampleFrames())); }, dir + "/c.mdd",
                   "times must increase");
  test::expectInputError([&] { writePc2(dir + "/d.pc2", 0, 2, from(sampleFrames())); }, dir + "/d.pc2", "no points");
  EXPECT_TRUE(fs::is_empty(dir));  // no output and no temporary left behind
}

TEST(PointCache, BrokenPc2FilesAreInputErrorsNamingTheProblem) {
  const std::string dir = test::tempDir("pc2_bad");
  const std::string good = dir + "/good.pc2";
  writePc2(good, 3, 2, from(sampleFrames()));
  const std::string bytes = test::slurp(good);
  const std::string p = dir + "/bad.pc2";

  test::spit(p, bytes.substr(0, bytes.size() - 1));
  test::expectInputError([&] { readPc2(p); }, p, "truncated: the header says 3 points x 2 frames (104 bytes), the file has 103 bytes");
  test::spit(p, bytes + "x");
  test::expectInputError([&] { readPc2(p); }, p, "wrong size: the header says 3 points x 2 frames (104 bytes), the file has 105");
  test::spit(p, bytes.substr(0, 20));
  test::expectInputError([&] { readPc2(p); }, p, "a PC2 header needs 32");
  test::spit(p, "POINTCACHE3" + bytes.substr(11));
  test::expectInputError([&] { readPc2(p); }, p, "no POINTCACHE2 signature");
  test::spit(p, bytes.substr(0, 12) + le32(2) + bytes.substr(16));
  test::expectInputError([&] { readPc2(p); }, p, "PC2 version 2 is not supported");
  test::spit(p, bytes.substr(0, 16) + le32(0xffffffffu) + bytes.substr(20));
  test::expectInputError([&] { readPc2(p); }, p, "negative point count -1");
  test::spit(p, bytes.substr(0, 16) + le32(0) + bytes.substr(20, 8) + le32(0x7fffffff));
  test::expectInputError([&] { readPc2(p); }, p, "the header says 0 points");
  // A header asking for 2^31 x 2^31 positions in a 32-byte file must fail on
  // the size check, before any allocation.
  test::spit(p, bytes.substr(0, 16) + le32(0x7fffffff) + bytes.substr(20, 8) + le32(0x7fffffff));
  test::expectInputError([&] { readPc2(p); }, p, "(more bytes than any file holds), the file has 32 bytes");
  test::expectInputError([&] { readPointCacheInfo(p); }, p, "truncated");
  test::spit(p, bytes.substr(0, 16) + le32(1000000) + bytes.substr(20, 8) + le32(1000000));
  test::expectInputError([&] { readPc2(p); }, p, "(12000000000032 bytes), the file has 32 bytes");
  test::expectInputError([&] { readPc2(dir + "/none.pc2"); }, dir + "/none.pc2", "file not found");
  test::expectInputError([&] { readPointCacheInfo(dir); }, dir, "not a regular file");
}

TEST(PointCache, BrokenMddFilesAreInputErrorsNamingTheProblem) {
  const std::string dir = test::tempDir("mdd_bad");
  const std::string good = dir + "/good.mdd";
  writeMdd(good, 3, {0, 0.5}, from(sampleFrames()));
  const std::string bytes = test::slurp(good);
  const std::string p = dir + "/bad.mdd";
  test::spit(p, bytes.substr(0, bytes.size() - 12));
  test::expectInputError([&] { readMdd(p); }, p, "truncated: the header says 3 points x 2 frames (88 bytes), the file has 76");
  test::spit(p, bytes.substr(0, 5));
  test::expectInputError([&] { readMdd(p); }, p, "an MDD header needs 8");
  // 2^31-1 frames: the times alone would be 8 GiB.
  test::spit(p, be32(0x7fffffff) + be32(3));
  test::expectInputError([&] { readPointCacheInfo(p); }, p, "truncated: the header says 3 points x 2147483647 frames");
  test::spit(p, be32(0x80000000u) + be32(3));
  test::expectInputError([&] { readMdd(p); }, p, "negative frame count");
  test::spit(p, be32(1) + be32(0) + be32(0));
  test::expectInputError([&] { readMdd(p); }, p, "the header says 0 points");
  test::spit(p, bytes.substr(0, 8) + be32(0x7fc00000u) + bytes.substr(12));  // a NaN time
  test::expectInputError([&] { readMdd(p); }, p, "time of frame 0 is not a finite number");
  test::spit(dir + "/x.abc", bytes);
  test::expectInputError([&] { readPointCacheInfo(dir + "/x.abc"); }, dir + "/x.abc", "not .pc2 or .mdd");
}

}  // namespace
}  // namespace ft
