// IDL subset parser: modules, structs, enums, typedefs, arrays, sequences, strings,
// primitive types, comments, annotations (skipped) and #include.
#include <algorithm>
#include <cctype>
#include <map>
#include <set>
#include <sstream>

#include "hubot/idl/parser.hpp"

namespace hubot::idl {

ParseError::ParseError(std::string file, int line, int column, const std::string& message)
    : std::runtime_error(file + ":" + std::to_string(line) + ":" + std::to_string(column) + ": " +
                         message),
      file_(std::move(file)),
      line_(line),
      column_(column) {}

std::string_view primitive_name(Primitive p) {
  switch (p) {
    case Primitive::kBool:
      return "boolean";
    case Primitive::kOctet:
      return "octet";
    case Primitive::kChar:
      return "char";
    case Primitive::kInt8:
      return "int8";
    case Primitive::kUInt8:
      return "uint8";
    case Primitive::kInt16:
      return "int16";
    case Primitive::kUInt16:
      return "uint16";
    case Primitive::kInt32:
      return "int32";
    case Primitive::kUInt32:
      return "uint32";
    case Primitive::kInt64:
      return "int64";
    case Primitive::kUInt64:
      return "uint64";
    case Primitive::kFloat:
      return "float";
    case Primitive::kDouble:
      return "double";
    case Primitive::kString:
      return "string";
  }
  return "?";
}

std::size_t primitive_size(Primitive p) {
  switch (p) {
    case Primitive::kBool:
    case Primitive::kOctet:
    case Primitive::kChar:
    case Primitive::kInt8:
    case Primitive::kUInt8:
      return 1;
    case Primitive::kInt16:
    case Primitive::kUInt16:
      return 2;
    case Primitive::kInt32:
    case Primitive::kUInt32:
    case Primitive::kFloat:
      return 4;
    case Primitive::kInt64:
    case Primitive::kUInt64:
    case Primitive::kDouble:
      return 8;
    case Primitive::kString:
      return 0;
  }
  return 0;
}

namespace {

struct Token {
  enum class Kind { kIdent, kNumber, kString, kPunct, kInclude, kEnd };
  Kind kind;
  std::string text;
  int line;
  int column;
};

class Lexer {
 public:
  Lexer(std::string_view text, std::string file) : text_(text), file_(std::move(file)) {}

  /// The line comments by line, once tokens() has run.
  const std::map<int, std::string>& comments() const { return comments_; }

  std::vector<Token> tokens() {
    std::vector<Token> out;
    while (true) {
      skip_space_and_comments();
      if (pos_ >= text_.size()) {
        out.push_back({Token::Kind::kEnd, "", line_, col_});
        return out;
      }
      const int line = line_;
      const int col = col_;
      const char c = text_[pos_];
      if (c == '#') {
        std::string directive = read_line();
        std::istringstream ss(directive);
        std::string word;
        ss >> word;
        if (word == "#include") {
          const auto open = directive.find_first_of("\"<");
          const auto close = directive.find_first_of("\">", open + 1);
          if (open == std::string::npos || close == std::string::npos)
            throw ParseError(file_, line, col, "malformed #include");
          out.push_back(
              {Token::Kind::kInclude, directive.substr(open + 1, close - open - 1), line, col});
        }
        continue;  // other directives (#pragma, include guards) carry no types
      }
      if (std::isalpha(static_cast<unsigned char>(c)) || c == '_') {
        std::string id;
        while (pos_ < text_.size() &&
               (std::isalnum(static_cast<unsigned char>(text_[pos_])) || text_[pos_] == '_'))
          id += advance();
        out.push_back({Token::Kind::kIdent, id, line, col});
      } else if (std::isdigit(static_cast<unsigned char>(c))) {
        std::string num;
        while (pos_ < text_.size() &&
               (std::isalnum(static_cast<unsigned char>(text_[pos_])) || text_[pos_] == '.'))
          num += advance();
        out.push_back({Token::Kind::kNumber, num, line, col});
      } else if (c == '"') {
        advance();
        std::string s;
        while (pos_ < text_.size() && text_[pos_] != '"') s += advance();
        if (pos_ >= text_.size()) throw ParseError(file_, line, col, "unterminated string");
        advance();
        out.push_back({Token::Kind::kString, s, line, col});
      } else if (c == ':' && pos_ + 1 < text_.size() && text_[pos_ + 1] == ':') {
        advance();
        advance();
        out.push_back({Token::Kind::kPunct, "::", line, col});
      } else if (std::string_view("{};<>[],:()=@-").find(c) != std::string_view::npos) {
        advance();
        out.push_back({Token::Kind::kPunct, std::string(1, c), line, col});
      } else {
        throw ParseError(file_, line, col, std::string("unexpected character '") + c + "'");
      }
    }
  }

