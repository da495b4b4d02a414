// No input aborts the process: the shipped scenes, mutated at random (values replaced by NaN, ±1e308, ±2^63,
// ±1e19, empty strings, lists and objects, keys and array elements deleted, files truncated), each give a
// one-line error naming the file, or a render. Most go through the library in this process (a crash fails
// the whole test binary); a sample goes through the CLI to check its exit status (0 or 1, never a signal),
// its one line on stderr and that a failed run writes nothing.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <random>
#include <set>

#include "core/atomic_file.h"
#include "json_places.h"
#include "scene/accel.h"
#include "test_util.h"

extern char** environ;

namespace vg {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// Every case is reproducible from the seed: scene, mutations and their places are drawn from it.
constexpr uint64_t kSeed = 20261219;
constexpr int kMutationsPerScene = 240;  // × 25 shipped scenes: 6,000 scenes
constexpr int kCliEvery = 20;            // every 20th case also through the CLI (300)

// The generator sizes of the shipped scenes (the fig10 teapots and tree have up to 5M triangles) clamped so
// that every scene costs milliseconds. No mutation can make a shape larger again: every replacement value
// is outside each size key's range or of the wrong type, and a deleted size key falls back to its default
// (at most 40K triangles: a tree of 10,000 leaves).
void shrink(json& scene) {
  if (!scene.contains("objects") || !scene["objects"].is_object()) return;
  const std::pair<const char*, int> caps[] = {{"leaves", 50},      {"resolution", 3}, {"subdivide", 1},
                                              {"subdivisions", 2}, {"frequency", 4},  {"segments", 16},
                                              {"rings", 2}};
  for (auto& [name, object] : scene["objects"].items()) {
    if (!object.contains("shape")) continue;
    json& shape = object["shape"];
    for (const auto& [key, cap] : caps)
      if (shape.contains(key) && shape[key].is_number_integer())
        shape[key] = std::min(shape[key].get<int>(), cap);
  }
}

// Placeholders for what nlohmann::json cannot hold, put into the text after dumping.
const char* const kNanMark = "@@NaN@@";
const char* const kHugeMark = "@@1e999@@";

json replacement(std::mt19937_64& rng) {
  const json scalars[] = {kNanMark, kHugeMark, nullptr, 1e308, -1e308, uint64_t(1) << 63,
                          std::numeric_limits<int64_t>::min(), 1e19, -1e19, 1.5e11, -1e11,
                          // extremes most keys accept, so that mutated scenes also reach the renderer
                          1e10, -1e10, 0, -1, 0.5, 1e-308, 5e-324, "", true};
  const size_t n = std::size(scalars);
  switch (std::uniform_int_distribution<int>(0, 9)(rng)) {
    case 0:
      return json::array();
    case 1: {  // a list of three: what vectors expect, with values that are not
      const json v = scalars[rng() % n];
      return json::array({v, v, scalars[rng() % n]});
    }
    case 2:
      return json::object();
    default:
      return scalars[rng() % n];
  }
}

using test::collect_places;

// A place drawn either uniformly over all places, or by a random descent from the root that stops at each
// level with probability 1/3 (so that a long array, such as a heightfield's heights, does not take most
// of the draws).
json::json_pointer random_place(const json& doc, std::mt19937_64& rng) {
  if (rng() % 2) {
    std::vector<json::json_pointer> places;
    collect_places(doc, json::json_pointer(), places);
    return places[rng() % places.size()];
  }
  json::json_pointer at;
  const json* node = &doc;
  while ((node->is_object() || node->is_array()) && !node->empty()) {
    const size_t k = rng() % node->size();
    if (node->is_object()) {
      auto it = node->begin();
      std::advance(it, k);
      at /= it.key();
      node = &*it;
    } else {
      at /= k;
      node = &(*node)[k];
    }
    if (rng() % 3 == 0) break;
  }
  return at.empty() ? json::json_pointer("/camera") : at;
}

std::string mutate(json doc, std::mt19937_64& rng) {
  const int count = 1 + int(rng() % 4 == 0) + int(rng() % 8 == 0);
  for (int m = 0; m < count; ++m) {
    const json::json_pointer at = random_place(doc, rng);
    if (!doc.contains(at)) continue;  // removed by an earlier mutation
    if (rng() % 4 == 0) {             // delete the key or element
      json& parent = doc[at.parent_pointer()];
      if (parent.is_object())
        parent.erase(at.back());
      else
        parent.erase(size_t(std::stoul(at.back())));
    } else {
      doc[at] = replacement(rng);
    }
  }
  std::string text = doc.dump(1);
  for (const auto& [mark, literal] : {std::pair{kNanMark, "NaN"}, std::pair{kHugeMark, "1e999"}})
    for (size_t p; (p = text.find('"' + std::string(mark) + '"')) != std::string::npos;)
      text.replace(p, std::string(mark).size() + 2, literal);
  if (rng() % 16 == 0) text.resize(rng() % (text.size() + 1));  // a truncated file
  return text;
}

struct Case {
  std::string name, text;
  std::string error;  // in-process: the loader's or renderer's message, "" if it rendered
};

// Loads and renders one scene as `visgrad render SCENE --size 8x8 --spp 1` does.
std::string run_in_process(const std::string& text, const std::string& path) {
  try {
    Scene scene = load_scene_from_text(text, path);
    scene.camera.width = scene.camera.height = 8;
    test::estimate(scene, "none", nullptr, 1, 0, /*threads=*/1);
  } catch (const std::exception& e) {
    return std::string(e.what()).empty() ? "(empty message)" : e.what();
  }
  return "";
}

struct CliRun {
  pid_t pid = -1;
  size_t index = 0;
  fs::path err, out;
};

CliRun spawn_cli(const fs::path& scene, const fs::path& dir, size_t index) {
  CliRun r;
  r.index = index;
  r.err = dir / ("err-" + std::to_string(index));
  r.out = dir / ("out-" + std::to_string(index));
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&actions, 2, r.err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  std::vector<std::string> args = {VISGRAD_BIN, "render",      scene.string(), "--size", "8x8",
                                   "--spp",     "1",           "--threads",    "1",      "--quiet",
                                   "--out",     r.out.string()};
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  EXPECT_EQ(posix_spawn(&r.pid, VISGRAD_BIN, &actions, nullptr, argv.data(), environ), 0);
  posix_spawn_file_actions_destroy(&actions);
  return r;
}

int count_files(const fs::path& dir) {
  if (!fs::exists(dir)) return 0;
  int n = 0;
  for (auto& e : fs::recursive_directory_iterator(dir)) n += e.is_regular_file();
  return n;
}

}  // namespace

