// Type-driven CDR codec. Alignment follows XCDR1 as written by Fast CDR: each primitive is
// aligned to its size (at most 8) counted from the end of the encapsulation header.
#include "hubot/idl/cdr.hpp"

#include <charconv>
#include <cmath>
#include <cstring>
#include <limits>
#include <set>
#include <type_traits>

namespace hubot::cdr {
namespace {

using idl::Definition;
using idl::Primitive;
using idl::TypeRef;

constexpr std::size_t kHeader = 4;
// A sequence longer than the bytes left cannot be real; this also bounds allocations.
constexpr std::uint32_t kMaxElements = 1u << 28;

class Reader {
 public:
  /// With `flat`, reads into it (and returns null nodes) instead of building a tree.
  Reader(const idl::Library& lib, std::string_view root, const std::uint8_t* data, std::size_t size,
         const DecodeOptions& options, Fields* flat = nullptr)
      : lib_(lib), root_(root), data_(data), size_(size), options_(options), flat_(flat) {
    if (size < kHeader)
      throw CodecError(std::string(root) + ": payload of " + std::to_string(size) +
                       " bytes is shorter than the 4-byte encapsulation header");
    if (data[0] != 0 || (data[1] != 0 && data[1] != 1)) {
      char buf[64];
      std::snprintf(buf, sizeof buf, "0x%02x%02x", data[0], data[1]);
      throw CodecError(std::string(root) + ": unsupported encapsulation " + buf +
                       " at offset 0 (expected plain CDR, 0x0000 or 0x0001)");
    }
    little_ = data[1] == 1;
    pos_ = kHeader;
  }

  YAML::Node read_named(const std::string& type, std::string& path) {
    const Definition& d = lib_.get(type);
    switch (d.kind) {
      case Definition::Kind::kStruct: {
        YAML::Node node = container(YAML::NodeType::Map);
        for (const auto& m : d.members) {
          const auto len = path.size();
          if (!path.empty()) path += '.';
          path += m.name;
          YAML::Node value = read_member(m.type, m.array_dims, 0, path);
          if (!flat_) node[m.name] = value;
          path.resize(len);
        }
        return node;
      }
      case Definition::Kind::kEnum: {
        const auto v = read_uint<std::uint32_t>(path);
        return scalar(path, v < d.enumerators.size() ? d.enumerators[v] : std::to_string(v));
      }
      case Definition::Kind::kTypedef:
        return read_member(d.aliased, d.alias_dims, 0, path);
    }
    return {};
  }

  std::size_t position() const { return pos_; }

 private:
  YAML::Node read_member(const TypeRef& t, const std::vector<std::uint32_t>& dims, std::size_t dim,
                         std::string& path) {
    if (dim < dims.size()) {
      YAML::Node seq = container(YAML::NodeType::Sequence);
      for (std::uint32_t i = 0; i < dims[dim]; ++i) {
        const auto len = path.size();
        append_index(path, i);
        YAML::Node element = read_member(t, dims, dim + 1, path);
        if (!flat_) seq.push_back(element);
        path.resize(len);
      }
      return seq;
    }
    return read_type(t, path);
  }

  YAML::Node read_type(const TypeRef& t, std::string& path) {
    switch (t.kind) {
      case TypeRef::Kind::kPrimitive:
        return read_primitive(t.primitive, path);
      case TypeRef::Kind::kNamed:
        return read_named(t.name, path);
      case TypeRef::Kind::kSequence: {
        const auto n = read_uint<std::uint32_t>(path);
        if (n > kMaxElements || n > size_ - pos_)
          fail(path, "sequence length " + std::to_string(n) + " exceeds the " +
                         std::to_string(size_ - pos_) + " bytes left");
        if (t.bound && n > t.bound)
          fail(path, "sequence length " + std::to_string(n) + " exceeds its bound " +
                         std::to_string(t.bound));
        if (n > options_.longest_sequence && skip_elements(*t.element, n, path)) {
          if (flat_) return scalar(path + ".size", std::to_string(n));
          YAML::Node summary(YAML::NodeType::Map);
          summary["size"] = n;
          return summary;
        }
        YAML::Node seq = container(YAML::NodeType::Sequence);
        for (std::uint32_t i = 0; i < n; ++i) {
          const auto len = path.size();
          append_index(path, i);
          YAML::Node element = read_type(*t.element, path);
          if (!flat_) seq.push_back(element);
          path.resize(len);
        }
        return seq;
      }
    }
    return {};
  }