 private:
  char advance() {
    const char c = text_[pos_++];
    if (c == '\n') {
      ++line_;
      col_ = 1;
    } else {
      ++col_;
    }
    return c;
  }
  std::string read_line() {
    std::string s;
    while (pos_ < text_.size() && text_[pos_] != '\n') s += advance();
    return s;
  }
  void skip_space_and_comments() {
    while (pos_ < text_.size()) {
      const char c = text_[pos_];
      if (std::isspace(static_cast<unsigned char>(c))) {
        advance();
      } else if (c == '/' && pos_ + 1 < text_.size() && text_[pos_ + 1] == '/') {
        const int line = line_;
        comments_[line] = read_line();
      } else if (c == '/' && pos_ + 1 < text_.size() && text_[pos_ + 1] == '*') {
        const int line = line_;
        const int col = col_;
        advance();
        advance();
        while (pos_ + 1 < text_.size() && !(text_[pos_] == '*' && text_[pos_ + 1] == '/'))
          advance();
        if (pos_ + 1 >= text_.size()) throw ParseError(file_, line, col, "unterminated comment");
        advance();
        advance();
      } else {
        return;
      }
    }
  }

  std::string_view text_;
  std::string file_;
  std::size_t pos_ = 0;
  int line_ = 1;
  int col_ = 1;
  std::map<int, std::string> comments_;
};

/// The first bracketed unit of a comment ("tool tip [m], robot frame" → "m"): letters, digits,
/// '/', '^' and '²' only, so that "arms[i]" or "[0, 1]" are not taken for units.
std::string unit_of(const std::string& comment) {
  for (std::size_t open = comment.find('['); open != std::string::npos;
       open = comment.find('[', open + 1)) {
    const auto close = comment.find(']', open);
    if (close == std::string::npos) return {};
    const std::string u = comment.substr(open + 1, close - open - 1);
    const bool unit_like = u.size() > 1 || (u.size() == 1 && std::string_view("mNsV").find(u[0]) !=
                                                                 std::string_view::npos);
    if (unit_like && std::all_of(u.begin(), u.end(), [](char c) {
          return std::isalnum(static_cast<unsigned char>(c)) || c == '/' || c == '^' ||
                 static_cast<unsigned char>(c) >= 0x80;
        }))
      return u;
  }
  return {};
}

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

std::string join_scope(const std::vector<std::string>& scope, const std::string& name) {
  std::string out;
  for (const auto& s : scope) out += s + "::";
  return out + name;
}

}  // namespace

class Parser {
 public:
  Parser(Library& lib, std::string file, const IncludeResolver& resolver)
      : lib_(lib), file_(std::move(file)), resolver_(resolver) {}

  void run(std::string_view text) {
    Lexer lexer(text, file_);
    tokens_ = lexer.tokens();
    comments_ = lexer.comments();
    while (!at_end()) definition();
  }

