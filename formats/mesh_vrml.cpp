// VRML 2.0 (VRML97, .wrl) reader: a tokenizer and a generic node parser of the project's own,
// then the nodes a colour print needs: Transform / Group / Anchor / Billboard / Collision /
// Switch / LOD nesting, DEF / USE, Shape with Appearance (Material.diffuseColor, ImageTexture,
// TextureTransform ignored) and IndexedFaceSet (coordIndex, texCoordIndex, colorIndex,
// colorPerVertex, ccw, convex; the default texture mapping when texCoord is absent).
//
// Written here rather than through Coin3D (Debian's libcoin-dev reads VRML97): Coin brings an
// OpenGL stack and its own image loading to a file-format reader, its scene traversal hides
// which index of the file a corner came from, and a reader that must refuse every malformed
// file cleanly, name the line, and never recurse without bound is easier to make sure of at
// ~600 lines. PROTO / EXTERNPROTO definitions, ROUTEs and Script fields are parsed past;
// instances of prototypes, Inline and the primitive geometry nodes are skipped with a warning.
#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/mat3x3.hpp>
#include <glm/mat4x4.hpp>
#include <limits>
#include <map>
#include <memory>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "core/common/error.h"
#include "formats/mesh_io.h"
#include "formats/mesh_io_detail.h"

namespace unscatter {

using namespace mesh_detail;

namespace {

/// Nodes nested deeper than this are a hostile file, not a model (the parser recurses).
constexpr int kMaxDepth = 200;
/// Node instances a traversal may visit: USE lets a small file describe 2^N instances.
constexpr std::uint64_t kMaxVisits = 10'000'000;

struct Token {
  enum Kind { Word, Number, String, OpenBrace, CloseBrace, OpenBracket, CloseBracket, End };
  Kind kind = End;
  std::string text;
  double number = 0.0;
  int line = 0;
};

class Lexer {
 public:
  Lexer(const std::filesystem::path& path, const std::string& bytes) : path_(path), bytes_(bytes) {}

  const Token& peek() {
    if (!has_peek_) {
      peeked_ = read();
      has_peek_ = true;
    }
    return peeked_;
  }
  Token next() {
    peek();
    has_peek_ = false;
    return std::move(peeked_);
  }
  /// The next run of characters up to white space or a brace or bracket: ROUTE's
  /// "node.event" operands, where the dot is not a number's. Call with no token peeked.
  std::string raw_word() {
    skip_blank();
    const size_t start = at_;
    while (at_ < bytes_.size() && !std::isspace(static_cast<unsigned char>(bytes_[at_])) &&
           !std::strchr("{}[],#", bytes_[at_]))
      ++at_;
    if (at_ == start) error(line_, "ROUTE needs 'node.event TO node.event'");
    return bytes_.substr(start, at_ - start);
  }

  [[noreturn]] void error(int line, const std::string& problem) const {
    fail(path_, "line " + std::to_string(line) + ": " + problem);
  }

 private:
  static bool is_id_char(unsigned char c) {
    return c > 0x20 && c != 0x7f && !std::strchr("\"#',.[\\]{}", c);
  }

  // Commas are white space in VRML; '#' starts a comment to the end of the line.
  void skip_blank() {
    while (at_ < bytes_.size()) {
      const unsigned char c = static_cast<unsigned char>(bytes_[at_]);
      if (c == '\n') {
        ++line_;
        ++at_;
      } else if (std::isspace(c) || c == ',') {
        ++at_;
      } else if (c == '#') {
        while (at_ < bytes_.size() && bytes_[at_] != '\n') ++at_;
      } else {
        break;
      }
    }
  }