  /// Skips `n` elements of type `t` if they are primitives or enumerators (true), checking
  /// that the payload holds them; false, having read nothing, for any other element.
  bool skip_elements(const TypeRef& t, std::uint32_t n, const std::string& path) {
    std::size_t width = 0;
    if (t.kind == TypeRef::Kind::kNamed) {
      if (lib_.get(t.name).kind != Definition::Kind::kEnum) return false;
      width = 4;
    } else if (t.kind == TypeRef::Kind::kPrimitive) {
      width = idl::primitive_size(t.primitive);
    } else {
      return false;
    }
    if (width == 0) {  // strings: each its own length
      for (std::uint32_t i = 0; i < n; ++i) {
        const auto len = read_uint<std::uint32_t>(path);
        need(len, path);
        pos_ += len;
      }
      return true;
    }
    align(width);  // the first element's alignment is every element's
    need(static_cast<std::size_t>(n) * width, path);
    pos_ += static_cast<std::size_t>(n) * width;
    return true;
  }

  [[noreturn]] void fail(const std::string& path, const std::string& what) const {
    throw CodecError(root_ + ": " + what + " at offset " + std::to_string(pos_) + " (field '" +
                     path + "')");
  }

  void need(std::size_t n, const std::string& path) {
    if (n > size_ - pos_)
      fail(path, "payload ends after " + std::to_string(size_) + " bytes; needs " +
                     std::to_string(n) + " more");
  }

  void align(std::size_t n) {
    const std::size_t rel = pos_ - kHeader;
    const std::size_t pad = (n - rel % n) % n;
    pos_ += std::min(pad, size_ - pos_);
  }

  template <class U>
  U read_uint(const std::string& path) {
    align(sizeof(U));
    need(sizeof(U), path);
    U v = 0;
    for (std::size_t i = 0; i < sizeof(U); ++i) {
      const std::size_t b = little_ ? i : sizeof(U) - 1 - i;
      v = static_cast<U>(v | (static_cast<U>(data_[pos_ + i]) << (8 * b)));
    }
    pos_ += sizeof(U);
    return v;
  }

  YAML::Node read_primitive(Primitive p, const std::string& path) {
    return scalar(path, primitive_text(p, path));
  }

  /// A tree's map or sequence; nothing for the flat form (a node of any type allocates).
  YAML::Node container(YAML::NodeType::value type) const {
    return flat_ ? YAML::Node() : YAML::Node(type);
  }

  /// A value read: a tree's scalar, or a field of the flat form.
  YAML::Node scalar(const std::string& path, std::string text) {
    if (!flat_) return YAML::Node(std::move(text));
    flat_->emplace_back(path, std::move(text));
    return {};
  }

  static void append_index(std::string& path, std::uint32_t i) {
    char buf[16];
    buf[0] = '[';
    char* end = std::to_chars(buf + 1, buf + sizeof buf - 1, i).ptr;
    *end++ = ']';
    path.append(buf, end);
  }

  /// A primitive's spelling (what YAML's scalar of it holds): "true", "-5", "0.25", the text.
  std::string primitive_text(Primitive p, const std::string& path) {
    switch (p) {
      case Primitive::kBool: {
        const auto v = read_uint<std::uint8_t>(path);
        if (v > 1) fail(path, "boolean byte " + std::to_string(v) + " is neither 0 nor 1");
        return v == 1 ? "true" : "false";
      }
      case Primitive::kOctet:
      case Primitive::kUInt8:
        return std::to_string(read_uint<std::uint8_t>(path));
      case Primitive::kInt8:
        return std::to_string(static_cast<std::int8_t>(read_uint<std::uint8_t>(path)));
      case Primitive::kChar:
        return std::string(1, static_cast<char>(read_uint<std::uint8_t>(path)));
      case Primitive::kInt16:
        return std::to_string(static_cast<std::int16_t>(read_uint<std::uint16_t>(path)));
      case Primitive::kUInt16:
        return std::to_string(read_uint<std::uint16_t>(path));
      case Primitive::kInt32:
        return std::to_string(static_cast<std::int32_t>(read_uint<std::uint32_t>(path)));
      case Primitive::kUInt32:
        return std::to_string(read_uint<std::uint32_t>(path));
      case Primitive::kInt64:
        return std::to_string(static_cast<std::int64_t>(read_uint<std::uint64_t>(path)));
      case Primitive::kUInt64:
        return std::to_string(read_uint<std::uint64_t>(path));
      case Primitive::kFloat: {
        const auto bits = read_uint<std::uint32_t>(path);
        float f;
        std::memcpy(&f, &bits, sizeof f);
        return format_double(static_cast<double>(f));
      }
      case Primitive::kDouble: {
        const auto bits = read_uint<std::uint64_t>(path);
        double d;
        std::memcpy(&d, &bits, sizeof d);
        return format_double(d);
      }
      case Primitive::kString: {
        const auto n = read_uint<std::uint32_t>(path);
        if (n == 0) return {};  // some writers send 0 for ""
        need(n, path);
        if (data_[pos_ + n - 1] != 0) fail(path, "string is not NUL-terminated");
        std::string text(reinterpret_cast<const char*>(data_ + pos_), n - 1);
        pos_ += n;
        return text;
      }
    }
    return {};
  }

