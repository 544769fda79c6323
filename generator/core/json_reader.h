#pragma once
// The one reader of JSON input (scene files of every kind, `--set` overrides): typed getters that
// throw InvalidInput "<file>: <JSON path>: <problem>", and unknown-key warnings, either from a
// table of allowed keys per object path or per object. Used by generator/io/scene.cpp (targets,
// domain, supports, form diagram, fit, blocks) and sim/assembly_scene.cpp (assemblies, simulation).
#include <Eigen/Core>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <vector>

#include "generator/core/limits.h"

namespace masonry {


/// Parses JSON text with the depth limit. \throws InvalidInput "<where>: <problem>" for
/// malformed JSON, numbers out of the double range, or nesting deeper than kMaxJsonDepth.
nlohmann::json parse_json(const std::string& text, const std::string& where);

/// Serialises JSON; \throws InvalidInput naming `where` for strings that are not valid UTF-8.
std::string dump_json(const nlohmann::json& j, const std::string& where);

class JsonReader {
 public:
  using Json = nlohmann::json;
  /// Allowed keys per object path ("" = top level); objects at other paths are not checked.
  using Schema = std::map<std::string, std::set<std::string>>;

  /// `file` names the input in messages ("<scene>" when empty); unknown keys go to `warnings`.
  JsonReader(std::string file, std::vector<std::string>* warnings);

  [[noreturn]] void fail(const std::string& path, const std::string& msg) const;
  const std::string& file() const { return file_; }

  /// Parses text that must be a JSON object.
  Json parse_object(const std::string& text) const;

  /// Warns "<path>/<key>: unknown key (ignored)" for keys of `j` not in `keys`.
  void known(const Json& j, const std::string& path, const std::set<std::string>& keys) const;
  /// The same, recursively, for every object path listed in `schema`.
  void known(const Json& j, const std::string& path, const Schema& schema) const;

  // Values (the JSON path of the value itself).
  double number(const Json& j, const std::string& path) const;   ///< finite
  double positive(const Json& j, const std::string& path) const; ///< finite, > 0
  int integer(const Json& j, const std::string& path, int lo, int hi) const;
  bool boolean(const Json& j, const std::string& path) const;
  std::string string(const Json& j, const std::string& path) const;
  Eigen::Vector2d point(const Json& j, const std::string& path) const;              ///< [x, y]
  std::vector<Eigen::Vector2d> points(const Json& j, const std::string& path) const; ///< [[x, y], ...]

  // Optional members of object `j` at `path`, with a default and a range.
  /// In [lo, hi] (or (lo, hi] when open_lo).
  double num(const Json& j, const std::string& key, const std::string& path, double def, double lo, double hi,
             bool open_lo = false) const;
  int integer(const Json& j, const std::string& key, const std::string& path, int def, int lo, int hi) const;
  bool boolean(const Json& j, const std::string& key, const std::string& path, bool def) const;
  std::string str(const Json& j, const std::string& key, const std::string& path, const std::string& def) const;

 private:
  std::string file_;
  std::vector<std::string>* warnings_;
};

}  // namespace masonry
