// The dock-marker detector as a loadable module, for programs of the executor layer (swath-exec)
// that may not link OpenCV: libswath_dock_marker_module.so exports one C entry point, and
// load_detector_module() dlopen()s it and installs it as the executor's detector factory.
#pragma once

#include <string>

#include "executor/dock_marker/marker_detector.hpp"

namespace swath::exec {

// The module's entry point: a new detector (delete it through MarkerDetector's virtual dtor).
using DetectorModuleEntry = MarkerDetector* (*)(const RearCamera&, const DockGeometry&);
inline constexpr const char* kDetectorModuleSymbol = "swath_make_dock_marker_detector";

// Loads the module at `path` and installs it; an empty string on success, else why not.
std::string load_detector_module(const std::string& path);

}  // namespace swath::exec
