#include "generator/core/json_reader.h"

#include <cmath>
#include <stdexcept>

#include "generator/core/errors.h"

namespace masonry {

nlohmann::json parse_json(const std::string& text, const std::string& where) {
  using Json = nlohmann::json;
  bool too_deep = false;
  const Json::parser_callback_t limit = [&too_deep](int depth, Json::parse_event_t event, Json&) {
    if ((event == Json::parse_event_t::object_start || event == Json::parse_event_t::array_start) && depth >= kMaxJsonDepth) {
      too_deep = true;
      throw std::length_error("depth");
    }
    return true;
  };
  try {
    return Json::parse(text, limit);
  } catch (const std::length_error&) {
    if (!too_deep) throw;
    throw InvalidInput(where + ": JSON nested deeper than " + std::to_string(kMaxJsonDepth) + " levels");
  } catch (const Json::parse_error& e) {
    throw InvalidInput(where + ": malformed JSON: " + e.what());
  } catch (const Json::exception& e) {  // e.g. out_of_range.406: a number beyond the double range
    throw InvalidInput(where + ": malformed JSON: " + e.what());
  }
}

std::string dump_json(const nlohmann::json& j, const std::string& where) {
  try {
    return j.dump();
  } catch (const nlohmann::json::type_error& e) {
    throw InvalidInput(where + ": a string is not valid UTF-8 (" + e.what() + ")");
  }
}

JsonReader::JsonReader(std::string file, std::vector<std::string>* warnings)
    : file_(file.empty() ? std::string("<scene>") : std::move(file)), warnings_(warnings) {}

void JsonReader::fail(const std::string& path, const std::string& msg) const {
  throw InvalidInput(file_ + ": " + (path.empty() ? "/" : path) + ": " + msg);
}

JsonReader::Json JsonReader::parse_object(const std::string& text) const {
  Json j = parse_json(text, file_ + ": /");
  if (!j.is_object()) fail("", "a scene must be a JSON object");
  return j;
}

void JsonReader::known(const Json& j, const std::string& path, const std::set<std::string>& keys) const {
  if (!j.is_object() || !warnings_) return;
  for (const auto& [k, v] : j.items())
    if (!keys.count(k)) warnings_->push_back(path + "/" + k + ": unknown key (ignored)");
}

void JsonReader::known(const Json& j, const std::string& path, const Schema& schema) const {
  const auto it = schema.find(path);
  if (it == schema.end() || !j.is_object() || !warnings_) return;
  for (const auto& [k, v] : j.items()) {
    if (!it->second.count(k)) warnings_->push_back(path + "/" + k + ": unknown key (ignored)");
    else known(v, path + "/" + k, schema);
  }
}

double JsonReader::number(const Json& j, const std::string& path) const {
  if (!j.is_number()) fail(path, "expected a number");
  const double v = j.get<double>();
  if (!std::isfinite(v)) fail(path, "must be finite");
  return v;
}

double JsonReader::positive(const Json& j, const std::string& path) const {
  const double v = number(j, path);
  if (!(v > 0)) fail(path, "must be > 0");
  return v;
}

int JsonReader::integer(const Json& j, const std::string& path, int lo, int hi) const {
  if (!j.is_number_integer()) fail(path, "expected an integer");
  const auto v = j.get<long long>();
  if (v < lo || v > hi) fail(path, "must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
  return static_cast<int>(v);
}

bool JsonReader::boolean(const Json& j, const std::string& path) const {
  if (!j.is_boolean()) fail(path, "expected true or false");
  return j.get<bool>();
}

std::string JsonReader::string(const Json& j, const std::string& path) const {
  if (!j.is_string()) fail(path, "expected a string");
  return j.get<std::string>();
}

Eigen::Vector2d JsonReader::point(const Json& j, const std::string& path) const {
  if (!j.is_array() || j.size() != 2) fail(path, "expected a point [x, y]");
  return {number(j[0], path + "/0"), number(j[1], path + "/1")};
}

std::vector<Eigen::Vector2d> JsonReader::points(const Json& j, const std::string& path) const {
  if (!j.is_array()) fail(path, "expected a list of points [[x, y], ...]");
  std::vector<Eigen::Vector2d> p;
  for (size_t i = 0; i < j.size(); ++i) p.push_back(point(j[i], path + "/" + std::to_string(i)));
  return p;
}

double JsonReader::num(const Json& j, const std::string& key, const std::string& p, double def, double lo, double hi,
                       bool open_lo) const {
  if (!j.contains(key)) return def;
  const Json& v = j[key];
  if (!v.is_number()) fail(p + "/" + key, "expected a number");
  const double x = v.get<double>();
  if (!std::isfinite(x) || x < lo || x > hi || (open_lo && x <= lo))
    fail(p + "/" + key, "must be in " + std::string(open_lo ? "(" : "[") + std::to_string(lo) + ", " + std::to_string(hi) + "]");
  return x;
}

int JsonReader::integer(const Json& j, const std::string& key, const std::string& p, int def, int lo, int hi) const {
  if (!j.contains(key)) return def;
  return integer(j[key], p + "/" + key, lo, hi);
}

bool JsonReader::boolean(const Json& j, const std::string& key, const std::string& p, bool def) const {
  if (!j.contains(key)) return def;
  return boolean(j[key], p + "/" + key);
}

std::string JsonReader::str(const Json& j, const std::string& key, const std::string& p, const std::string& def) const {
  if (!j.contains(key)) return def;
  return string(j[key], p + "/" + key);
}

}  // namespace masonry
