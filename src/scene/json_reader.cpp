#include "scene/json_reader.h"

#include <cmath>

#include "core/atomic_file.h"
#include "scene/coordinate_bound.h"

namespace vg {

JsonObject::JsonObject(const nlohmann::json& j, std::string file, std::string where)
    : j_(j), file_(std::move(file)), where_(std::move(where)) {
  if (!j_.is_object())
    throw SceneError(file_ + ": " + (where_.empty() ? std::string("top level") : where_) +
                     ": expected an object");
}

void JsonObject::fail(const std::string& key, const std::string& what) const {
  throw SceneError(file_ + ": " + path(key) + ": " + what);
}

const nlohmann::json* JsonObject::get(const std::string& key) {
  known_.insert(key);
  auto it = j_.find(key);
  return it == j_.end() ? nullptr : &*it;
}

const nlohmann::json& JsonObject::require(const std::string& key) {
  const nlohmann::json* v = get(key);
  if (!v) fail(key, "missing");
  return *v;
}

namespace {
double finite_number(const JsonObject& o, const std::string& key, const nlohmann::json& v) {
  if (!v.is_number()) o.fail(key, "expected a number");
  double d = v.get<double>();
  if (!std::isfinite(d)) o.fail(key, "not a finite number");
  return d;
}
}  // namespace

double JsonObject::number(const std::string& key, double fallback) {
  const nlohmann::json* v = get(key);
  return v ? finite_number(*this, key, *v) : fallback;
}
double JsonObject::number(const std::string& key) { return finite_number(*this, key, require(key)); }

int JsonObject::integer(const std::string& key, int fallback, int lo, int hi) {
  const nlohmann::json* v = get(key);
  if (!v) return fallback;
  if (!v->is_number_integer()) fail(key, "expected an integer");
  if (!integer_in(*v, lo, hi))
    fail(key, "must be between " + std::to_string(lo) + " and " + std::to_string(hi));
  return v->get<int>();
}

bool integer_in(const nlohmann::json& v, long long lo, long long hi) {
  if (!v.is_number_integer()) return false;
  if (v.is_number_unsigned()) {
    const unsigned long long u = v.get<unsigned long long>();
    return hi >= 0 && u <= (unsigned long long)hi && (lo <= 0 || u >= (unsigned long long)lo);
  }
  const long long i = v.get<long long>();
  return i >= lo && i <= hi;
}

std::string JsonObject::string(const std::string& key) {
  const nlohmann::json& v = require(key);
  if (!v.is_string()) fail(key, "expected a string");
  return v.get<std::string>();
}
std::string JsonObject::string(const std::string& key, const std::string& fallback) {
  return has(key) ? string(key) : (get(key), fallback);
}

bool JsonObject::boolean(const std::string& key, bool fallback) {
  const nlohmann::json* v = get(key);
  if (!v) return fallback;
  if (!v->is_boolean()) fail(key, "expected true or false");
  return v->get<bool>();
}

Vec3d JsonObject::vec3(const std::string& key) {
  const nlohmann::json& v = require(key);
  if (!v.is_array() || v.size() != 3) fail(key, "expected an array of 3 numbers");
  Vec3d out;
  for (int i = 0; i < 3; ++i) out[i] = finite_number(*this, key, v[i]);
  return out;
}
Vec3d JsonObject::vec3(const std::string& key, const Vec3d& fallback) {
  return has(key) ? vec3(key) : (get(key), fallback);
}

Vec3d JsonObject::coordinates(const std::string& key) {
  const Vec3d v = vec3(key);
  if (!traceable(v)) fail(key, untraceable_message(v));
  return v;
}
Vec3d JsonObject::coordinates(const std::string& key, const Vec3d& fallback) {
  return has(key) ? coordinates(key) : (get(key), fallback);
}

Color JsonObject::color(const std::string& key, const Color& fallback) {
  const nlohmann::json* v = get(key);
  if (!v) return fallback;
  if (v->is_number()) return Color(finite_number(*this, key, *v));
  return vec3(key);
}

JsonObject JsonObject::object(const std::string& key) { return JsonObject(require(key), file_, path(key)); }

void JsonObject::allow_only(std::initializer_list<const char*> allowed) const {
  for (auto it = j_.begin(); it != j_.end(); ++it) {
    bool ok = false;
    for (const char* a : allowed) ok = ok || it.key() == a;
    if (!ok) fail(it.key(), "unknown key");
  }
}

void JsonObject::finish() const {
  for (auto it = j_.begin(); it != j_.end(); ++it)
    if (!known_.count(it.key())) fail(it.key(), "unknown key");
}

nlohmann::json read_json_object(const std::string& path) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(read_text_file(path));
  } catch (const nlohmann::json::exception& e) {  // parse_error, and out_of_range for numbers like 1e999
    throw std::runtime_error(path + ": not valid JSON (" + std::string(e.what()) + ")");
  }
  if (!j.is_object()) throw std::runtime_error(path + ": expected a JSON object");
  return j;
}

nlohmann::json with_variant_settings(const nlohmann::json& spec, const std::string& path,
                                     const std::string& variant, std::initializer_list<const char*> allowed,
                                     std::initializer_list<const char*> variants) {
  nlohmann::json effective = spec;
  for (const char* v : variants) effective.erase(v);
  if (variant.empty()) return effective;
  if (!spec.contains(variant))
    throw std::runtime_error(path + ": " + variant + ": no " + variant + " settings in this spec");
  if (!spec[variant].is_object()) throw std::runtime_error(path + ": " + variant + ": expected an object");
  JsonObject q(spec[variant], path, variant);
  q.allow_only(allowed);
  for (auto& [key, value] : spec[variant].items()) effective[key] = value;
  return effective;
}

std::pair<int, int> integer_pair(const JsonObject& o, const std::string& key, const nlohmann::json& v, int lo,
                                 int hi, const char* message) {
  if (!v.is_array() || v.size() != 2 || !integer_in(v[0], lo, hi) || !integer_in(v[1], lo, hi))
    o.fail(key, message);
  return {v[0].get<int>(), v[1].get<int>()};
}

}  // namespace vg