  Token read() {
    skip_blank();
    Token t;
    t.line = line_;
    if (at_ >= bytes_.size()) return t;
    const char c = bytes_[at_];
    const char* single = "{}[]";
    if (const char* hit = std::strchr(single, c); hit && c != '\0') {
      ++at_;
      t.kind = c == '{'   ? Token::OpenBrace
               : c == '}' ? Token::CloseBrace
               : c == '[' ? Token::OpenBracket
                          : Token::CloseBracket;
      return t;
    }
    if (c == '"') {
      ++at_;
      t.kind = Token::String;
      while (at_ < bytes_.size() && bytes_[at_] != '"') {
        if (bytes_[at_] == '\\' && at_ + 1 < bytes_.size()) ++at_;
        if (bytes_[at_] == '\n') ++line_;
        t.text += bytes_[at_++];
      }
      if (at_ >= bytes_.size()) error(t.line, "a string is not closed");
      ++at_;
      return t;
    }
    const size_t start = at_;
    if (std::isdigit(static_cast<unsigned char>(c)) || c == '+' || c == '-' || c == '.') {
      while (at_ < bytes_.size() &&
             (std::isalnum(static_cast<unsigned char>(bytes_[at_])) || bytes_[at_] == '+' ||
              bytes_[at_] == '-' || bytes_[at_] == '.'))
        ++at_;
      t.kind = Token::Number;
      t.text = bytes_.substr(start, std::min<size_t>(at_ - start, 64));
      char* end = nullptr;
      t.number = std::strtod(t.text.c_str(), &end);
      // Hexadecimal integers (SFImage pixels) are numbers too.
      if (end != t.text.c_str() + t.text.size()) {
        t.number = double(std::strtoll(t.text.c_str(), &end, 0));
        if (end != t.text.c_str() + t.text.size())
          error(t.line, "'" + library_message(t.text) + "' is not a number");
      }
      return t;
    }
    if (!is_id_char(static_cast<unsigned char>(c)))
      error(t.line, "unexpected character '" + library_message(std::string(1, c)) + "'");
    while (at_ < bytes_.size() && is_id_char(static_cast<unsigned char>(bytes_[at_]))) ++at_;
    t.kind = Token::Word;
    t.text = bytes_.substr(start, at_ - start);
    return t;
  }

  const std::filesystem::path& path_;
  const std::string& bytes_;
  size_t at_ = 0;
  int line_ = 1;
  Token peeked_;
  bool has_peek_ = false;
};

struct Node;
using NodePtr = std::shared_ptr<const Node>;

/// A field's value as written: numbers, strings, words (TRUE, FALSE) and nodes, in order.
struct Value {
  std::vector<double> numbers;
  std::vector<std::string> strings;
  std::vector<std::string> words;
  std::vector<NodePtr> nodes;
  int line = 0;
};

struct Node {
  std::string type;
  int line = 0;
  std::map<std::string, Value> fields;

  const Value* field(const std::string& name) const {
    const auto it = fields.find(name);
    return it == fields.end() ? nullptr : &it->second;
  }
  NodePtr node(const std::string& name) const {
    const Value* v = field(name);
    return v && !v->nodes.empty() ? v->nodes.front() : nullptr;
  }
  bool flag(const std::string& name, bool fallback) const {
    const Value* v = field(name);
    if (!v || v->words.empty()) return fallback;
    return v->words.front() == "TRUE";
  }
};

class Parser {
 public:
  Parser(const std::filesystem::path& path, const std::string& bytes) : lexer_(path, bytes) {}

  std::vector<NodePtr> parse_file() {
    std::vector<NodePtr> roots;
    while (lexer_.peek().kind != Token::End) {
      if (NodePtr n = statement(0)) roots.push_back(std::move(n));
    }
    return roots;
  }
  const std::set<std::string>& prototypes() const { return prototypes_; }

 private:
  // One top-level or children statement: a node, DEF/USE, or a PROTO / ROUTE parsed past.
  NodePtr statement(int depth) {
    const Token t = lexer_.next();
    if (t.kind != Token::Word) lexer_.error(t.line, "expected a node, found " + describe(t));
    if (t.text == "ROUTE") {
      for (int i = 0; i < 3; ++i) lexer_.raw_word();  // a.b TO c.d
      return nullptr;
    }
    if (t.text == "PROTO" || t.text == "EXTERNPROTO") {
      prototypes_.insert(expect_word(t.line, t.text).text);
      skip_balanced(Token::OpenBracket, Token::CloseBracket, t.line);
      if (t.text == "PROTO")
        skip_balanced(Token::OpenBrace, Token::CloseBrace, t.line);
      else
        value(depth + 1);  // the URL list
      return nullptr;
    }
    return node_after(t, depth);
  }

