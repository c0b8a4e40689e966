// libFuzzer harness: the map readers on untrusted files. The first byte chooses the reader:
// a map_server YAML with a PGM image, the same with a PNG image, a Moving AI map, a Moving AI
// scenario, an elevation tile (YAML + 16-bit PNG); the rest of the input is the file (for the
// YAML readers: the YAML, then after a NUL byte the image). Readers may throw tseasl::Error; no
// other outcome is allowed.
#include "tseasl/core/error.hpp"
#include "tseasl/core/map_io.hpp"
#include "tseasl/core/terrain.hpp"

#include <unistd.h>

#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

namespace {

/// This process's scratch folder; never destroyed, so the exit handler can still read it.
const std::filesystem::path* scratch_dir = nullptr;

const std::filesystem::path& scratch() {
  if (scratch_dir == nullptr) {
    scratch_dir = new std::filesystem::path(std::filesystem::temp_directory_path() /
                                            ("tseasl-fuzz-maps-" + std::to_string(::getpid())));
    std::filesystem::create_directories(*scratch_dir);
    // libFuzzer ends a timed run with exit(): the scratch files go with it.
    std::atexit([] {
      std::error_code ignored;
      std::filesystem::remove_all(*scratch_dir, ignored);
    });
  }
  return *scratch_dir;
}

void write(const std::filesystem::path& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary).write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  const int reader = data[0] % 5;
  const std::string rest(reinterpret_cast<const char*>(data) + 1, size - 1);
  const auto nul = rest.find('\0');
  const std::string yaml = nul == std::string::npos ? rest : rest.substr(0, nul);
  const std::string image = nul == std::string::npos ? std::string() : rest.substr(nul + 1);
  const auto dir = scratch();
  try {
    switch (reader) {
      case 0:
      case 1: {
        // The YAML names its image; whatever it names, image.pgm / image.png hold the bytes.
        write(dir / "image.pgm", image);
        write(dir / "image.png", image);
        write(dir / "map.yaml", yaml);
        (void)tseasl::loadRosMap(dir / "map.yaml");
        break;
      }
      case 2:
        write(dir / "grid.map", rest);
        (void)tseasl::loadMovingAiMap(dir / "grid.map");
        break;
      case 3:
        write(dir / "queries.scen", rest);
        (void)tseasl::loadMovingAiScenario(dir / "queries.scen");
        break;
      default:
        write(dir / "ground.png", image);
        write(dir / "ground.yaml", yaml);
        (void)tseasl::loadElevation(dir / "ground.yaml");
        break;
    }
  } catch (const tseasl::Error&) {
    // A clear error naming the file: what a bad file must give.
  }
  return 0;
}