  const idl::Library& lib_;
  std::string root_;
  const std::uint8_t* data_;
  std::size_t size_;
  DecodeOptions options_;
  Fields* flat_;
  std::size_t pos_ = 0;
  bool little_ = true;
};

class Writer {
 public:
  Writer(const idl::Library& lib, std::string_view root) : lib_(lib), root_(root) {
    out_ = {0x00, 0x01, 0x00, 0x00};  // CDR, little-endian
  }

  void write_named(const std::string& type, const YAML::Node& v, std::string& path) {
    const Definition& d = lib_.get(type);
    switch (d.kind) {
      case Definition::Kind::kStruct: {
        if (v && !v.IsNull() && !v.IsMap())
          fail(path, "expected a map of the fields of " + d.full_name);
        if (v && v.IsMap()) {
          std::set<std::string> known;
          for (const auto& m : d.members) known.insert(m.name);
          for (const auto& kv : v) {
            const auto key = kv.first.as<std::string>();
            if (!known.count(key))
              fail(path.empty() ? key : path + "." + key,
                   "unknown field '" + key + "' of " + d.full_name);
          }
        }
        for (const auto& m : d.members) {
          const auto len = path.size();
          path += path.empty() ? m.name : "." + m.name;
          write_member(m.type, m.array_dims, 0, (v && v.IsMap()) ? v[m.name] : YAML::Node(), path);
          path.resize(len);
        }
        return;
      }
      case Definition::Kind::kEnum: {
        std::uint32_t index = 0;
        if (v && !v.IsNull()) {
          if (!v.IsScalar()) fail(path, "expected an enumerator of " + d.full_name);
          const auto s = v.Scalar();
          const auto it = std::find(d.enumerators.begin(), d.enumerators.end(), s);
          if (it != d.enumerators.end()) {
            index = static_cast<std::uint32_t>(it - d.enumerators.begin());
          } else {
            std::uint64_t n = 0;
            const auto r = std::from_chars(s.data(), s.data() + s.size(), n);
            if (r.ec != std::errc() || r.ptr != s.data() + s.size() || n >= d.enumerators.size()) {
              std::string names;
              for (const auto& e : d.enumerators) names += (names.empty() ? "" : ", ") + e;
              fail(path, "'" + s + "' is not an enumerator of " + d.full_name + " (" + names + ")");
            }
            index = static_cast<std::uint32_t>(n);
          }
        }
        put_uint<std::uint32_t>(index);
        return;
      }
      case Definition::Kind::kTypedef:
        write_member(d.aliased, d.alias_dims, 0, v, path);
        return;
    }
  }

  std::vector<std::uint8_t> take() { return std::move(out_); }

 private:
  [[noreturn]] void fail(const std::string& path, const std::string& what) const {
    throw CodecError(root_ + ": " + what + (path.empty() ? "" : " (field '" + path + "')"));
  }

  void write_member(const TypeRef& t, const std::vector<std::uint32_t>& dims, std::size_t dim,
                    const YAML::Node& v, std::string& path) {
    if (dim < dims.size()) {
      const bool given = v && !v.IsNull();
      if (given && (!v.IsSequence() || v.size() != dims[dim]))
        fail(path, "expected a list of exactly " + std::to_string(dims[dim]) + " elements");
      for (std::uint32_t i = 0; i < dims[dim]; ++i) {
        const auto len = path.size();
        path += "[" + std::to_string(i) + "]";
        write_member(t, dims, dim + 1, given ? v[i] : YAML::Node(), path);
        path.resize(len);
      }
      return;
    }
    write_type(t, v, path);
  }

