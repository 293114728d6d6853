// Internal to src/io: the syntactic level of pbrt scenes (pbrt-v4 src/pbrt/parser.cpp): a
// stream of directives, each a name, its positional arguments and its parameter list.
// Include and Import are followed here (relative to the main scene's folder, as pbrt-v4's
// ResolveFilename, then to the including file's), with a depth limit and a cycle check, so the
// builder sees one flat sequence.
#pragma once
#include <functional>
#include <string>
#include <vector>

#include "io/pbrt_params.h"
#include "io/pbrt_tokenizer.h"

namespace ml::pbrt {

struct Directive {
  std::string name;                  // "Shape", "Translate", ...
  Loc loc;
  std::vector<std::string> strings;  // positional string arguments, unquoted
  std::vector<double> numbers;       // positional numbers (Translate 1 2 3, Transform [16])
  std::string word;                  // a bare-word argument (ActiveTransform All)
  ParamList params;
};

// Calls `handle` for every directive of `path` and the files it includes. Throws ml::Error
// "file:line: ..." on a syntax error: an unknown directive, a missing or malformed argument,
// an unterminated [, a parameter whose "type name" is malformed or whose value is missing.
void parse_pbrt_file(const std::string& path, const std::function<void(Directive&)>& handle);

}  // namespace ml::pbrt