 private:
  const Token& peek() const { return tokens_[pos_]; }
  bool at_end() const { return peek().kind == Token::Kind::kEnd; }
  [[noreturn]] void fail(const Token& t, const std::string& msg) const {
    throw ParseError(file_, t.line, t.column, msg);
  }
  const Token& next() {
    const Token& t = tokens_[pos_];
    if (t.kind != Token::Kind::kEnd) ++pos_;
    return t;
  }
  bool accept(std::string_view punct) {
    if (peek().kind == Token::Kind::kPunct && peek().text == punct) {
      ++pos_;
      return true;
    }
    return false;
  }
  void expect(std::string_view punct) {
    if (!accept(punct))
      fail(peek(), "expected '" + std::string(punct) + "', found " + describe(peek()));
  }
  static std::string describe(const Token& t) {
    if (t.kind == Token::Kind::kEnd) return "end of file";
    return "'" + t.text + "'";
  }
  std::string identifier() {
    const Token& t = next();
    if (t.kind != Token::Kind::kIdent) fail(t, "expected an identifier, found " + describe(t));
    return t.text;
  }
  std::uint32_t number() {
    const Token& t = next();
    if (t.kind != Token::Kind::kNumber) fail(t, "expected a number, found " + describe(t));
    try {
      std::size_t used = 0;
      const unsigned long v = std::stoul(t.text, &used, 0);
      if (used != t.text.size() || v > 0xffffffffUL) throw std::out_of_range("");
      return static_cast<std::uint32_t>(v);
    } catch (const std::exception&) {
      fail(t, "expected an unsigned integer, found '" + t.text + "'");
    }
  }

  void skip_annotation() {
    // @name or @name(...)
    identifier();
    if (accept("(")) {
      int depth = 1;
      while (depth > 0) {
        const Token& t = next();
        if (t.kind == Token::Kind::kEnd) fail(t, "unterminated annotation");
        if (t.kind == Token::Kind::kPunct && t.text == "(") ++depth;
        if (t.kind == Token::Kind::kPunct && t.text == ")") --depth;
      }
    }
  }

  void definition() {
    while (accept("@")) skip_annotation();
    const Token& t = peek();
    if (t.kind == Token::Kind::kInclude) {
      next();
      include(t);
      return;
    }
    if (t.kind != Token::Kind::kIdent) fail(t, "expected a definition, found " + describe(t));
    if (t.text == "module") {
      next();
      scope_.push_back(identifier());
      expect("{");
      while (!accept("}")) {
        if (at_end()) fail(peek(), "module '" + scope_.back() + "' is not closed");
        definition();
      }
      expect(";");
      scope_.pop_back();
    } else if (t.text == "struct") {
      structure();
    } else if (t.text == "enum") {
      enumeration();
    } else if (t.text == "typedef") {
      type_alias();
    } else {
      fail(t, "unsupported IDL construct '" + t.text + "'");
    }
  }

  void include(const Token& t) {
    if (!resolver_) fail(t, "#include \"" + t.text + "\" but no include path is set");
    std::string resolved;
    const auto text = resolver_(file_, t.text, resolved);
    if (!text) fail(t, "cannot find included file '" + t.text + "'");
    if (std::find(lib_.parsed_files_.begin(), lib_.parsed_files_.end(), resolved) !=
        lib_.parsed_files_.end())
      return;
    lib_.parsed_files_.push_back(resolved);
    Parser inner(lib_, resolved, resolver_);
    inner.run(*text);
  }

  void add(Definition def, const Token& at) {
    def.scope = scope_;
    def.full_name = join_scope(scope_, def.local_name);
    def.file = file_;
    def.line = at.line;
    if (lib_.definitions_.count(def.full_name))
      fail(at, "'" + def.full_name + "' is defined twice");
    lib_.order_.push_back(def.full_name);
    lib_.definitions_.emplace(def.full_name, std::move(def));
  }