  void write_type(const TypeRef& t, const YAML::Node& v, std::string& path) {
    switch (t.kind) {
      case TypeRef::Kind::kPrimitive:
        write_primitive(t.primitive, t.bound, v, path);
        return;
      case TypeRef::Kind::kNamed:
        write_named(t.name, v, path);
        return;
      case TypeRef::Kind::kSequence: {
        const bool given = v && !v.IsNull();
        if (given && !v.IsSequence()) fail(path, "expected a list");
        const std::size_t n = given ? v.size() : 0;
        if (t.bound && n > t.bound)
          fail(path, std::to_string(n) + " elements exceed the bound " + std::to_string(t.bound));
        put_uint<std::uint32_t>(static_cast<std::uint32_t>(n));
        for (std::size_t i = 0; i < n; ++i) {
          const auto len = path.size();
          path += "[" + std::to_string(i) + "]";
          write_type(*t.element, v[i], path);
          path.resize(len);
        }
        return;
      }
    }
  }

  void align(std::size_t n) {
    while ((out_.size() - kHeader) % n) out_.push_back(0);
  }

  template <class U>
  void put_uint(U v) {
    align(sizeof(U));
    for (std::size_t i = 0; i < sizeof(U); ++i)
      out_.push_back(static_cast<std::uint8_t>((v >> (8 * i)) & 0xff));
  }

  template <class I>
  I integer(const YAML::Node& v, const std::string& path) {
    if (!v || v.IsNull()) return 0;
    if (!v.IsScalar()) fail(path, "expected an integer");
    const std::string s = v.Scalar();
    I out{};
    const auto r = std::from_chars(s.data(), s.data() + s.size(), out);
    const bool negative_unsigned = std::is_unsigned_v<I> && !s.empty() && s[0] == '-';
    if (r.ec == std::errc::result_out_of_range || negative_unsigned)
      fail(path, "'" + s + "' is out of range [" + std::to_string(std::numeric_limits<I>::min()) +
                     ", " + std::to_string(std::numeric_limits<I>::max()) + "]");
    if (r.ec != std::errc() || r.ptr != s.data() + s.size())
      fail(path, "'" + s + "' is not an integer");
    return out;
  }

  double real(const YAML::Node& v, const std::string& path) {
    if (!v || v.IsNull()) return 0.0;
    if (!v.IsScalar()) fail(path, "expected a number");
    const std::string s = v.Scalar();
    if (s == ".nan" || s == ".NaN" || s == "nan" || s == "NaN")
      return std::numeric_limits<double>::quiet_NaN();
    if (s == ".inf" || s == "+.inf" || s == "inf" || s == ".Inf")
      return std::numeric_limits<double>::infinity();
    if (s == "-.inf" || s == "-inf" || s == "-.Inf")
      return -std::numeric_limits<double>::infinity();
    double out = 0;
    const char* begin = s.data() + (s.size() > 1 && s[0] == '+' ? 1 : 0);
    const auto r = std::from_chars(begin, s.data() + s.size(), out);
    if (r.ec != std::errc() || r.ptr != s.data() + s.size())
      fail(path, "'" + s + "' is not a number");
    return out;
  }

