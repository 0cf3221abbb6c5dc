// The loaders' fuzzing entry points (entry_points.h). Cost: one parse of the input, plus one
// write of it to a file in memory (/dev/shm) for the loaders that read only from a path.
#include "entry_points.h"

#include <toml++/toml.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "core/error.h"
#include "io/image_io.h"
#include "io/json_reader.h"
#include "io/scene_loader.h"
#include "io/settings_json.h"
#include "io/settings_reader.h"
#include "io/toml_reader.h"
#include "scene/render_settings.h"
#include "scene/scene.h"

namespace lucerna::fuzz {
namespace fs = std::filesystem;

namespace {

// This process's folder for input files, created on first use and removed at exit. Held by a
// pointer that is never deleted, so that it outlives the static destructors the exit handler
// may run after.
const fs::path& scratchFolder() {
    static const fs::path* const folder = [] {
        const fs::path shm = "/dev/shm";
        std::error_code ec;
        const fs::path base = fs::is_directory(shm, ec) ? shm : fs::temp_directory_path();
        auto* f = new fs::path(base / ("lucerna-fuzz-" + std::to_string(::getpid())));
        fs::create_directories(*f);
        std::atexit([] {
            std::error_code ignored;
            fs::remove_all(scratchFolder(), ignored);
        });
        return f;
    }();
    return *folder;
}

std::string writeScratch(const std::string& name, std::string_view bytes) {
    const fs::path path = scratchFolder() / name;
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(bytes.data(), std::streamsize(bytes.size()));
    out.close();
    if (!out) throw std::runtime_error("fuzz: cannot write " + path.string());
    return path.string();
}

std::string_view text(const uint8_t* data, size_t size) {
    return {reinterpret_cast<const char*>(data), size};
}

void meshFile(const uint8_t* data, size_t size, const char* name) {
    if (size > kMaxInput) return;
    const std::string path = writeScratch(name, text(data, size));
    Scene scene;
    std::vector<std::string> warnings;
    loadGltfInto(scene, path, Mat4f::identity(), &warnings);
}

}  // namespace

void tomlScene(const uint8_t* data, size_t size) {
    if (size > kMaxInput) return;
    parseTomlScene(std::string(text(data, size)), LUCERNA_FUZZ_DATA "/fuzz-input.toml");
}

void gltf(const uint8_t* data, size_t size) {
    meshFile(data, size, "in.gltf");
}
void glb(const uint8_t* data, size_t size) {
    meshFile(data, size, "in.glb");
}

void objMtl(const uint8_t* data, size_t size) {
    if (size > kMaxInput) return;
    const std::string_view all = text(data, size);
    const size_t cut = all.find(kObjMtlSeparator);
    const fs::path mtl = scratchFolder() / kMtlName;
    std::error_code ignored;
    fs::remove(mtl, ignored);
    if (cut != std::string_view::npos) writeScratch(kMtlName, all.substr(cut + 1));
    const std::string path = writeScratch("in.obj", all.substr(0, cut));
    Scene scene;
    std::vector<std::string> warnings;
    loadObjInto(scene, path, Mat4f::identity(), &warnings);
}

void image(const uint8_t* data, size_t size) {
    if (size > kMaxInput || size == 0) return;
    decodeImage(data, size, "fuzz-input", size % 2 == 1);
}

void savedView(const uint8_t* data, size_t size) {
    if (size > kMaxInput) return;
    parseSavedViewJson(std::string(text(data, size)), "fuzz-input.json");
}

void settings(const uint8_t* data, size_t size) {
    if (size > kMaxInput) return;
    const std::string input(text(data, size));
    RenderSettings s;
    if (!input.empty() && input[0] == '{') {
        const std::string file = "fuzz-input.json";
        loader::OrderedJson doc;
        try {
            doc = loader::OrderedJson::parse(input);
        } catch (const loader::OrderedJson::exception& e) {
            fail("{}: invalid JSON: {}", file, e.what());
        }
        if (!doc.is_object()) fail("{}: expected a JSON object", file);
        loader::JsonReader r(file, doc, "settings");
        loader::readSettings(r, s);
        r.finish("in settings");
    } else {
        const std::string file = "fuzz-input.toml";
        toml::table table;
        try {
            table = toml::parse(input, file);
        } catch (const toml::parse_error& e) {
            fail("{}: TOML syntax error: {}", file, e.description());
        }
        loader::TomlReader r(file, table, "render");
        loader::readSettings(r, s);
        r.finish("in the [render] table");
    }
    s.validate();
}

EntryPoint entryPoint(std::string_view name) {
    if (name == "toml") return tomlScene;
    if (name == "gltf") return gltf;
    if (name == "glb") return glb;
    if (name == "obj") return objMtl;
    if (name == "image") return image;
    if (name == "view") return savedView;
    if (name == "settings") return settings;
    return nullptr;
}

}  // namespace lucerna::fuzz
