// The `manylight` command: render, compare, info, methods.
//   manylight                         renders the built-in Cornell box to manylight.exr/.png
//   manylight render scene.xml -o out.exr --method path --spp 64 ...
//   manylight compare image.exr reference.exr [--error-image err.png] [--regions regions.exr]
//   manylight regions scene.xml -o regions.exr [--width W --height H]   corner / glossy masks
//   manylight convert scene.pbrt -o scene.xml       any scene as Mitsuba XML (+ PLY meshes)
//   manylight merge part*.exr -o final.exr   joins the parts of --pixel-bounds / --passes-range
//   mpirun -np N manylight render ...        one render across N ranks (render/distributed_render.h)
//   manylight report a.exr b.exr --reference ref.exr -o page.html       HTML comparison page
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <thread>
#include <iostream>

#include <CLI/CLI.hpp>

#include "app/compare_command.h"
#include "app/merge_command.h"
#include "app/render_command.h"
#include "app/report_command.h"
#include "core/error.h"
#include "render/comm.h"

namespace {

// An error in an MPI job: say it, then end every rank (the others would wait for this one
// forever). Ranks other than 0 wait a moment first, so that an error every rank meets is
// reported once, by rank 0.
int fail_job(const char* what) {
  ml::Comm& comm = ml::world();
  if (comm.size() > 1 && comm.rank() > 0) std::this_thread::sleep_for(std::chrono::seconds(1));
  if (comm.size() > 1)
    std::fprintf(stderr, "manylight (rank %d of %d): error: %s\n", comm.rank(), comm.size(), what);
  else
    std::fprintf(stderr, "manylight: error: %s\n", what);
  if (comm.size() > 1) {
    std::fflush(stderr);
    ml::abort_other_ranks(1);
  }
  return 1;
}

}  // namespace

int main(int argc, char** argv) {
  ml::CommSession mpi(argc, argv);
  CLI::App app{"manylight: many-light global illumination renderer (instant radiosity, Lightcuts, ...)"};
  app.require_subcommand(0, 1);
  ml::RenderArgs ra;
  CLI::App* render = app.add_subcommand("render", "render a scene (Mitsuba XML, OBJ, pbrt-v4, glTF; none = built-in Cornell box)");
  ml::add_render_options(*render, ra);

  std::string cmp_image, cmp_ref, cmp_err, cmp_regions;
  CLI::App* compare = app.add_subcommand("compare", "relative MSE, RMSE and MAE of an image against a reference");
  compare->add_option("image", cmp_image, "image to measure")->required()->check(CLI::ExistingFile);
  compare->add_option("reference", cmp_ref, "reference image")->required()->check(CLI::ExistingFile);
  compare->add_option("--error-image", cmp_err, "write a false-colour relative error image (PNG/EXR)");
  compare->add_option("--regions", cmp_regions, "also the relMSE over the corner and glossy pixels of this `regions` image")
      ->check(CLI::ExistingFile);

  std::string reg_scene, reg_out;
  std::vector<std::string> reg_defines;
  int reg_w = -1, reg_h = -1;
  float reg_radius = 0.05f;
  CLI::App* regions = app.add_subcommand("regions", "masks of corner and glossy pixels (R, G; B = covered), for compare --regions");
  regions->add_option("scene", reg_scene, "scene file (none = built-in Cornell box)");
  regions->add_option("-o,--output", reg_out, "output image (EXR)")->required();
  regions->add_option("--width", reg_w, "film width (overrides the scene)")->check(CLI::Range(1, 16384));
  regions->add_option("--height", reg_h, "film height (overrides the scene)")->check(CLI::Range(1, 16384));
  regions->add_option("--corner-radius", reg_radius,
                      "reach of the corner test, a fraction of the scene's bounding radius (default 0.05)");
  regions->add_option("-D,--define", reg_defines, "name=value for the scene's $name parameters");

  std::string info_scene;
  std::vector<std::string> info_defines;
  CLI::App* info = app.add_subcommand("info", "load a scene and print it as built, with its warnings");
  info->add_option("scene", info_scene, "scene file")->required();
  info->add_option("-D,--define", info_defines, "name=value for the scene's $name parameters");

  std::string conv_scene, conv_out;
  std::vector<std::string> conv_defines;
  CLI::App* convert = app.add_subcommand("convert", "write a scene (any format) as Mitsuba XML, meshes as PLY beside it");
  convert->add_option("scene", conv_scene, "scene file (.xml, .obj, .pbrt, .gltf, .glb)")->required();
  convert->add_option("-o,--output", conv_out, "output .xml (meshes and images go to <name>-files/)")->required();
  convert->add_option("-D,--define", conv_defines, "name=value for the scene's $name parameters");

  CLI::App* methods = app.add_subcommand("methods", "list the rendering methods");

  std::vector<std::string> merge_parts, merge_out;
  float merge_exposure = 0;
  CLI::App* merge = app.add_subcommand("merge", "join farm parts (--pixel-bounds / --passes-range) into the whole image");
  merge->add_option("parts", merge_parts, "part files (EXR) of one job")->required()->check(CLI::ExistingFile);
  merge->add_option("-o,--output", merge_out, "output image(s), format by extension")->required();
  merge->add_option("--exposure", merge_exposure, "exposure (stops) for PNG output");
  ml::ReportArgs report_args;
  CLI::App* report = app.add_subcommand("report", "one self-contained HTML page comparing images with a reference");
  ml::add_report_options(*report, report_args);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  try {
    if (*compare) return ml::run_compare(cmp_image, cmp_ref, cmp_err, cmp_regions);
    if (*regions) return ml::run_regions(reg_scene, reg_defines, reg_w, reg_h, reg_radius, reg_out);
    if (*info) return ml::run_info(info_scene, info_defines);
    if (*convert) return ml::run_convert(conv_scene, conv_defines, conv_out);
    if (*methods) return ml::run_methods();
    if (*merge) return ml::run_merge(merge_parts, merge_out, merge_exposure);
    if (*report) return ml::run_report(report_args);
    // No subcommand: render the built-in scene with defaults.
    return ml::run_render(ra);
  } catch (const ml::JobStopped& e) {
    // mpirun is ending the job (or it was cancelled): no MPI_Finalize, the others are gone.
    std::fprintf(stderr, "manylight: %s\n", e.what());
    std::fflush(stderr);
    std::_Exit(128 + (e.signal() > 0 ? e.signal() : 15));
  } catch (const std::exception& e) {
    return fail_job(e.what());
  }
}
