// Internal to src/io: the second stage of the Mitsuba XML loader, shared by mitsuba_xml.cpp
// (scene, sensor, shapes, emitters), mitsuba_xml_materials.cpp (bsdfs, textures) and
// mitsuba_xml_props.cpp (parameter values).
//
// Every plugin element is read through a Props: it indexes the element's named parameters and
// its unnamed nested objects, converts values with the element's file and line in every error,
// and remembers which parameters were asked for, so that whatever a builder did not use is
// reported as a warning naming the parameter, the element, the file and the line (pbrt's
// ReportUnused(), Mitsuba's "unreferenced property" check, made non-fatal).
#pragma once
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "core/color.h"
#include "core/image.h"
#include "core/transform.h"
#include "io/mitsuba_xml_parse.h"
#include "scene/bsdf.h"
#include "scene/scene.h"
#include "scene/texture.h"

namespace ml::mitsuba {

// An ml::Error whose message already starts with "file:line:": handlers that add the location
// of what they were building let it through unchanged.
class LocatedError : public Error {
 public:
  using Error::Error;
};

// Throws LocatedError "file:line: <element ...>: message".
[[noreturn]] void fail_at(const XmlNode& at, const std::string& message);

struct BuildContext {
  BuildContext(Scene& scene, const XmlDocument& doc);

  Scene& scene;
  const XmlDocument& doc;
  std::map<std::string, const XmlNode*> ids;       // every object with an id, whole document
  std::map<const XmlNode*, TextureRef> textures;  // built once per element
  std::map<const XmlNode*, BSDFRef> bsdfs;
  std::map<const XmlNode*, int> bsdf_index;  // index in scene.bsdfs; nullptr = Mitsuba's default
  std::map<const XmlNode*, int> medium_index;  // index in scene.media
  std::set<const XmlNode*> referenced;       // objects some <ref> pointed at
  std::set<const XmlNode*> in_progress;      // bsdfs/textures being built: a <ref> cycle guard
  std::map<std::string, std::shared_ptr<const Image>> images;

  Warnings& warnings() { return scene.warnings; }
  // Mitsuba 0.x scenes (version < 2) get 0.x defaults where the two differ.
  bool legacy() const { return doc.version_major < 2; }
  template <typename... Args>
  void warn(const XmlNode& at, fmt::format_string<Args...> f, Args&&... args) {
    scene.warnings.add("{}: {}", at.where(), fmt::format(f, std::forward<Args>(args)...));
  }
  // The object a <ref id="..."/> names; throws at the ref's line when the id is unknown.
  const XmlNode& resolve(const XmlNode& ref);
  // A file named by the scene: relative to the XML file that names it, then to the main scene's
  // folder (Mitsuba's file resolver). Throws at `at` when it does not exist.
  std::string resolve_file(const XmlNode& at, const std::string& filename);
  // Images are read once per (path, raw) even when several textures name them.
  std::shared_ptr<const Image> image(const XmlNode& at, const std::string& path, bool raw);
};

class Props {
 public:
  Props(BuildContext& ctx, const XmlNode& node);

  const XmlNode& node() const { return node_; }
  const std::string& type() const { return type_; }
  bool has(const std::string& name) const { return params_.count(name) > 0; }
  // The parameter's element (marked used), or nullptr.
  const XmlNode* param(const std::string& name);

  float get_float(const std::string& name, float def);
  int get_int(const std::string& name, int def);
  bool get_bool(const std::string& name, bool def);
  std::string get_string(const std::string& name, const std::string& def);
  // A colour: rgb, srgb, spectrum or a single float; a texture gives its mean (with a warning).
  RGB get_rgb(const std::string& name, RGB def);
  // A colour or a texture (inline, or <ref name=... id=.../>).
  TextureRef get_texture(const std::string& name, RGB def);
  std::optional<Vec3> get_point(const std::string& name);
  Transform get_transform(const std::string& name, const Transform& def = Transform());
  // An index of refraction given as a number or as a Mitsuba material name ("bk7", "air").
  float get_ior(const std::string& name, const char* default_name);

  // Unnamed nested objects with this tag (inline or through <ref id=.../>), in document order;
  // they count as used.
  std::vector<const XmlNode*> nested(const std::string& tag);
  // Named parameters that are objects with this tag (e.g. <medium name="interior">), marked used.
  std::vector<std::pair<std::string, const XmlNode*>> named_objects(const std::string& tag);
  // Parameters a builder reads nothing from on purpose (output-only options): not reported.
  void ignore(const std::string& name);
  void ignore_all();

  // Throws at the parameter's own line (or the element's when it is absent).
  [[noreturn]] void fail_param(const std::string& name, const std::string& message) const;
  // Warns about everything that was never asked for. Call once, when the element is built.
  void report_unused();

 private:
  struct Entry {
    const XmlNode* node;
    bool used = false;
  };
  static const XmlNode& use(Entry& e);
  // A parameter element that is an object: resolves <ref>.
  const XmlNode& object_of(const XmlNode& n);
  TextureRef texture_param(const std::string& name, const XmlNode& n);

  BuildContext& ctx_;
  const XmlNode& node_;
  std::string type_;
  std::map<std::string, Entry> params_;
  std::vector<Entry> nested_;
};

// Value syntax shared by Props and the transform parser. Each throws at `at` on bad syntax.
float parse_float(const XmlNode& at, const std::string& text, const std::string& what);
std::vector<float> parse_floats(const XmlNode& at, const std::string& text, const std::string& what);
Transform parse_transform(const XmlNode& transform_node);

// Mitsuba's tables (mitsuba3 include/mitsuba/render/ior.h and its conductor data).
std::optional<float> lookup_ior(const std::string& name);
bool lookup_conductor(const std::string& name, RGB* eta, RGB* k);

TextureRef build_texture(BuildContext& ctx, const XmlNode& node);  // nullptr: unsupported type (warned)
BSDFRef build_bsdf(BuildContext& ctx, const XmlNode& node);
// Builds a <medium> once (mitsuba_xml_media.cpp); returns its index in scene.media.
int build_medium(BuildContext& ctx, const XmlNode& node);

}  // namespace ml::mitsuba
