#pragma once
// Strict reading of JSON objects: every key must be known, every value of the right type. Errors name the
// file and the key path ("shadow.json: objects.occluder.transform.rotat: unknown key").
#include <nlohmann/json.hpp>
#include <set>
#include <stdexcept>
#include <string>

#include "core/vec3.h"

namespace vg {

class JsonObject {
 public:
  JsonObject(const nlohmann::json& j, std::string file, std::string where);

  bool has(const std::string& key) const { return j_.contains(key); }
  /// The value at key, or nullptr; marks the key as known.
  const nlohmann::json* get(const std::string& key);
  const nlohmann::json& require(const std::string& key);

  double number(const std::string& key, double fallback);
  double number(const std::string& key);
  int integer(const std::string& key, int fallback, int lo, int hi);
  std::string string(const std::string& key);
  std::string string(const std::string& key, const std::string& fallback);
  bool boolean(const std::string& key, bool fallback);
  Vec3d vec3(const std::string& key);
  Vec3d vec3(const std::string& key, const Vec3d& fallback);
  /// vec3 whose components are coordinates the renderer can trace (coordinate_bound.h): camera points,
  /// translations, light positions and directions.
  Vec3d coordinates(const std::string& key);
  Vec3d coordinates(const std::string& key, const Vec3d& fallback);
  /// A colour: three numbers, or one number for grey.
  Color color(const std::string& key, const Color& fallback);
  JsonObject object(const std::string& key);

  /// Throws on the first key not in `allowed` (checked up front, before any content error).
  void allow_only(std::initializer_list<const char*> allowed) const;
  /// Throws on the first key that was never asked for.
  void finish() const;
  [[noreturn]] void fail(const std::string& key, const std::string& what) const;
  std::string path(const std::string& key) const { return where_.empty() ? key : where_ + "." + key; }
  const std::string& file() const { return file_; }

 private:
  const nlohmann::json& j_;
  std::string file_, where_;
  std::set<std::string> known_;
};

/// Whether v is an integer in [lo, hi] (JSON integers beyond int64, read as unsigned, included: no
/// wrap-around on the way).
bool integer_in(const nlohmann::json& v, long long lo, long long hi);
/// v (o's key): [a, b], two integers each in [lo, hi]; otherwise fails naming the key with message.
std::pair<int, int> integer_pair(const JsonObject& o, const std::string& key, const nlohmann::json& v, int lo,
                                 int hi, const char* message);

/// The JSON object in file `path`; throws "<path>: not valid JSON (…)" or "<path>: expected a JSON object".
nlohmann::json read_json_object(const std::string& path);

/// The settings of a spec with variants (experiments, optimize problems: "quick", a reduced version; "paper",
/// the paper's size and sample counts): the top level without the variants' objects, and with `variant`
/// ("" for none), the keys of that object — which may only be those in `allowed` — replacing the top-level
/// ones. `variants` are the variant objects this kind of spec may have (others stay, for the unknown-key
/// check). Throws naming the file when the variant is asked for and absent.
nlohmann::json with_variant_settings(const nlohmann::json& spec, const std::string& path,
                                     const std::string& variant, std::initializer_list<const char*> allowed,
                                     std::initializer_list<const char*> variants = {"quick"});

/// Error with the file and key path already in its message.
struct SceneError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

}  // namespace vg