  // The node that word `t` starts (DEF name Type {...}, USE name, or Type {...}).
  NodePtr node_after(const Token& t, int depth) {
    if (depth > kMaxDepth)
      lexer_.error(t.line, "nodes nested more than " + std::to_string(kMaxDepth) + " deep");
    if (t.text == "USE") {
      const Token name = expect_word(t.line, "USE");
      const auto it = defs_.find(name.text);
      if (it == defs_.end())
        lexer_.error(name.line, "USE '" + library_message(name.text) + "' before its DEF");
      return it->second;
    }
    if (t.text == "DEF") {
      const Token name = expect_word(t.line, "DEF");
      const Token type = expect_word(name.line, "DEF " + name.text);
      NodePtr n = node_body(type, depth);
      defs_[name.text] = n;
      return n;
    }
    if (t.text == "NULL") return nullptr;
    return node_body(t, depth);
  }

  NodePtr node_body(const Token& type, int depth) {
    auto n = std::make_shared<Node>();
    n->type = type.text;
    n->line = type.line;
    const Token open = lexer_.next();
    if (open.kind != Token::OpenBrace)
      lexer_.error(open.line, "expected '{' after " + library_message(type.text) + ", found " +
                                  describe(open));
    for (;;) {
      const Token t = lexer_.next();
      if (t.kind == Token::CloseBrace) break;
      if (t.kind == Token::End)
        lexer_.error(type.line, library_message(type.text) + " is not closed");
      if (t.kind != Token::Word)
        lexer_.error(t.line, "expected a field name, found " + describe(t));
      if (t.text == "ROUTE") {
        for (int i = 0; i < 3; ++i) lexer_.raw_word();  // a.b TO c.d
        continue;
      }
      if (t.text == "PROTO" || t.text == "EXTERNPROTO") {
        lexer_.error(t.line, "a PROTO inside a node is not supported");
      }
      // Script and prototype interface declarations: [eventIn|eventOut] TYPE NAME, or
      // [field|exposedField] TYPE NAME VALUE.
      if (t.text == "eventIn" || t.text == "eventOut") {
        expect_word(t.line, t.text);
        expect_word(t.line, t.text);
        continue;
      }
      if (t.text == "field" || t.text == "exposedField") {
        expect_word(t.line, t.text);
        expect_word(t.line, t.text);
        value(depth + 1);
        continue;
      }
      if (lexer_.peek().kind == Token::Word && lexer_.peek().text == "IS") {
        lexer_.next();
        expect_word(t.line, "IS");
        continue;
      }
      Value v = value(depth + 1);
      n->fields[t.text] = std::move(v);
    }
    return n;
  }

  Value value(int depth) {
    Value v;
    v.line = lexer_.peek().line;
    const Token& first = lexer_.peek();
    if (first.kind == Token::OpenBracket) {
      lexer_.next();
      for (;;) {
        const Token& p = lexer_.peek();
        if (p.kind == Token::CloseBracket) {
          lexer_.next();
          break;
        }
        if (p.kind == Token::End) lexer_.error(v.line, "a '[' list is not closed");
        item(v, depth);
      }
      return v;
    }
    if (first.kind == Token::Number) {
      while (lexer_.peek().kind == Token::Number) v.numbers.push_back(lexer_.next().number);
      return v;
    }
    item(v, depth);
    return v;
  }

  // One element of a value: a number, a string, TRUE / FALSE, or a node.
  void item(Value& v, int depth) {
    Token t = lexer_.next();
    switch (t.kind) {
      case Token::Number:
        v.numbers.push_back(t.number);
        return;
      case Token::String:
        v.strings.push_back(std::move(t.text));
        return;
      case Token::Word:
        if (t.text == "TRUE" || t.text == "FALSE") {
          v.words.push_back(t.text);
          return;
        }
        if (NodePtr n = node_after(t, depth)) v.nodes.push_back(std::move(n));
        return;
      default:
        lexer_.error(t.line, "unexpected " + describe(t));
    }
  }

  Token expect_word(int line, const std::string& after) {
    Token t = lexer_.next();
    if (t.kind != Token::Word)
      lexer_.error(t.kind == Token::End ? line : t.line,
                   "expected a name after " + library_message(after) + ", found " + describe(t));
    return t;
  }

  void skip_balanced(Token::Kind open, Token::Kind close, int line) {
    Token t = lexer_.next();
    if (t.kind != open) lexer_.error(t.line, "expected a PROTO's interface or body");
    int depth = 1;
    while (depth > 0) {
      t = lexer_.next();
      if (t.kind == Token::End) lexer_.error(line, "a PROTO is not closed");
      if (t.kind == open) ++depth;
      if (t.kind == close) --depth;
    }
  }

