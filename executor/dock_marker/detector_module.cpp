#include "executor/dock_marker/detector_module.hpp"

#include <dlfcn.h>

#include <atomic>

namespace swath::exec {

namespace {
std::atomic<DetectorModuleEntry> g_entry{nullptr};

std::unique_ptr<MarkerDetector> from_module(const RearCamera& camera, const DockGeometry& dock) {
  const DetectorModuleEntry entry = g_entry.load();
  return std::unique_ptr<MarkerDetector>(entry ? entry(camera, dock) : nullptr);
}
}  // namespace

std::string load_detector_module(const std::string& path) {
  // Kept loaded for the life of the process: detectors made from it live as long.
  void* handle = ::dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (handle == nullptr) {
    const char* e = ::dlerror();
    return path + ": " + (e ? e : "dlopen failed");
  }
  auto entry = reinterpret_cast<DetectorModuleEntry>(::dlsym(handle, kDetectorModuleSymbol));
  if (entry == nullptr) return path + ": no symbol " + kDetectorModuleSymbol;
  g_entry.store(entry);
  set_marker_detector_factory(&from_module);
  return {};
}

}  // namespace swath::exec
