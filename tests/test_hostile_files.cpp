// Files a scene names that are not regular files (issue 19): /dev/zero as an include used to
// grow the process until it was killed, a FIFO as the scene or an include blocked forever,
// and /dev/zero as a mesh was reported as "not found". Each is now a clear error at once.
#include <gtest/gtest.h>

#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "core/error.h"
#include "core/file_read.h"
#include "io/loaders.h"
#include "mitsuba_xml_test_util.h"

namespace ml {
namespace {

using mlxml::expect_error;
using mlxml::TempDir;

TEST(HostileFiles, DevZeroAsAnIncludeIsRefusedAtOnce) {
  TempDir d;
  const std::string xml = d.write("z.xml", "<scene version=\"0.6.0\">\n<include filename=\"/dev/zero\"/>\n</scene>\n");
  expect_error([&] { load_scene(xml); }, {xml + ":2:", "/dev/zero", "character device, not a regular file"});
}

TEST(HostileFiles, AFifoAsTheSceneOrAnIncludeDoesNotBlock) {
  TempDir d;
  const std::string fifo = d.path("f.xml");
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  expect_error([&] { load_scene(fifo); }, {"f.xml", "FIFO"});
  const std::string xml = d.write("inc.xml", "<scene version=\"0.6.0\">\n<include filename=\"f.xml\"/>\n</scene>\n");
  expect_error([&] { load_scene(xml); }, {xml + ":2:", "FIFO"});
  const std::string obj = d.path("f.obj");
  ASSERT_EQ(::mkfifo(obj.c_str(), 0600), 0);
  expect_error([&] { load_scene(obj); }, {"f.obj", "FIFO"});
}

TEST(HostileFiles, ADeviceAsAMeshIsNamedAsSuch) {
  TempDir d;
  const std::string xml = d.write("m.xml", "<scene version=\"0.6.0\">\n<shape type=\"obj\"><string name=\"filename\" "
                                           "value=\"/dev/zero\"/></shape>\n</scene>\n");
  expect_error([&] { load_scene(xml); }, {xml + ":2:", "/dev/zero", "not a regular file"});
}

TEST(HostileFiles, SizeLimitsAndFoldersAreRefused) {
  TempDir d;
  const std::string big = d.write("big.xml", std::string(100, ' '));
  expect_error([&] { read_regular_file(big, 10, "scene file"); }, {"big.xml", "100 bytes", "limit of 10 bytes"});
  EXPECT_EQ(read_regular_file(big, 100, "scene file").size(), 100u);
  std::filesystem::create_directories(d.path("dir.xml"));
  expect_error([&] { load_scene(d.path("dir.xml")); }, {"dir.xml", "a folder"});
}

}  // namespace
}  // namespace ml