  static std::string describe(const Token& t) {
    switch (t.kind) {
      case Token::Word:
        return "'" + library_message(t.text) + "'";
      case Token::Number:
        return "the number " + library_message(t.text);
      case Token::String:
        return "a string";
      case Token::OpenBrace:
        return "'{'";
      case Token::CloseBrace:
        return "'}'";
      case Token::OpenBracket:
        return "'['";
      case Token::CloseBracket:
        return "']'";
      default:
        return "the end of the file";
    }
  }

  Lexer lexer_;
  std::map<std::string, NodePtr> defs_;
  std::set<std::string> prototypes_;
};

/// Geometry nodes the reader does not turn into triangles (a warning names them once).
bool is_skipped_geometry(const std::string& type) {
  static const std::set<std::string> names = {"Box",      "Cone",           "Cylinder",
                                              "Sphere",   "ElevationGrid",  "Extrusion",
                                              "PointSet", "IndexedLineSet", "Text"};
  return names.count(type) > 0;
}

class SceneBuilder {
 public:
  SceneBuilder(const std::filesystem::path& path, Diagnostics& diagnostics,
               const ModelLimits& limits, const std::set<std::string>& prototypes)
      : path_(path), diagnostics_(diagnostics), limits_(limits), prototypes_(prototypes) {}

  Scene build(const std::vector<NodePtr>& roots) {
    scene_.source_path = path_.string();
    scene_.native_unit_mm = 1000.0;  // VRML is in metres
    for (const NodePtr& n : roots) visit(*n, glm::dmat4(1.0));
    for (const std::string& type : skipped_)
      diagnostics_.warn(file_label(path_) + ": " + type + " nodes are not printed (only " +
                        "IndexedFaceSet geometry is read)");
    if (scene_.triangles.empty()) fail(path_, "no IndexedFaceSet triangles to print");
    if (!any_uvs_) scene_.uvs.clear();
    if (!any_colors_) scene_.colors.clear();
    return std::move(scene_);
  }

 private:
  void visit(const Node& n, const glm::dmat4& m) {
    if (++visits_ > kMaxVisits)
      fail(path_, "line " + std::to_string(n.line) + ": more than " + std::to_string(kMaxVisits) +
                      " node instances (USE repeated too often)");
    const std::string& type = n.type;
    if (type == "Transform") {
      visit_children(n.field("children"), m * transform_of(n));
    } else if (type == "Group" || type == "Anchor" || type == "Billboard" || type == "Collision") {
      visit_children(n.field("children"), m);
    } else if (type == "Switch") {
      const Value* choice = n.field("choice");
      const Value* which = n.field("whichChoice");
      const double k = which && !which->numbers.empty() ? which->numbers[0] : -1.0;
      if (choice && k >= 0.0 && k < double(choice->nodes.size()))
        visit(*choice->nodes[size_t(k)], m);
    } else if (type == "LOD") {
      const Value* level = n.field("level");
      if (level && !level->nodes.empty()) visit(*level->nodes.front(), m);
    } else if (type == "Shape") {
      shape(n, m);
    } else if (type == "Inline" || prototypes_.count(type) || is_skipped_geometry(type)) {
      skipped_.insert(type);
    }
    // Everything else (viewpoints, lights, sensors, interpolators, backgrounds) does not print.
  }

  void visit_children(const Value* children, const glm::dmat4& m) {
    if (!children) return;
    for (const NodePtr& c : children->nodes) visit(*c, m);
  }

