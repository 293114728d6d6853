// Writes a loaded Scene as a Mitsuba 3 XML scene that our Mitsuba loader reads back into the
// same scene (`manylight convert`): meshes as binary PLY files and bitmaps and environment maps
// as linear EXR files in the folder "<name>-files" beside the XML; BSDFs, textures, lights,
// camera, film, sampler and integrator as elements. Every file is written to a temporary and
// all are renamed together at the end, so a failure leaves none of them.
#pragma once
#include <string>

#include "core/error.h"
#include "scene/scene.h"

namespace ml {

// What cannot be written exactly (a pbrt gaussian filter's radius) goes to `warnings`.
void write_mitsuba_xml(const Scene& scene, const std::string& xml_path, Warnings& warnings);

}  // namespace ml
