// Internal to src/io: the lexical level of pbrt's scene format (pbrt-v4 src/pbrt/parser.cpp,
// Tokenizer): words, numbers, "quoted strings", [ and ], and # comments to the end of the line.
// Every token carries its file and line so that errors and warnings can name them.
#pragma once
#include <memory>
#include <optional>
#include <string>

namespace ml::pbrt {

struct Loc {
  std::shared_ptr<const std::string> file;
  int line = 0;
  std::string str() const;  // "file:line"
};

struct Token {
  std::string text;  // a quoted string keeps its quotes, so that "1" and 1 differ
  Loc loc;
  bool is_string() const { return text.size() >= 2 && text.front() == '"'; }
  // The string's contents with escapes resolved (\" \\ \n \t); only for is_string().
  std::string unquoted() const;
};

class Tokenizer {
 public:
  // Reads `path` (a regular file, scene-text size limit). Throws ml::Error naming it.
  explicit Tokenizer(const std::string& path);
  // The next token, or nothing at the end of the file. Throws "file:line: ..." on an
  // unterminated string or a stray control character.
  std::optional<Token> next();
  const std::string& path() const { return *file_; }

 private:
  std::shared_ptr<const std::string> file_;
  std::string text_;
  size_t pos_ = 0;
  int line_ = 1;
};

}  // namespace ml::pbrt