  void structure() {
    const Token& at = next();
    Definition def;
    def.kind = Definition::Kind::kStruct;
    def.local_name = identifier();
    if (accept(";")) fail(at, "forward declarations are not supported");
    expect("{");
    std::set<std::string> names;
    while (!accept("}")) {
      while (accept("@")) skip_annotation();
      const Token& member_at = peek();
      Member m;
      m.type = type_spec();
      m.name = identifier();
      m.array_dims = array_dims();
      const int end_line = peek().line;
      expect(";");
      if (const auto c = comments_.find(end_line); c != comments_.end())
        m.unit = unit_of(c->second);
      // IDL identifiers collide regardless of case, also with the type they name.
      if (!names.insert(lower(m.name)).second)
        fail(member_at, "member '" + m.name + "' of '" + def.local_name + "' is declared twice");
      // Like fastddsgen, only a type of the struct's own module collides with a member:
      // `geometry::Pose pose;` in module foxglove is fine, `Pose pose;` beside Pose is not.
      if (m.type.kind == TypeRef::Kind::kNamed) {
        const auto& tn = m.type.name;
        const auto cut = tn.rfind("::");
        const auto local = tn.substr(cut == std::string::npos ? 0 : cut + 2);
        const auto type_scope = tn.substr(0, cut == std::string::npos ? 0 : cut + 2);
        if (type_scope == join_scope(scope_, "") && lower(local) == lower(m.name))
          fail(member_at, "member '" + m.name + "' differs from its type '" + local +
                              "' only in case; IDL identifiers are case-insensitive");
      }
      def.members.push_back(std::move(m));
    }
    expect(";");
    add(std::move(def), at);
  }

  void enumeration() {
    const Token& at = next();
    Definition def;
    def.kind = Definition::Kind::kEnum;
    def.local_name = identifier();
    expect("{");
    do {
      while (accept("@")) skip_annotation();
      def.enumerators.push_back(identifier());
    } while (accept(","));
    expect("}");
    expect(";");
    add(std::move(def), at);
  }

  void type_alias() {
    const Token& at = next();
    Definition def;
    def.kind = Definition::Kind::kTypedef;
    def.aliased = type_spec();
    def.local_name = identifier();
    def.alias_dims = array_dims();
    expect(";");
    add(std::move(def), at);
  }

  std::vector<std::uint32_t> array_dims() {
    std::vector<std::uint32_t> dims;
    while (accept("[")) {
      dims.push_back(number());
      expect("]");
    }
    return dims;
  }

  TypeRef type_spec() {
    const Token& t = peek();
    if (t.kind == Token::Kind::kPunct && t.text == "::") {
      next();
      return named(identifier(), true);
    }
    const std::string word = identifier();
    TypeRef ref;
    ref.kind = TypeRef::Kind::kPrimitive;
    auto prim = [&](Primitive p) {
      ref.primitive = p;
      return ref;
    };
    if (word == "boolean") return prim(Primitive::kBool);
    if (word == "octet") return prim(Primitive::kOctet);
    if (word == "char") return prim(Primitive::kChar);
    if (word == "int8") return prim(Primitive::kInt8);
    if (word == "uint8") return prim(Primitive::kUInt8);
    if (word == "short" || word == "int16") return prim(Primitive::kInt16);
    if (word == "uint16") return prim(Primitive::kUInt16);
    if (word == "int32") return prim(Primitive::kInt32);
    if (word == "uint32") return prim(Primitive::kUInt32);
    if (word == "int64") return prim(Primitive::kInt64);
    if (word == "uint64") return prim(Primitive::kUInt64);
    if (word == "float") return prim(Primitive::kFloat);
    if (word == "double") return prim(Primitive::kDouble);
    if (word == "long") {
      if (peek().kind == Token::Kind::kIdent && peek().text == "long") {
        next();
        return prim(Primitive::kInt64);
      }
      if (peek().kind == Token::Kind::kIdent && peek().text == "double")
        fail(peek(), "'long double' is not supported");
      return prim(Primitive::kInt32);
    }
    if (word == "unsigned") {
      const std::string w2 = identifier();
      if (w2 == "short") return prim(Primitive::kUInt16);
      if (w2 == "long") {
        if (peek().kind == Token::Kind::kIdent && peek().text == "long") {
          next();
          return prim(Primitive::kUInt64);
        }
        return prim(Primitive::kUInt32);
      }
      fail(t, "expected 'short' or 'long' after 'unsigned'");
    }
    if (word == "string") {
      ref.primitive = Primitive::kString;
      if (accept("<")) {
        ref.bound = number();
        expect(">");
      }
      return ref;
    }
    if (word == "wstring" || word == "wchar" || word == "any" || word == "fixed")
      fail(t, "unsupported IDL type '" + word + "'");
    if (word == "sequence") {
      expect("<");
      TypeRef seq;
      seq.kind = TypeRef::Kind::kSequence;
      seq.element = std::make_shared<TypeRef>(type_spec());
      if (accept(",")) seq.bound = number();
      expect(">");
      return seq;
    }
    return named(word, false);
  }