TEST(Robustness, MutatedScenesExitCleanly) {
  const auto start = std::chrono::steady_clock::now();
  const fs::path dir = test::fresh_dir("mutated");
  const fs::path shipped = fs::path(VISGRAD_SOURCE_DIR) / "experiments" / "scenes";
  std::vector<fs::path> scenes;
  for (const auto& e : fs::directory_iterator(shipped)) {
    if (e.path().extension() == ".json") scenes.push_back(e.path());
    if (e.path().extension() == ".obj") fs::copy_file(e.path(), dir / e.path().filename());  // their meshes
  }
  std::sort(scenes.begin(), scenes.end());
  ASSERT_GE(scenes.size(), 20u);

  std::mt19937_64 rng(kSeed);
  std::vector<Case> cases;
  for (const fs::path& scene : scenes) {
    json doc = json::parse(read_text_file(scene.string()));
    shrink(doc);
    for (int k = 0; k < kMutationsPerScene; ++k)
      cases.push_back({scene.stem().string() + "-" + std::to_string(k) + ".json", mutate(doc, rng), ""});
  }
  // The issue's crashes, whatever the draws: camera points beyond Embree's float limit (1.8e18).
  for (const char* origin : {"[-9223372036854775808, -4.2, 3]", "[1e19, 0, 1]", "[0, 1e308, 1]"}) {
    json doc = json::parse(read_text_file((shipped / "shadow.json").string()));
    doc["camera"]["look_at"]["origin"] = json::parse(origin);
    cases.push_back({"origin-" + std::to_string(cases.size()) + ".json", doc.dump(), ""});
  }

  int rendered = 0;
  for (Case& c : cases) {
    const std::string path = (dir / c.name).string();
    c.error = run_in_process(c.text, path);
    if (c.error.empty()) {
      ++rendered;
      continue;
    }
    EXPECT_EQ(c.error.find('\n'), std::string::npos) << c.name << ": " << c.error;
    EXPECT_EQ(c.error.rfind(path + ": ", 0), 0u) << "the message does not name the file: " << c.error;
  }
  EXPECT_FALSE(HasFailure()) << "in-process failures above";
  const double in_process = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

  // The CLI, two processes at a time: every kCliEvery-th case and the origin cases at the end.
  std::vector<size_t> cli;
  for (size_t i = 0; i < cases.size(); ++i)
    if (i % kCliEvery == 0 || i + 3 >= cases.size()) cli.push_back(i);
  std::vector<CliRun> running;
  auto finish = [&](const CliRun& r, int status) {
    const Case& c = cases[r.index];
    ASSERT_TRUE(WIFEXITED(status)) << c.name << " ended by signal " << WTERMSIG(status) << ":\n" << c.text;
    const int code = WEXITSTATUS(status);
    const std::string err = read_text_file(r.err.string());
    if (c.error.empty()) {
      EXPECT_EQ(code, 0) << c.name << ": " << err;
      EXPECT_EQ(err, "") << c.name;
    } else {
      EXPECT_EQ(code, 1) << c.name << ": " << err;
      EXPECT_EQ(err, "visgrad: error: " + c.error + "\n") << c.name;
      EXPECT_EQ(count_files(r.out), 0) << c.name << ": output written despite the error";
    }
  };
  for (size_t i : cli) {
    const fs::path scene = dir / cases[i].name;
    std::ofstream(scene) << cases[i].text;
    if (running.size() == 2) {
      int status = 0;
      const pid_t done = waitpid(-1, &status, 0);
      auto it = std::find_if(running.begin(), running.end(), [&](const CliRun& r) { return r.pid == done; });
      ASSERT_NE(it, running.end());
      const CliRun r = *it;
      running.erase(it);
      finish(r, status);
    }
    running.push_back(spawn_cli(scene, dir, i));
  }
  for (const CliRun& r : running) {
    int status = 0;
    waitpid(r.pid, &status, 0);
    finish(r, status);
  }

  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf(
      "%zu mutated scenes (%d rendered, %zu refused) in %.1f s, %zu of them through the CLI in %.1f s\n",
      cases.size(), rendered, cases.size() - rendered, in_process, cli.size(), seconds - in_process);
  EXPECT_GT(rendered, int(cases.size()) / 20) << "too few mutations leave a scene that renders";
  fs::remove_all(dir);
}