  // VRML 2.0 Transform: T * C * R * SR * S * -SR * -C.
  static glm::dmat4 transform_of(const Node& n) {
    auto vec3 = [&](const char* name, glm::dvec3 fallback) {
      const Value* v = n.field(name);
      return v && v->numbers.size() >= 3 ? glm::dvec3(v->numbers[0], v->numbers[1], v->numbers[2])
                                         : fallback;
    };
    auto rotation = [&](const char* name) {
      const Value* v = n.field(name);
      if (!v || v->numbers.size() < 4) return glm::dmat4(1.0);
      const glm::dvec3 axis(v->numbers[0], v->numbers[1], v->numbers[2]);
      const double length = glm::length(axis);
      if (!(length > 0.0) || !std::isfinite(length) || !std::isfinite(v->numbers[3]))
        return glm::dmat4(1.0);
      return glm::rotate(glm::dmat4(1.0), v->numbers[3], axis / length);
    };
    const glm::dvec3 t = vec3("translation", glm::dvec3(0.0));
    const glm::dvec3 c = vec3("center", glm::dvec3(0.0));
    const glm::dvec3 s = vec3("scale", glm::dvec3(1.0));
    const glm::dmat4 sr = rotation("scaleOrientation");
    return glm::translate(glm::dmat4(1.0), t + c) * rotation("rotation") * sr *
           glm::scale(glm::dmat4(1.0), s) * glm::inverse(sr) * glm::translate(glm::dmat4(1.0), -c);
  }

  void shape(const Node& n, const glm::dmat4& m) {
    const NodePtr geometry = n.node("geometry");
    if (!geometry) return;
    if (geometry->type != "IndexedFaceSet") {
      if (is_skipped_geometry(geometry->type)) skipped_.insert(geometry->type);
      return;
    }
    // Appearance: an RGB texture replaces the diffuse colour (VRML 2.0 lighting table); without
    // a Material the shape is unlit white.
    glm::vec3 factor(1.0f);
    int texture = -1;
    if (const NodePtr appearance = n.node("appearance")) {
      if (const NodePtr material = appearance->node("material")) {
        const Value* d = material->field("diffuseColor");
        glm::vec3 srgb(0.8f);
        if (d && d->numbers.size() >= 3)
          srgb = glm::vec3(float(d->numbers[0]), float(d->numbers[1]), float(d->numbers[2]));
        factor = glm::vec3(srgb_decode(srgb.r), srgb_decode(srgb.g), srgb_decode(srgb.b));
      }
      if (const NodePtr image = appearance->node("texture")) {
        if (image->type == "ImageTexture") {
          texture = image_texture(*image);
        } else {
          skipped_.insert(image->type);
        }
      }
    }
    if (texture >= 0) factor = glm::vec3(1.0f);
    faces(*geometry, m, material_for(factor, texture), texture >= 0);
  }

  int image_texture(const Node& image) {
    const Value* url = image.field("url");
    if (!url || url->strings.empty()) {
      diagnostics_.warn(file_label(path_) + ": line " + std::to_string(image.line) +
                        ": ImageTexture without a url; printing its shape untextured");
      return -1;
    }
    const bool repeat_s = image.flag("repeatS", true), repeat_t = image.flag("repeatT", true);
    std::string reasons;
    for (const std::string& name : url->strings) {
      const std::filesystem::path file = path_.parent_path() / name;
      const std::string key = file.string() + (repeat_s ? "|s" : "|-") + (repeat_t ? "t" : "-");
      if (const auto known = textures_.find(key); known != textures_.end()) return known->second;
      try {
        Texture t = load_texture_image(file, limits_.max_texture_pixels);
        t.wrap_s = repeat_s ? TextureWrap::Repeat : TextureWrap::ClampToEdge;
        t.wrap_t = repeat_t ? TextureWrap::Repeat : TextureWrap::ClampToEdge;
        scene_.textures.push_back(std::move(t));
        textures_[key] = int(scene_.textures.size()) - 1;
        return textures_[key];
      } catch (const InputError& e) {
        reasons += std::string(reasons.empty() ? "" : "; ") + e.what();
      }
    }
    diagnostics_.warn(unusable_texture(file_label(path_) + ": line " + std::to_string(image.line) +
                                           ": ImageTexture not loaded (" + reasons + ")",
                                       limits_, "printing its shape untextured"));
    return -1;
  }

  int material_for(const glm::vec3& factor, int texture) {
    for (size_t i = 0; i < scene_.materials.size(); ++i)
      if (scene_.materials[i].base_color_factor == factor && scene_.materials[i].texture == texture)
        return int(i);
    SurfaceMaterial material;
    material.name = "vrml " + std::to_string(scene_.materials.size());
    material.base_color_factor = factor;
    material.texture = texture;
    scene_.materials.push_back(material);
    return int(scene_.materials.size()) - 1;
  }

