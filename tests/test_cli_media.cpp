// The command line on media scenes: cornell-fog and the repository's volumetric caustic render
// with `path` (the scene's volpath maps to it without a note); the many-light methods, which do
// not handle media yet, say so.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <string>

#include "core/image.h"

namespace {

struct Result {
  int code = -1;
  std::string output;
};

Result run(const std::string& args) {
  Result r;
  FILE* p = popen((std::string(MANYLIGHT_BINARY) + " " + args + " 2>&1").c_str(), "r");
  if (!p) return r;
  char buf[4096];
  size_t n;
  while ((n = fread(buf, 1, sizeof buf, p)) > 0) r.output.append(buf, n);
  int status = pclose(p);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

std::string out_file(const std::string& name) {
  return (std::filesystem::temp_directory_path() / ("manylight-cli-media-" + std::to_string(::getpid()) + "-" + name))
      .string();
}

}  // namespace

TEST(CliMedia, FogAndVolumetricCausticRenderWithPath) {
  const std::string fog = std::string(MANYLIGHT_SHARED_DIR) + "/scenes/cornell-fog/scene.xml";
  const std::string caustic = std::string(MANYLIGHT_TEST_DATA_DIR) + "/../../scenes/volumetric-caustic/scene.xml";
  for (const std::string& scene : {fog, caustic}) {
    std::string o = out_file("path.exr");
    Result r = run("render " + scene + " --spp 2 --width 16 --height 12 -o " + o);
    ASSERT_EQ(r.code, 0) << scene << "\n" << r.output;
    EXPECT_EQ(r.output.find("warning"), std::string::npos) << scene << "\n" << r.output;
    ml::RGB mean = ml::read_image(o).mean();
    EXPECT_TRUE(mean.is_finite() && mean.average() > 0.f) << scene;
    std::filesystem::remove(o);
  }
  std::string o = out_file("ir.exr");
  Result r = run("render " + fog + " --method ir --vpls 50 --width 16 --height 12 -q -o " + o);
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("method 'ir' ignores participating media"), std::string::npos) << r.output;
  std::filesystem::remove(o);
}
