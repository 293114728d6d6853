// pbrt scene tokenizer (pbrt_tokenizer.h).
#include "io/pbrt_tokenizer.h"

#include "core/error.h"
#include "core/file_read.h"

namespace ml::pbrt {

std::string Loc::str() const { return fmt::format("{}:{}", file ? *file : std::string("?"), line); }

std::string Token::unquoted() const {
  std::string out;
  for (size_t i = 1; i + 1 < text.size(); ++i) {
    char c = text[i];
    if (c == '\\' && i + 2 < text.size()) {
      char e = text[++i];
      switch (e) {
        case 'n': out += '\n'; break;
        case 't': out += '\t'; break;
        case 'r': out += '\r'; break;
        case 'b': out += '\b'; break;
        case 'f': out += '\f'; break;
        default: out += e;  // \" \\ \' and anything else: the character itself, as pbrt does
      }
    } else {
      out += c;
    }
  }
  return out;
}

Tokenizer::Tokenizer(const std::string& path)
    : file_(std::make_shared<const std::string>(path)), text_(read_regular_file(path, kMaxSceneTextBytes, "pbrt scene")) {}

std::optional<Token> Tokenizer::next() {
  auto is_space = [](char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\f' || c == '\v'; };
  while (pos_ < text_.size()) {
    char c = text_[pos_];
    if (c == '\n') {
      ++line_;
      ++pos_;
    } else if (is_space(c)) {
      ++pos_;
    } else if (c == '#') {
      while (pos_ < text_.size() && text_[pos_] != '\n') ++pos_;
    } else {
      break;
    }
  }
  if (pos_ >= text_.size()) return std::nullopt;
  Token t;
  t.loc = Loc{file_, line_};
  size_t start = pos_;
  char c = text_[pos_];
  if (c == '[' || c == ']') {
    ++pos_;
  } else if (c == '"') {
    ++pos_;
    while (true) {
      if (pos_ >= text_.size()) fail("{}: unterminated string", t.loc.str());
      char d = text_[pos_];
      if (d == '\n') fail("{}: a string must end on its line (missing \")", t.loc.str());
      if (d == '\\') {
        if (pos_ + 1 >= text_.size()) fail("{}: unterminated string", t.loc.str());
        pos_ += 2;
        continue;
      }
      ++pos_;
      if (d == '"') break;
    }
  } else {
    while (pos_ < text_.size()) {
      char d = text_[pos_];
      if (is_space(d) || d == '"' || d == '[' || d == ']' || d == '#') break;
      if (static_cast<unsigned char>(d) < 32)
        fail("{}: unexpected control character (code {}) in the scene text", t.loc.str(), int(d));
      ++pos_;
    }
  }
  t.text = text_.substr(start, pos_ - start);
  return t;
}

}  // namespace ml::pbrt