TEST(Robustness, RaysEmbreeWouldRefuseMissInsteadOfAborting) {
  // Embree asserts |origin|, |direction| ≤ 1.844e18, tnear ≥ 0 and no NaN, and aborts the process on any
  // other ray: such rays are not cast, in single calls and in packets, and the others in a packet still are.
  const Scene scene = test::small_scene("shadow.json", 8);
  const Accel accel(scene);
  const Vec3d down(0, 0, -1), above(0, 0, 3);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const Ray good{above, down, 0, 1e30};
  ASSERT_TRUE(accel.intersect(good.o, good.d).hit());
  const Ray refused[] = {{Vec3d(nan, 0, 3), down, 0, 1e30},
                         {Vec3d(0, 0, 1e19), down, 0, 1e30},
                         {above, Vec3d(0, nan, -1), 0, 1e30},
                         {above, Vec3d(0, 0, -1e300), 0, 1e30},
                         {above, down, -1, 1e30},
                         {above, down, nan, 1e30},
                         {above, down, 0, nan}};
  for (const Ray& r : refused) {
    EXPECT_FALSE(accel.intersect(r.o, r.d, r.tmin, r.tmax).hit());
    EXPECT_FALSE(accel.occluded(r.o, r.d, r.tmin, r.tmax));
    for (int count : {2, 4}) {
      const Ray packet[4] = {r, good, r, good};
      RayHit hits[4];
      bool blocked[4];
      accel.intersect(packet, count, hits);
      accel.occluded(packet, count, blocked);
      for (int k = 0; k < count; ++k) {
        EXPECT_EQ(hits[k].hit(), k % 2 == 1) << k;
        EXPECT_EQ(blocked[k], k % 2 == 1) << k;
      }
    }
  }
}

}  // namespace vg