  // The IndexedFaceSet's faces, split into triangles, appended with their own vertices.
  void faces(const Node& ifs, const glm::dmat4& m, int material, bool textured) {
    const std::string where = "line " + std::to_string(ifs.line) + ": IndexedFaceSet";
    // The values of node field `field`'s `values` (Coordinate.point, Color.color, ...).
    auto points_of = [&](const char* field, const char* values,
                         size_t width) -> std::vector<double> {
      const NodePtr holder = ifs.node(field);
      if (!holder) return {};
      const Value* point = holder->field(values);
      if (!point) return {};
      if (point->numbers.size() % width != 0)
        fail(path_, where + ": " + field + " values are not a whole number of " +
                        std::to_string(width) + "-tuples");
      return point->numbers;
    };
    const std::vector<double> coords = points_of("coord", "point", 3);
    const std::vector<double> texcoords = points_of("texCoord", "point", 2);
    const std::vector<double> colors = points_of("color", "color", 3);
    auto indices = [&](const char* name) {
      const Value* v = ifs.field(name);
      return v ? v->numbers : std::vector<double>{};
    };
    const std::vector<double> coord_index = indices("coordIndex");
    std::vector<double> tex_index = indices("texCoordIndex");
    std::vector<double> color_index = indices("colorIndex");
    // A mirroring transform turns counter-clockwise faces clockwise.
    const bool mirrored = glm::determinant(glm::dmat3(m)) < 0.0;
    const bool ccw = ifs.flag("ccw", true) != mirrored;
    const bool color_per_vertex = ifs.flag("colorPerVertex", true);
    const size_t n_points = coords.size() / 3;
    const bool use_tex = textured && !texcoords.empty();
    const bool use_colors = !textured && !colors.empty();
    if (use_tex && tex_index.empty()) tex_index = coord_index;
    if (use_colors && color_per_vertex && color_index.empty()) color_index = coord_index;

    // Positions in the build frame, and the default texture mapping (VRML 2.0 6.24): S along
    // the bounding box's longest side, T along the second, both scaled by the longest.
    std::vector<glm::vec3> placed(n_points);
    glm::dvec3 lo(std::numeric_limits<double>::max()), hi(-std::numeric_limits<double>::max());
    for (size_t i = 0; i < n_points; ++i) {
      const glm::dvec3 p(coords[3 * i], coords[3 * i + 1], coords[3 * i + 2]);
      lo = glm::min(lo, p);
      hi = glm::max(hi, p);
      placed[i] = glm::vec3(m * glm::dvec4(p, 1.0));
      if (!std::isfinite(placed[i].x) || !std::isfinite(placed[i].y) || !std::isfinite(placed[i].z))
        fail(path_, where + ": point " + std::to_string(i) + " is not finite");
    }
    int s_axis = 0, t_axis = 1;
    const glm::dvec3 size = hi - lo;
    {
      std::array<int, 3> order{0, 1, 2};
      std::sort(order.begin(), order.end(), [&](int a, int b) { return size[a] > size[b]; });
      s_axis = order[0];
      t_axis = order[1];
    }
    const double span = size[s_axis] > 0.0 ? size[s_axis] : 1.0;

    // Scene vertices of this set, one per distinct (point, texcoord, colour) of its corners.
    std::map<std::array<std::int64_t, 3>, std::uint32_t> made;
    auto check_index = [&](double v, size_t count, const char* what, size_t at) {
      if (v < 0.0 || v >= double(count) || v != std::floor(v))
        fail(path_, where + ": " + what + " entry " + std::to_string(at) + " (" +
                        std::to_string(std::llround(v)) + ") out of range (" +
                        std::to_string(count) + " values)");
      return std::int64_t(v);
    };
    size_t face = 0, start = 0;
    std::vector<std::array<std::int64_t, 3>> corners;
    std::vector<glm::dvec3> corner_positions;
    for (size_t i = 0; i <= coord_index.size(); ++i) {
      if (i < coord_index.size() && coord_index[i] >= 0.0) continue;
      // Corners start..i-1 form one face (the last may end without -1).
      corners.clear();
      corner_positions.clear();
      for (size_t k = start; k < i; ++k) {
        std::array<std::int64_t, 3> key{check_index(coord_index[k], n_points, "coordIndex", k), -1,
                                        -1};
        if (use_tex) {
          if (k >= tex_index.size())
            fail(path_, where + ": texCoordIndex has fewer entries than coordIndex");
          key[1] = check_index(tex_index[k], texcoords.size() / 2, "texCoordIndex", k);
        }
        if (use_colors) {
          if (color_per_vertex) {
            if (k >= color_index.size())
              fail(path_, where + ": colorIndex has fewer entries than coordIndex");
            key[2] = check_index(color_index[k], colors.size() / 3, "colorIndex", k);
          } else {
            key[2] = color_index.empty()
                         ? check_index(double(face), colors.size() / 3, "face colour", face)
                         : check_index(face < color_index.size() ? color_index[face] : -1.0,
                                       colors.size() / 3, "colorIndex", face);
          }
        }
        corners.push_back(key);
        corner_positions.push_back(glm::dvec3(placed[size_t(key[0])]));
      }
      start = i + 1;
      if (corners.empty()) continue;
      ++face;
      if (corners.size() < 3) continue;
      if (!ccw) {
        std::reverse(corners.begin(), corners.end());
        std::reverse(corner_positions.begin(), corner_positions.end());
      }
      const std::vector<size_t> tris = triangulate(corner_positions);
      check_triangle_limit(path_, where + " face " + std::to_string(face - 1),
                           scene_.triangles.size(), tris.size() / 3, limits_);
      for (size_t t = 0; t + 2 < tris.size(); t += 3) {
        glm::uvec3 tri;
        for (int c = 0; c < 3; ++c) {
          const auto& key = corners[tris[t + size_t(c)]];
          const auto found = made.find(key);
          if (found != made.end()) {
            tri[c] = found->second;
            continue;
          }
          const std::uint32_t id = std::uint32_t(scene_.positions.size());
          made.emplace(key, id);
          scene_.positions.push_back(placed[size_t(key[0])]);
          glm::vec2 uv(0.0f);
          if (use_tex) {
            uv = glm::vec2(float(texcoords[2 * size_t(key[1])]),
                           float(texcoords[2 * size_t(key[1]) + 1]));
          } else if (textured) {
            const double* p = &coords[3 * size_t(key[0])];
            uv = glm::vec2(float((p[s_axis] - lo[s_axis]) / span),
                           float((p[t_axis] - lo[t_axis]) / span));
          }
          // VRML's t runs up from the image's lower edge; the scene keeps glTF's v down.
          scene_.uvs.emplace_back(uv.x, 1.0f - uv.y);
          glm::vec3 color(1.0f);
          if (use_colors) {
            const double* c3 = &colors[3 * size_t(key[2])];
            color = glm::vec3(srgb_decode(float(c3[0])), srgb_decode(float(c3[1])),
                              srgb_decode(float(c3[2])));
          }
          scene_.colors.push_back(color);
          tri[c] = id;
        }
        scene_.triangles.push_back(tri);
        scene_.triangle_material.push_back(material);
      }
    }
    any_uvs_ = any_uvs_ || textured;
    any_colors_ = any_colors_ || use_colors;
  }