  TypeRef named(std::string first, bool absolute) {
    const Token& at = tokens_[pos_ - 1];
    std::string path = first;
    while (accept("::")) path += "::" + identifier();
    TypeRef ref;
    ref.kind = TypeRef::Kind::kNamed;
    if (absolute) {
      if (!lib_.definitions_.count(path)) fail(at, "unknown type '::" + path + "'");
      ref.name = path;
      return ref;
    }
    // Search from the innermost enclosing scope outward.
    for (std::size_t n = scope_.size() + 1; n-- > 0;) {
      const std::vector<std::string> s(scope_.begin(), scope_.begin() + static_cast<long>(n));
      const std::string candidate = join_scope(s, path);
      if (lib_.definitions_.count(candidate)) {
        ref.name = candidate;
        return ref;
      }
    }
    fail(at, "unknown type '" + path + "'");
  }

  Library& lib_;
  std::string file_;
  const IncludeResolver& resolver_;
  std::vector<Token> tokens_;
  std::map<int, std::string> comments_;
  std::size_t pos_ = 0;
  std::vector<std::string> scope_;
};

void Library::parse(std::string_view text, const std::string& file_name,
                    const IncludeResolver& resolver) {
  if (std::find(parsed_files_.begin(), parsed_files_.end(), file_name) != parsed_files_.end())
    return;
  parsed_files_.push_back(file_name);
  Parser(*this, file_name, resolver).run(text);
}

const Definition* Library::find(std::string_view full_name) const {
  if (full_name.substr(0, 2) == "::") full_name.remove_prefix(2);
  const auto it = definitions_.find(full_name);
  return it == definitions_.end() ? nullptr : &it->second;
}

const Definition& Library::get(std::string_view full_name) const {
  const Definition* d = find(full_name);
  if (!d) throw std::out_of_range("unknown IDL type '" + std::string(full_name) + "'");
  return *d;
}

std::string Library::unit_of(std::string_view type, std::string_view path) const {
  std::string unit;
  std::string current(type);
  while (!path.empty()) {
    const auto dot = path.find('.');
    std::string_view name = path.substr(0, dot);
    path = dot == std::string_view::npos ? std::string_view() : path.substr(dot + 1);
    if (const auto bracket = name.find('['); bracket != std::string_view::npos)
      name = name.substr(0, bracket);
    const Definition* d = find(current);
    while (d && d->kind == Definition::Kind::kTypedef && d->aliased.kind == TypeRef::Kind::kNamed)
      d = find(d->aliased.name);
    if (!d || d->kind != Definition::Kind::kStruct) return {};
    const auto m = std::find_if(d->members.begin(), d->members.end(),
                                [&](const Member& x) { return x.name == name; });
    if (m == d->members.end()) return {};
    if (!m->unit.empty()) unit = m->unit;
    const TypeRef* t = &m->type;
    while (t->kind == TypeRef::Kind::kSequence && t->element) t = t->element.get();
    if (t->kind != TypeRef::Kind::kNamed) return path.empty() ? unit : std::string();
    current = t->name;
  }
  return unit;
}

std::vector<std::string> Library::struct_names() const {
  std::vector<std::string> out;
  for (const auto& name : order_)
    if (definitions_.at(name).kind == Definition::Kind::kStruct) out.push_back(name);
  return out;
}

namespace {

std::string type_text(const TypeRef& t, const std::vector<std::string>& scope) {
  switch (t.kind) {
    case TypeRef::Kind::kPrimitive:
      if (t.primitive == Primitive::kString && t.bound)
        return "string<" + std::to_string(t.bound) + ">";
      return std::string(primitive_name(t.primitive));
    case TypeRef::Kind::kSequence:
      return "sequence<" + type_text(*t.element, scope) +
             (t.bound ? ", " + std::to_string(t.bound) : std::string()) + ">";
    case TypeRef::Kind::kNamed: {
      // Relative to the current scope when the type is inside it (`Vector3`, `base::Pose`), as
      // people write; otherwise the full name (`foxglove::Vector3` from module foxglove::base),
      // which resolves the same from any scope. Never a leading `::`: Foxglove's OMG IDL parser
      // does not take one.
      const std::string prefix = join_scope(scope, "");
      if (!prefix.empty() && t.name.rfind(prefix, 0) == 0) return t.name.substr(prefix.size());
      return t.name;
    }
  }
  return "";
}

std::string dims_text(const std::vector<std::uint32_t>& dims) {
  std::string s;
  for (auto d : dims) s += "[" + std::to_string(d) + "]";
  return s;
}

}  // namespace

std::string Library::self_contained_idl(std::string_view full_name) const {
  return self_contained_idl(std::vector<std::string>{std::string(full_name)});
}

std::string Library::self_contained_idl(const std::vector<std::string>& roots) const {
  std::vector<const Definition*> ordered;
  std::set<std::string> seen;
  std::function<void(const TypeRef&)> visit_ref;
  std::function<void(const Definition&)> visit = [&](const Definition& d) {
    if (!seen.insert(d.full_name).second) return;
    for (const auto& m : d.members) visit_ref(m.type);
    if (d.kind == Definition::Kind::kTypedef) visit_ref(d.aliased);
    ordered.push_back(&d);
  };
  visit_ref = [&](const TypeRef& t) {
    if (t.kind == TypeRef::Kind::kNamed) visit(get(t.name));
    if (t.kind == TypeRef::Kind::kSequence) visit_ref(*t.element);
  };
  for (const auto& r : roots) visit(get(r));

  std::ostringstream out;
  std::vector<std::string> open;  // currently open modules
  auto reopen = [&](const std::vector<std::string>& scope) {
    std::size_t common = 0;
    while (common < open.size() && common < scope.size() && open[common] == scope[common]) ++common;
    while (open.size() > common) {
      open.pop_back();
      out << "};\n";
    }
    while (open.size() < scope.size()) {
      out << "module " << scope[open.size()] << " {\n";
      open.push_back(scope[open.size()]);
    }
  };
  for (const Definition* d : ordered) {
    reopen(d->scope);
    switch (d->kind) {
      case Definition::Kind::kStruct:
        out << "struct " << d->local_name << " {\n";
        for (const auto& m : d->members)
          out << "    " << type_text(m.type, d->scope) << " " << m.name << dims_text(m.array_dims)
              << ";" << (m.unit.empty() ? "" : "  // [" + m.unit + "]") << "\n";
        out << "};\n";
        break;
      case Definition::Kind::kEnum:
        out << "enum " << d->local_name << " {\n";
        for (std::size_t i = 0; i < d->enumerators.size(); ++i)
          out << "    " << d->enumerators[i] << (i + 1 < d->enumerators.size() ? ",\n" : "\n");
        out << "};\n";
        break;
      case Definition::Kind::kTypedef:
        out << "typedef " << type_text(d->aliased, d->scope) << " " << d->local_name
            << dims_text(d->alias_dims) << ";\n";
        break;
    }
  }
  reopen({});
  return out.str();
}

}  // namespace hubot::idl
