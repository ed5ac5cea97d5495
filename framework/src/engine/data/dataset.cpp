// SPDX-License-Identifier: MIT
// Dataset directories (curio/engine/data/dataset.hpp).
#include <curio/engine/data/dataset.hpp>

#include <pwd.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <vector>

#include <nlohmann/json.hpp>

#include <spdlog/spdlog.h>

#include <curio/core/scene_io.hpp>
#include <curio/core/schema_io.hpp>
#include <curio/engine/config/experiment.hpp>
#include <curio/engine/data/generate.hpp>
#include <curio/errors.hpp>
#include <curio/io/bounded_read.hpp>
#include <curio/vision/image_file.hpp>

namespace curio {
namespace fs = std::filesystem;

std::string fnv1a_hex(const std::string& bytes) {
  uint64_t h = 0xcbf29ce484222325ull;
  for (unsigned char c : bytes) {
    h ^= c;
    h *= 0x100000001b3ull;
  }
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

namespace {

// scenes.json's bytes, refused as a configuration error when the directory has none.
std::string read_scenes_file(const fs::path& scenes_path, const std::string& directory) {
  if (!fs::exists(scenes_path))
    throw ConfigError(scenes_path.string() + ": cannot open file (is '" + directory +
                      "' a curio dataset directory?)");
  try {
    return read_regular_file(scenes_path.string(), kMaxDataFileBytes, "scenes file",
                             "a scenes.json file");
  } catch (const Error& e) {
    throw ConfigError(e.what());
  }
}

// The scene file's top-level "schema" and "schema_file" fields ("" when absent), from one
// parse. Only these fields are needed here; scene_io reports malformed JSON precisely.
struct SchemaFields {
  std::string schema, schema_file;
};
SchemaFields schema_fields(const std::string& bytes) {
  const nlohmann::json j = nlohmann::json::parse(bytes, nullptr, false);
  SchemaFields f;
  if (!j.is_object()) return f;
  if (j.contains("schema") && j["schema"].is_string()) f.schema = j["schema"].get<std::string>();
  if (j.contains("schema_file") && j["schema_file"].is_string())
    f.schema_file = j["schema_file"].get<std::string>();
  return f;
}

// The schema the experiment names, else the one the scene file carries (an import from
// --schema FILE: a file in the dataset's folder, wherever it is read from), else the one it
// names.
std::string schema_name_of(const std::string& schema_name_or_path, const std::string& bytes,
                           const fs::path& scenes_path) {
  if (!schema_name_or_path.empty()) return schema_name_or_path;
  const SchemaFields f = schema_fields(bytes);
  if (!f.schema_file.empty()) {
    const fs::path file = f.schema_file;
    if (file.is_absolute() || file.filename() != file)
      throw ConfigError(scenes_path.string() +
                        ": schema_file must be a file name in the "
                        "dataset's folder, not '" +
                        file.string() + "'");
    return (scenes_path.parent_path() / file).string();
  }
  if (f.schema.empty())
    throw ConfigError(scenes_path.string() +
                      ": no top-level \"schema\" field; name the schema in the experiment "
                      "(datasets.<name>.schema)");
  return f.schema;
}

// The header only (cheap): an image whose size differs from the scene's would have its
// boxes silently clamped.
void check_image_size(const ImageRef& ref, const std::string& where) {
  ImageFileSize size;
  try {
    size = probe_image_file(ref.image_path);
  } catch (const Error& e) {
    throw ConfigError(where + ": " + e.what());
  }
  if (ref.width > 0 && ref.height > 0 && (size.width != ref.width || size.height != ref.height))
    throw ConfigError(where + ": image '" + ref.image_path + "' is " + std::to_string(size.width) +
                      " x " + std::to_string(size.height) + " pixels, but the scene says " +
                      std::to_string(ref.width) + " x " + std::to_string(ref.height));
}

// What the agent sees of scene i: its image file and a box per object (every object must
// have one).
ImageRef image_ref(const Dataset& d, size_t i, const fs::path& scenes_path, bool require_images) {
  const Scene& s = d.scenes[i];
  ImageRef ref;
  ref.dataset_id = d.view.id;
  ref.image_path = (fs::path(d.directory) / "images" / s.image_filename).string();
  ref.index = static_cast<int>(i);
  ref.width = s.width;
  ref.height = s.height;
  const std::string where = scenes_path.string() + ": scenes[" + std::to_string(i) + "]";
  for (size_t k = 0; k < s.objects.size(); ++k) {
    if (!s.objects[k].has_box)
      throw ConfigError(where + ".objects[" + std::to_string(k) +
                        "]: no \"bbox\"; the agent needs a box per object");
    ref.boxes.push_back(s.objects[k].box);
  }
  if (s.objects.empty()) throw ConfigError(where + ": a scene needs at least one object");
  const bool exists = fs::exists(ref.image_path);
  if (require_images && !exists)
    throw ConfigError(where + ": image '" + ref.image_path + "' does not exist");
  if (exists) check_image_size(ref, where);
  return ref;
}

}  // namespace

bool is_schema_file_name(const std::string& s) {
  const std::string ext = fs::path(s).extension().string();
  return ext == ".yaml" || ext == ".yml";
}

std::string scenes_file_schema(const std::string& directory) {
  const fs::path scenes_path = fs::path(directory) / "scenes.json";
  return schema_fields(read_scenes_file(scenes_path, directory)).schema;
}

Dataset load_dataset(const std::string& directory, const std::string& schema_name_or_path,
                     const std::string& name, bool require_images, LabelPolicy labels) {
  const fs::path scenes_path = fs::path(directory) / "scenes.json";
  const std::string bytes = read_scenes_file(scenes_path, directory);
  const std::string schema_name = schema_name_of(schema_name_or_path, bytes, scenes_path);
  Dataset d;
  d.name = name;
  d.directory = directory;
  d.schema = load_schema(schema_name);
  d.content_hash = fnv1a_hex(bytes);
  d.scenes = parse_scene_json(bytes, scenes_path.string(), d.schema, labels).scenes;
  d.view.id = name + "@" + d.content_hash;
  d.view.directory = directory;
  for (size_t i = 0; i < d.scenes.size(); ++i)
    d.view.images.push_back(image_ref(d, i, scenes_path, require_images));
  return d;
}

// Part of every cached dataset's name: bump it whenever the renderer's pixels or the
// sampler's scenes change, so that stale caches are never reused. r3: the split's name is
// part of every image's random stream.
constexpr const char* kRendererRevision = "r3";

std::string cache_directory() {
  if (const char* d = std::getenv("CURIO_CACHE_DIR"); d && *d) return d;
  if (const char* d = std::getenv("XDG_CACHE_HOME"); d && *d)
    return (fs::path(d) / "curio").string();
  if (const char* d = std::getenv("HOME"); d && *d)
    return (fs::path(d) / ".cache" / "curio").string();
  // No shared fallback: a folder in the world-writable temporary directory could be made by
  // another user first, with datasets of their choosing. The account's own home, else stop.
  std::vector<char> buf(16384);
  passwd entry{};
  passwd* found = nullptr;
  if (::getpwuid_r(::getuid(), &entry, buf.data(), buf.size(), &found) == 0 && found &&
      found->pw_dir && *found->pw_dir && std::string(found->pw_dir) != "/")
    return (fs::path(found->pw_dir) / ".cache" / "curio").string();
  throw Error(
      "no folder for curio's cache: HOME is not set and the account has no home; set "
      "CURIO_CACHE_DIR to a folder of your own");
}

Dataset materialize_dataset(const DatasetSpec& spec, bool require_images) {
  std::string dir = spec.path;
  if (dir.empty()) {
    const GenerateSpec& g = spec.generate;
    dir = (fs::path(cache_directory()) / "datasets" /
           (g.split + "-" + g.subset + "-n" + std::to_string(g.count) + "-s" +
            std::to_string(g.seed) + "-" + std::to_string(g.width) + "x" +
            std::to_string(g.height) + "-" + kRendererRevision))
              .string();
  }
  // A rendered dataset in the cache is trusted only when this account made it: one that
  // another user owns, or may write, could hold any images and labels.
  if (spec.path.empty() && fs::exists(fs::path(dir) / "scenes.json")) {
    for (const fs::path& p : {fs::path(dir), fs::path(dir) / "scenes.json"}) {
      struct stat st {};
      if (::stat(p.c_str(), &st) != 0) continue;
      if (st.st_uid != ::getuid() || (st.st_mode & S_IWOTH) != 0)
        throw Error("dataset '" + spec.name + "': the cached copy '" + p.string() +
                    "' belongs to another user or may be written by others; curio does not "
                    "trust it. Remove it, or set CURIO_CACHE_DIR to a folder of your own");
    }
  }
  if (!fs::exists(fs::path(dir) / "scenes.json")) {
    if (!spec.has_generate)
      throw ConfigError(spec.where + ": dataset '" + spec.name + "': no scenes.json in '" + dir +
                        "'");
    spdlog::info("dataset '{}': rendering {} {} images of the {} split into {}", spec.name,
                 spec.generate.count, spec.generate.subset, spec.generate.split, dir);
    generate_dataset(spec.generate, dir);
  }
  return load_dataset(dir, spec.schema, spec.name, require_images);
}

}  // namespace curio