  void write_primitive(Primitive p, std::uint32_t bound, const YAML::Node& v,
                       const std::string& path) {
    switch (p) {
      case Primitive::kBool: {
        bool b = false;
        if (v && !v.IsNull()) {
          const std::string s = v.IsScalar() ? v.Scalar() : "";
          if (s == "true" || s == "True" || s == "TRUE")
            b = true;
          else if (s == "false" || s == "False" || s == "FALSE")
            b = false;
          else
            fail(path, "'" + s + "' is not a boolean (true or false)");
        }
        put_uint<std::uint8_t>(b ? 1 : 0);
        return;
      }
      case Primitive::kOctet:
      case Primitive::kUInt8:
        put_uint<std::uint8_t>(integer<std::uint8_t>(v, path));
        return;
      case Primitive::kInt8:
        put_uint<std::uint8_t>(static_cast<std::uint8_t>(integer<std::int8_t>(v, path)));
        return;
      case Primitive::kChar: {
        const std::string s = (v && v.IsScalar()) ? v.Scalar() : std::string(1, '\0');
        if (s.size() != 1) fail(path, "expected a single character");
        put_uint<std::uint8_t>(static_cast<std::uint8_t>(s[0]));
        return;
      }
      case Primitive::kInt16:
        put_uint<std::uint16_t>(static_cast<std::uint16_t>(integer<std::int16_t>(v, path)));
        return;
      case Primitive::kUInt16:
        put_uint<std::uint16_t>(integer<std::uint16_t>(v, path));
        return;
      case Primitive::kInt32:
        put_uint<std::uint32_t>(static_cast<std::uint32_t>(integer<std::int32_t>(v, path)));
        return;
      case Primitive::kUInt32:
        put_uint<std::uint32_t>(integer<std::uint32_t>(v, path));
        return;
      case Primitive::kInt64:
        put_uint<std::uint64_t>(static_cast<std::uint64_t>(integer<std::int64_t>(v, path)));
        return;
      case Primitive::kUInt64:
        put_uint<std::uint64_t>(integer<std::uint64_t>(v, path));
        return;
      case Primitive::kFloat: {
        const double d = real(v, path);
        // A finite value a float32 cannot hold is an error, not infinity (NaN and inf given as such
        // stay).
        if (std::isfinite(d) && std::abs(d) > std::numeric_limits<float>::max())
          fail(path, v.Scalar() + " does not fit a float32 (at most " +
                         format_double(std::numeric_limits<float>::max()) + ")");
        const float f = static_cast<float>(d);
        std::uint32_t bits;
        std::memcpy(&bits, &f, sizeof bits);
        put_uint<std::uint32_t>(bits);
        return;
      }
      case Primitive::kDouble: {
        const double d = real(v, path);
        std::uint64_t bits;
        std::memcpy(&bits, &d, sizeof bits);
        put_uint<std::uint64_t>(bits);
        return;
      }
      case Primitive::kString: {
        std::string s;
        if (v && !v.IsNull()) {
          if (!v.IsScalar()) fail(path, "expected a string");
          s = v.Scalar();
        }
        if (bound && s.size() > bound)
          fail(path, "string of " + std::to_string(s.size()) + " characters exceeds its bound " +
                         std::to_string(bound));
        put_uint<std::uint32_t>(static_cast<std::uint32_t>(s.size() + 1));
        out_.insert(out_.end(), s.begin(), s.end());
        out_.push_back(0);
        return;
      }
    }
  }

  const idl::Library& lib_;
  std::string root_;
  std::vector<std::uint8_t> out_;
};

}  // namespace

std::string format_double(double v) {
  if (std::isnan(v)) return ".nan";
  if (std::isinf(v)) return v > 0 ? ".inf" : "-.inf";
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  std::string s(buf, r.ptr);
  // Keep floating-point values recognisable as such ("1.0", not "1").
  if (s.find_first_of(".eE") == std::string::npos) s += ".0";
  return s;
}

YAML::Node decode(const idl::Library& lib, std::string_view type, const std::uint8_t* data,
                  std::size_t size, const DecodeOptions& options) {
  if (!lib.find(type)) throw CodecError("unknown type '" + std::string(type) + "'");
  Reader r(lib, type, data, size, options);
  std::string path;
  return r.read_named(std::string(type), path);
}

void decode_fields(const idl::Library& lib, std::string_view type, const std::uint8_t* data,
                   std::size_t size, Fields& fields, const DecodeOptions& options) {
  if (!lib.find(type)) throw CodecError("unknown type '" + std::string(type) + "'");
  fields.clear();
  Reader r(lib, type, data, size, options, &fields);
  std::string path;
  path.reserve(64);
  r.read_named(std::string(type), path);
}

std::vector<std::uint8_t> encode(const idl::Library& lib, std::string_view type,
                                 const YAML::Node& value) {
  if (!lib.find(type)) throw CodecError("unknown type '" + std::string(type) + "'");
  Writer w(lib, type);
  std::string path;
  w.write_named(std::string(type), value, path);
  return w.take();
}

YAML::Node zero_value(const idl::Library& lib, std::string_view type) {
  const auto bytes = encode(lib, type, YAML::Node());
  return decode(lib, type, bytes.data(), bytes.size());
}

}  // namespace hubot::cdr