  const std::filesystem::path& path_;
  Diagnostics& diagnostics_;
  const ModelLimits& limits_;
  const std::set<std::string>& prototypes_;
  Scene scene_;
  std::map<std::string, int> textures_;
  std::set<std::string> skipped_;
  std::uint64_t visits_ = 0;
  bool any_uvs_ = false, any_colors_ = false;
};

}  // namespace

Scene load_vrml(const std::filesystem::path& path, Diagnostics& diagnostics,
                const ModelLimits& limits) {
  const std::string bytes = read_model_file(path);
  if (bytes.size() >= 2 && static_cast<unsigned char>(bytes[0]) == 0x1f &&
      static_cast<unsigned char>(bytes[1]) == 0x8b)
    fail(path, "a gzip-compressed VRML file; unpack it first (gunzip)");
  if (bytes.rfind("#VRML V1.0", 0) == 0)
    fail(path, "a VRML 1.0 file; only VRML 2.0 (VRML97) is read");
  if (bytes.rfind("#VRML V2.0", 0) != 0)
    fail(path, "not a VRML 2.0 file (it does not start with '#VRML V2.0')");
  Parser parser(path, bytes);
  const std::vector<NodePtr> roots = parser.parse_file();
  return SceneBuilder(path, diagnostics, limits, parser.prototypes()).build(roots);
}

}  // namespace unscatter
